#pragma once
// The editable scene description: what a glTF file says, in plain structs with integer indices
// (yocto-gl style). The loader (gltf_loader.h) fills it; RenderScene::build (render/) freezes it.
// Nothing here knows about Embree, tinygltf or images on disk.
//
// Units and conventions follow glTF 2.0: right-handed, +Y up, metres, cameras look down -Z,
// lights shine down -Z. Colours are linear Rgb (sRGB-encoded inputs are decoded by the loader).

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "core/color.h"
#include "core/math.h"

namespace mdlc::scene {

/// Decoded texture image, linear float RGBA, row 0 at the top (as glTF UV v = 0).
struct TextureImage {
    std::string name;  ///< uri or "images[i]" for diagnostics
    int width = 0, height = 0;
    std::vector<float> rgba;  ///< width*height*4, linear
};

enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };
enum class Filter { Nearest, Linear };

/// A texture reference as a material uses it: image + sampler + which UV set.
struct TextureRef {
    int image = -1;  ///< index into SceneDesc::images; -1 = none
    Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
    Filter filter = Filter::Linear;  ///< magnification filter (minification uses the same)
    int texCoord = 0;                ///< only TEXCOORD_0 is supported; others warn at load
    float scale = 1.f;               ///< normalTexture.scale
    bool valid() const { return image >= 0; }
};

enum class AlphaMode { Opaque, Mask, Blend };

/// glTF pbrMetallicRoughness material (spec 3.9 and Appendix B).
struct MaterialDesc {
    std::string name;
    Rgb baseColor{1.f};           ///< baseColorFactor.rgb (linear)
    float baseAlpha = 1.f;        ///< baseColorFactor.a
    TextureRef baseColorTexture;  ///< decoded from sRGB; alpha channel is linear coverage
    float metallic = 1.f, roughness = 1.f;
    TextureRef metallicRoughnessTexture;  ///< linear; B = metallic, G = roughness
    TextureRef normalTexture;             ///< linear, tangent space
    Rgb emissive{0.f};  ///< emissiveFactor × KHR_materials_emissive_strength.emissiveStrength
    TextureRef emissiveTexture;  ///< decoded from sRGB
    bool doubleSided = false;
    AlphaMode alphaMode = AlphaMode::Opaque;  ///< Blend is rendered as Opaque with a warning
    float alphaCutoff = 0.5f;
};

/// One triangle primitive in the mesh's local space. All per-vertex arrays have positions.size()
/// entries or are empty; indices has a multiple of 3 entries (non-indexed primitives get 0..n-1).
struct PrimitiveDesc {
    std::vector<vec3> positions;
    std::vector<vec3> normals;   ///< unit; when the file has none the loader makes flat normals
                                 ///< (vertices split per triangle, as glTF requires)
    std::vector<vec2> uvs;       ///< TEXCOORD_0, empty if absent
    std::vector<vec4> tangents;  ///< xyz + handedness w; computed when a normal map needs them
                                 ///< and uvs exist; empty otherwise (normal map not applicable)
    std::vector<uint32_t> indices;
    int material = -1;     ///< -1 = glTF default material
    std::string jsonPath;  ///< "meshes[i].primitives[j]" for diagnostics
};

struct MeshDesc {
    std::string name;
    std::vector<PrimitiveDesc> primitives;
};

struct PerspectiveCamera {
    float yfov = 0.8f;                 ///< radians, vertical
    std::optional<float> aspectRatio;  ///< when absent, the image's aspect is used
    float znear = 0.01f;
};
struct OrthographicCamera {
    float xmag = 1.f, ymag = 1.f;  ///< half extents
};
struct CameraDesc {
    std::string name;
    std::variant<PerspectiveCamera, OrthographicCamera> projection;
};

/// KHR_lights_punctual. Intensities are used as given (see README): candela for point/spot as
/// radiant intensity, lux for directional as irradiance.
enum class PunctualType { Point, Spot, Directional };
struct PunctualLightDesc {
    std::string name;
    PunctualType type = PunctualType::Point;
    Rgb color{1.f};
    float intensity = 1.f;
    std::optional<float> range;  ///< point/spot only
    float innerConeAngle = 0.f;  ///< radians, spot only
    float outerConeAngle = kPi / 4.f;
};

/// Node local transform: either a matrix or TRS (glTF allows exactly one of the two).
struct NodeDesc {
    std::string name;
    vec3 translation{0.f};
    glm::quat rotation{1.f, 0.f, 0.f, 0.f};  ///< glm::quat(w, x, y, z)
    vec3 scale{1.f};
    std::optional<mat4> matrix;  ///< when set, TRS is unused
    std::vector<int> children;
    int mesh = -1, camera = -1, light = -1;
    mat4 localMatrix() const;  ///< matrix, or T * R * S
};

/// glTF animations (spec 3.11). Only node TRS targets are kept; "weights" (morph targets) and
/// extension-defined targets are skipped by the loader with a warning. Sampling and posing are
/// in scene/animation.h.
enum class Interpolation { Step, Linear, CubicSpline };
enum class AnimPath { Translation, Rotation, Scale };

/// Keyframes of one animated property. values are vec3 in xyz (w = 0) for translation/scale and
/// quaternions (x, y, z, w) for rotation. Step/Linear: one value per key. CubicSpline: three
/// per key, as the spec stores them: (in-tangent a_k, value v_k, out-tangent b_k).
/// Loader guarantees: times non-empty, finite, >= 0, strictly increasing; values finite with
/// times.size() (× 3 for CubicSpline) entries; rotation key values (not tangents) unit length.
/// A sampler no supported channel uses keeps its times but has empty values.
struct AnimationSampler {
    std::vector<float> times;  ///< seconds
    std::vector<vec4> values;
    Interpolation interp = Interpolation::Linear;
};

/// Animates nodes[node]'s TRS component `path` with samplers[sampler] (of the same animation).
/// The loader guarantees indices in range, that the node has no matrix, and that no
/// (node, path) pair occurs twice within one animation.
struct AnimationChannel {
    int sampler = -1;
    int node = -1;
    AnimPath path = AnimPath::Translation;
};

struct AnimationDesc {
    std::string name;                        ///< may be empty
    std::vector<AnimationSampler> samplers;  ///< same indices as the file's samplers
    std::vector<AnimationChannel> channels;  ///< supported channels only, in file order
    float start = 0.f, end = 0.f;            ///< first and last key time over all samplers
};

struct SceneDesc {
    std::string sourceFile;  ///< path as given by the user, for diagnostics
    std::vector<NodeDesc> nodes;
    std::vector<int> rootNodes;  ///< the chosen scene's root nodes
    std::vector<MeshDesc> meshes;
    std::vector<MaterialDesc> materials;
    std::vector<TextureImage> images;
    std::vector<CameraDesc> cameras;
    std::vector<PunctualLightDesc> lights;
    std::vector<AnimationDesc> animations;  ///< same indices as the file's animations
};

/// A flattened node instance at a given time: its world matrix (the product of its ancestors').
struct NodeInstance {
    int node;
    mat4 world;
};
/// Walks the hierarchy from rootNodes; every node reachable from a root appears once.
std::vector<NodeInstance> flattenNodes(const SceneDesc& scene);

}  // namespace mdlc::scene
