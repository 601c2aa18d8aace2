#pragma once
// GltfBuilder: writes small glTF 2.0 fixtures for tests (.gltf with an external .bin or base64
// data URIs, or .glb). All binary data goes into a single buffer 0; each bufferView starts on a
// 4-byte boundary. The document is an nlohmann::json that tests may edit (json(), or the `edit`
// hook of the write functions) to produce malformed files.
//
// Typical use:
//   GltfBuilder b;
//   int mat = b.addMaterial({.baseColor = {0.8f, 0.2f, 0.2f, 1.f}, .roughness = 0.5f});
//   int mesh = b.addMesh(makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0), mat));
//   int cam = b.addPerspectiveCamera(0.8f);
//   int light = b.addPointLight(Rgb(1.f), 10.f);
//   b.addNode({.mesh = mesh});
//   b.addNode({.camera = cam, .translation = vec3(0, 0, 3)});
//   b.addNode({.light = light, .translation = vec3(0, 2, 2)});
//   std::string path = b.writeGltf(tmp.file("scene.gltf"));   // + scene.bin
//
// Conventions are glTF's: right-handed, +Y up, cameras look down -Z, lights shine down -Z,
// UV (0, 0) at the image's top-left corner.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "core/color.h"
#include "core/math.h"

// The fixture structs are meant for C++20 designated initializers ({.mesh = m}). GCC 12 applies
// -Wmissing-field-initializers (enabled by -Wextra) to designated initializers that leave
// members at their defaults (GCC bug 96868), which is the whole point here; silence it in the
// test files that use this header.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace mdlc::test {

/// glTF enumeration values.
namespace gl {
inline constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
                     kUnsignedInt = 5125, kFloat = 5126;
inline constexpr int kPoints = 0, kLines = 1, kLineLoop = 2, kLineStrip = 3, kTriangles = 4,
                     kTriangleStrip = 5, kTriangleFan = 6;
inline constexpr int kNearest = 9728, kLinear = 9729;
inline constexpr int kRepeat = 10497, kClampToEdge = 33071, kMirroredRepeat = 33648;
}  // namespace gl

/// Geometry of one primitive. Empty arrays are omitted from the file (so a test can leave out
/// NORMAL to exercise computed normals, or indices for a non-indexed primitive).
struct FixturePrimitive {
    std::vector<vec3> positions;
    std::vector<vec3> normals;
    std::vector<vec2> uvs;          ///< TEXCOORD_0, written as FLOAT
    std::vector<vec4> tangents;     ///< TANGENT
    std::vector<uint32_t> indices;  ///< empty = non-indexed
    int material = -1;
    int mode = gl::kTriangles;
    int indexComponentType = gl::kUnsignedInt;  ///< or gl::kUnsignedShort / gl::kUnsignedByte
    /// Skinning: JOINTS_n (VEC4 of jointComponentType) and WEIGHTS_n (VEC4 of
    /// weightComponentType: FLOAT, or normalized UNSIGNED_BYTE / UNSIGNED_SHORT, quantised)
    /// for n = 0, 1, ...
    std::vector<std::vector<glm::uvec4>> joints;
    std::vector<std::vector<vec4>> weights;
    int jointComponentType = gl::kUnsignedShort;
    int weightComponentType = gl::kFloat;
    /// Morph targets: displacements (FLOAT VEC3), empty arrays omitted.
    struct Target {
        std::vector<vec3> positions, normals, tangents;
    };
    std::vector<Target> targets;
};

/// Quad with corners center ± u ± v, facing n = normalize(cross(u, v)) (counter-clockwise seen
/// from n). 4 vertices, 2 indexed triangles, normals = n, uv (0,0) at center - u + v and (1,1)
/// at center + u - v (so u runs along +u and v runs along -v, as on an upright image).
FixturePrimitive makeQuad(const vec3& center, const vec3& u, const vec3& v, int material = -1);
/// Axis-aligned box, 6 faces × 4 vertices with outward normals (makeQuad per face).
FixturePrimitive makeBox(const vec3& center, const vec3& halfExtent, int material = -1);
/// Single triangle a, b, c (normal along cross(b - a, c - a)), uvs (0,0), (1,0), (0,1).
FixturePrimitive makeTriangle(const vec3& a, const vec3& b, const vec3& c, int material = -1);

/// Material fields as written (glTF defaults when left alone). Texture fields are indices
/// returned by addTexture(); -1 = none.
struct FixtureMaterial {
    std::string name;
    vec4 baseColor{1.f};  ///< baseColorFactor, linear RGBA
    float metallic = 1.f, roughness = 1.f;
    vec3 emissive{0.f};
    std::optional<float> emissiveStrength;  ///< KHR_materials_emissive_strength (added to used)
    int baseColorTexture = -1, metallicRoughnessTexture = -1, normalTexture = -1,
        emissiveTexture = -1;
    float normalScale = 1.f;
    bool doubleSided = false;
    std::string alphaMode;  ///< "" = omitted (OPAQUE); "OPAQUE", "MASK", "BLEND"
    std::optional<float> alphaCutoff;
};

/// Node fields as written. Set either matrix or any of translation/rotation/scale.
struct FixtureNode {
    std::string name;
    int mesh = -1, camera = -1, light = -1;
    std::vector<int> children;
    std::optional<vec3> translation;
    std::optional<glm::quat> rotation;  ///< glm::quat(w, x, y, z); written as [x, y, z, w]
    std::optional<vec3> scale;
    std::optional<mat4> matrix;  ///< written column-major, as glTF wants
    int skin = -1;
    std::vector<float> weights;  ///< morph weights (node.weights); empty = omitted
};

/// A skin as written: joints (node indices), inverse bind matrices (FLOAT MAT4; empty = the
/// property is omitted), skeleton (-1 = omitted).
struct FixtureSkin {
    std::vector<int> joints;
    std::vector<mat4> inverseBindMatrices;
    int skeleton = -1;
};

/// One animation sampler as written: input = FLOAT SCALAR accessor of `times` (with min/max);
/// output = accessor of `outputType` ("VEC3", "VEC4", "SCALAR") taking that many components of
/// each value, stored as `outputComponentType` (FLOAT, or a normalized integer type: values
/// quantised as the spec's normalisation prescribes). For CUBICSPLINE give three values per key
/// (in-tangent, value, out-tangent).
struct FixtureAnimSampler {
    std::vector<float> times;
    std::vector<vec4> values;
    std::string interpolation;  ///< "" = omitted (LINEAR); any string is written as given
    std::string outputType = "VEC3";
    int outputComponentType = gl::kFloat;
};
/// Translation or scale keys (VEC3 FLOAT).
FixtureAnimSampler vec3Keys(const std::vector<float>& times, const std::vector<vec3>& values,
                            const std::string& interpolation = "");
/// Rotation keys (VEC4 FLOAT), glm::quat(w, x, y, z) written as [x, y, z, w] (not normalised).
FixtureAnimSampler quatKeys(const std::vector<float>& times, const std::vector<glm::quat>& values,
                            const std::string& interpolation = "");

struct FixtureChannel {
    int sampler = 0;
    int node = 0;
    std::string path = "translation";  ///< written as target.path
};
struct FixtureAnimation {
    std::string name;
    std::vector<FixtureAnimSampler> samplers;
    std::vector<FixtureChannel> channels;
};

class GltfBuilder {
  public:
    GltfBuilder();

    // --- raw data -------------------------------------------------------------------------
    /// Appends bytes to buffer 0 (4-byte aligned) and adds a bufferView over them.
    int addBufferView(const void* data, size_t byteLength, int byteStride = 0);
    template <class T>
    int addBufferView(const std::vector<T>& v, int byteStride = 0) {
        return addBufferView(v.data(), v.size() * sizeof(T), byteStride);
    }
    /// Adds an accessor over an existing bufferView. type is "SCALAR", "VEC2", "VEC3", ...
    int addAccessor(int bufferView, int componentType, size_t count, const std::string& type,
                    size_t byteOffset = 0, bool normalized = false);
    /// Tightly packed FLOAT accessors in a fresh bufferView. VEC3 ones get min/max (required
    /// for POSITION).
    int addAccessor(const std::vector<float>& scalars);
    int addAccessor(const std::vector<vec2>& v);
    int addAccessor(const std::vector<vec3>& v);
    int addAccessor(const std::vector<vec4>& v);
    /// Index accessor, stored as gl::kUnsignedByte/Short/Int.
    int addIndexAccessor(const std::vector<uint32_t>& indices,
                         int componentType = gl::kUnsignedInt);

    // --- meshes ---------------------------------------------------------------------------
    /// weights: the mesh's default morph weights (mesh.weights); empty = omitted.
    int addMesh(const std::vector<FixturePrimitive>& primitives, const std::string& name = "",
                const std::vector<float>& weights = {});
    int addMesh(const FixturePrimitive& primitive, const std::string& name = "",
                const std::vector<float>& weights = {}) {
        return addMesh(std::vector<FixturePrimitive>{primitive}, name, weights);
    }

    // --- materials and textures -----------------------------------------------------------
    int addMaterial(const FixtureMaterial& m);
    /// Image in an external file; uri is relative to the written .gltf/.glb.
    int addImageUri(const std::string& uri);
    /// Image stored (still encoded, e.g. PNG bytes) in a bufferView of buffer 0.
    int addImageBytes(const std::vector<uint8_t>& encoded,
                      const std::string& mimeType = "image/png");
    /// Image embedded as a base64 data URI.
    int addImageDataUri(const std::vector<uint8_t>& encoded,
                        const std::string& mimeType = "image/png");
    /// magFilter/minFilter -1 = omitted.
    int addSampler(int magFilter = -1, int minFilter = -1, int wrapS = gl::kRepeat,
                   int wrapT = gl::kRepeat);
    int addTexture(int image, int sampler = -1);

    // --- cameras --------------------------------------------------------------------------
    int addPerspectiveCamera(float yfov, std::optional<float> aspectRatio = {}, float znear = 0.01f,
                             std::optional<float> zfar = {});
    int addOrthographicCamera(float xmag, float ymag, float znear = 0.01f, float zfar = 100.f);

    // --- KHR_lights_punctual (the extension is added to extensionsUsed) ------------------
    int addPointLight(const Rgb& color, float intensity, std::optional<float> range = {},
                      const std::string& name = "");
    int addSpotLight(const Rgb& color, float intensity, float innerConeAngle, float outerConeAngle,
                     std::optional<float> range = {}, const std::string& name = "");
    int addDirectionalLight(const Rgb& color, float intensity, const std::string& name = "");

    // --- nodes and scenes -----------------------------------------------------------------
    int addNode(const FixtureNode& node);
    void addChild(int parent, int child);
    /// Adds a scene. If no scene is added, writing adds one holding every parentless node
    /// and makes it the default.
    int addScene(const std::vector<int>& rootNodes, const std::string& name = "");
    void setDefaultScene(int scene);

    void useExtension(const std::string& name, bool required = false);

    // --- skins ----------------------------------------------------------------------------
    int addSkin(const FixtureSkin& skin);

    // --- animations -----------------------------------------------------------------------
    /// Adds animations[i] (each sampler gets its own input and output accessors). Returns i.
    int addAnimation(const FixtureAnimation& animation);

    // --- escape hatches for malformed fixtures --------------------------------------------
    /// The document so far. buffers[0] (uri, byteLength) and the implicit scene are filled in
    /// by the write functions.
    nlohmann::json& json() { return doc_; }
    /// Buffer 0's bytes.
    std::vector<uint8_t>& binary() { return bin_; }

    enum class Buffers { ExternalBin, DataUri };
    using Edit = std::function<void(nlohmann::json&)>;

    /// The final document as writeGltf would write it (edit applied last).
    nlohmann::json finalJson(Buffers mode, const std::string& binUri, const Edit& edit = {}) const;
    /// Writes path (a .gltf) and, for ExternalBin, its buffer as "<stem>.bin" next to it.
    /// Returns path.
    std::string writeGltf(const std::string& path, Buffers mode = Buffers::ExternalBin,
                          const Edit& edit = {}) const;
    /// Writes a binary glTF with buffer 0 in the BIN chunk. Returns path.
    std::string writeGlb(const std::string& path, const Edit& edit = {}) const;

  private:
    nlohmann::json doc_;
    std::vector<uint8_t> bin_;
    int push(const char* array, nlohmann::json value);
    void addLightsExtension();
};

/// A small valid scene: material 0 (grey, roughness 0.5); mesh 0 = one indexed quad in the
/// z = 0 plane facing +Z, corners (±1, ±1, 0), with POSITION (accessor 0), NORMAL (1),
/// TEXCOORD_0 (2) and UNSIGNED_INT indices (3) in bufferViews 0..3; perspective camera 0;
/// point light 0 (white, 10 cd). Nodes: 0 = the quad, 1 = the camera at (0, 0, 3),
/// 2 = the light at (0, 0, 2). Bad-input fixtures are derived from it by small edits.
GltfBuilder quadScene();

/// A malformed file and what its LoadError message must contain (a JSON path such as
/// "meshes[0].primitives[0].indices", or a phrase when the problem has no path).
struct BadFixture {
    std::string name;    ///< short identifier, also the file's stem
    std::string file;    ///< path of the written file
    std::string expect;  ///< substring of LoadError::what()
};
/// Writes every bad-input fixture into dir (one file, plus .bin where relevant, each).
std::vector<BadFixture> writeBadFixtures(const std::string& dir);

/// what() of the mdlc::LoadError that scene::loadGltf(path) throws; "" and a test failure if
/// it loads.
std::string loadGltfError(const std::string& path);

/// Base64 (RFC 4648, with padding), for data URIs.
std::string base64Encode(const uint8_t* data, size_t size);
/// Whole file as bytes; throws std::runtime_error if it cannot be read.
std::vector<uint8_t> readBytes(const std::string& path);
void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace mdlc::test
