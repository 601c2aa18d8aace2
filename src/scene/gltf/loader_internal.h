#pragma once
// What the parts of the glTF loader share: tinygltf (included the one way), the Loader class
// that holds the parsed model and the SceneDesc being built, and the accessor types. Internal to
// the module: only the files in src/scene/gltf/ include this header, and no other part of the
// tree includes tinygltf (docs/architecture.md). The public interface is scene/gltf_loader.h.
//
// Each Loader member is defined in the file of its section:
//   gltf_loader.cpp  construction, run(), the URI helper; loadGltf(); compiles tinygltf
//   parsing.cpp      reading the file, the GLB container, tinygltf's callbacks, diagnosing
//                    what tinygltf refuses or drops, extensions
//   accessors.cpp    bufferViews and accessors: validation and decoding
//   materials.cpp    materials, textures, samplers, images
//   meshes.cpp       meshes and primitives
//   nodes.cpp        cameras, lights, nodes, scenes
//   animations.cpp   animations and their samplers
//   skins.cpp        skins (joints, inverse bind matrices) and the skinned nodes' checks
// diagnostics.h names things in messages (JSON paths, counts, glTF enum names).

// tinygltf's configuration (no stb_image, external images left as URIs; gltf_loader.cpp says
// why) changes its declarations (the TinyGLTF class's default image callbacks), so it is set
// here, once, for every file that includes tinygltf. TINYGLTF_IMPLEMENTATION is defined in
// gltf_loader.cpp only.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/error.h"
#include "core/log.h"
#include "scene/gltf/diagnostics.h"
#include "scene/gltf_loader.h"
#include "scene/scene_desc.h"

namespace mdlc::scene::gltf_detail {

// --- buffers and accessors (accessors.cpp) -----------------------------------------------

/// Where an accessor's elements are, after validation. data == nullptr: no bufferView (zeros).
struct AccessorLayout {
    const tinygltf::Accessor* acc = nullptr;
    const unsigned char* data = nullptr;
    size_t stride = 0, count = 0;
    int numComponents = 0, componentType = 0, componentBytes = 0;
    bool normalized = false;
};

/// An allowed (componentType, normalized) pair for an attribute; FLOAT ignores `normalized`.
struct ComponentRule {
    int componentType;
    bool normalized;
};

// --- the loader ------------------------------------------------------------------------------

/// Converts one glTF file: run() parses it and fills the SceneDesc section by section, each
/// validating every index, offset and count before any byte is read (see gltf_loader.cpp).
class Loader {
  public:
    Loader(std::string path, LoadOptions opts);

    SceneDesc run();

  private:
    std::string file_, baseDir_;
    LoadOptions opts_;
    std::vector<unsigned char> bytes_;  // the file itself (GLB: also backs the BIN chunk)
    bool isGlb_ = false;
    std::string jsonText_;  // the JSON (GLB: the JSON chunk), for diagnostics
    size_t glbBinSize_ = 0;
    bool glbHasBin_ = false;
    tinygltf::Model model_;
    SceneDesc out_;
    std::map<std::pair<int, bool>, int> imageCache_;  // (glTF image, sRGB) -> out_.images or -1
    std::map<std::pair<int, bool>, std::string> imageErrors_;
    std::vector<bool> materialNeedsTangents_;
    std::vector<std::vector<size_t>> rawChannel_;  // [animation][kept channel] -> file index
    std::set<int> boundsChecked_;                  // accessors whose min/max were compared
    std::vector<int> parent_;                      // [node] -> parent node or -1 (convertNodes)

    [[noreturn]] void fail(const std::string& jsonPath, const std::string& msg) const {
        throw LoadError(file_, jsonPath, msg);
    }
    void warn(const std::string& jsonPath, const std::string& msg) const {
        log::warn(file_ + ": " + (jsonPath.empty() ? "" : jsonPath + ": ") + msg);
    }
    std::string uriToPath(const std::string& uri) const;

    // --- parsing (parsing.cpp) ---------------------------------------------------------------
    void parse();
    void checkGlbLayout();
    void checkRawDocument();
    void checkAsset(const nlohmann::json& j);
    void checkRequiredProperties(const nlohmann::json& j);
    void checkRawIndices(nlohmann::json& v, const std::string& path,
                         std::map<std::string, std::string>& extensionUses, size_t* fixed);
    void replaceJson(std::string text);
    void checkRawValues(const nlohmann::json& j);
    [[noreturn]] void diagnoseParseFailure(const std::string& tinyErr);
    void diagnoseBuffer(const nlohmann::json& b, const std::string& path);
    void checkRawPrimitiveCounts();
    void diagnoseAnimations(const nlohmann::json& j);
    void checkRawAnimationChannels();
    void checkExtensions(const std::vector<std::string>& used,
                         const std::vector<std::string>& required);

    // --- buffers and accessors (accessors.cpp) -----------------------------------------------
    const unsigned char* bufferView(int index, const std::string& refPath, size_t* length);
    const tinygltf::Accessor& accessorRef(int index, const std::string& refPath);
    void checkBuffersAndAccessors();
    void checkUnstrided(int accessor, const std::string& refPath, const std::string& use);
    void checkBounds(const tinygltf::Accessor& acc, int index, const std::vector<float>& v,
                     const std::string& path);
    AccessorLayout layout(int index, const std::string& refPath);
    void checkSparse(const tinygltf::Accessor& acc, const std::string& path, size_t elemBytes);
    template <class T>
    std::vector<T> decode(const AccessorLayout& L, int index);  // T = float or uint32_t
    const tinygltf::Accessor& checkAccessorType(int index, const std::string& path, int type,
                                                const std::vector<ComponentRule>& rules,
                                                const std::string& expected);
    std::vector<float> readAttribute(int index, const std::string& path, int type,
                                     const std::vector<ComponentRule>& rules,
                                     const std::string& expected, size_t expectedCount);

    // --- materials and textures (materials.cpp) ----------------------------------------------
    TextureRef textureRef(int texIndex, int texCoord, const std::string& path, bool srgb);
    Wrap wrap(int v, const std::string& path) const;
    int image(int index, bool srgb, const std::string& usePath);
    static bool finiteAll(const std::vector<double>& v);
    void checkTexturesAndImages();
    void convertMaterials();

    // --- meshes (meshes.cpp) -----------------------------------------------------------------
    void convertMeshes();
    std::optional<PrimitiveDesc> convertPrimitive(const tinygltf::Primitive& prim,
                                                  const std::string& path);
    void readSkinAttributes(const tinygltf::Primitive& prim, const std::string& path,
                            PrimitiveDesc& p);
    void readMorphTargets(const tinygltf::Primitive& prim, const std::string& path,
                          PrimitiveDesc& p, bool hasNormals);
    void checkAttributeSet(const tinygltf::Primitive& prim, const std::string& path);
    bool weightsWarned_ = false;  // the mesh being converted has warned about its skin weights

    // --- skins (skins.cpp) -------------------------------------------------------------------
    void convertSkins();

    // --- cameras, lights, nodes, scenes (nodes.cpp) ------------------------------------------
    void convertCameras();
    void convertLights();
    void convertNodes();
    void convertTransform(const tinygltf::Node& src, const std::string& path, NodeDesc& d);
    void checkSceneRoots(size_t scene, bool chosen);
    void chooseScene();

    // --- animations (animations.cpp) ---------------------------------------------------------

    /// What a sampler's output holds, as required by the channels that use it.
    enum class OutputKind { Unused, Vec3, Quat, Weights };

    size_t rawChannelIndex(size_t animation, size_t channel) const;
    const tinygltf::Accessor& checkOutputType(int accessor, const std::string& outPath,
                                              OutputKind kind, const std::string& why);
    void convertAnimations();
    AnimationSampler convertSampler(const tinygltf::AnimationSampler& src, const std::string& sPath,
                                    OutputKind kind, size_t width);
};

}  // namespace mdlc::scene::gltf_detail
