// Morph targets (glTF 2.0 §3.7.2.2): POSITION / NORMAL / TANGENT displacements with default
// weights from mesh.weights, overridden by node.weights, animated by `weights` channels (STEP,
// LINEAR, CUBICSPLINE); morphing before skinning; the loader's errors; the Khronos SimpleMorph
// sample.

#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "job/frame.h"
#include "scene/animation.h"
#include "scene/gltf_loader.h"
#include "support/desc_builder.h"
#include "support/gltf_fixtures.h"
#include "support/test_support.h"

using namespace mdlc;
using namespace mdlc::scene;
using namespace mdlc::test;
using nlohmann::json;

namespace {

// A triangle with two targets: target 0 moves vertex 0 by d0 (and tilts its normal), target 1
// moves vertex 2 by d1. The mesh node is translated by kNodeT (morphing is in local space).
const std::vector<vec3> kPos = {vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 1, 0)};
const vec3 kD0(0.f, 0.f, 0.5f), kD1(0.2f, 0.3f, -0.4f), kNodeT(1.f, 2.f, 3.f);
const vec3 kN0(0.3f, 0.f, 0.f);  // target 0's normal displacement of vertex 0

FixturePrimitive morphTriangle() {
    FixturePrimitive p = makeTriangle(kPos[0], kPos[1], kPos[2]);
    p.normals = {vec3(0, 0, 1), vec3(0, 0, 1), vec3(0, 0, 1)};
    p.indices = {0, 1, 2};
    p.targets = {{.positions = {kD0, vec3(0), vec3(0)}, .normals = {kN0, vec3(0), vec3(0)}},
                 {.positions = {vec3(0), vec3(0), kD1}}};
    return p;
}

/// Nodes: 0 = the morphed triangle (translated), 1 = camera, 2 = light. Keys at 0, 1, 2 s of
/// the weights animation (2 targets per key) when `interp` is given.
GltfBuilder morphScene(const std::vector<float>& meshWeights, const std::vector<float>& nodeWeights,
                       const std::string& interp = "", const std::vector<float>& keys = {}) {
    GltfBuilder b;
    int mesh = b.addMesh(morphTriangle(), "tri", meshWeights);
    b.addNode({.mesh = mesh, .translation = kNodeT, .weights = nodeWeights});
    b.addNode({.camera = b.addPerspectiveCamera(0.8f), .translation = vec3(0, 0, 5)});
    b.addNode({.light = b.addPointLight(Rgb(1.f), 20.f), .translation = vec3(0, 2, 4)});
    if (!interp.empty()) {
        FixtureAnimSampler s{
            .times = {0.f, 1.f, 2.f}, .interpolation = interp, .outputType = "SCALAR"};
        for (float k : keys) s.values.push_back(vec4(k, 0.f, 0.f, 0.f));
        b.addAnimation(
            {.samplers = {s}, .channels = {{.sampler = 0, .node = 0, .path = "weights"}}});
    }
    return b;
}

/// The triangle's world positions and vertex 0's normal for weights (w0, w1), in double.
std::vector<glm::dvec3> expectedPositions(double w0, double w1) {
    std::vector<glm::dvec3> p;
    for (int v = 0; v < 3; ++v) p.push_back(glm::dvec3(kPos[v]) + glm::dvec3(kNodeT));
    p[0] += w0 * glm::dvec3(kD0);
    p[2] += w1 * glm::dvec3(kD1);
    return p;
}

void expectMorphed(const SceneDesc& d, float t, double w0, double w1) {
    job::FrameTime ft;
    ft.time = t;
    auto rs = render::RenderScene::build(d, nullptr, job::poseFrame(d, ft).frame);
    ASSERT_EQ(rs->meshCount(), 1u);
    const auto& m = rs->mesh(0);
    const auto e = expectedPositions(w0, w1);
    for (int v = 0; v < 3; ++v)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(m.positions[v][c], e[v][c], 1e-5) << "t " << t << " vertex " << v;
    const glm::dvec3 n0 = glm::normalize(glm::dvec3(0, 0, 1) + w0 * glm::dvec3(kN0));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.normals[0][c], n0[c], 1e-5) << "t " << t;
}

/// Cubic Hermite of the spec (Appendix C) in double.
double hermite(double v0, double b0, double v1, double a1, double td, double u) {
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * v0 + td * (u3 - 2 * u2 + u) * b0 + (-2 * u3 + 3 * u2) * v1 +
           td * (u3 - u2) * a1;
}

}  // namespace

TEST(Morph, DefaultWeightsThenNodeWeights) {
    TempDir tmp;
    SceneDesc a = loadGltf(morphScene({0.25f, 0.5f}, {}).writeGltf(tmp.file("a.gltf")));
    ASSERT_EQ(a.meshes[0].morphTargets(), 2u);
    expectMorphed(a, 0.f, 0.25, 0.5);
    SceneDesc b = loadGltf(morphScene({0.25f, 0.5f}, {1.f, -0.5f}).writeGltf(tmp.file("b.gltf")));
    expectMorphed(b, 0.f, 1.0, -0.5);
    SceneDesc c = loadGltf(morphScene({}, {}).writeGltf(tmp.file("c.gltf")));  // zeros
    expectMorphed(c, 0.f, 0.0, 0.0);
}

TEST(Morph, AnimatedWeightsUnderEachInterpolation) {
    TempDir tmp;
    // Keys (w0, w1): t=0 (0, 1), t=1 (1, 0.5), t=2 (0.2, 0.2).
    const std::vector<float> keys = {0.f, 1.f, 1.f, 0.5f, 0.2f, 0.2f};
    SceneDesc step = loadGltf(morphScene({}, {}, "STEP", keys).writeGltf(tmp.file("s.gltf")));
    expectMorphed(step, 0.5f, 0.0, 1.0);
    expectMorphed(step, 1.7f, 1.0, 0.5);
    expectMorphed(step, 3.f, 0.2, 0.2);
    SceneDesc lin = loadGltf(morphScene({}, {}, "LINEAR", keys).writeGltf(tmp.file("l.gltf")));
    expectMorphed(lin, 0.25f, 0.25, 0.875);
    expectMorphed(lin, 1.5f, 0.6, 0.35);
    // CUBICSPLINE: per key, the two in-tangents, the two values, the two out-tangents.
    const std::vector<float> cubic = {0.f,  0.f, 0.f,  1.f,  2.f,  -1.f,  // key 0: a, v, b
                                      0.5f, 1.f, 1.f,  0.5f, -3.f, 0.f,   // key 1
                                      0.f,  0.f, 0.2f, 0.2f, 0.f,  0.f};  // key 2
    SceneDesc cub =
        loadGltf(morphScene({}, {}, "CUBICSPLINE", cubic).writeGltf(tmp.file("c.gltf")));
    for (double t : {0.3, 0.8, 1.25}) {
        const int k = t < 1.0 ? 0 : 1;
        const double u = t - k;
        auto v = [&](int key, int i) { return double(cubic[key * 6 + 2 + i]); };
        auto a = [&](int key, int i) { return double(cubic[key * 6 + 0 + i]); };
        auto b = [&](int key, int i) { return double(cubic[key * 6 + 4 + i]); };
        expectMorphed(cub, float(t), hermite(v(k, 0), b(k, 0), v(k + 1, 0), a(k + 1, 0), 1.0, u),
                      hermite(v(k, 1), b(k, 1), v(k + 1, 1), a(k + 1, 1), 1.0, u));
    }
}

TEST(Morph, SampleWeightsMatchesTheSpecOnAnyTargetCount) {
    AnimationSampler s;
    s.times = {0.f, 2.f};
    s.interp = Interpolation::Linear;
    s.width = 5;
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 5; ++i) s.weights.push_back(float(k * 10 + i));
    const std::vector<float> w = sampleWeights(s, 0.5f);
    ASSERT_EQ(w.size(), 5u);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(w[i], 0.25f * 10 + i, 1e-5f);
}

TEST(Morph, MorphingAppliesBeforeSkinning) {
    // One joint translated by (0, 1, 0) and turned a quarter about Z: the displaced vertex is
    // skinned, so the displacement turns with the joint.
    TempDir tmp;
    GltfBuilder b;
    FixturePrimitive p = morphTriangle();
    p.joints = {std::vector<glm::uvec4>(3, glm::uvec4(0))};
    p.weights = {std::vector<vec4>(3, vec4(1, 0, 0, 0))};
    int mesh = b.addMesh(p, "tri", std::vector<float>{1.f, 0.f});
    const glm::quat r = glm::angleAxis(kPi / 2, vec3(0, 0, 1));
    b.addNode({.translation = vec3(0, 1, 0), .rotation = r});
    b.addNode({.mesh = mesh, .translation = kNodeT, .skin = 0});
    b.addNode({.light = b.addPointLight(Rgb(1.f), 20.f), .translation = vec3(0, 2, 4)});
    b.addSkin({.joints = {0}});
    SceneDesc d = loadGltf(b.writeGltf(tmp.file("ms.gltf")));
    auto rs = render::RenderScene::build(d);
    const vec3 v0 = rs->mesh(0).positions[0];
    const vec3 expect = vec3(0, 1, 0) + (r * (kPos[0] + kD0));  // node transform ignored
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(v0[c], expect[c], 1e-5f);
}

TEST(Morph, AnimatedWeightsMoveTheMeshUnderMotionBlur) {
    TempDir tmp;
    const std::vector<float> keys = {0.f, 0.f, 1.f, 1.f, 1.f, 1.f};
    SceneDesc d = loadGltf(morphScene({}, {}, "LINEAR", keys).writeGltf(tmp.file("l.gltf")));
    job::FrameTime ft;
    ft.time = 0.5f;
    ft.fps = 1.f;
    ft.shutter = 0.5f;
    ft.timeInstants = 3;  // t = 1/3, 1/2, 2/3
    const job::FramePoses poses = job::poseFrame(d, ft);
    auto rs = render::RenderScene::build(d, nullptr, poses.frame, &poses.instants);
    const auto& m = rs->mesh(0);
    ASSERT_TRUE(m.moving());
    ASSERT_EQ(m.stepPositions.size(), 3u);
    const float ts[3] = {1.f / 3, 0.5f, 2.f / 3};
    for (int k = 0; k < 3; ++k) {
        const auto e = expectedPositions(ts[k], ts[k]);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(m.stepPositions[k][0][c], e[0][c], 1e-5);
            EXPECT_NEAR(m.stepPositions[k][2][c], e[2][c], 1e-5);
        }
    }
    // Static weights over the shutter (before the first key): deformed once, not moving.
    ft.time = -2.f;
    const job::FramePoses early = job::poseFrame(d, ft);
    auto still = render::RenderScene::build(d, nullptr, early.frame, &early.instants);
    EXPECT_FALSE(still->mesh(0).moving());
    EXPECT_EQ(still->deformations(), 1);
}

TEST(MorphLoad, BadMorphInputNamesItsJsonPath) {
    TempDir tmp;
    struct Case {
        std::string name;
        GltfBuilder builder;
        std::function<void(json&)> edit;
        std::string expect;
    };
    const std::vector<Case> cases = {
        {"mesh_weights", morphScene({0.f, 0.f, 1.f}, {}), nullptr,
         "meshes[0].weights: 3 weights for 2 morph targets (one weight per target)"},
        {"node_weights", morphScene({}, {1.f}), nullptr,
         "nodes[0].weights: 1 weight for 2 morph targets of meshes[0]"},
        {"target_count", morphScene({}, {}),
         [](json& d) {
             const int a = d["meshes"][0]["primitives"][0]["targets"][1]["POSITION"];
             d["accessors"][a]["count"] = 2;
         },
         "meshes[0].primitives[0].targets[1].POSITION: accessor"},
        {"anim_count", morphScene({}, {}, "LINEAR", {0.f, 1.f, 1.f, 0.f, 0.5f}), nullptr,
         "animations[0].samplers[0].output: accessor"},
        {"anim_cubic_count", morphScene({}, {}, "CUBICSPLINE", {0.f, 1.f, 1.f, 0.f, 0.5f, 0.5f}),
         nullptr, "× 3 for CUBICSPLINE"},
        {"anim_no_targets", morphScene({}, {}, "LINEAR", {0.f, 1.f, 1.f, 0.f, 0.5f, 0.5f}),
         [](json& d) { d["animations"][0]["channels"][0]["target"]["node"] = 1; },
         "animations[0].channels[0].target.node: node 1 has no mesh with morph targets"},
    };
    for (const Case& c : cases) {
        const std::string file = c.builder.writeGltf(tmp.file(c.name + ".gltf"),
                                                     GltfBuilder::Buffers::ExternalBin, c.edit);
        EXPECT_CONTAINS(loadGltfError(file), c.expect);
    }
    EXPECT_CONTAINS(loadGltfError(tmp.file("target_count.gltf")),
                    "has 2 elements, expected 3 (the POSITION count)");
    EXPECT_CONTAINS(loadGltfError(tmp.file("anim_count.gltf")),
                    "has 5 elements, expected 6 (2 morph targets × 3 keys");
}

TEST(MorphSamples, SimpleMorphMovesWithItsWeights) {
    SceneDesc s = loadGltf(std::string(MDLC_SCENES_DIR) +
                           "/../tests/data/gltf-samples/SimpleMorph/SimpleMorph.gltf");
    ASSERT_EQ(s.meshes[0].morphTargets(), 2u);
    EXPECT_EQ(s.meshes[0].weights, (std::vector<float>{0.5f, 0.5f}));
    PunctualLightDesc l;
    l.intensity = 8.f;
    addLight(s, l, vec3(0.5f, 0.8f, 3.f));
    addPerspectiveCamera(s, 0.9f, vec3(0.5f, 0.7f, 3.f), vec3(0.5f, 0.7f, 0.f));
    auto render = [&](const SceneDesc& d) { return renderWith(prepare(d, 40, 40, 1, 0), "brute"); };
    auto at = [&](float t) {
        SceneDesc d = s;
        applyAnimations(d, t);
        return render(d);
    };
    // The base shape: weights (0, 0), as the animation has them at t = 0 and 4 s.
    SceneDesc base = s;
    base.animations.clear();
    base.meshes[0].weights = {0.f, 0.f};
    const image::Image ref = render(base);
    auto differing = [](const image::Image& a, const image::Image& b) {
        int n = 0;
        for (size_t i = 0; i < a.pixels.size(); ++i)
            n += std::abs(a.pixels[i] - b.pixels[i]) > 1e-4f;
        return n;
    };
    EXPECT_EQ(differing(at(0.f), ref), 0);
    EXPECT_EQ(differing(at(4.f), ref), 0);
    EXPECT_GT(differing(at(1.f), ref), 10);  // target 1 at full weight
    EXPECT_GT(differing(at(2.f), ref), 10);  // both
    EXPECT_GT(differing(at(1.f), at(3.f)), 10);
}
