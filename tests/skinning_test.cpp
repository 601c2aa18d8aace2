// Skinned meshes (glTF 2.0 §3.7.3): joint matrices world(joint) × inverse bind matrix, up to 4
// influences per JOINTS_n / WEIGHTS_n set, normals by the inverse transpose, the mesh node's own
// transform ignored; motion blur of deforming meshes through the Embree steps; the loader's
// errors; the Khronos SimpleSkin and RiggedFigure samples.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtx/quaternion.hpp>

#include "core/error.h"
#include "core/log.h"
#include "core/sampling.h"
#include "job/frame.h"
#include "scene/animation.h"
#include "scene/deform.h"
#include "scene/gltf_loader.h"
#include "support/desc_builder.h"
#include "support/gltf_fixtures.h"
#include "support/test_support.h"

using namespace mdlc;
using namespace mdlc::scene;
using namespace mdlc::test;
using nlohmann::json;

namespace {

std::string samplePath(const std::string& model) {
    return std::string(MDLC_SCENES_DIR) + "/../tests/data/gltf-samples/" + model + "/" + model +
           ".gltf";
}

glm::dmat4 trs(const vec3& t, const glm::quat& r) {
    return glm::translate(glm::dmat4(1.0), glm::dvec3(t)) * glm::mat4_cast(glm::dquat(r));
}

// The hand-computed case: joint 0 (a root) and joint 1 (its child), each rotated and
// translated; non-trivial inverse bind matrices; the mesh node translated (which skinning
// ignores). Vertex 0 is weighted 0.3 / 0.7, vertex 1 follows joint 0, vertex 2 joint 1.
const vec3 kT0(1.f, 0.f, 0.f), kT1(0.f, 2.f, 0.f);
const glm::quat kR0 = glm::angleAxis(0.5f, vec3(0, 0, 1));
const glm::quat kR1 = glm::angleAxis(-0.7f, glm::normalize(vec3(1, 1, 0)));
const glm::quat kR1b = glm::angleAxis(0.9f, glm::normalize(vec3(0, 1, 1)));  // animated, t = 1
const mat4 kIbm0 = glm::translate(mat4(1.f), vec3(-0.2f, 0.f, 0.f));
const mat4 kIbm1 = glm::inverse(glm::translate(mat4(1.f), vec3(0.f, 1.5f, 0.f)) *
                                glm::rotate(mat4(1.f), 0.3f, vec3(1, 0, 0)));
const std::vector<vec3> kPos = {vec3(0.5f, 1.f, 0.2f), vec3(1.f, 0.f, 0.f), vec3(0.f, 1.f, 0.f)};
const std::vector<vec3> kNrm = {glm::normalize(vec3(0.2f, 0.1f, 1.f)), vec3(0, 0, 1),
                                vec3(0, 0, 1)};
const std::vector<vec4> kTan = {vec4(1, 0, 0, 1), vec4(1, 0, 0, 1), vec4(1, 0, 0, -1)};

/// Nodes: 0 = joint 0, 1 = joint 1 (child of 0), 2 = the mesh node (translated; skin 0),
/// 3 = camera, 4 = light. Animation 0 turns joint 1 from kR1 to kR1b over [0, 1] (LINEAR).
GltfBuilder twoJointScene(FixturePrimitive prim) {
    GltfBuilder b;
    int mat = b.addMaterial({.baseColor = vec4(0.8f, 0.8f, 0.8f, 1.f), .roughness = 0.5f});
    prim.material = mat;
    int mesh = b.addMesh(prim);
    b.addNode({.name = "j0", .children = {1}, .translation = kT0, .rotation = kR0});
    b.addNode({.name = "j1", .translation = kT1, .rotation = kR1});
    b.addNode({.name = "skinned", .mesh = mesh, .translation = vec3(5.f, 5.f, 5.f), .skin = 0});
    b.addNode({.camera = b.addPerspectiveCamera(0.8f), .translation = vec3(0, 1, 6)});
    b.addNode({.light = b.addPointLight(Rgb(1.f), 20.f), .translation = vec3(0, 2, 4)});
    b.addSkin({.joints = {0, 1}, .inverseBindMatrices = {kIbm0, kIbm1}, .skeleton = 0});
    b.addAnimation({.samplers = {quatKeys({0.f, 1.f}, {kR1, kR1b})},
                    .channels = {{.sampler = 0, .node = 1, .path = "rotation"}}});
    return b;
}

FixturePrimitive twoJointTriangle() {
    FixturePrimitive p;
    p.positions = kPos;
    p.normals = kNrm;
    p.tangents = kTan;
    p.indices = {0, 1, 2};
    p.joints = {{glm::uvec4(0, 1, 0, 0), glm::uvec4(0, 0, 0, 0), glm::uvec4(1, 0, 0, 0)}};
    p.weights = {{vec4(0.3f, 0.7f, 0, 0), vec4(1, 0, 0, 0), vec4(1, 0, 0, 0)}};
    return p;
}

/// The expected skinned vertices, in double precision, with joint 1 rotated by r1.
struct Expected {
    std::vector<glm::dvec3> p, n, t;
};
Expected expectedSkin(const glm::quat& r1) {
    const glm::dmat4 w0 = trs(kT0, kR0), w1 = w0 * trs(kT1, r1);
    const glm::dmat4 j0 = w0 * glm::dmat4(kIbm0), j1 = w1 * glm::dmat4(kIbm1);
    const glm::dmat4 m[3] = {0.3 * j0 + 0.7 * j1, j0, j1};
    Expected e;
    for (int v = 0; v < 3; ++v) {
        const glm::dmat3 a(m[v]);
        e.p.push_back(glm::dvec3(m[v] * glm::dvec4(glm::dvec3(kPos[v]), 1.0)));
        e.n.push_back(glm::normalize(glm::transpose(glm::inverse(a)) * glm::dvec3(kNrm[v])));
        e.t.push_back(glm::normalize(a * glm::dvec3(vec3(kTan[v]))));
    }
    return e;
}

void expectNear(const vec3& a, const glm::dvec3& b, double eps, const std::string& what) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], eps) << what << " component " << c;
}

const render::MeshInstance& onlyMesh(const render::RenderScene& rs) {
    EXPECT_EQ(rs.meshCount(), 1u);
    return rs.mesh(0);
}

/// The skinned triangle of `d` at its rest pose has the hand-computed positions.
void expectRestPositions(const SceneDesc& d, double eps) {
    auto rs = render::RenderScene::build(d);
    const Expected e = expectedSkin(kR1);
    for (int v = 0; v < 3; ++v)
        expectNear(onlyMesh(*rs).positions[v], e.p[v], eps, "vertex " + std::to_string(v));
}

}  // namespace

TEST(Skinning, TwoJointsMatchHandComputedValues) {
    TempDir tmp;
    SceneDesc d = loadGltf(twoJointScene(twoJointTriangle()).writeGltf(tmp.file("s.gltf")));
    ASSERT_EQ(d.skins.size(), 1u);
    EXPECT_EQ(d.nodes[2].skin, 0);
    // The rest pose (time 0 = the file's own TRS) and the animated pose at t = 1.
    for (const auto& [t, r1] : {std::pair{0.f, kR1}, std::pair{1.f, kR1b}}) {
        job::FrameTime ft;
        ft.time = t;
        const job::FramePoses poses = job::poseFrame(d, ft);
        auto rs = render::RenderScene::build(d, nullptr, poses.frame);
        const render::MeshInstance& m = onlyMesh(*rs);
        const Expected e = expectedSkin(r1);
        for (int v = 0; v < 3; ++v) {
            const std::string what = "t " + std::to_string(t) + " vertex " + std::to_string(v);
            expectNear(m.positions[v], e.p[v], 1e-5, what + " position");
            expectNear(m.normals[v], e.n[v], 1e-5, what + " normal");
            expectNear(vec3(m.tangents[v]), e.t[v], 1e-5, what + " tangent");
            EXPECT_EQ(m.tangents[v].w, kTan[v].w);
        }
        EXPECT_FALSE(m.moving());
        EXPECT_EQ(rs->deformedMeshes(), 1);
    }
}

TEST(Skinning, SeveralJointSetsAndQuantisedWeights) {
    // Vertex 0's 0.3 / 0.7 split over JOINTS_0 / JOINTS_1 (two sets), weights as normalized
    // UNSIGNED_SHORT and UNSIGNED_BYTE joints: the same vertices as the single-set file.
    TempDir tmp;
    FixturePrimitive p = twoJointTriangle();
    p.joints = {{glm::uvec4(0, 0, 0, 0), glm::uvec4(0, 0, 0, 0), glm::uvec4(1, 0, 0, 0)},
                {glm::uvec4(1, 0, 0, 0), glm::uvec4(0, 0, 0, 0), glm::uvec4(0, 0, 0, 0)}};
    p.weights = {{vec4(0.3f, 0, 0, 0), vec4(1, 0, 0, 0), vec4(1, 0, 0, 0)},
                 {vec4(0.7f, 0, 0, 0), vec4(0), vec4(0)}};
    p.jointComponentType = gl::kUnsignedByte;
    p.weightComponentType = gl::kUnsignedShort;
    SceneDesc d = loadGltf(twoJointScene(p).writeGltf(tmp.file("s.gltf")));
    EXPECT_EQ(d.meshes[0].primitives[0].jointSets, 2);
    expectRestPositions(d, 1e-4);
}

TEST(Skinning, WeightsThatDoNotSumToOneAreNormalisedWithOneWarningPerMesh) {
    TempDir tmp;
    FixturePrimitive p = twoJointTriangle();
    p.weights = {{vec4(0.15f, 0.35f, 0, 0), vec4(2, 0, 0, 0), vec4(0.5f, 0, 0, 0)}};
    const std::string file = twoJointScene(p).writeGltf(tmp.file("s.gltf"));
    const int before = log::warningCount();
    SceneDesc d = loadGltf(file);
    EXPECT_EQ(log::warningCount() - before, 1);  // three vertices off, one warning
    const auto& w = d.meshes[0].primitives[0].weights;
    EXPECT_NEAR(w[0], 0.3f, 1e-6f);
    EXPECT_NEAR(w[1], 0.7f, 1e-6f);
    EXPECT_NEAR(w[4], 1.f, 1e-6f);
    expectRestPositions(d, 1e-5);
}

TEST(Skinning, SkeletonThatIsNotAnAncestorWarnsAndRenders) {
    TempDir tmp;
    GltfBuilder b = twoJointScene(twoJointTriangle());
    b.json()["skins"][0]["skeleton"] = 3;  // the camera node
    const std::string file = b.writeGltf(tmp.file("s.gltf"));
    const int before = log::warningCount();
    SceneDesc d = loadGltf(file);
    EXPECT_EQ(log::warningCount() - before, 1);
    auto rs = render::RenderScene::build(d);
    expectNear(onlyMesh(*rs).positions[0], expectedSkin(kR1).p[0], 1e-5, "vertex 0");
}

TEST(Skinning, StaticSkinIsDeformedOnceAndAnimatedSkinPerStep) {
    TempDir tmp;
    // Animated joint: moving, one pose per step plus the frame's.
    SceneDesc d = loadGltf(twoJointScene(twoJointTriangle()).writeGltf(tmp.file("s.gltf")));
    job::FrameTime ft;
    ft.time = 0.5f;
    ft.fps = 1.f;
    ft.shutter = 0.5f;
    ft.timeInstants = 5;
    const job::FramePoses moving = job::poseFrame(d, ft);
    auto rs = render::RenderScene::build(d, nullptr, moving.frame, &moving.instants);
    EXPECT_TRUE(onlyMesh(*rs).moving());
    EXPECT_EQ(rs->deformations(), 1 + 5);
    // The animation moves the camera instead: the skin does not change over the shutter.
    GltfBuilder b = twoJointScene(twoJointTriangle());
    b.json()["animations"][0]["channels"][0]["target"]["node"] = 3;
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("still.gltf")));
    const job::FramePoses poses = job::poseFrame(s, ft);
    auto still = render::RenderScene::build(s, nullptr, poses.frame, &poses.instants);
    EXPECT_FALSE(onlyMesh(*still).moving());
    EXPECT_EQ(still->deformations(), 1);
    EXPECT_EQ(still->instants(), 5);
}

// --- motion blur -------------------------------------------------------------------------------

namespace {

/// A floor, a skinned "arm" (a box bent by two joints; joint 1 swings a quarter turn over
/// [0, 1]) and an emissive skinned panel that joint 2 lifts, static point lights.
SceneDesc skinnedBlurScene() {
    SceneDesc d;
    int floorM = addMaterial(d, Rgb(0.6f), 0.f, 0.8f);
    int red = addMaterial(d, Rgb(0.8f, 0.2f, 0.1f), 0.f, 0.5f);
    int em = addMaterial(d, Rgb(0.f), 0.f, 1.f, Rgb(4.f, 4.f, 5.f), true);
    addQuad(d, 3.f, 3.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    // Joints: 1 at the origin, 2 its child 0.6 up (swinging), 3 a root lifting the panel.
    const int j0 = static_cast<int>(d.nodes.size());
    d.nodes.push_back({.name = "j0", .translation = vec3(0.f, 0.05f, 0.f)});
    d.nodes.push_back({.name = "j1", .translation = vec3(0.f, 0.6f, 0.f)});
    d.nodes[j0].children = {j0 + 1};
    d.nodes.push_back({.name = "j2", .translation = vec3(0.8f, 1.2f, 0.f)});
    d.rootNodes.push_back(j0);
    d.rootNodes.push_back(j0 + 2);
    SkinDesc skin;
    skin.joints = {j0, j0 + 1, j0 + 2};
    skin.inverseBindMatrices = {glm::translate(mat4(1.f), vec3(0.f, -0.05f, 0.f)),
                                glm::translate(mat4(1.f), vec3(0.f, -0.65f, 0.f)),
                                glm::translate(mat4(1.f), vec3(-0.8f, -1.2f, 0.f))};
    d.skins.push_back(skin);
    // The arm: a 0.3 × 1.2 × 0.3 box from y = 0.05, its upper half on joint 1, a blend between.
    MeshDesc arm;
    PrimitiveDesc box;
    box.material = red;
    for (int f = 0; f < 6; ++f) {
        const int axis = f / 2;
        const float s = f % 2 ? -1.f : 1.f;
        vec3 n(0.f);
        n[axis] = s;
        vec3 u(0.f), v(0.f);
        u[(axis + 1) % 3] = 1.f;
        v[(axis + 2) % 3] = 1.f;
        if (s < 0.f) std::swap(u, v);
        const uint32_t base = static_cast<uint32_t>(box.positions.size());
        for (int k = 0; k < 4; ++k) {
            const float a = (k == 1 || k == 2) ? 1.f : -1.f, b = k >= 2 ? 1.f : -1.f;
            vec3 p = 0.5f * (n + a * u + b * v);  // unit cube
            p = vec3(0.3f * p.x, 0.65f + 1.2f * p.y, 0.3f * p.z);
            box.positions.push_back(p);
            box.normals.push_back(n);
            const float up = std::clamp((p.y - 0.45f) / 0.4f, 0.f, 1.f);
            box.jointSets = 1;
            for (float x : {1.f - up, up, 0.f, 0.f}) box.weights.push_back(x);
            for (uint16_t j : {uint16_t(0), uint16_t(1), uint16_t(0), uint16_t(0)})
                box.joints.push_back(j);
        }
        for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) box.indices.push_back(base + i);
    }
    arm.primitives.push_back(box);
    d.meshes.push_back(arm);
    // The panel (emissive, facing down), all on joint 2.
    MeshDesc panelMesh;
    PrimitiveDesc panel;
    panel.material = em;
    panel.positions = {vec3(0.6f, 1.2f, -0.2f), vec3(1.f, 1.2f, -0.2f), vec3(1.f, 1.2f, 0.2f),
                       vec3(0.6f, 1.2f, 0.2f)};
    panel.normals.assign(4, vec3(0.f, -1.f, 0.f));
    panel.indices = {0, 2, 1, 0, 3, 2};
    panel.jointSets = 1;
    for (int v = 0; v < 4; ++v) {
        for (float x : {1.f, 0.f, 0.f, 0.f}) panel.weights.push_back(x);
        for (uint16_t j : {uint16_t(2), uint16_t(0), uint16_t(0), uint16_t(0)})
            panel.joints.push_back(j);
    }
    panelMesh.primitives.push_back(panel);
    d.meshes.push_back(panelMesh);
    for (int m : {1, 2}) {
        d.nodes.push_back({.name = "skinned", .translation = vec3(3.f, 0.f, 0.f)});  // ignored
        d.nodes.back().mesh = static_cast<int>(d.meshes.size()) - 3 + m;
        d.nodes.back().skin = 0;
        d.rootNodes.push_back(static_cast<int>(d.nodes.size()) - 1);
    }
    AnimationDesc anim;
    AnimationSampler swing, lift;
    swing.times = lift.times = {0.f, 1.f};
    const glm::quat q0(1.f, 0.f, 0.f, 0.f), q1 = glm::angleAxis(kPi / 2, vec3(0.f, 0.f, 1.f));
    swing.values = {vec4(q0.x, q0.y, q0.z, q0.w), vec4(q1.x, q1.y, q1.z, q1.w)};
    lift.values = {vec4(0.8f, 1.2f, 0.f, 0.f), vec4(0.3f, 1.6f, 0.3f, 0.f)};
    anim.samplers = {swing, lift};
    anim.channels = {{0, j0 + 1, AnimPath::Rotation}, {1, j0 + 2, AnimPath::Translation}};
    anim.end = 1.f;
    d.animations.push_back(anim);
    Rng rng(5);
    for (int i = 0; i < 40; ++i) {
        PunctualLightDesc l;
        l.intensity = 0.1f + 0.2f * rng.uniform();
        addLight(d, l,
                 vec3(4.f * rng.uniform() - 2.f, 1.8f + rng.uniform(), 3.f * rng.uniform() - 1.f));
    }
    addPerspectiveCamera(d, 0.8f, vec3(0.f, 1.5f, 3.5f), vec3(0.f, 0.6f, 0.f));
    return d;
}

SceneDesc posedAt(float t) {
    SceneDesc d = skinnedBlurScene();
    applyAnimations(d, t);
    return d;
}

double imageSum(const image::Image& im) {
    double s = 0;
    for (float v : im.pixels) s += v;
    return s;
}

}  // namespace

TEST(SkinningMotionBlur, BlurredImageIsTheAverageOfStaticRendersAtItsInstants) {
    // As MotionBlur.BlurredPixelIsTheAverageOverInstants: K gather points per pixel at K
    // instants; the static renders share the blurred render's (static, punctual) light points.
    const std::vector<float> times = {0.1f, 0.35f, 0.6f, 0.85f};
    light::LightPointOptions lo;
    lo.areaSamples = 0;
    auto blurred = prepare(skinnedBlurScene(), 24, 18, 16, lo, times);
    int moving = 0;
    for (size_t i = 0; i < blurred.scene->meshCount(); ++i)
        moving += blurred.scene->mesh(i).moving();
    EXPECT_EQ(moving, 2);  // the arm and the panel; not the floor
    const double blur = imageSum(renderWith(blurred, "brute"));
    double mean = 0, lo0 = 1e30, hi0 = 0;
    for (float t : times) {
        auto still = prepare(posedAt(t), 24, 18, 16, lo);
        ASSERT_EQ(still.lights.omni.size(), blurred.lights.omni.size());
        const double s = imageSum(renderWith(still, "brute"));
        mean += s / times.size();
        lo0 = std::min(lo0, s);
        hi0 = std::max(hi0, s);
    }
    std::printf("  image sums: blurred %.4f, static mean %.4f, range %.4f .. %.4f\n", blur, mean,
                lo0, hi0);
    EXPECT_GT(hi0 - lo0, 0.02 * mean);
    EXPECT_NEAR(blur, mean, 0.005 * mean);
}

TEST(SkinningMotionBlur, EachInstantSeesTheSkinnedSurfaceAtItsTime) {
    // Ray by ray: a camera ray at instant k of the blurred scene sees what the same ray sees in
    // the static scene posed at t_k.
    const std::vector<float> times = {0.05f, 0.5f, 0.95f};
    light::LightPointOptions lo;
    lo.areaSamples = 0;
    auto blurred = prepare(skinnedBlurScene(), 32, 24, 1, lo, times);
    Rng rng(3);
    int hitsDiffer = 0;
    for (int k = 0; k < 3; ++k) {
        auto still = prepare(posedAt(times[k]), 32, 24, 1, lo);
        for (int i = 0; i < 300; ++i) {
            const vec2 film(32.f * rng.uniform(), 24.f * rng.uniform());
            const render::Ray a =
                blurred.camera.generateRay(film, vec2(0.5f), blurred.scene->rayTime(k));
            const render::Ray b = still.camera.generateRay(film, vec2(0.5f), 0.f);
            const auto ha = blurred.scene->accel().intersect(a);
            const auto hb = still.scene->accel().intersect(b);
            ASSERT_EQ(ha.has_value(), hb.has_value()) << "instant " << k << " sample " << i;
            if (!ha) continue;
            EXPECT_EQ(ha->geomId, hb->geomId);
            const auto sa = blurred.scene->surfaceAt(a, *ha), sb = still.scene->surfaceAt(b, *hb);
            for (int c = 0; c < 3; ++c) {
                EXPECT_NEAR(sa.position[c], sb.position[c], 1e-4f);
                EXPECT_NEAR(sa.ns[c], sb.ns[c], 1e-3f);
            }
            if (k > 0) {
                const auto h0 = blurred.scene->accel().intersect(
                    blurred.camera.generateRay(film, vec2(0.5f), 0.f));
                hitsDiffer += !h0 || h0->geomId != ha->geomId;
            }
        }
    }
    EXPECT_GT(hitsDiffer, 5);
}

TEST(SkinningMotionBlur, EmissiveSkinnedMeshHasLightPointsPerInstantOnItsPose) {
    const std::vector<float> times = {0.1f, 0.5f, 0.9f};
    light::LightPointOptions lo;
    lo.areaSamples = 30;
    auto p = prepare(skinnedBlurScene(), 16, 12, 1, lo, times);
    int per[3] = {0, 0, 0};
    for (const auto& l : p.lights.oriented) {
        ASSERT_NE(l.instant, light::kAllInstants);
        ++per[l.instant];
        // Joint 2 lifts the panel: y = 1.2 + 0.4 t, centre x = 0.8 − 0.5 t, z = 0.3 t.
        const float t = times[l.instant];
        EXPECT_NEAR(l.position.y, 1.2f + 0.4f * t, 1e-4f);
        EXPECT_LE(std::abs(l.position.x - (0.8f - 0.5f * t)), 0.2f + 1e-4f);
        EXPECT_LE(std::abs(l.position.z - 0.3f * t), 0.2f + 1e-4f);
    }
    for (int k = 0; k < 3; ++k) EXPECT_GT(per[k], 0) << k;
}

TEST(SkinningMotionBlur, ExhaustiveCutsEqualBruteForce) {
    const std::vector<float> times = {0.f, 0.25f, 0.5f, 0.75f, 1.f};
    light::LightPointOptions lo;
    lo.areaSamples = 24;
    auto p = prepare(skinnedBlurScene(), 16, 12, 10, lo, times);
    image::Image ref = renderWith(p, "brute");
    for (const char* m : {"lightcuts", "mdlc"}) {
        image::CompareResult c = compareExhaustive(p, m, ref);
        EXPECT_EQ(c.within, c.pixels) << m << " max rel " << c.maxRelError;
    }
}

// --- bad input ---------------------------------------------------------------------------------

TEST(SkinningLoad, BadSkinsNameTheirJsonPath) {
    TempDir tmp;
    struct Case {
        std::string name;
        std::function<void(json&)> edit;
        std::string expect;
    };
    const std::vector<Case> cases = {
        {"joint_value_range", [](json& d) { d["skins"][0]["joints"] = {0}; },
         "meshes[0].primitives[0].attributes.JOINTS_0: vertex 0 has joint 1 >= the 1 joint of "
         "skins[0] (nodes[2].skin)"},
        {"joint_node_range", [](json& d) { d["skins"][0]["joints"][1] = 17; },
         "skins[0].joints[1]: node 17 out of range (5 nodes)"},
        {"ibm_count",
         [](json& d) {
             const int a = d["skins"][0]["inverseBindMatrices"];
             d["accessors"][a]["count"] = 1;
         },
         "skins[0].inverseBindMatrices: accessor"},
        {"ibm_type",
         [](json& d) {
             const int a = d["skins"][0]["inverseBindMatrices"];
             d["accessors"][a]["type"] = "VEC4";
         },
         "skins[0].inverseBindMatrices: accessor"},
        {"node_skin_range", [](json& d) { d["nodes"][2]["skin"] = 4; },
         "nodes[2].skin: skin 4 out of range (1 skin)"},
        {"skeleton_range", [](json& d) { d["skins"][0]["skeleton"] = 40; },
         "skins[0].skeleton: node 40 out of range"},
        {"joints_type",
         [](json& d) {
             const int a = d["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"];
             d["accessors"][a]["componentType"] = gl::kFloat;
         },
         "meshes[0].primitives[0].attributes.JOINTS_0: accessor"},
        {"weights_without_joints",
         [](json& d) {
             auto& at = d["meshes"][0]["primitives"][0]["attributes"];
             at["WEIGHTS_1"] = at["WEIGHTS_0"];
         },
         "meshes[0].primitives[0].attributes.WEIGHTS_1: WEIGHTS_1 without JOINTS_1"},
    };
    for (const Case& c : cases) {
        const std::string file =
            twoJointScene(twoJointTriangle())
                .writeGltf(tmp.file(c.name + ".gltf"), GltfBuilder::Buffers::ExternalBin, c.edit);
        EXPECT_CONTAINS(loadGltfError(file), c.expect);
    }
    // The counts in the messages.
    const std::string count =
        twoJointScene(twoJointTriangle())
            .writeGltf(tmp.file("count.gltf"), GltfBuilder::Buffers::ExternalBin, cases[2].edit);
    EXPECT_CONTAINS(loadGltfError(count), "has 1 element, expected at least 2 (one per joint)");
    const std::string type =
        twoJointScene(twoJointTriangle())
            .writeGltf(tmp.file("type.gltf"), GltfBuilder::Buffers::ExternalBin, cases[3].edit);
    EXPECT_CONTAINS(loadGltfError(type), "expected FLOAT MAT4");
}

// --- Khronos samples ---------------------------------------------------------------------------

namespace {

/// The sample with a camera looking at `target` from `eye` and a point light at the eye.
SceneDesc withCameraAndLight(SceneDesc d, vec3 eye, vec3 target) {
    PunctualLightDesc l;
    l.intensity = 8.f;
    addLight(d, l, eye + vec3(0.3f, 0.5f, 0.f));
    addPerspectiveCamera(d, 0.8f, eye, target);
    return d;
}

image::Image renderAt(const SceneDesc& base, float t) {
    SceneDesc d = base;
    applyAnimations(d, t);
    return renderWith(prepare(std::move(d), 48, 48, 1, 0), "brute");
}

/// Pixels that differ by more than eps.
int differing(const image::Image& a, const image::Image& b, float eps = 1e-4f) {
    int n = 0;
    const size_t nc = static_cast<size_t>(a.numChannels());
    for (size_t i = 0; i + nc <= a.pixels.size(); i += nc) {
        bool d = false;
        for (size_t c = 0; c < 3; ++c) d = d || std::abs(a.pixels[i + c] - b.pixels[i + c]) > eps;
        n += d;
    }
    return n;
}

}  // namespace

TEST(SkinningSamples, SimpleSkinBendsAndIsInItsBindPoseWhenTheJointRests) {
    SceneDesc s = loadGltf(samplePath("SimpleSkin"));
    ASSERT_EQ(s.skins.size(), 1u);
    SceneDesc d = withCameraAndLight(s, vec3(0.5f, 1.f, 4.f), vec3(0.5f, 1.f, 0.f));
    // The bind pose: the same mesh without its skin (the mesh node has no transform).
    SceneDesc bind = d;
    bind.nodes[0].skin = -1;
    bind.animations.clear();
    const image::Image ref = renderWith(prepare(bind, 48, 48, 1, 0), "brute");
    // The joint's rotation is the identity at t = 0, 2.5 and 3 s; a quarter turn at 1 and 1.5 s.
    for (float t : {0.f, 2.5f, 3.f}) EXPECT_EQ(differing(renderAt(d, t), ref), 0) << t;
    for (float t : {1.f, 4.f}) EXPECT_GT(differing(renderAt(d, t), ref), 40) << t;
    EXPECT_GT(differing(renderAt(d, 1.f), renderAt(d, 4.f)), 40);  // bent the other way
}

TEST(SkinningSamples, RiggedFigureMovesOnlyWhereTheFigureIs) {
    SceneDesc s = loadGltf(samplePath("RiggedFigure"));
    ASSERT_EQ(s.skins.size(), 1u);
    EXPECT_EQ(s.skins[0].joints.size(), 19u);
    // The figure stands on the origin (its root turns Z-up into glTF's Y-up).
    SceneDesc d = withCameraAndLight(s, vec3(0.f, 0.8f, 3.5f), vec3(0.f, 0.6f, 0.f));
    // A floor: the figure's shadows fall behind it (the light is by the camera), so the floor
    // in front of the figure, at the bottom of the image, is the same at every time.
    addQuad(d, 4.f, 4.f, addMaterial(d, Rgb(0.6f), 0.f, 0.8f), vec3(0.f),
            glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    const std::vector<float> times = {0.f, 0.4f, 0.8f, 1.2f};
    std::vector<image::Image> im;
    for (float t : times) im.push_back(renderAt(d, t));
    // Pixels the figure covers at some time (non-black) and the rest, which stay black (no
    // background, no floor): identical at every time.
    const size_t nc = static_cast<size_t>(im[0].numChannels());
    const size_t n = im[0].pixels.size() / nc;
    int covered = 0, never = 0;
    for (size_t p = 0; p < n; ++p) {
        bool any = false;
        for (const auto& x : im)
            for (size_t c = 0; c < 3; ++c) any = any || x.pixels[nc * p + c] != 0.f;
        covered += any;
        never += !any;
    }
    EXPECT_GT(covered, 1000);  // the floor and the figure
    EXPECT_GT(never, 100);     // the sky above the floor's horizon
    // The bottom rows (floor in front of the figure) match at every time, and are lit.
    const int w = im[0].width(), h = im[0].height();
    for (int y = h - 6; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            EXPECT_GT(im[0].at(x, y, 1), 0.f);
            for (const auto& i : im) ASSERT_EQ(i.at(x, y, 1), im[0].at(x, y, 1)) << x << "," << y;
        }
    // The walk moves the figure between these times.
    for (size_t k = 1; k < im.size(); ++k) EXPECT_GT(differing(im[0], im[k]), 20) << times[k];
}
