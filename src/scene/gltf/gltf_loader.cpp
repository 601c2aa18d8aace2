// glTF 2.0 -> SceneDesc: loadGltf() and the Loader's driver, run(). The module is this folder,
// src/scene/gltf/ (loader_internal.h lists which file holds which section); this is the one
// translation unit that compiles tinygltf (TINYGLTF_IMPLEMENTATION).
//
// Division of labour: tinygltf parses the JSON into its Model and fetches the buffers (external
// files, data URIs, the GLB BIN chunk) and checks their sizes. It does *not* check most index
// ranges or any accessor bounds, so every index, offset, stride and count is validated by the
// sections before a byte is read. Images are never decoded by tinygltf (no stb_image here):
// external images are left as URIs (TINYGLTF_NO_EXTERNAL_IMAGE) and the image callback only
// keeps the raw bytes of data-URI images; we decode through mdlc::image once we know whether an
// image is used as colour (sRGB) or data (linear). Where tinygltf refuses a file without a JSON
// path, parsing.cpp finds one.

#define TINYGLTF_IMPLEMENTATION
#include "scene/gltf/loader_internal.h"

#include <filesystem>

namespace mdlc::scene {
namespace gltf_detail {

namespace fs = std::filesystem;

Loader::Loader(std::string path, LoadOptions opts) : file_(std::move(path)), opts_(opts) {
    baseDir_ = fs::path(file_).parent_path().string();
}

SceneDesc Loader::run() {
    parse();
    checkExtensions(model_.extensionsUsed, model_.extensionsRequired);
    out_.sourceFile = file_;
    convertMaterials();
    convertMeshes();
    convertCameras();
    convertLights();
    convertNodes();
    convertSkins();
    convertAnimations();
    // Each section has checked what it reads (bounds before any byte), with messages that name
    // the referring property; now the rest of the file: every view, accessor, texture, sampler
    // and image, used or not.
    checkBuffersAndAccessors();
    checkTexturesAndImages();
    chooseScene();
    return std::move(out_);
}

/// The file that a buffer's or image's relative URI names: percent-decoded, then resolved
/// against the glTF file's directory. Defined here because tinygltf's urldecode exists only in
/// the translation unit that compiles tinygltf.
std::string Loader::uriToPath(const std::string& uri) const {
    std::string decoded = tinygltf::dlib::urldecode(uri);
    return baseDir_.empty() ? decoded : (fs::path(baseDir_) / decoded).string();
}

}  // namespace gltf_detail

SceneDesc loadGltf(const std::string& path, const LoadOptions& options) {
    try {
        return gltf_detail::Loader(path, options).run();
    } catch (const LoadError&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw LoadError(path, "", "out of memory while loading");
    } catch (const std::exception& e) {
        // tinygltf / nlohmann may throw on inputs we did not anticipate; keep the contract.
        throw LoadError(path, "", std::string("cannot load: ") + e.what());
    }
}

}  // namespace mdlc::scene
