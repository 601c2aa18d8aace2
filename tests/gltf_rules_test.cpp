// The glTF 2.0 data rules (the Khronos glTF-Validator's Error-severity issue codes, plus the
// version and buffer-size rules of issue #13), one row per rule: a valid base scene, one
// mutation, and what the loader must do -- refuse it with one LoadError naming the file and the
// JSON path, or load it with a warning naming them. docs/scene-loading.md ("glTF rules") lists
// every rule with its row here or the existing test that covers it (loader_test,
// animation_test, skinning_test, morph_test, cli_badinput_test).

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "image/image_io.h"
#include "scene/gltf_loader.h"
#include "support/gltf_fixtures.h"
#include "support/test_support.h"

namespace {

using namespace mdlc;
using namespace mdlc::scene;
using namespace mdlc::test;
using json = nlohmann::json;

/// quadScene() (mesh 0 = the quad, accessors 0..3 = POSITION, NORMAL, TEXCOORD_0, indices in
/// bufferViews 0..3; material 0; camera 0; point light 0; nodes 0..2) plus what the other
/// sections need: material 1 with a base colour texture 0 (image 0 = PNG bytes in a
/// bufferView, sampler 0); mesh 1 = a textured, skinned triangle on node 3 (skin 0, joint =
/// node 4, one inverse bind matrix); animation 0 = node 4's translation. Loads without warning.
GltfBuilder rulesBase(const std::string& pngPath) {
    GltfBuilder b = quadScene();
    image::writePngDisplay(pngPath, 2, 2, std::vector<float>(12, 0.5f));
    const int tex =
        b.addTexture(b.addImageBytes(readBytes(pngPath)), b.addSampler(gl::kLinear, gl::kLinear));
    const int mat = b.addMaterial({.baseColorTexture = tex});
    FixturePrimitive tri = makeTriangle(vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 1, 0), mat);
    tri.joints = {{glm::uvec4(0), glm::uvec4(0), glm::uvec4(0)}};
    tri.weights = {{vec4(1, 0, 0, 0), vec4(1, 0, 0, 0), vec4(1, 0, 0, 0)}};
    const int mesh = b.addMesh(tri);
    b.addNode({.mesh = mesh, .skin = 0});
    b.addNode({.translation = vec3(0, 0, -1)});
    b.addSkin({.joints = {4}, .inverseBindMatrices = {mat4(1.f)}});
    b.addAnimation({.samplers = {vec3Keys({0.f, 1.f}, {vec3(0, 0, -1), vec3(0, 1, -1)})},
                    .channels = {{.sampler = 0, .node = 4, .path = "translation"}}});
    return b;
}

enum class Outcome { Reject, Warn };

struct Rule {
    std::string code;  ///< the validator's issue code(s), or the rule's name
    Outcome outcome;
    std::string path;      ///< JSON path the message names ("" = the file itself)
    std::string fragment;  ///< further part of the message
    GltfBuilder::Edit edit = {};
    std::function<void(GltfBuilder&)> build = {};  ///< applied to the base before writing
    bool glb = false;
    std::function<void(std::vector<uint8_t>&)> bytes = {};  ///< applied to the written file
};

json& prim(json& d, int mesh = 0) {
    return d["meshes"][mesh]["primitives"][0];
}
std::string bv(int i) {
    return "bufferViews[" + std::to_string(i) + "]";
}

// Views of the base, in the order rulesBase() adds them.
constexpr int kIndexView = 3, kImageView = 4;

/// GLB chunk surgery: u32 at a byte offset.
uint32_t u32(const std::vector<uint8_t>& b, size_t off) {
    return uint32_t(b[off]) | uint32_t(b[off + 1]) << 8 | uint32_t(b[off + 2]) << 16 |
           uint32_t(b[off + 3]) << 24;
}
void setU32(std::vector<uint8_t>& b, size_t off, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[off + i] = uint8_t(v >> (8 * i));
}

std::vector<Rule> rules(const json& base) {
    const int nA = static_cast<int>(base["accessors"].size());
    const int nV = static_cast<int>(base["bufferViews"].size());
    const std::string A = "accessors[" + std::to_string(nA) + "]";  // an added accessor
    const std::string V = bv(nV);                                   // an added view
    const std::string P = "meshes[0].primitives[0]";
    const std::string light = "extensions.KHR_lights_punctual.lights[0]";
    auto viewOfBase = [&](int accessor) {
        return base["accessors"][accessor]["bufferView"].get<int>();
    };
    const int ibmView = viewOfBase(base["skins"][0]["inverseBindMatrices"].get<int>());
    const int inputView = viewOfBase(base["animations"][0]["samplers"][0]["input"].get<int>());
    auto pushAccessor = [](json& d, json a) { d["accessors"].push_back(std::move(a)); };
    return {
        // --- asset and extensions -------------------------------------------------------
        {"UNKNOWN_ASSET_MAJOR_VERSION", Outcome::Reject, "asset.version", "not supported",
         [](json& d) { d["asset"]["version"] = "3.0"; }},
        {"UNKNOWN_ASSET_MAJOR_VERSION (1.0)", Outcome::Reject, "asset.version", "not supported",
         [](json& d) { d["asset"]["version"] = "1.0"; }},
        {"UNDEFINED_PROPERTY asset", Outcome::Reject, "asset", "missing",
         [](json& d) { d.erase("asset"); }},
        {"UNDEFINED_PROPERTY asset.version", Outcome::Reject, "asset.version", "missing",
         [](json& d) { d["asset"].erase("version"); }},
        {"PATTERN_MISMATCH asset.version", Outcome::Reject, "asset.version", "MAJOR.MINOR",
         [](json& d) { d["asset"]["version"] = "2"; }},
        {"minVersion > 2.0", Outcome::Reject, "asset.minVersion", "glTF 2.0 only",
         [](json& d) { d["asset"]["minVersion"] = "2.1"; }},
        {"ASSET_MIN_VERSION_GREATER_THAN_VERSION", Outcome::Reject, "asset.minVersion",
         "glTF 2.0 only",
         [](json& d) {
             d["asset"]["version"] = "2.0";
             d["asset"]["minVersion"] = "3.0";
         }},
        {"UNKNOWN_ASSET_MINOR_VERSION", Outcome::Warn, "asset.version", "read as 2.0",
         [](json& d) { d["asset"]["version"] = "2.1"; }},
        {"minVersion 2.0 (valid)", Outcome::Warn, "asset.version", "read as 2.0",
         [](json& d) {
             d["asset"]["version"] = "2.2";
             d["asset"]["minVersion"] = "2.0";
         }},
        {"UNUSED_EXTENSION_REQUIRED", Outcome::Warn, "extensionsRequired[0]",
         "not listed in extensionsUsed",
         [](json& d) { d["extensionsRequired"] = {"KHR_materials_emissive_strength"}; }},
        {"UNDECLARED_EXTENSION", Outcome::Warn, "extensions.KHR_lights_punctual",
         "not listed in extensionsUsed", [](json& d) { d.erase("extensionsUsed"); }},

        // --- required properties (UNDEFINED_PROPERTY) and JSON types ----------------------
        {"UNDEFINED_PROPERTY accessor.count", Outcome::Reject, "accessors[0].count", "missing",
         [](json& d) { d["accessors"][0].erase("count"); }},
        {"UNDEFINED_PROPERTY accessor.type", Outcome::Reject, "accessors[2].type", "missing",
         [](json& d) { d["accessors"][2].erase("type"); }},
        {"VALUE_NOT_IN_LIST accessor.type", Outcome::Reject, "accessors[2].type", "VEC5",
         [](json& d) { d["accessors"][2]["type"] = "VEC5"; }},
        {"UNDEFINED_PROPERTY bufferView.buffer", Outcome::Reject, "bufferViews[1].buffer",
         "missing", [](json& d) { d["bufferViews"][1].erase("buffer"); }},
        {"UNDEFINED_PROPERTY buffer.byteLength", Outcome::Reject, "buffers[0].byteLength",
         "missing", [](json& d) { d["buffers"][0].erase("byteLength"); }},
        {"EMPTY_ENTITY mesh.primitives", Outcome::Reject, "meshes[0].primitives", "non-empty",
         [](json& d) { d["meshes"][0]["primitives"] = json::array(); }},
        {"UNDEFINED_PROPERTY camera.type", Outcome::Reject, "cameras[0].type", "missing",
         [](json& d) { d["cameras"][0].erase("type"); }},
        {"VALUE_NOT_IN_LIST camera.type", Outcome::Reject, "cameras[0].type", "fisheye",
         [](json& d) { d["cameras"][0]["type"] = "fisheye"; }},
        {"UNDEFINED_PROPERTY perspective.yfov", Outcome::Reject, "cameras[0].perspective.yfov",
         "missing", [](json& d) { d["cameras"][0]["perspective"].erase("yfov"); }},
        {"UNDEFINED_PROPERTY skin.joints", Outcome::Reject, "skins[0].joints", "missing",
         [](json& d) { d["skins"][0].erase("joints"); }},
        {"UNDEFINED_PROPERTY light.type", Outcome::Reject, light + ".type", "missing",
         [](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0].erase("type"); }},
        {"UNDEFINED_PROPERTY textureInfo.index", Outcome::Reject,
         "materials[1].pbrMetallicRoughness.baseColorTexture.index", "missing",
         [](json& d) {
             d["materials"][1]["pbrMetallicRoughness"]["baseColorTexture"] = json::object();
         }},
        {"UNDEFINED_PROPERTY sparse.values", Outcome::Reject, "accessors[0].sparse.values",
         "missing",
         [](json& d) {
             d["accessors"][0]["sparse"] = {
                 {"count", 1},
                 {"indices", {{"bufferView", kIndexView}, {"componentType", gl::kUnsignedInt}}}};
         }},
        {"ONE_OF_MISMATCH image uri/bufferView", Outcome::Reject, "images[0]", "exactly one",
         [](json& d) { d["images"][0]["uri"] = "x.png"; }},
        {"ONE_OF_MISMATCH camera", Outcome::Reject, "cameras[0]", "both",
         [](json& d) {
             d["cameras"][0]["orthographic"] = {
                 {"xmag", 1}, {"ymag", 1}, {"znear", 0}, {"zfar", 10}};
         }},
        {"UNSATISFIED_DEPENDENCY image.mimeType", Outcome::Warn, "images[0]", "mimeType",
         [](json& d) { d["images"][0].erase("mimeType"); }},

        // --- indices: INVALID_INDEX, UNRESOLVED_REFERENCE (used or not) --------------------
        {"INVALID_INDEX nodes[i].mesh = -1", Outcome::Reject, "nodes[0].mesh",
         "mesh -1 out of range", [](json& d) { d["nodes"][0]["mesh"] = -1; }},
        {"INVALID_INDEX indices = -1", Outcome::Reject, P + ".indices", "accessor -1",
         [](json& d) { prim(d)["indices"] = -1; }},
        {"INVALID_INDEX attribute = -1", Outcome::Reject, P + ".attributes.NORMAL", "accessor -1",
         [](json& d) { prim(d)["attributes"]["NORMAL"] = -1; }},
        {"INVALID_INDEX scene root = -2", Outcome::Reject, "scenes[0].nodes[0]", "node -2",
         [](json& d) { d["scenes"][0]["nodes"][0] = -2; }},
        {"INVALID_INDEX fractional", Outcome::Reject, "nodes[0].mesh", "0.5",
         [](json& d) { d["nodes"][0]["mesh"] = 0.5; }},
        {"INTEGER_WRITTEN_AS_FLOAT with a fraction", Outcome::Reject, "bufferViews[1].byteOffset",
         "is not an integer", [](json& d) { d["bufferViews"][1]["byteOffset"] = 48.5; }},
        {"UNRESOLVED_REFERENCE unused texture.source", Outcome::Reject, "textures[1].source",
         "out of range",
         [](json& d) {
             d["textures"].push_back({{"source", 9}});
         }},
        {"UNRESOLVED_REFERENCE texture.sampler", Outcome::Reject, "textures[0].sampler",
         "out of range", [](json& d) { d["textures"][0]["sampler"] = 7; }},
        {"UNRESOLVED_REFERENCE image.bufferView", Outcome::Reject, "images[0].bufferView",
         "out of range", [](json& d) { d["images"][0]["bufferView"] = 99; }},
        {"UNRESOLVED_REFERENCE occlusionTexture", Outcome::Reject,
         "materials[0].occlusionTexture.index", "out of range",
         [](json& d) {
             d["materials"][0]["occlusionTexture"] = {{"index", 5}};
         }},
        {"UNRESOLVED_REFERENCE unused accessor.bufferView", Outcome::Reject, A + ".bufferView",
         "out of range",
         [=](json& d) {
             pushAccessor(d, {{"bufferView", 50},
                              {"componentType", gl::kFloat},
                              {"count", 1},
                              {"type", "SCALAR"}});
         }},
        {"UNRESOLVED_REFERENCE unused scene", Outcome::Reject, "scenes[1].nodes[0]", "out of range",
         [](json& d) {
             d["scenes"].push_back({{"nodes", {77}}});
         }},
        {"SCENE_NON_ROOT_NODE (scene not chosen)", Outcome::Reject, "scenes[1].nodes[0]",
         "not a root",
         [](json& d) {
             d["nodes"][3]["children"] = {4};
             d["scenes"][0]["nodes"] = {0, 1, 2, 3};
             d["scenes"].push_back({{"nodes", {4}}});
         }},

        // --- buffers, bufferViews, accessors -------------------------------------------
        {"BUFFER_VIEW_TOO_LONG (unused view)", Outcome::Reject, V, "exceeds",
         [](json& d) {
             d["bufferViews"].push_back({{"buffer", 0}, {"byteLength", 1000000}});
         }},
        {"ACCESSOR_TOO_LONG (unused accessor)", Outcome::Reject, A, "need",
         [=](json& d) {
             pushAccessor(d, {{"bufferView", 0},
                              {"componentType", gl::kFloat},
                              {"count", 1000},
                              {"type", "VEC3"}});
         }},
        {"ACCESSOR_TOO_LONG stride*(count-1)+elementSize", Outcome::Reject, "accessors[0]",
         "need 60 bytes but bufferViews[0] has 48",
         [](json& d) { d["bufferViews"][0]["byteStride"] = 16; }},
        {"ACCESSOR_SMALL_BYTESTRIDE", Outcome::Reject, "accessors[0]",
         "element size 12 exceeds bufferViews[0].byteStride 8",
         [](json& d) { d["bufferViews"][0]["byteStride"] = 8; }},
        {"ACCESSOR_MATRIX_ALIGNMENT (padded MAT3 size)", Outcome::Reject, A, "need 12 bytes",
         [=](json& d) {
             d["bufferViews"].push_back({{"buffer", 0}, {"byteLength", 9}});
             pushAccessor(d, {{"bufferView", nV},
                              {"componentType", gl::kUnsignedByte},
                              {"count", 1},
                              {"type", "MAT3"}});
         }},
        {"BUFFER_VIEW_TOO_BIG_BYTE_STRIDE", Outcome::Warn, V + ".byteStride",
         "greater than byteLength",
         [](json& d) {
             d["bufferViews"].push_back({{"buffer", 0}, {"byteLength", 12}, {"byteStride", 16}});
         }},
        {"INVALID_GL_VALUE bufferView.target", Outcome::Warn, "bufferViews[0].target", "34962",
         [](json& d) { d["bufferViews"][0]["target"] = 1234; }},
        {"INVALID_GL_VALUE accessor.componentType (unused)", Outcome::Reject, A + ".componentType",
         "invalid value 5130",
         [=](json& d) {
             pushAccessor(
                 d, {{"bufferView", 0}, {"componentType", 5130}, {"count", 1}, {"type", "SCALAR"}});
         }},
        {"INVALID_GL_VALUE componentType INT (unused)", Outcome::Reject, A + ".componentType",
         "5124",
         [=](json& d) {
             pushAccessor(
                 d, {{"bufferView", 0}, {"componentType", 5124}, {"count", 1}, {"type", "SCALAR"}});
         }},
        {"ACCESSOR_NORMALIZED_INVALID", Outcome::Warn, "accessors[0].normalized",
         "can be normalized", [](json& d) { d["accessors"][0]["normalized"] = true; }},
        {"ACCESSOR_OFFSET_ALIGNMENT", Outcome::Warn, A + ".byteOffset", "not aligned",
         [=](json& d) {
             pushAccessor(d, {{"bufferView", 0},
                              {"byteOffset", 2},
                              {"componentType", gl::kFloat},
                              {"count", 1},
                              {"type", "SCALAR"}});
         }},
        {"UNSATISFIED_DEPENDENCY accessor.byteOffset", Outcome::Warn, A + ".byteOffset",
         "without a bufferView",
         [=](json& d) {
             pushAccessor(d, {{"byteOffset", 4},
                              {"componentType", gl::kFloat},
                              {"count", 1},
                              {"type", "SCALAR"}});
         }},
        {"GLB: only buffers[0] uses the BIN chunk",
         Outcome::Reject,
         "buffers[1]",
         "only buffers[0]",
         [](json& d) {
             d["buffers"].push_back({{"byteLength", 4}});
         },
         {},
         true},
        {"GLB_EXTRA_DATA",
         Outcome::Warn,
         "",
         "bytes after the GLB are ignored",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) { b.insert(b.end(), 8, 0); }},
        {"GLB_CHUNK_LENGTH_UNALIGNED (BIN)", Outcome::Reject, "", "not a multiple of 4",
         [](json& d) {
             d["buffers"][0]["byteLength"] = d["buffers"][0]["byteLength"].get<int>() - 1;
         },
         [](GltfBuilder& b) { b.binary().insert(b.binary().end(), 4, 0); },  // unused tail
         true,
         [](std::vector<uint8_t>& b) {
             const size_t bin = 20 + u32(b, 12);
             setU32(b, bin, u32(b, bin) - 1);
         }},

        {"GLB_INVALID_VERSION",
         Outcome::Reject,
         "",
         "unsupported GLB container version 1",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) { setU32(b, 4, 1); }},
        {"GLB_LENGTH_TOO_SMALL",
         Outcome::Reject,
         "",
         "header length 12",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) { setU32(b, 8, 12); }},
        {"GLB_LENGTH_MISMATCH (declared beyond the file)",
         Outcome::Reject,
         "",
         "truncated file?",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) { setU32(b, 8, static_cast<uint32_t>(b.size() + 4)); }},
        {"GLB_UNEXPECTED_FIRST_CHUNK",
         Outcome::Reject,
         "",
         "first chunk is not JSON",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) { setU32(b, 16, 0x004E4942u); }},
        {"GLB_EMPTY_CHUNK (JSON)",
         Outcome::Reject,
         "",
         "JSON chunk length 0",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) { setU32(b, 12, 0); }},
        {"GLB_CHUNK_TOO_BIG",
         Outcome::Reject,
         "",
         "exceeds the file",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) {
             const size_t bin = 20 + u32(b, 12);
             setU32(b, bin, u32(b, bin) + 1000);
         }},
        {"GLB_UNEXPECTED_BIN_CHUNK / GLB_UNKNOWN_CHUNK_TYPE",
         Outcome::Reject,
         "",
         "second chunk is not BIN",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) { setU32(b, 20 + u32(b, 12) + 4, 0x12345678u); }},
        {"GLB_DUPLICATE_CHUNK (BIN)",
         Outcome::Warn,
         "",
         "second BIN chunk",
         {},
         {},
         true,
         [](std::vector<uint8_t>& b) {
             b.insert(b.end(), {4, 0, 0, 0, 'B', 'I', 'N', 0, 0, 0, 0, 0});
             setU32(b, 8, static_cast<uint32_t>(b.size()));
         }},
        {"BUFFER_DATA_URI_MIME_TYPE_INVALID", Outcome::Warn, "buffers[0].uri",
         "application/octet-stream",
         [](json& d) {
             std::string uri = d["buffers"][0]["uri"];
             d["buffers"][0]["uri"] = "data:text/plain" + uri.substr(uri.find(';'));
         }},
        {"VALUE_NOT_IN_RANGE bufferView.byteLength = 0", Outcome::Reject, V + ".byteLength",
         "at least 1",
         [](json& d) {
             d["bufferViews"].push_back({{"buffer", 0}, {"byteLength", 0}});
         }},

        // --- sparse accessors (the base's indices 0, 1, 2 serve as sparse indices) --------
        {"ACCESSOR_SPARSE_COUNT_OUT_OF_RANGE", Outcome::Reject, "accessors[0].sparse.count",
         "must be in [1, 4]",
         [](json& d) {
             d["accessors"][0]["sparse"] = {
                 {"count", 5},
                 {"indices", {{"bufferView", kIndexView}, {"componentType", gl::kUnsignedInt}}},
                 {"values", {{"bufferView", 0}}}};
         }},
        {"ACCESSOR_SPARSE_INDICES_NON_INCREASING", Outcome::Reject, "accessors[0].sparse.indices",
         "strictly increasing",
         [](json& d) {
             d["accessors"][0]["sparse"] = {
                 // indices 0, 1, 2, 0
                 {"count", 4},
                 {"indices", {{"bufferView", kIndexView}, {"componentType", gl::kUnsignedInt}}},
                 {"values", {{"bufferView", 1}}}};
         }},
        {"sparse indices componentType", Outcome::Reject,
         "accessors[0].sparse.indices.componentType", "UNSIGNED",
         [](json& d) {
             d["accessors"][0]["sparse"] = {
                 {"count", 1},
                 {"indices", {{"bufferView", kIndexView}, {"componentType", gl::kFloat}}},
                 {"values", {{"bufferView", 0}}}};
         }},
        {"sparse values out of their bufferView", Outcome::Reject, "accessors[0].sparse.values",
         "need",
         [](json& d) {
             d["accessors"][0]["sparse"] = {
                 {"count", 3},
                 {"indices", {{"bufferView", kIndexView}, {"componentType", gl::kUnsignedInt}}},
                 {"values", {{"bufferView", 0}, {"byteOffset", 40}}}};
         }},

        // --- meshes ---------------------------------------------------------------------
        {"MESH_PRIMITIVE_INVALID_ATTRIBUTE", Outcome::Warn, P + ".attributes.NORMALS",
         "not a glTF attribute name", [](json& d) { prim(d)["attributes"]["NORMALS"] = 1; }},
        {"MESH_PRIMITIVE_INDEXED_SEMANTIC_CONTINUITY (TEXCOORD)", Outcome::Warn,
         P + ".attributes.TEXCOORD_1", "without TEXCOORD_0",
         [](json& d) {
             auto& a = prim(d)["attributes"];
             a["TEXCOORD_1"] = a["TEXCOORD_0"];
             a.erase("TEXCOORD_0");
         }},
        {"MESH_PRIMITIVE_INDEXED_SEMANTIC_CONTINUITY (JOINTS)", Outcome::Reject,
         "meshes[1].primitives[0].attributes.JOINTS_2", "without JOINTS_1",
         [](json& d) {
             auto& a = prim(d, 1)["attributes"];
             a["JOINTS_2"] = a["JOINTS_0"];
             a["WEIGHTS_2"] = a["WEIGHTS_0"];
         }},
        {"MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT (unread attribute)", Outcome::Warn,
         P + ".attributes.COLOR_0", "same count",
         [](json& d) { prim(d)["attributes"]["COLOR_0"] = 3; }},
        {"MESH_PRIMITIVE_MORPH_TARGET_NO_BASE_ACCESSOR", Outcome::Warn, P + ".targets[0].TANGENT",
         "does not have",
         [](json& d) {
             prim(d)["targets"] = {{{"TANGENT", 1}}};
         }},
        {"MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE", Outcome::Reject,
         bv(kIndexView) + ".byteStride", "only vertex attributes may be strided",
         [](json& d) {
             d["bufferViews"][kIndexView]["byteStride"] = 8;
             d["accessors"][3]["count"] = 3;
         }},
        {"indices byteStride = element size", Outcome::Warn, bv(kIndexView) + ".byteStride",
         "only vertex attributes may be strided",
         [](json& d) { d["bufferViews"][kIndexView]["byteStride"] = 4; }},
        {"ACCESSOR_INDEX_PRIMITIVE_RESTART",
         Outcome::Warn,
         "meshes[2].primitives[0].indices",
         "primitive-restart value 255",
         {},
         [](GltfBuilder& b) {
             FixturePrimitive p;
             for (int i = 0; i < 258; ++i) p.positions.push_back(vec3(i % 2, i / 2, 0));
             p.indices = {0, 1, 2, 253, 254, 255};
             p.indexComponentType = gl::kUnsignedByte;
             b.addNode({.mesh = b.addMesh(p)});
         }},
        {"MESH_PRIMITIVE_ACCESSOR_UNALIGNED", Outcome::Warn, P + ".attributes.COLOR_0",
         "4-byte boundary",
         [=](json& d) {
             pushAccessor(d, {{"bufferView", 2},
                              {"byteOffset", 2},
                              {"componentType", gl::kUnsignedByte},
                              {"normalized", true},
                              {"count", 4},
                              {"type", "VEC4"}});
             prim(d)["attributes"]["COLOR_0"] = nA;
         }},
        {"ACCESSOR_WEIGHTS_NEGATIVE",
         Outcome::Reject,
         "meshes[2].primitives[0].attributes.WEIGHTS_0",
         "must not be negative",
         {},
         [](GltfBuilder& b) {
             FixturePrimitive t = makeTriangle(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
             t.joints = {std::vector<glm::uvec4>(3, glm::uvec4(0))};
             t.weights = {std::vector<vec4>(3, vec4(-0.5f, 1.5f, 0, 0))};
             b.addNode({.mesh = b.addMesh(t), .skin = 0});
         }},
        {"ACCESSOR_JOINTS_INDEX_DUPLICATE",
         Outcome::Warn,
         "meshes[2].primitives[0].attributes.JOINTS_0",
         "use a joint twice",
         {},
         [](GltfBuilder& b) {
             FixturePrimitive t = makeTriangle(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
             t.joints = {std::vector<glm::uvec4>(3, glm::uvec4(0))};
             t.weights = {std::vector<vec4>(3, vec4(0.5f, 0.5f, 0, 0))};
             b.addNode({.mesh = b.addMesh(t), .skin = 0});
         }},
        {"ACCESSOR_INVALID_IBM",
         Outcome::Reject,
         "skins[1].inverseBindMatrices",
         "not finite",
         {},
         [](GltfBuilder& b) {
             mat4 m(1.f);
             m[3][0] = std::nanf("");
             b.addSkin({.joints = {4}, .inverseBindMatrices = {m}});
         }},
        {"MESH_PRIMITIVE_NO_POSITION", Outcome::Warn, "meshes[2].primitives[0].attributes",
         "no POSITION; primitive skipped",
         [](json& d) {
             d["meshes"].push_back({{"primitives", {{{"attributes", {{"NORMAL", 1}}}}}}});
         }},
        {"MESH_PRIMITIVE_TANGENT_WITHOUT_NORMAL", Outcome::Warn,
         "meshes[2].primitives[0].attributes.TANGENT", "TANGENT without NORMAL",
         [](json& d) { d["meshes"][2]["primitives"][0]["attributes"].erase("NORMAL"); },
         [](GltfBuilder& b) {
             FixturePrimitive t = makeTriangle(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
             t.tangents.assign(3, vec4(1, 0, 0, 1));
             b.addNode({.mesh = b.addMesh(t)});
         }},
        {"MESH_PRIMITIVE_TOO_FEW_TEXCOORDS", Outcome::Warn, "meshes[1].primitives[0]",
         "baseColorTexture but the primitive has no TEXCOORD_0",
         [](json& d) { prim(d, 1)["attributes"].erase("TEXCOORD_0"); }},
        {"MESH_PRIMITIVE_POSITION_ACCESSOR_WITHOUT_BOUNDS", Outcome::Warn,
         P + ".attributes.POSITION", "no min/max",
         [](json& d) {
             d["accessors"][0].erase("min");
             d["accessors"][0].erase("max");
         }},
        {"ACCESSOR_ELEMENT_OUT_OF_MAX_BOUND", Outcome::Warn, "accessors[0]",
         "outside the accessor's declared min/max",
         [](json& d) {
             d["accessors"][0]["max"] = {0.5, 0.5, 0};
         }},
        {"ACCESSOR_VECTOR3_NON_UNIT (NORMAL)",
         Outcome::Warn,
         "meshes[2].primitives[0].attributes.NORMAL",
         "not unit length",
         {},
         [](GltfBuilder& b) {
             FixturePrimitive t = makeTriangle(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
             for (auto& n : t.normals) n *= 2.f;
             b.addNode({.mesh = b.addMesh(t)});
         }},
        {"ACCESSOR_INVALID_SIGN (TANGENT.w)",
         Outcome::Warn,
         "meshes[2].primitives[0].attributes.TANGENT",
         "w other than 1 or -1",
         {},
         [](GltfBuilder& b) {
             FixturePrimitive t = makeTriangle(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
             t.tangents.assign(3, vec4(1, 0, 0, 0.5f));
             b.addNode({.mesh = b.addMesh(t)});
         }},

        // --- nodes and skins ------------------------------------------------------------
        {"NODE_MATRIX_TRS", Outcome::Reject, "nodes[1].translation", "also has a matrix",
         [](json& d) {
             d["nodes"][1]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 3, 1};
         }},
        {"NODE_MATRIX_NON_TRS (projective)", Outcome::Reject, "nodes[0].matrix",
         "last row must be (0, 0, 0, 1)",
         [](json& d) {
             d["nodes"][0]["matrix"] = {1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
         }},
        {"NODE_MATRIX_NON_TRS (shear)", Outcome::Warn, "nodes[0].matrix", "shear",
         [](json& d) {
             d["nodes"][0]["matrix"] = {1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
         }},
        {"ROTATION_NON_UNIT", Outcome::Warn, "nodes[0].rotation", "not a unit quaternion",
         [](json& d) {
             d["nodes"][0]["rotation"] = {0, 0, 0, 2};
         }},
        {"NODE_SKIN_WITH_NON_SKINNED_MESH", Outcome::Warn, P + ".attributes", "no JOINTS_0",
         [](json& d) { d["nodes"][0]["skin"] = 0; }},
        {"DUPLICATE_ELEMENTS skin.joints", Outcome::Warn, "skins[0].joints[1]", "listed twice",
         [](json& d) {
             d["skins"][0]["joints"] = {4, 4};
             d["skins"][0].erase("inverseBindMatrices");
         }},
        {"SKIN_NO_COMMON_ROOT", Outcome::Warn, "skins[0].joints", "no common root",
         [](json& d) {
             d["skins"][0]["joints"] = {4, 0};
             d["skins"][0].erase("inverseBindMatrices");
         }},
        {"SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE", Outcome::Reject, bv(ibmView) + ".byteStride",
         "inverse bind matrices", [=](json& d) { d["bufferViews"][ibmView]["byteStride"] = 128; }},

        // --- animations -----------------------------------------------------------------
        {"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE", Outcome::Warn, bv(inputView) + ".byteStride",
         "animation key times", [=](json& d) { d["bufferViews"][inputView]["byteStride"] = 4; }},
        {"ANIMATION_SAMPLER_INPUT_ACCESSOR_WITHOUT_BOUNDS", Outcome::Warn,
         "animations[0].samplers[0].input", "no min/max",
         [](json& d) {
             const int a = d["animations"][0]["samplers"][0]["input"];
             d["accessors"][a].erase("min");
             d["accessors"][a].erase("max");
         }},
        {"ANIMATION_SAMPLER_INPUT_ACCESSOR_TOO_FEW_ELEMENTS",
         Outcome::Warn,
         "animations[1].samplers[0].input",
         "at least 2 keys",
         {},
         [](GltfBuilder& b) {
             b.addAnimation(
                 {.samplers = {vec3Keys({0.f}, {vec3(0), vec3(1), vec3(0)}, "CUBICSPLINE")},
                  .channels = {{.sampler = 0, .node = 4, .path = "scale"}}});
         }},

        // --- materials, textures, samplers, images -------------------------------------
        {"INVALID_GL_VALUE sampler.wrapS (unused sampler)", Outcome::Reject, "samplers[1].wrapS",
         "invalid wrap mode",
         [](json& d) {
             d["samplers"].push_back({{"wrapS", 1}});
         }},
        {"INVALID_GL_VALUE sampler.magFilter", Outcome::Reject, "samplers[0].magFilter",
         "invalid value 9986", [](json& d) { d["samplers"][0]["magFilter"] = 9986; }},
        {"INVALID_GL_VALUE sampler.minFilter", Outcome::Warn, "samplers[0].minFilter",
         "invalid value 5", [](json& d) { d["samplers"][0]["minFilter"] = 5; }},
        {"IMAGE_BUFFER_VIEW_WITH_BYTESTRIDE", Outcome::Warn, bv(kImageView) + ".byteStride",
         "holding an image", [](json& d) { d["bufferViews"][kImageView]["byteStride"] = 4; }},
        {"TEXTURE_INVALID_IMAGE_MIME_TYPE", Outcome::Warn, "images[0].mimeType", "image/gif",
         [](json& d) { d["images"][0]["mimeType"] = "image/gif"; }},
        {"VALUE_NOT_IN_RANGE alphaCutoff < 0", Outcome::Reject, "materials[0].alphaCutoff", ">= 0",
         [](json& d) {
             d["materials"][0]["alphaMode"] = "MASK";
             d["materials"][0]["alphaCutoff"] = -1;
         }},
        {"VALUE_NOT_IN_RANGE texCoord < 0", Outcome::Reject,
         "materials[1].pbrMetallicRoughness.baseColorTexture.texCoord", "must not be negative",
         [](json& d) {
             d["materials"][1]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = -1;
         }},
        {"VALUE_NOT_IN_RANGE metallicFactor", Outcome::Warn,
         "materials[0].pbrMetallicRoughness.metallicFactor", "clamped",
         [](json& d) { d["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 2; }},
        {"VALUE_NOT_IN_RANGE baseColorFactor", Outcome::Warn,
         "materials[0].pbrMetallicRoughness.baseColorFactor[0]", "clamped",
         [](json& d) { d["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"][0] = 1.5; }},
        {"VALUE_NOT_IN_RANGE emissiveFactor", Outcome::Warn, "materials[0].emissiveFactor[1]",
         "clamped",
         [](json& d) {
             d["materials"][0]["emissiveFactor"] = {0, -1, 0};
         }},

        // --- cameras and lights ---------------------------------------------------------
        {"CAMERA_ZFAR_LEQUAL_ZNEAR (perspective)", Outcome::Reject, "cameras[0].perspective.zfar",
         "greater than znear", [](json& d) { d["cameras"][0]["perspective"]["zfar"] = 0.001; }},
        {"CAMERA_ZFAR_LEQUAL_ZNEAR (orthographic)", Outcome::Reject, "cameras[0].orthographic.zfar",
         "greater than znear",
         [](json& d) {
             d["cameras"][0] = {
                 {"type", "orthographic"},
                 {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 2}, {"zfar", 1}}}};
         }},
        {"CAMERA_XMAG_YMAG_ZERO", Outcome::Reject, "cameras[0].orthographic.xmag", "non-zero",
         [](json& d) {
             d["cameras"][0] = {
                 {"type", "orthographic"},
                 {"orthographic", {{"xmag", 0}, {"ymag", 1}, {"znear", 0}, {"zfar", 1}}}};
         }},
        {"VALUE_NOT_IN_RANGE aspectRatio = 0", Outcome::Reject,
         "cameras[0].perspective.aspectRatio", "must be > 0",
         [](json& d) { d["cameras"][0]["perspective"]["aspectRatio"] = 0; }},
        {"VALUE_NOT_IN_RANGE light.range = 0", Outcome::Reject, light + ".range", "must be > 0",
         [](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0]["range"] = 0; }},
        {"VALUE_NOT_IN_RANGE perspective.znear = 0", Outcome::Reject,
         "cameras[0].perspective.znear", "must be > 0",
         [](json& d) { d["cameras"][0]["perspective"]["znear"] = 0; }},
        {"VALUE_NOT_IN_RANGE spot.innerConeAngle < 0", Outcome::Reject,
         light + ".spot.innerConeAngle", "must be >= 0",
         [](json& d) {
             auto& l = d["extensions"]["KHR_lights_punctual"]["lights"][0];
             l["type"] = "spot";
             l["spot"] = {{"innerConeAngle", -0.1}, {"outerConeAngle", 0.5}};
         }},
        {"KHR_LIGHTS_PUNCTUAL_LIGHT_SPOT_ANGLES", Outcome::Warn, light + ".spot.innerConeAngle",
         "clamped",
         [](json& d) {
             auto& l = d["extensions"]["KHR_lights_punctual"]["lights"][0];
             l["type"] = "spot";
             l["spot"] = {{"innerConeAngle", 0.5}, {"outerConeAngle", 0.5}};
         }},
    };
}

/// Writes the base with the rule's mutation; returns the file.
std::string writeCase(const TempDir& tmp, size_t i, const Rule& r) {
    GltfBuilder b = rulesBase(tmp.file("t.png"));
    if (r.build) r.build(b);
    const std::string name = tmp.file("rule" + std::to_string(i) + (r.glb ? ".glb" : ".gltf"));
    if (r.glb)
        b.writeGlb(name, r.edit);
    else
        b.writeGltf(name, GltfBuilder::Buffers::DataUri, r.edit);
    if (r.bytes) {
        std::vector<uint8_t> bytes = readBytes(name);
        r.bytes(bytes);
        writeBytes(name, bytes);
    }
    return name;
}

/// Loads file, capturing stderr; error = what() of a LoadError ("" if it loaded).
void load(const std::string& file, std::string* error, std::string* warnings) {
    testing::internal::CaptureStderr();
    try {
        loadGltf(file);
    } catch (const LoadError& e) {
        *error = e.what();
    } catch (const std::exception& e) {
        *error = std::string("unexpected exception: ") + e.what();
    }
    *warnings = testing::internal::GetCapturedStderr();
}

/// The line of text that names "FILE: PATH: " (or "FILE: " when path is empty) and contains
/// fragment; "" if none.
std::string lineWith(const std::string& text, const std::string& prefix,
                     const std::string& fragment) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        if (line.find(prefix) != std::string::npos && line.find(fragment) != std::string::npos)
            return line;
    return "";
}

TEST(GltfRules, TheBaseSceneLoadsWithoutWarnings) {
    TempDir tmp;
    for (bool glb : {false, true}) {
        SCOPED_TRACE(glb ? "glb" : "gltf");
        GltfBuilder b = rulesBase(tmp.file("t.png"));
        const std::string file =
            glb ? b.writeGlb(tmp.file("base.glb"))
                : b.writeGltf(tmp.file("base.gltf"), GltfBuilder::Buffers::DataUri);
        std::string error, warnings;
        load(file, &error, &warnings);
        EXPECT_EQ(error, "");
        EXPECT_EQ(warnings, "");
    }
    // The base has what the rows mutate.
    const json d = rulesBase(tmp.file("t.png")).finalJson(GltfBuilder::Buffers::DataUri, "");
    EXPECT_EQ(d["accessors"][3]["count"], 6);
    EXPECT_EQ(d["accessors"][3]["bufferView"], kIndexView);
    EXPECT_EQ(d["images"][0]["bufferView"], kImageView);
    EXPECT_EQ(d["bufferViews"][0]["byteLength"], 48);
}

// JSON Schema 2020-12 counts 1.0 as an integer; tinygltf alone would drop such a property
// (node 0 would have no mesh, bufferView 1 would start at offset 0).
TEST(GltfRules, IntegersWrittenWithAFractionPartAreReadAsIntegers) {
    TempDir tmp;
    auto edit = [](json& d) {
        d["nodes"][0]["mesh"] = 0.0;
        d["bufferViews"][1]["byteOffset"] = d["bufferViews"][1]["byteOffset"].get<double>();
        d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1.0;
    };
    GltfBuilder b = rulesBase(tmp.file("t.png"));
    for (const std::string& file :
         {b.writeGltf(tmp.file("f.gltf"), GltfBuilder::Buffers::DataUri, edit),
          b.writeGlb(tmp.file("f.glb"), edit)}) {
        SCOPED_TRACE(file);
        const std::vector<uint8_t> bytes = readBytes(file);
        const std::string text(bytes.begin(), bytes.end());
        ASSERT_TRUE(text.find("\"mesh\":0.0") != std::string::npos ||
                    text.find("\"mesh\": 0.0") != std::string::npos);  // really written as 0.0
        testing::internal::CaptureStderr();
        SceneDesc s = loadGltf(file);
        EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
        EXPECT_EQ(s.nodes[0].mesh, 0);
        ASSERT_EQ(s.meshes[0].primitives.size(), 1u);
        for (const vec3& n : s.meshes[0].primitives[0].normals) {  // bufferView 1 = NORMAL
            EXPECT_NEAR(n.z, 1.f, 1e-6f);
        }
    }
}

TEST(GltfRules, EachRuleRejectsWithItsPathOrWarns) {
    TempDir tmp;
    const json base = rulesBase(tmp.file("t.png")).finalJson(GltfBuilder::Buffers::DataUri, "");
    const std::vector<Rule> table = rules(base);
    std::set<std::string> codes;
    size_t rejected = 0, warned = 0;
    for (size_t i = 0; i < table.size(); ++i) {
        const Rule& r = table[i];
        SCOPED_TRACE("row " + std::to_string(i) + ": " + r.code);
        EXPECT_TRUE(codes.insert(r.code).second) << "duplicate row";
        const std::string file = writeCase(tmp, i, r);
        const std::string prefix = file + ": " + (r.path.empty() ? "" : r.path + ": ");
        std::string error, warnings;
        load(file, &error, &warnings);
        if (r.outcome == Outcome::Reject) {
            ++rejected;
            EXPECT_EQ(error.rfind(prefix, 0), 0u) << error;
            EXPECT_NE(error.find(r.fragment), std::string::npos) << error;
            EXPECT_EQ(error.find('\n'), std::string::npos) << "one line: " << error;
        } else {
            ++warned;
            EXPECT_EQ(error, "") << "must load";
            EXPECT_NE(lineWith(warnings, "warning: " + prefix, r.fragment), "") << "warnings:\n"
                                                                                << warnings;
        }
    }
    EXPECT_GE(rejected, 50u);
    EXPECT_GE(warned, 30u);
}

}  // namespace
