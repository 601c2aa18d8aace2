#pragma once
// glTF 2.0 loader: .gltf (external files or data URIs) and .glb into a SceneDesc.
//
// This is the only module that knows about tinygltf; it is implemented in src/scene/gltf/.
// tinygltf parses the JSON and fetches the buffers; everything it does not check (index ranges,
// accessor and bufferView bounds, component types, counts, hierarchy shape, finite values) is
// validated there before any byte is read, so a malformed file produces a LoadError and never a
// crash, an out-of-bounds read or a hang.
// docs/scene-loading.md describes the supported subset and every conversion choice.

#include <string>

#include "scene/scene_desc.h"

namespace mdlc::scene {

struct LoadOptions {
    /// Scene to load: -1 = the file's "scene" property, or scenes[0] when it has none.
    int sceneIndex = -1;
};

/// Loads a glTF 2.0 asset. The format is chosen by content (the "glTF" GLB magic), not by the
/// file name; relative URIs resolve against the file's directory.
///
/// Guarantees on the returned SceneDesc (beyond scene_desc.h's own contracts):
/// - sourceFile == path; nodes/meshes/materials/cameras/lights keep the file's indices, so
///   "meshes[3]" in a diagnostic is SceneDesc::meshes[3]. All of the file's nodes and meshes are
///   converted (not only the chosen scene's); rootNodes are the chosen scene's roots.
/// - The node graph is a forest: every index is in range, no node has two parents, no cycles,
///   no root is another node's child (flattenNodes relies on this).
/// - Every primitive is a triangle list: TRIANGLES as is, TRIANGLE_STRIP / TRIANGLE_FAN converted;
///   points and lines are skipped with a warning (the MeshDesc keeps its remaining primitives,
///   each with its original jsonPath). Positions are finite; indices < positions.size().
/// - normals are always present and unit length. When the file has no NORMAL the loader makes
///   flat normals, as the glTF spec requires, by giving each triangle its own three vertices
///   (and, per spec, ignores any TANGENT given in that case).
/// - uvs: TEXCOORD_0 (normalized integers decoded to [0,1]) or empty.
/// - tangents: TANGENT when given (xyz normalized, w = ±1); otherwise computed from the UVs
///   (MikkTSpace-like, see mesh_attributes.h) when the primitive's material has a normal texture
///   and the primitive has UVs; otherwise empty.
/// - Texture references point at decoded images: colour textures (base colour, emissive) are
///   decoded from sRGB to linear, data textures (metallic-roughness, normal) stay linear; an
///   image used both ways is stored twice. A texture that cannot be read or decoded is a warning
///   and the reference is dropped (the material falls back to its factors).
/// - animations keep the file's indices (and their samplers'); channels are the supported ones
///   (node translation/rotation/scale; weights and extension targets are skipped with a
///   warning) and satisfy AnimationSampler/AnimationChannel's contracts in scene_desc.h.
/// - At least one mesh instance with triangles or one light is reachable from rootNodes.
///
/// Throws mdlc::LoadError(path, jsonPath, message) for an unreadable or malformed file, e.g.
/// "scene.gltf: meshes[0].primitives[0].indices: index 7 >= vertex count 4". Warnings (skipped
/// primitives, unsupported optional extensions, BLEND treated as opaque, missing textures) go to
/// mdlc::log::warn, also prefixed "FILE: JSON.PATH: ".
SceneDesc loadGltf(const std::string& path, const LoadOptions& options = {});

}  // namespace mdlc::scene
