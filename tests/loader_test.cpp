// glTF loader: one test per supported feature on small generated fixtures, one per class of bad
// input (LoadError with the right JSON path), a mutation sweep (never crash), and the Khronos
// samples in tests/data/gltf-samples.

#include "scene/gltf_loader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtx/quaternion.hpp>

#include "core/error.h"
#include "core/log.h"
#include "image/image_io.h"
#include "support/gltf_fixtures.h"
#include "support/test_support.h"

using namespace mdlc;
using namespace mdlc::scene;
using namespace mdlc::test;
using nlohmann::json;

namespace {

/// what() of the LoadError that loading `path` throws ("" and a test failure if none).
std::string loadError(const std::string& path, const LoadOptions& opts = {}) {
    try {
        loadGltf(path, opts);
    } catch (const LoadError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a LoadError for " << path;
    return "";
}

const NodeInstance& instanceOf(const std::vector<NodeInstance>& inst, int node) {
    for (const auto& i : inst)
        if (i.node == node) return i;
    throw std::runtime_error("node not instanced");
}

void expectNear(const vec3& a, const vec3& b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
    EXPECT_NEAR(a.z, b.z, eps);
}

void expectMatNear(const mat4& a, const mat4& b, float eps = 1e-5f) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            EXPECT_NEAR(a[c][r], b[c][r], eps) << "m[" << c << "][" << r << "]";
}

/// Writes a w×h PNG whose every pixel is (r, g, b) (display values in [0,1]).
std::string writeSolidPng(const std::string& path, float r, float g, float b, int w = 2,
                          int h = 2) {
    std::vector<float> rgb;
    for (int i = 0; i < w * h; ++i) rgb.insert(rgb.end(), {r, g, b});
    image::writePngDisplay(path, w, h, rgb);
    return path;
}

/// The value an 8-bit PNG stores for display value v, as the decoder returns it.
float stored8(float v) {
    return std::lround(v * 255.f) / 255.f;
}

}  // namespace

// ---- geometry --------------------------------------------------------------------------------

TEST(GltfLoader, IndexedQuad) {
    TempDir tmp;
    SceneDesc s = loadGltf(quadScene().writeGltf(tmp.file("quad.gltf")));
    EXPECT_EQ(s.sourceFile, tmp.file("quad.gltf"));
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.meshes[0].primitives.size(), 1u);
    const PrimitiveDesc& p = s.meshes[0].primitives[0];
    EXPECT_EQ(p.positions.size(), 4u);
    EXPECT_EQ(p.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    expectNear(p.positions[2], vec3(1, 1, 0));
    ASSERT_EQ(p.normals.size(), 4u);
    expectNear(p.normals[0], vec3(0, 0, 1));
    ASSERT_EQ(p.uvs.size(), 4u);
    EXPECT_FLOAT_EQ(p.uvs[3].x, 0.f);
    EXPECT_FLOAT_EQ(p.uvs[0].y, 1.f);
    EXPECT_TRUE(p.tangents.empty());  // no normal texture: not needed
    EXPECT_EQ(p.material, 0);
    EXPECT_EQ(p.jsonPath, "meshes[0].primitives[0]");
    EXPECT_EQ(s.rootNodes, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(s.nodes[0].mesh, 0);
    EXPECT_EQ(s.nodes[1].camera, 0);
    EXPECT_EQ(s.nodes[2].light, 0);
}

TEST(GltfLoader, NonIndexedAndSmallIndexTypes) {
    TempDir tmp;
    GltfBuilder b;
    FixturePrimitive tri = makeTriangle(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
    FixturePrimitive q16 = makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
    q16.indexComponentType = gl::kUnsignedShort;
    FixturePrimitive q8 = q16;
    q8.indexComponentType = gl::kUnsignedByte;
    b.addMesh({tri, q16, q8});
    b.addNode({.mesh = 0});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    const auto& prims = s.meshes[0].primitives;
    ASSERT_EQ(prims.size(), 3u);
    EXPECT_EQ(prims[0].indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(prims[1].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(prims[2].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(prims[2].jsonPath, "meshes[0].primitives[2]");
}

TEST(GltfLoader, StripAndFanAreTriangulated) {
    TempDir tmp;
    GltfBuilder b;
    FixturePrimitive strip;
    strip.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
    strip.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    strip.mode = gl::kTriangleStrip;
    FixturePrimitive fan = strip;
    fan.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    fan.mode = gl::kTriangleFan;
    b.addMesh({strip, fan});
    b.addNode({.mesh = 0});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    const auto& prims = s.meshes[0].primitives;
    ASSERT_EQ(prims.size(), 2u);
    EXPECT_EQ(prims[0].indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2}));
    EXPECT_EQ(prims[1].indices, (std::vector<uint32_t>{1, 2, 0, 2, 3, 0}));
    // Both keep counter-clockwise winding seen from +Z.
    for (const auto& p : prims)
        for (size_t t = 0; t < p.indices.size(); t += 3) {
            vec3 n = glm::cross(p.positions[p.indices[t + 1]] - p.positions[p.indices[t]],
                                p.positions[p.indices[t + 2]] - p.positions[p.indices[t]]);
            EXPECT_GT(n.z, 0.f);
        }
}

TEST(GltfLoader, NonTriangleModesAreSkippedWithWarning) {
    TempDir tmp;
    GltfBuilder b;
    FixturePrimitive lines = makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
    lines.mode = gl::kLines;
    FixturePrimitive points = lines;
    points.mode = gl::kPoints;
    b.addMesh({lines, makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0)), points});
    b.addNode({.mesh = 0});
    int before = log::warningCount();
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    EXPECT_EQ(log::warningCount() - before, 2);
    ASSERT_EQ(s.meshes[0].primitives.size(), 1u);
    EXPECT_EQ(s.meshes[0].primitives[0].jsonPath, "meshes[0].primitives[1]");
}

TEST(GltfLoader, OnlyLinesMeansEmptyScene) {
    TempDir tmp;
    GltfBuilder b;
    FixturePrimitive lines = makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
    lines.mode = gl::kLineStrip;
    b.addMesh(lines);
    b.addNode({.mesh = 0});
    EXPECT_CONTAINS(loadError(b.writeGltf(tmp.file("a.gltf"))), "scenes[0]: ");
}

TEST(GltfLoader, MissingNormalsBecomeFlat) {
    TempDir tmp;
    GltfBuilder b;
    // A folded quad: two triangles at 90 degrees sharing the edge (0,0,0)-(1,0,0).
    FixturePrimitive p;
    p.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, -1}};
    p.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    p.indices = {0, 1, 2, 0, 1, 3};
    b.addMesh(p);
    b.addNode({.mesh = 0});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    const PrimitiveDesc& q = s.meshes[0].primitives[0];
    // Flat: vertices are split per triangle, each with its face normal.
    ASSERT_EQ(q.positions.size(), 6u);
    ASSERT_EQ(q.normals.size(), 6u);
    ASSERT_EQ(q.uvs.size(), 6u);
    EXPECT_EQ(q.indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
    for (int k = 0; k < 3; ++k) expectNear(q.normals[k], vec3(0, 0, 1));
    for (int k = 3; k < 6; ++k) expectNear(q.normals[k], vec3(0, 1, 0));
    expectNear(q.positions[5], vec3(0, 0, -1));
    EXPECT_FLOAT_EQ(q.uvs[5].y, 1.f);
}

TEST(GltfLoader, GivenNormalsAreNormalized) {
    TempDir tmp;
    GltfBuilder b;
    FixturePrimitive p = makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
    p.normals = {{0, 0, 2}, {0, 0, 3}, {0, 0, 0}, {0, 0, 1}};  // one degenerate
    b.addMesh(p);
    b.addNode({.mesh = 0});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    for (const vec3& n : s.meshes[0].primitives[0].normals) expectNear(n, vec3(0, 0, 1));
}

TEST(GltfLoader, TangentsComputedForNormalTexture) {
    TempDir tmp;
    writeSolidPng(tmp.file("n.png"), 0.5f, 0.5f, 1.f);
    GltfBuilder b;
    int tex = b.addTexture(b.addImageUri("n.png"));
    int mat = b.addMaterial({.normalTexture = tex, .normalScale = 0.5f});
    // Quad in the XZ plane facing +Y: u along +X, image "up" along -Z.
    FixturePrimitive p = makeQuad(vec3(0), vec3(2, 0, 0), vec3(0, 0, -1), mat);
    FixturePrimitive mirrored = p;
    for (auto& uv : mirrored.uvs) uv.x = 1.f - uv.x;  // mirrored U: tangent flips, so does w
    b.addMesh({p, mirrored});
    b.addNode({.mesh = 0});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    EXPECT_FLOAT_EQ(s.materials[0].normalTexture.scale, 0.5f);
    ASSERT_TRUE(s.materials[0].normalTexture.valid());
    const auto& a = s.meshes[0].primitives[0];
    ASSERT_EQ(a.tangents.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        expectNear(a.normals[i], vec3(0, 1, 0));
        expectNear(vec3(a.tangents[i]), vec3(1, 0, 0));
        EXPECT_EQ(a.tangents[i].w, 1.f);
        // bitangent = cross(n, t) * w points to the image top (-Z here).
        expectNear(glm::cross(a.normals[i], vec3(a.tangents[i])) * a.tangents[i].w, vec3(0, 0, -1));
    }
    const auto& m = s.meshes[0].primitives[1];
    ASSERT_EQ(m.tangents.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        expectNear(vec3(m.tangents[i]), vec3(-1, 0, 0));
        EXPECT_EQ(m.tangents[i].w, -1.f);
        expectNear(glm::cross(m.normals[i], vec3(m.tangents[i])) * m.tangents[i].w, vec3(0, 0, -1));
    }
}

TEST(GltfLoader, GivenTangentsAreKept) {
    TempDir tmp;
    GltfBuilder b;
    FixturePrimitive p = makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
    p.tangents = {{0, 2, 0, -1}, {0, 1, 0, -1}, {0, 1, 0, -1}, {0, 1, 0, -1}};
    b.addMesh(p);
    b.addNode({.mesh = 0});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    const auto& t = s.meshes[0].primitives[0].tangents;
    ASSERT_EQ(t.size(), 4u);
    expectNear(vec3(t[0]), vec3(0, 1, 0));
    EXPECT_EQ(t[0].w, -1.f);
}

TEST(GltfLoader, NormalizedIntegerTexcoords) {
    TempDir tmp;
    for (int type : {gl::kUnsignedByte, gl::kUnsignedShort}) {
        GltfBuilder b;
        FixturePrimitive p = makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
        p.uvs.clear();
        b.addMesh(p);
        const float maxv = type == gl::kUnsignedByte ? 255.f : 65535.f;
        std::vector<uint32_t> raw = {0, uint32_t(maxv), uint32_t(maxv), uint32_t(maxv), 51, 0, 0,
                                     0};
        int view;
        if (type == gl::kUnsignedByte)
            view = b.addBufferView(std::vector<uint8_t>(raw.begin(), raw.end()));
        else
            view = b.addBufferView(std::vector<uint16_t>(raw.begin(), raw.end()));
        int acc = b.addAccessor(view, type, 4, "VEC2", 0, /*normalized=*/true);
        b.json()["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = acc;
        b.addNode({.mesh = 0});
        SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
        const auto& uv = s.meshes[0].primitives[0].uvs;
        ASSERT_EQ(uv.size(), 4u);
        EXPECT_FLOAT_EQ(uv[0].x, 0.f);
        EXPECT_FLOAT_EQ(uv[0].y, 1.f);
        EXPECT_FLOAT_EQ(uv[1].x, 1.f);
        EXPECT_NEAR(uv[2].x, 51.f / maxv, 1e-7);
    }
}

TEST(GltfLoader, SparseAccessor) {
    TempDir tmp;
    GltfBuilder b;
    FixturePrimitive p = makeQuad(vec3(0), vec3(1, 0, 0), vec3(0, 1, 0));
    b.addMesh(p);
    // Move vertex 2 to (5, 5, 0) and vertex 3 to (-5, 5, 0) through a sparse substitution.
    int iv = b.addBufferView(std::vector<uint16_t>{2, 3});
    int vv = b.addBufferView(std::vector<vec3>{{5, 5, 0}, {-5, 5, 0}});
    b.json()["accessors"][0]["sparse"] = {
        {"count", 2},
        {"indices", {{"bufferView", iv}, {"componentType", gl::kUnsignedShort}}},
        {"values", {{"bufferView", vv}}}};
    // A second, bufferView-less accessor: zeros plus one sparse value.
    int iv2 = b.addBufferView(std::vector<uint8_t>{1});
    int vv2 = b.addBufferView(std::vector<vec3>{{0, 0, 7}});
    int zeros = static_cast<int>(b.json()["accessors"].size());
    b.json()["accessors"].push_back(
        {{"componentType", gl::kFloat},
         {"count", 3},
         {"type", "VEC3"},
         {"sparse",
          {{"count", 1},
           {"indices", {{"bufferView", iv2}, {"componentType", gl::kUnsignedByte}}},
           {"values", {{"bufferView", vv2}}}}}});
    json prim = {{"attributes", {{"POSITION", zeros}}}};
    b.json()["meshes"].push_back({{"primitives", json::array({prim})}});
    b.addNode({.mesh = 0});
    b.addNode({.mesh = 1});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    const auto& pos = s.meshes[0].primitives[0].positions;
    expectNear(pos[0], vec3(-1, -1, 0));
    expectNear(pos[2], vec3(5, 5, 0));
    expectNear(pos[3], vec3(-5, 5, 0));
    const auto& z = s.meshes[1].primitives[0].positions;  // flat normals: split (same here)
    ASSERT_EQ(z.size(), 3u);
    expectNear(z[0], vec3(0));
    expectNear(z[1], vec3(0, 0, 7));
}

TEST(GltfLoader, InterleavedByteStride) {
    TempDir tmp;
    GltfBuilder b;
    // POSITION and NORMAL interleaved (stride 24), plus 8 bytes of padding per vertex for
    // TEXCOORD_0 at offset 24 in a 32-byte stride view.
    struct V {
        float p[3], n[3], uv[2];
    };
    std::vector<V> verts = {{{0, 0, 0}, {0, 0, 1}, {0, 0}},
                            {{1, 0, 0}, {0, 0, 1}, {1, 0}},
                            {{0, 1, 0}, {0, 0, 1}, {0, 1}}};
    int view = b.addBufferView(verts.data(), verts.size() * sizeof(V), sizeof(V));
    int pos = b.addAccessor(view, gl::kFloat, 3, "VEC3", 0);
    int nrm = b.addAccessor(view, gl::kFloat, 3, "VEC3", 12);
    int uv = b.addAccessor(view, gl::kFloat, 3, "VEC2", 24);
    json prim = {{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}}};
    b.json()["meshes"] = json::array({{{"primitives", json::array({prim})}}});
    b.addNode({.mesh = 0});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    const auto& p = s.meshes[0].primitives[0];
    expectNear(p.positions[1], vec3(1, 0, 0));
    expectNear(p.positions[2], vec3(0, 1, 0));
    expectNear(p.normals[2], vec3(0, 0, 1));
    EXPECT_FLOAT_EQ(p.uvs[1].x, 1.f);
    EXPECT_FLOAT_EQ(p.uvs[2].y, 1.f);
}

TEST(GltfLoader, DataUriExternalBinAndGlbAgree) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    SceneDesc ext = loadGltf(b.writeGltf(tmp.file("ext.gltf")));
    SceneDesc uri = loadGltf(b.writeGltf(tmp.file("uri.gltf"), GltfBuilder::Buffers::DataUri));
    SceneDesc glb = loadGltf(b.writeGlb(tmp.file("bin.glb")));
    EXPECT_TRUE(std::filesystem::exists(tmp.file("ext.bin")));
    EXPECT_FALSE(std::filesystem::exists(tmp.file("uri.bin")));
    for (const SceneDesc* s : {&uri, &glb}) {
        const auto& a = ext.meshes[0].primitives[0];
        const auto& c = s->meshes[0].primitives[0];
        EXPECT_EQ(a.positions, c.positions);
        EXPECT_EQ(a.normals, c.normals);
        EXPECT_EQ(a.uvs, c.uvs);
        EXPECT_EQ(a.indices, c.indices);
        EXPECT_EQ(s->nodes.size(), ext.nodes.size());
    }
}

TEST(GltfLoader, FormatIsDetectedByContent) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    b.writeGlb(tmp.file("scene.glb"));
    std::filesystem::rename(tmp.file("scene.glb"), tmp.file("misnamed.gltf"));
    SceneDesc s = loadGltf(tmp.file("misnamed.gltf"));
    EXPECT_EQ(s.meshes[0].primitives[0].positions.size(), 4u);
}

// ---- hierarchy -------------------------------------------------------------------------------

TEST(GltfLoader, TrsHierarchyWorldMatrices) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    glm::quat rot = glm::angleAxis(kPi / 2, vec3(0, 0, 1));
    int child = b.addNode({.mesh = 0, .translation = vec3(1, 0, 0)});
    int parent = b.addNode({.name = "parent",
                            .children = {child},
                            .translation = vec3(0, 0, 5),
                            .rotation = rot,
                            .scale = vec3(2.f)});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    EXPECT_EQ(s.nodes[parent].name, "parent");
    EXPECT_EQ(s.nodes[parent].children, (std::vector<int>{child}));
    EXPECT_EQ(s.rootNodes, (std::vector<int>{0, 1, 2, parent}));
    auto inst = flattenNodes(s);
    EXPECT_EQ(inst.size(), 5u);
    const mat4 world = instanceOf(inst, child).world;
    // Child origin: parent T(0,0,5) R(90° about Z) S(2) applied to (1,0,0) -> (0, 2, 5).
    expectNear(vec3(world * vec4(0, 0, 0, 1)), vec3(0, 2, 5));
    expectNear(vec3(world * vec4(1, 0, 0, 1)), vec3(0, 4, 5));
    mat4 expected = glm::translate(mat4(1), vec3(0, 0, 5)) * glm::mat4_cast(rot) *
                    glm::scale(mat4(1), vec3(2.f)) * glm::translate(mat4(1), vec3(1, 0, 0));
    expectMatNear(world, expected);
}

TEST(GltfLoader, MatrixHierarchyWorldMatrices) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    mat4 pm = glm::translate(mat4(1), vec3(1, 2, 3)) * glm::rotate(mat4(1), 0.3f, vec3(0, 1, 0));
    mat4 cm = glm::scale(mat4(1), vec3(1, 2, 3));
    cm[3] = vec4(0, 1, 0, 1);  // non-trivial translation column: tests column-major order
    int child = b.addNode({.mesh = 0, .matrix = cm});
    int parent = b.addNode({.children = {child}, .matrix = pm});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    ASSERT_TRUE(s.nodes[child].matrix.has_value());
    expectMatNear(*s.nodes[child].matrix, cm);
    auto inst = flattenNodes(s);
    expectMatNear(instanceOf(inst, child).world, pm * cm);
    expectMatNear(instanceOf(inst, parent).world, pm);
}

// ---- materials and textures ----------------------------------------------------------------

TEST(GltfLoader, MaterialFactors) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    b.addMaterial({.name = "m",
                   .baseColor = vec4(0.1f, 0.2f, 0.3f, 0.4f),
                   .metallic = 0.25f,
                   .roughness = 0.75f,
                   .emissive = vec3(1, 0.5f, 0),
                   .doubleSided = true,
                   .alphaMode = "MASK",
                   .alphaCutoff = 0.3f});
    int before = log::warningCount();
    b.addMaterial({.alphaMode = "BLEND"});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    ASSERT_EQ(s.materials.size(), 3u);
    const MaterialDesc& m = s.materials[1];
    EXPECT_EQ(m.name, "m");
    EXPECT_EQ(m.baseColor, Rgb(0.1f, 0.2f, 0.3f));
    EXPECT_FLOAT_EQ(m.baseAlpha, 0.4f);
    EXPECT_FLOAT_EQ(m.metallic, 0.25f);
    EXPECT_FLOAT_EQ(m.roughness, 0.75f);
    EXPECT_EQ(m.emissive, Rgb(1.f, 0.5f, 0.f));
    EXPECT_TRUE(m.doubleSided);
    EXPECT_EQ(m.alphaMode, AlphaMode::Mask);
    EXPECT_FLOAT_EQ(m.alphaCutoff, 0.3f);
    EXPECT_FALSE(m.baseColorTexture.valid());
    EXPECT_EQ(s.materials[2].alphaMode, AlphaMode::Blend);
    EXPECT_EQ(log::warningCount() - before, 1);  // BLEND
    // glTF defaults.
    const MaterialDesc& d = s.materials[2];
    EXPECT_EQ(d.baseColor, Rgb(1.f));
    EXPECT_FLOAT_EQ(d.metallic, 1.f);
    EXPECT_FLOAT_EQ(d.alphaCutoff, 0.5f);
    EXPECT_FALSE(d.doubleSided);
}

TEST(GltfLoader, EmissiveStrength) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    b.addMaterial({.emissive = vec3(1, 0.5f, 0.25f), .emissiveStrength = 8.f});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    EXPECT_EQ(s.materials[1].emissive, Rgb(8.f, 4.f, 2.f));
}

TEST(GltfLoader, ColourTexturesAreDecodedFromSrgbDataTexturesStayLinear) {
    TempDir tmp;
    writeSolidPng(tmp.file("tex.png"), 0.5f, 0.25f, 1.f);
    GltfBuilder b = quadScene();
    int img = b.addImageUri("tex.png");
    int tex = b.addTexture(img);
    int mat = b.addMaterial({.baseColorTexture = tex,
                             .metallicRoughnessTexture = tex,
                             .normalTexture = tex,
                             .emissiveTexture = tex});
    b.json()["meshes"][0]["primitives"][0]["material"] = mat;
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    const MaterialDesc& m = s.materials[mat];
    ASSERT_TRUE(m.baseColorTexture.valid());
    ASSERT_TRUE(m.metallicRoughnessTexture.valid());
    // One glTF image used as colour and as data: two decoded images, colour shared.
    ASSERT_EQ(s.images.size(), 2u);
    EXPECT_EQ(m.baseColorTexture.image, m.emissiveTexture.image);
    EXPECT_EQ(m.metallicRoughnessTexture.image, m.normalTexture.image);
    EXPECT_NE(m.baseColorTexture.image, m.metallicRoughnessTexture.image);
    const TextureImage& colour = s.images[m.baseColorTexture.image];
    const TextureImage& data = s.images[m.metallicRoughnessTexture.image];
    EXPECT_EQ(colour.width, 2);
    EXPECT_EQ(colour.height, 2);
    ASSERT_EQ(colour.rgba.size(), 16u);
    EXPECT_EQ(colour.name, "tex.png");
    EXPECT_NEAR(colour.rgba[0], srgbToLinear(stored8(0.5f)), 1e-5);
    EXPECT_NEAR(colour.rgba[1], srgbToLinear(stored8(0.25f)), 1e-5);
    EXPECT_NEAR(colour.rgba[2], 1.f, 1e-5);
    EXPECT_NEAR(colour.rgba[3], 1.f, 1e-6);  // alpha stays linear (opaque PNG)
    EXPECT_NEAR(data.rgba[0], stored8(0.5f), 1e-5);
    EXPECT_NEAR(data.rgba[1], stored8(0.25f), 1e-5);
    // A normal texture makes the loader compute tangents for the quad.
    EXPECT_EQ(s.meshes[0].primitives[0].tangents.size(), 4u);
}

TEST(GltfLoader, EmbeddedImagesInGlbAndDataUri) {
    TempDir tmp;
    writeSolidPng(tmp.file("t.png"), 1.f, 0.f, 0.f);
    std::vector<uint8_t> png = readBytes(tmp.file("t.png"));
    GltfBuilder b = quadScene();
    int t0 = b.addTexture(b.addImageBytes(png));
    int t1 = b.addTexture(b.addImageDataUri(png));
    b.addMaterial({.baseColorTexture = t0, .emissiveTexture = t1});
    SceneDesc s = loadGltf(b.writeGlb(tmp.file("a.glb")));
    const MaterialDesc& m = s.materials[1];
    ASSERT_TRUE(m.baseColorTexture.valid());
    ASSERT_TRUE(m.emissiveTexture.valid());
    EXPECT_EQ(s.images[m.baseColorTexture.image].name, "images[0]");
    EXPECT_NEAR(s.images[m.emissiveTexture.image].rgba[0], 1.f, 1e-6);
    EXPECT_NEAR(s.images[m.emissiveTexture.image].rgba[1], 0.f, 1e-6);
}

TEST(GltfLoader, MissingOrCorruptTextureIsDroppedWithWarning) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    int missing = b.addTexture(b.addImageUri("nope.png"));
    int corrupt = b.addTexture(b.addImageBytes({1, 2, 3, 4, 5, 6, 7, 8}));
    b.addMaterial({.baseColor = vec4(0.2f, 0.3f, 0.4f, 1.f),
                   .baseColorTexture = missing,
                   .normalTexture = corrupt});
    b.json()["meshes"][0]["primitives"][0]["material"] = 1;
    int before = log::warningCount();
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    EXPECT_EQ(log::warningCount() - before, 2);
    EXPECT_FALSE(s.materials[1].baseColorTexture.valid());
    EXPECT_FALSE(s.materials[1].normalTexture.valid());
    EXPECT_EQ(s.materials[1].baseColor, Rgb(0.2f, 0.3f, 0.4f));
    EXPECT_TRUE(s.meshes[0].primitives[0].tangents.empty());  // no normal map any more
    EXPECT_TRUE(s.images.empty());
}

TEST(GltfLoader, Samplers) {
    TempDir tmp;
    writeSolidPng(tmp.file("t.png"), 1.f, 1.f, 1.f);
    GltfBuilder b = quadScene();
    int img = b.addImageUri("t.png");
    int s0 = b.addSampler(gl::kNearest, -1, gl::kClampToEdge, gl::kMirroredRepeat);
    int s1 = b.addSampler(gl::kLinear, gl::kLinear, gl::kMirroredRepeat, gl::kRepeat);
    b.addMaterial({.baseColorTexture = b.addTexture(img, s0),
                   .metallicRoughnessTexture = b.addTexture(img, s1),
                   .emissiveTexture = b.addTexture(img)});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    const MaterialDesc& m = s.materials[1];
    EXPECT_EQ(m.baseColorTexture.wrapS, Wrap::ClampToEdge);
    EXPECT_EQ(m.baseColorTexture.wrapT, Wrap::MirroredRepeat);
    EXPECT_EQ(m.baseColorTexture.filter, Filter::Nearest);
    EXPECT_EQ(m.metallicRoughnessTexture.wrapS, Wrap::MirroredRepeat);
    EXPECT_EQ(m.metallicRoughnessTexture.wrapT, Wrap::Repeat);
    EXPECT_EQ(m.metallicRoughnessTexture.filter, Filter::Linear);
    // No sampler: repeat, linear.
    EXPECT_EQ(m.emissiveTexture.wrapS, Wrap::Repeat);
    EXPECT_EQ(m.emissiveTexture.filter, Filter::Linear);
}

// ---- cameras and lights --------------------------------------------------------------------

TEST(GltfLoader, Cameras) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    b.addPerspectiveCamera(0.5f, 1.5f, 0.1f, 100.f);
    b.addOrthographicCamera(2.f, 3.f);
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    ASSERT_EQ(s.cameras.size(), 3u);
    auto& p0 = std::get<PerspectiveCamera>(s.cameras[0].projection);
    EXPECT_FLOAT_EQ(p0.yfov, 0.8f);
    EXPECT_FALSE(p0.aspectRatio.has_value());
    EXPECT_FLOAT_EQ(p0.znear, 0.01f);
    auto& p1 = std::get<PerspectiveCamera>(s.cameras[1].projection);
    EXPECT_FLOAT_EQ(p1.yfov, 0.5f);
    ASSERT_TRUE(p1.aspectRatio.has_value());
    EXPECT_FLOAT_EQ(*p1.aspectRatio, 1.5f);
    EXPECT_FLOAT_EQ(p1.znear, 0.1f);
    auto& o = std::get<OrthographicCamera>(s.cameras[2].projection);
    EXPECT_FLOAT_EQ(o.xmag, 2.f);
    EXPECT_FLOAT_EQ(o.ymag, 3.f);
}

TEST(GltfLoader, PunctualLights) {
    TempDir tmp;
    GltfBuilder b;
    int point = b.addPointLight(Rgb(1, 0.5f, 0.25f), 20.f, 7.f, "p");
    int spot = b.addSpotLight(Rgb(0, 1, 0), 5.f, 0.2f, 0.6f);
    int dir = b.addDirectionalLight(Rgb(1), 3.f);
    int inf = b.addPointLight(Rgb(1), 1.f);
    b.addNode({.light = point});
    b.addNode({.light = spot, .rotation = glm::angleAxis(-kPi / 2, vec3(1, 0, 0))});
    b.addNode({.light = dir});
    b.addNode({.light = inf});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    ASSERT_EQ(s.lights.size(), 4u);
    const auto& p = s.lights[point];
    EXPECT_EQ(p.name, "p");
    EXPECT_EQ(p.type, PunctualType::Point);
    EXPECT_EQ(p.color, Rgb(1, 0.5f, 0.25f));
    EXPECT_FLOAT_EQ(p.intensity, 20.f);
    ASSERT_TRUE(p.range.has_value());
    EXPECT_FLOAT_EQ(*p.range, 7.f);
    const auto& sp = s.lights[spot];
    EXPECT_EQ(sp.type, PunctualType::Spot);
    EXPECT_FLOAT_EQ(sp.innerConeAngle, 0.2f);
    EXPECT_FLOAT_EQ(sp.outerConeAngle, 0.6f);
    EXPECT_FALSE(sp.range.has_value());
    EXPECT_EQ(s.lights[dir].type, PunctualType::Directional);
    EXPECT_FLOAT_EQ(s.lights[dir].intensity, 3.f);
    EXPECT_FALSE(s.lights[inf].range.has_value());
    for (int i = 0; i < 4; ++i) EXPECT_EQ(s.nodes[i].light, i);
    // The spot node is rotated so that its -Z axis points down (-Y).
    auto inst = flattenNodes(s);
    expectNear(vec3(instanceOf(inst, 1).world * vec4(0, 0, -1, 0)), vec3(0, -1, 0));
}

// ---- scenes and extensions -----------------------------------------------------------------

TEST(GltfLoader, SceneSelection) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    int other = b.addNode({.mesh = 0, .translation = vec3(9, 0, 0)});
    b.addScene({0, 1, 2}, "first");
    b.addScene({other}, "second");
    b.setDefaultScene(1);
    std::string path = b.writeGltf(tmp.file("a.gltf"));
    EXPECT_EQ(loadGltf(path).rootNodes, (std::vector<int>{other}));
    EXPECT_EQ(loadGltf(path, {.sceneIndex = 0}).rootNodes, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(loadGltf(path, {.sceneIndex = 1}).rootNodes, (std::vector<int>{other}));
    EXPECT_CONTAINS(loadError(path, {.sceneIndex = 2}), "scenes[2]: ");
    // Without "scene", scenes[0] is used.
    std::string noDefault = b.writeGltf(tmp.file("b.gltf"), GltfBuilder::Buffers::ExternalBin,
                                        [](json& d) { d.erase("scene"); });
    EXPECT_EQ(loadGltf(noDefault).rootNodes, (std::vector<int>{0, 1, 2}));
}

TEST(GltfLoader, UnknownUsedExtensionWarns) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    b.useExtension("KHR_materials_sheen");
    int before = log::warningCount();
    loadGltf(b.writeGltf(tmp.file("a.gltf")));
    EXPECT_EQ(log::warningCount() - before, 1);
}

TEST(GltfLoader, SupportedRequiredExtensionsLoad) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    b.useExtension("KHR_lights_punctual", true);
    b.useExtension("KHR_materials_emissive_strength", true);
    EXPECT_NO_THROW(loadGltf(b.writeGltf(tmp.file("a.gltf"))));
}

TEST(GltfLoader, LightOnlySceneIsNotEmpty) {
    TempDir tmp;
    GltfBuilder b;
    b.addNode({.light = b.addDirectionalLight(Rgb(1), 1.f)});
    EXPECT_NO_THROW(loadGltf(b.writeGltf(tmp.file("a.gltf"))));
}

// ---- bad input -----------------------------------------------------------------------------

TEST(GltfLoaderBadInput, EveryBadFixtureThrowsWithItsJsonPath) {
    TempDir tmp;
    auto fixtures = writeBadFixtures(tmp.path().string());
    EXPECT_GE(fixtures.size(), 30u);
    for (const auto& f : fixtures) {
        SCOPED_TRACE(f.name);
        std::string what = loadError(f.file);
        EXPECT_CONTAINS(what, f.expect);
        EXPECT_EQ(what.rfind(f.file + ": ", 0), 0u) << what;  // "FILE: ..." prefix
    }
}

TEST(GltfLoaderBadInput, IndexOutOfRangeMessage) {
    TempDir tmp;
    for (const auto& f : writeBadFixtures(tmp.path().string())) {
        if (f.name == "index_range") {
            EXPECT_EQ(loadError(f.file),
                      f.file + ": meshes[0].primitives[0].indices: index 7 >= vertex count 4");
        }
    }
}

TEST(GltfLoaderBadInput, LoadErrorCarriesFileAndPath) {
    TempDir tmp;
    std::string path = quadScene().writeGltf(tmp.file("a.gltf"), GltfBuilder::Buffers::ExternalBin,
                                             [](json& d) { d["nodes"][0]["mesh"] = 5; });
    try {
        loadGltf(path);
        FAIL();
    } catch (const LoadError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.jsonPath(), "nodes[0].mesh");
    }
}

TEST(GltfLoaderBadInput, MissingAndEmptyFiles) {
    TempDir tmp;
    EXPECT_CONTAINS(loadError(tmp.file("none.gltf")), "file not found");
    writeText(tmp.file("empty.gltf"), "");
    EXPECT_CONTAINS(loadError(tmp.file("empty.gltf")), "empty");
    EXPECT_CONTAINS(loadError(tmp.path().string()), "not a regular file");
    writeText(tmp.file("array.gltf"), "[1, 2, 3]");
    EXPECT_NE(loadError(tmp.file("array.gltf")), "");
}

TEST(GltfLoaderBadInput, MoreInvalidValues) {
    TempDir tmp;
    struct Case {
        const char* expect;
        GltfBuilder::Edit edit;
    };
    std::vector<Case> cases = {
        {"cameras[0].perspective.yfov: ",
         [](json& d) { d["cameras"][0]["perspective"]["yfov"] = -1; }},
        {"extensions.KHR_lights_punctual.lights[0].type: ",
         [](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0]["type"] = "area"; }},
        {"extensions.KHR_lights_punctual.lights[0].intensity: ",
         [](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = -2; }},
        {"materials[0].alphaMode: ", [](json& d) { d["materials"][0]["alphaMode"] = "FUZZY"; }},
        {"nodes[0].matrix: ",
         [](json& d) {
             d["nodes"][0]["matrix"] = {1, 0, 0};
         }},
        {"nodes[0].rotation: ",
         [](json& d) {
             d["nodes"][0]["rotation"] = {0, 0, 0, 0};
         }},
        {"nodes[0].children[0]: ", [](json& d) { d["nodes"][0]["children"] = {0}; }},
        {"scenes[0].nodes[1]: ",
         [](json& d) {
             d["scenes"][0]["nodes"] = {0, 0};
         }},
        {"scenes[0].nodes[0]: ",  // a root that is someone's child
         [](json& d) { d["nodes"][1]["children"] = {0}; }},
        {"scenes: ",
         [](json& d) {
             d.erase("scenes");
             d.erase("scene");
         }},
        {"meshes[0].primitives[0].indices: accessor 3 is INT SCALAR",
         [](json& d) { d["accessors"][3]["componentType"] = 5124; }},
        {"meshes[0].primitives[0].indices: ", [](json& d) { d["accessors"][3]["type"] = "VEC2"; }},
        {"accessors[0].count: ", [](json& d) { d["accessors"][0]["count"] = 0; }},
        {"samplers[0].wrapS: ",
         [](json& d) {
             d["samplers"] = {{{"wrapS", 1234}}};
             d["images"] = {{{"uri", "x.png"}}};
             d["textures"] = {{{"source", 0}, {"sampler", 0}}};
             d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
         }},
        {"textures[0].source: ",
         [](json& d) {
             d["textures"] = {{{"source", 3}}};
             d["materials"][0]["emissiveTexture"] = {{"index", 0}};
         }},
        {"meshes[0].primitives[0].attributes: ",  // tinygltf silently drops such a primitive
         [](json& d) { d["meshes"][0]["primitives"][0].erase("attributes"); }},
        {"extensions.KHR_lights_punctual.lights[0].spot.outerConeAngle: ",
         [](json& d) {
             auto& l = d["extensions"]["KHR_lights_punctual"]["lights"][0];
             l["type"] = "spot";
             l["spot"] = {{"outerConeAngle", 2.0}};
         }},
        {"materials[0].extensions.KHR_materials_emissive_strength.emissiveStrength: ",
         [](json& d) {
             d["materials"][0]["extensions"]["KHR_materials_emissive_strength"] = {
                 {"emissiveStrength", -1}};
         }},
    };
    for (size_t i = 0; i < cases.size(); ++i) {
        SCOPED_TRACE(cases[i].expect);
        std::string path = quadScene().writeGltf(tmp.file(std::to_string(i) + "-case.gltf"),
                                                 GltfBuilder::Buffers::ExternalBin, cases[i].edit);
        EXPECT_CONTAINS(loadError(path), cases[i].expect);
    }
}

/// Truncations and byte flips of valid files: loading returns or throws LoadError, never
/// crashes (run under AddressSanitizer to also catch silent out-of-bounds reads).
TEST(GltfLoaderBadInput, MutatedFilesNeverCrash) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    writeSolidPng(tmp.file("t.png"), 0.5f, 0.5f, 0.5f);
    b.addMaterial(
        {.baseColorTexture = b.addTexture(b.addImageBytes(readBytes(tmp.file("t.png"))))});
    b.json()["meshes"][0]["primitives"][0]["material"] = 1;
    std::vector<uint8_t> glb = readBytes(b.writeGlb(tmp.file("base.glb")));
    std::vector<uint8_t> gltf =
        readBytes(b.writeGltf(tmp.file("base.gltf"), GltfBuilder::Buffers::DataUri));
    std::mt19937 rng(1234);
    int loaded = 0, errors = 0;
    auto tryLoad = [&](const std::vector<uint8_t>& bytes, const char* ext) {
        std::string path = tmp.file(std::string("m") + ext);
        writeBytes(path, bytes);
        try {
            loadGltf(path);
            ++loaded;
        } catch (const LoadError&) {
            ++errors;
        }
    };
    for (const auto* base : {&glb, &gltf}) {
        const char* ext = base == &glb ? ".glb" : ".gltf";
        for (size_t cut = 0; cut < base->size(); cut += std::max<size_t>(1, base->size() / 60)) {
            std::vector<uint8_t> t(base->begin(), base->begin() + cut);
            tryLoad(t, ext);
        }
        for (int k = 0; k < 150; ++k) {
            std::vector<uint8_t> m = *base;
            int flips = 1 + static_cast<int>(rng() % 4);
            for (int f = 0; f < flips; ++f) m[rng() % m.size()] = static_cast<uint8_t>(rng());
            tryLoad(m, ext);
        }
    }
    EXPECT_GT(errors, 0);
    EXPECT_GT(loaded, 0);
}

// ---- Khronos samples -----------------------------------------------------------------------

TEST(GltfLoaderSamples, KhronosSamplesLoad) {
    const std::filesystem::path dir = testDataDir() + "/gltf-samples";
    for (const char* name :
         {"Box", "AnimatedCube", "AnimatedTriangle", "Cameras", "EmissiveStrengthTest"}) {
        SCOPED_TRACE(name);
        const auto path = dir / name / (std::string(name) + ".gltf");
        if (!std::filesystem::exists(path)) {
            ADD_FAILURE() << path << " missing";
            continue;
        }
        SceneDesc s;
        ASSERT_NO_THROW(s = loadGltf(path.string()));
        EXPECT_FALSE(s.meshes.empty());
        EXPECT_FALSE(flattenNodes(s).empty());
        for (const auto& m : s.meshes)
            for (const auto& p : m.primitives) {
                EXPECT_EQ(p.normals.size(), p.positions.size());
                EXPECT_EQ(p.indices.size() % 3, 0u);
            }
    }
}

TEST(GltfLoaderSamples, SampleDetails) {
    const std::string dir = testDataDir() + "/gltf-samples";
    SceneDesc cams = loadGltf(dir + "/Cameras/Cameras.gltf");
    ASSERT_EQ(cams.cameras.size(), 2u);
    EXPECT_TRUE(std::holds_alternative<PerspectiveCamera>(cams.cameras[0].projection));
    EXPECT_TRUE(std::holds_alternative<OrthographicCamera>(cams.cameras[1].projection));
    SceneDesc cube = loadGltf(dir + "/AnimatedCube/AnimatedCube.gltf");
    const MaterialDesc& m = cube.materials[0];
    EXPECT_TRUE(m.baseColorTexture.valid());
    EXPECT_TRUE(m.metallicRoughnessTexture.valid());
    SceneDesc em = loadGltf(dir + "/EmissiveStrengthTest/EmissiveStrengthTest.gltf");
    float maxEmissive = 0.f;
    for (const auto& mat : em.materials)
        maxEmissive = std::max(maxEmissive, mat.emissive.maxComponent());
    EXPECT_GT(maxEmissive, 1.f);  // strengths > 1 multiplied in
}
