#pragma once
// How the glTF loader's messages ("FILE: JSON.PATH: message") name things: JSON paths, counts
// and the glTF names of enum values. Internal to the loader (src/scene/gltf/).

#include <cstddef>
#include <string>

namespace mdlc::scene::gltf_detail {

/// "array[i]", e.g. at("meshes", 3) == "meshes[3]".
std::string at(const std::string& array, size_t i);

/// "n word" or "n words", e.g. count(2, "accessor") == "2 accessors".
std::string count(size_t n, const std::string& word);

/// The glTF names of an accessor component type, an accessor type and a primitive mode; "?"
/// for a value glTF does not define.
const char* componentTypeName(int t);
const char* typeName(int t);
const char* modeName(int mode);

}  // namespace mdlc::scene::gltf_detail
