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
    int material = -1;         ///< -1 = glTF default material
    std::string jsonPath;      ///< "meshes[i].primitives[j]" for diagnostics
    bool flatNormals = false;  ///< normals were made flat by the loader (no NORMAL in the file):
                               ///< a deformed primitive recomputes them from its triangles

    /// Skinning (glTF 3.7.3): per vertex, jointSets groups of 4 (joint, weight) influences,
    /// JOINTS_n / WEIGHTS_n for n < jointSets, stored vertex-major: vertex v's influences are
    /// joints[v * 4 * jointSets + ...]. Joint values index the skin's joints array. The loader
    /// normalises each vertex's weights to sum 1. Empty when the primitive is not skinned.
    int jointSets = 0;
    std::vector<uint16_t> joints;
    std::vector<float> weights;
    bool skinned() const { return jointSets > 0; }

    /// Morph targets (glTF 3.7.2.2): displacements added with the morph weights before
    /// skinning. Each array has positions.size() entries or is empty (attribute absent).
    struct MorphTarget {
        std::vector<vec3> positions, normals, tangents;
    };
    std::vector<MorphTarget> targets;
};

struct MeshDesc {
    std::string name;
    std::vector<PrimitiveDesc> primitives;
    std::vector<float> weights;  ///< default morph weights (mesh.weights; zeros when absent),
                                 ///< one per morph target of every primitive
    size_t morphTargets() const { return weights.size(); }
};

/// glTF skins (spec 3.7.3): the joints (node indices) and their inverse bind matrices. A skinned
/// vertex is Σ w_i · world(joints[j_i]) · inverseBindMatrices[j_i] · v, in world space: the
/// transform of the node that instantiates the mesh is ignored.
struct SkinDesc {
    std::string name;
    std::vector<int> joints;
    std::vector<mat4> inverseBindMatrices;  ///< one per joint (identity when the file has none)
    int skeleton = -1;                      ///< the skeleton root (informative only)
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
    int skin = -1;               ///< index into SceneDesc::skins; -1 = not skinned
    std::vector<float> weights;  ///< morph weights (node.weights, or animated); empty = the
                                 ///< mesh's default weights
    mat4 localMatrix() const;    ///< matrix, or T * R * S
};

/// glTF animations (spec 3.11). Node TRS and morph "weights" targets are kept; extension-defined
/// targets are skipped by the loader with a warning. Sampling and posing are in
/// scene/animation.h.
enum class Interpolation { Step, Linear, CubicSpline };
enum class AnimPath { Translation, Rotation, Scale, Weights };

/// Keyframes of one animated property. values are vec3 in xyz (w = 0) for translation/scale and
/// quaternions (x, y, z, w) for rotation. Step/Linear: one value per key. CubicSpline: three
/// per key, as the spec stores them: (in-tangent a_k, value v_k, out-tangent b_k).
/// Loader guarantees: times non-empty, finite, >= 0, strictly increasing; values finite with
/// times.size() (× 3 for CubicSpline) entries; rotation key values (not tangents) unit length.
/// A sampler no supported channel uses keeps its times but has empty values.
/// Weights samplers (morph targets) keep `weights` instead of `values`: `width` scalars per key
/// (the number of morph targets), CubicSpline grouped per key as the spec does: width in-tangents,
/// width values, width out-tangents.
struct AnimationSampler {
    std::vector<float> times;  ///< seconds
    std::vector<vec4> values;
    Interpolation interp = Interpolation::Linear;
    std::vector<float> weights;  ///< weights samplers: times.size() × width (× 3 for CubicSpline)
    int width = 0;               ///< weights samplers: values per key (the morph target count)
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
    std::vector<SkinDesc> skins;            ///< same indices as the file's skins
};

/// A flattened node instance at a given time: its world matrix (the product of its ancestors')
/// and, for a node whose mesh has morph targets, its morph weights at that time (node.weights
/// as posed; empty = the mesh's defaults).
struct NodeInstance {
    int node;
    mat4 world;
    std::vector<float> weights{};
};
/// Walks the hierarchy from rootNodes; every node reachable from a root appears once.
std::vector<NodeInstance> flattenNodes(const SceneDesc& scene);

}  // namespace mdlc::scene
