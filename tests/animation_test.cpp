// glTF animations: sampling (STEP / LINEAR / CUBICSPLINE against hand-computed values, clamping,
// shortest-path slerp, quaternion normalisation), posing a SceneDesc, selecting an animation by
// name or index, the loader's validation of animations (each bad case with its JSON path), and
// the Khronos AnimatedCube / AnimatedTriangle samples (tests/data/gltf-samples).

#include "scene/animation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "core/log.h"
#include "scene/gltf_loader.h"
#include "support/gltf_fixtures.h"
#include "support/test_support.h"

using namespace mdlc;
using namespace mdlc::scene;
using namespace mdlc::test;
using nlohmann::json;

namespace {

// sin / cos of 22.5°, 45°, 67.5° (written out: the expected values are computed by hand).
constexpr float kS225 = 0.38268343f, kC225 = 0.92387953f;
constexpr float kS45 = 0.70710678f;

void expectVec(const vec4& a, const vec4& b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps) << "x";
    EXPECT_NEAR(a.y, b.y, eps) << "y";
    EXPECT_NEAR(a.z, b.z, eps) << "z";
    EXPECT_NEAR(a.w, b.w, eps) << "w";
}
void expectVec3(const vec3& a, const vec3& b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps) << "x";
    EXPECT_NEAR(a.y, b.y, eps) << "y";
    EXPECT_NEAR(a.z, b.z, eps) << "z";
}
/// Same rotation: q and -q are equal rotations.
void expectSameRotation(const vec4& q, const vec4& expected, float eps = 1e-5f) {
    EXPECT_NEAR(std::abs(glm::dot(q, expected)), 1.f, eps)
        << "q = (" << q.x << ", " << q.y << ", " << q.z << ", " << q.w << ")";
}
void expectUnit(const vec4& q) {
    EXPECT_NEAR(glm::length(q), 1.f, 1e-6f);
}

AnimationSampler sampler(Interpolation interp, std::vector<float> times, std::vector<vec4> values) {
    return AnimationSampler{std::move(times), std::move(values), interp};
}

vec4 p3(float x, float y, float z) {
    return vec4(x, y, z, 0.f);
}

/// quadScene() (nodes 0 quad, 1 camera, 2 light; accessors 0..3) plus one animation; its first
/// sampler's input is accessor 4 and output accessor 5.
GltfBuilder animated(const FixtureAnimation& a) {
    GltfBuilder b = quadScene();
    b.addAnimation(a);
    return b;
}

FixtureAnimation translation2Keys() {
    return {.name = "move",
            .samplers = {vec3Keys({0.f, 1.f}, {vec3(0.f), vec3(4.f, 8.f, -2.f)})},
            .channels = {{.sampler = 0, .node = 0, .path = "translation"}}};
}

/// The loader's error for `path` (support/gltf_fixtures.h).
std::string loadError(const std::string& path) {
    return loadGltfError(path);
}

}  // namespace

// ---- sampling ------------------------------------------------------------------------------

TEST(AnimationSampling, LinearTranslationIsLerp) {
    auto s = sampler(Interpolation::Linear, {0.f, 1.f}, {p3(0, 0, 0), p3(4, 8, -2)});
    expectVec(sampleAnimation(s, AnimPath::Translation, 0.25f), p3(1, 2, -0.5f));
    expectVec(sampleAnimation(s, AnimPath::Translation, 0.5f), p3(2, 4, -1));
    expectVec(sampleAnimation(s, AnimPath::Translation, 0.f), p3(0, 0, 0));
    expectVec(sampleAnimation(s, AnimPath::Translation, 1.f), p3(4, 8, -2));
    // Non-uniform key spacing: t = 3 lies 1/4 of the way from key 1 (t = 2) to key 2 (t = 6).
    auto u =
        sampler(Interpolation::Linear, {0.f, 2.f, 6.f}, {p3(0, 0, 0), p3(1, 1, 1), p3(5, 1, -3)});
    expectVec(sampleAnimation(u, AnimPath::Scale, 3.f), p3(2, 1, 0));
}

TEST(AnimationSampling, LinearRotationSlerpsHalfwayTo45Degrees) {
    // Identity -> 90° about Z over [0, 2]; at t = 1 the result is 45° about Z.
    auto s = sampler(Interpolation::Linear, {0.f, 2.f}, {vec4(0, 0, 0, 1), vec4(0, 0, kS45, kS45)});
    vec4 q = sampleAnimation(s, AnimPath::Rotation, 1.f);
    expectVec(q, vec4(0, 0, kS225, kC225));
    expectUnit(q);
    // A quarter of the way: 22.5° about Z -> (0, 0, sin 11.25°, cos 11.25°).
    expectVec(sampleAnimation(s, AnimPath::Rotation, 0.5f), vec4(0, 0, 0.19509032f, 0.98078528f));
    // Slerp, not nlerp: normalised lerp would give z = 0.1874 at a quarter.
    const vec4 lerped = glm::normalize(0.75f * vec4(0, 0, 0, 1) + 0.25f * vec4(0, 0, kS45, kS45));
    EXPECT_GT(std::abs(lerped.z - 0.19509032f), 1e-3f);
}

TEST(AnimationSampling, SlerpTakesTheShortestPath) {
    // The second key is -(90° about Z): the same rotation, but dot(q0, q1) < 0, so it is
    // negated and the shorter arc passes through 45° about Z (the longer one, through 135°
    // about -Z, would give (0, 0, -0.92388, -0.38268)).
    auto s =
        sampler(Interpolation::Linear, {0.f, 1.f}, {vec4(0, 0, 0, 1), vec4(0, 0, -kS45, -kS45)});
    vec4 q = sampleAnimation(s, AnimPath::Rotation, 0.5f);
    expectVec(q, vec4(0, 0, kS225, kC225));
    // 180° about Z -> (0, 0, -s, s) = -90° = 270° about Z (dot < 0): the short way passes
    // 225° about Z = (0, 0, sin 112.5°, cos 112.5°), not 45°.
    auto t =
        sampler(Interpolation::Linear, {0.f, 1.f}, {vec4(0, 0, 1, 0), vec4(0, 0, -kS45, kS45)});
    expectVec(sampleAnimation(t, AnimPath::Rotation, 0.5f), vec4(0, 0, kC225, -kS225));
}

TEST(AnimationSampling, RotationsAreNormalised) {
    // Non-unit keys (2 × identity, 3 × 90° about Z): results are unit and the same as for
    // the unit keys.
    auto s = sampler(Interpolation::Linear, {0.f, 1.f},
                     {vec4(0, 0, 0, 2), vec4(0, 0, 3 * kS45, 3 * kS45)});
    vec4 q = sampleAnimation(s, AnimPath::Rotation, 0.5f);
    expectUnit(q);
    expectVec(q, vec4(0, 0, kS225, kC225));
    expectVec(sampleAnimation(s, AnimPath::Rotation, 0.f), vec4(0, 0, 0, 1));
    expectVec(sampleAnimation(s, AnimPath::Rotation, 7.f), vec4(0, 0, kS45, kS45));
    auto st = sampler(Interpolation::Step, {0.f, 1.f}, {vec4(0, 0, 0, 2), vec4(0, 0, 0, 1)});
    expectVec(sampleAnimation(st, AnimPath::Rotation, 0.5f), vec4(0, 0, 0, 1));
}

TEST(AnimationSampling, StepHoldsThePreviousKey) {
    auto s = sampler(Interpolation::Step, {0.f, 1.f, 2.f}, {p3(1, 0, 0), p3(2, 0, 0), p3(3, 0, 0)});
    expectVec(sampleAnimation(s, AnimPath::Translation, 0.f), p3(1, 0, 0));
    expectVec(sampleAnimation(s, AnimPath::Translation, 0.99f), p3(1, 0, 0));
    expectVec(sampleAnimation(s, AnimPath::Translation, 1.f), p3(2, 0, 0));
    expectVec(sampleAnimation(s, AnimPath::Translation, 1.5f), p3(2, 0, 0));
    expectVec(sampleAnimation(s, AnimPath::Translation, 2.f), p3(3, 0, 0));
    expectVec(sampleAnimation(s, AnimPath::Translation, 9.f), p3(3, 0, 0));
}

TEST(AnimationSampling, ClampsOutsideTheKeyRange) {
    auto s = sampler(Interpolation::Linear, {1.f, 3.f}, {p3(1, 1, 1), p3(3, 3, 3)});
    expectVec(sampleAnimation(s, AnimPath::Scale, 0.f), p3(1, 1, 1));
    expectVec(sampleAnimation(s, AnimPath::Scale, -5.f), p3(1, 1, 1));
    expectVec(sampleAnimation(s, AnimPath::Scale, 10.f), p3(3, 3, 3));
    expectVec(sampleAnimation(s, AnimPath::Scale, std::nanf("")), p3(1, 1, 1));
    // CUBICSPLINE clamps to the key *values*, not to the tangents around them.
    auto c =
        sampler(Interpolation::CubicSpline, {1.f, 3.f},
                {p3(9, 9, 9), p3(1, 1, 1), p3(8, 8, 8), p3(7, 7, 7), p3(3, 3, 3), p3(6, 6, 6)});
    expectVec(sampleAnimation(c, AnimPath::Translation, 0.f), p3(1, 1, 1));
    expectVec(sampleAnimation(c, AnimPath::Translation, 5.f), p3(3, 3, 3));
    // A single key is a constant.
    auto one = sampler(Interpolation::Linear, {0.5f}, {p3(2, 3, 4)});
    expectVec(sampleAnimation(one, AnimPath::Translation, 0.f), p3(2, 3, 4));
    expectVec(sampleAnimation(one, AnimPath::Translation, 1.f), p3(2, 3, 4));
}

TEST(AnimationSampling, CubicSplineFollowsTheHermiteBasis) {
    // Keys at t = 0 and t = 2 (t_d = 2): v0 = 0, out-tangent b0 = (1,0,0), in-tangent
    // a1 = (0,3,0), v1 = (2,2,2). The in-tangent of key 0 and the out-tangent of key 1 are
    // never used (garbage here).
    auto s = sampler(
        Interpolation::CubicSpline, {0.f, 2.f},
        {p3(99, 99, 99), p3(0, 0, 0), p3(1, 0, 0), p3(0, 3, 0), p3(2, 2, 2), p3(-99, -99, -99)});
    // t = 1, u = 1/2: h00 = 1/2, h10 = 1/8, h01 = 1/2, h11 = -1/8.
    // p = 1/2·0 + 2·1/8·(1,0,0) + 1/2·(2,2,2) − 2·1/8·(0,3,0) = (1.25, 0.25, 1).
    expectVec(sampleAnimation(s, AnimPath::Translation, 1.f), p3(1.25f, 0.25f, 1.f));
    // t = 0.5, u = 1/4: h00 = 27/32, h10 = 9/64, h01 = 5/32, h11 = -3/64.
    // p = 2·9/64·(1,0,0) + 5/32·(2,2,2) − 2·3/64·(0,3,0) = (0.59375, 0.03125, 0.3125).
    expectVec(sampleAnimation(s, AnimPath::Translation, 0.5f), p3(0.59375f, 0.03125f, 0.3125f));
    // At the keys: the values.
    expectVec(sampleAnimation(s, AnimPath::Translation, 0.f), p3(0, 0, 0));
    expectVec(sampleAnimation(s, AnimPath::Translation, 2.f), p3(2, 2, 2));
    // Tangents scale with the key interval: same keys over [0, 1] (t_d = 1) at u = 1/2:
    // p = 1/8·(1,0,0) + (1,1,1) − 1/8·(0,3,0) = (1.125, 0.625, 1).
    auto s1 = s;
    s1.times = {0.f, 1.f};
    expectVec(sampleAnimation(s1, AnimPath::Translation, 0.5f), p3(1.125f, 0.625f, 1.f));
}

TEST(AnimationSampling, CubicSplineRotationIsNormalised) {
    // Identity -> 90° about Z, zero tangents, u = 1/2: h00 = h01 = 1/2, so
    // p = (0, 0, s/2, (1 + s)/2) with s = sin 45° = (0, 0, 0.353553, 0.853553), |p| = 0.923880,
    // normalised = (0, 0, 0.382683, 0.923880) -- 45° about Z.
    auto s = sampler(
        Interpolation::CubicSpline, {0.f, 1.f},
        {vec4(0.f), vec4(0, 0, 0, 1), vec4(0.f), vec4(0.f), vec4(0, 0, kS45, kS45), vec4(0.f)});
    vec4 q = sampleAnimation(s, AnimPath::Rotation, 0.5f);
    expectUnit(q);
    expectVec(q, vec4(0, 0, kS225, kC225));
}

TEST(AnimationSampling, EmptySamplerIsIdentity) {
    AnimationSampler s;
    expectVec(sampleAnimation(s, AnimPath::Translation, 1.f), vec4(0.f));
    expectVec(sampleAnimation(s, AnimPath::Scale, 1.f), p3(1, 1, 1));
    expectVec(sampleAnimation(s, AnimPath::Rotation, 1.f), vec4(0, 0, 0, 1));
}

// ---- posing a scene ------------------------------------------------------------------------

namespace {
/// Node 0 (root, translated by animation 0) with child node 1 at (0, 1, 0) (rotated by
/// animation 1); node 2 has a matrix and is not animated.
SceneDesc twoAnimationScene() {
    SceneDesc s;
    s.sourceFile = "test.gltf";
    s.nodes.resize(3);
    s.nodes[0].children = {1};
    s.nodes[1].translation = vec3(0, 1, 0);
    s.nodes[2].matrix = glm::translate(mat4(1.f), vec3(5, 0, 0));
    s.rootNodes = {0, 2};
    AnimationDesc move{
        .name = "move",
        .samplers = {sampler(Interpolation::Linear, {0.f, 1.f}, {p3(0, 0, 0), p3(2, 0, 0)})},
        .channels = {{0, 0, AnimPath::Translation}},
        .start = 0.f,
        .end = 1.f};
    AnimationDesc spin{.name = "spin",
                       .samplers = {sampler(Interpolation::Step, {0.f, 0.5f},
                                            {vec4(0, 0, 0, 1), vec4(0, 0, kS45, kS45)})},
                       .channels = {{0, 1, AnimPath::Rotation}},
                       .start = 0.f,
                       .end = 0.5f};
    s.animations = {move, spin};
    return s;
}
}  // namespace

TEST(AnimationPose, ApplyWritesTrsOfTheSelectedAnimations) {
    const SceneDesc rest = twoAnimationScene();
    SceneDesc a = rest;
    applyAnimations(a, 0.5f, 0);
    expectVec3(a.nodes[0].translation, vec3(1, 0, 0));
    EXPECT_EQ(a.nodes[1].rotation, rest.nodes[1].rotation);  // animation 1 not applied
    expectVec3(a.nodes[1].translation, vec3(0, 1, 0));       // not animated: kept
    SceneDesc b = rest;
    applyAnimations(b, 0.5f, -1);
    expectVec3(b.nodes[0].translation, vec3(1, 0, 0));
    EXPECT_NEAR(b.nodes[1].rotation.z, kS45, 1e-6f);
    EXPECT_NEAR(b.nodes[1].rotation.w, kS45, 1e-6f);
    // Clamped after the end.
    SceneDesc c = rest;
    applyAnimations(c, 10.f);
    expectVec3(c.nodes[0].translation, vec3(2, 0, 0));
}

TEST(AnimationPose, FlattenNodesAtGivesPosedWorldMatrices) {
    const SceneDesc s = twoAnimationScene();
    auto inst = flattenNodesAt(s, 0.5f);
    ASSERT_EQ(inst.size(), 3u);
    // world(1) = T(1,0,0) · T(0,1,0) · R(90° about Z): (1,0,0) -> (0,1,0) -> (0,2,0) -> (1,2,0).
    ASSERT_EQ(inst[1].node, 1);
    vec4 p = inst[1].world * vec4(1, 0, 0, 1);
    expectVec3(vec3(p), vec3(1, 2, 0));
    ASSERT_EQ(inst[2].node, 2);
    expectVec3(vec3(inst[2].world[3]), vec3(5, 0, 0));
    // Only animation 0: child not rotated, (1,0,0) -> (1,1,0) -> (2,1,0).
    auto only0 = flattenNodesAt(s, 0.5f, 0);
    expectVec3(vec3(only0[1].world * vec4(1, 0, 0, 1)), vec3(2, 1, 0));
    // The input is untouched (rest pose).
    expectVec3(s.nodes[0].translation, vec3(0.f));
}

TEST(AnimationPose, InvalidUseThrowsAndLeavesTheSceneUnchanged) {
    SceneDesc s = twoAnimationScene();
    EXPECT_THROW(applyAnimations(s, 0.f, 2), Error);
    EXPECT_THROW(applyAnimations(s, 0.f, -2), Error);
    EXPECT_THROW(flattenNodesAt(s, 0.f, 5), Error);
    // A channel on a matrix node (the loader rejects those; hand-built scenes may have them).
    s.animations[1].channels.push_back({0, 2, AnimPath::Rotation});
    try {
        applyAnimations(s, 0.5f);
        ADD_FAILURE() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_CONTAINS(e.what(), "animations[1].channels[1]");
        EXPECT_CONTAINS(e.what(), "matrix");
    }
    expectVec3(s.nodes[0].translation, vec3(0.f));  // animation 0 was not applied either
    s.animations[1].channels.back() = {3, 1, AnimPath::Rotation};
    EXPECT_THROW(applyAnimations(s, 0.5f, 1), Error);
    s.animations[1].channels.back() = {0, 7, AnimPath::Rotation};
    EXPECT_THROW(applyAnimations(s, 0.5f, 1), Error);
    s.animations[1].channels.pop_back();
    s.animations[1].samplers[0].values.pop_back();  // 2 keys, 1 value
    EXPECT_THROW(applyAnimations(s, 0.5f, 1), Error);
}

TEST(AnimationPose, TimeRange) {
    SceneDesc s = twoAnimationScene();
    s.animations[1].start = -1.f;
    EXPECT_EQ(animationTimeRange(s, 0), std::make_pair(0.f, 1.f));
    EXPECT_EQ(animationTimeRange(s, 1), std::make_pair(-1.f, 0.5f));
    EXPECT_EQ(animationTimeRange(s), std::make_pair(-1.f, 1.f));
    EXPECT_EQ(animationTimeRange(SceneDesc{}), std::make_pair(0.f, 0.f));
    EXPECT_THROW(animationTimeRange(s, 2), Error);
}

// ---- selection -----------------------------------------------------------------------------

TEST(AnimationSelect, ByNameOrIndex) {
    SceneDesc s = twoAnimationScene();
    s.animations.push_back({});  // unnamed
    s.animations.push_back({.name = "run"});
    EXPECT_EQ(animationNames(s), (std::vector<std::string>{"move", "spin", "", "run"}));
    EXPECT_EQ(findAnimation(s, "spin"), 1);
    EXPECT_EQ(findAnimation(s, "run"), 3);
    EXPECT_EQ(findAnimation(s, "0"), 0);
    EXPECT_EQ(findAnimation(s, "2"), 2);
    for (const char* bad : {"jump", "", "4", "99999999999999999999", "-1", "Move"}) {
        SCOPED_TRACE(bad);
        try {
            findAnimation(s, bad);
            ADD_FAILURE() << "expected an Error";
        } catch (const Error& e) {
            EXPECT_CONTAINS(e.what(), "test.gltf");
            EXPECT_CONTAINS(e.what(), "available: 0: 'move', 1: 'spin', 2: (unnamed), 3: 'run'");
        }
    }
    try {
        findAnimation(SceneDesc{.sourceFile = "still.gltf"}, "0");
        ADD_FAILURE() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_CONTAINS(e.what(), "still.gltf has no animations");
    }
}

// ---- loading -------------------------------------------------------------------------------

TEST(AnimationLoad, TranslationLinear) {
    TempDir tmp;
    SceneDesc s = loadGltf(animated(translation2Keys()).writeGltf(tmp.file("a.gltf")));
    ASSERT_EQ(s.animations.size(), 1u);
    const AnimationDesc& a = s.animations[0];
    EXPECT_EQ(a.name, "move");
    EXPECT_EQ(a.start, 0.f);
    EXPECT_EQ(a.end, 1.f);
    ASSERT_EQ(a.samplers.size(), 1u);
    EXPECT_EQ(a.samplers[0].interp, Interpolation::Linear);  // the default
    EXPECT_EQ(a.samplers[0].times, (std::vector<float>{0.f, 1.f}));
    ASSERT_EQ(a.channels.size(), 1u);
    EXPECT_EQ(a.channels[0].node, 0);
    EXPECT_EQ(a.channels[0].sampler, 0);
    EXPECT_EQ(a.channels[0].path, AnimPath::Translation);
    EXPECT_EQ(findAnimation(s, "move"), 0);
    SceneDesc posed = s;
    applyAnimations(posed, 0.25f);
    expectVec3(posed.nodes[0].translation, vec3(1, 2, -0.5f));
    // Same from GLB and data URIs.
    SceneDesc g = loadGltf(animated(translation2Keys()).writeGlb(tmp.file("a.glb")));
    SceneDesc d = loadGltf(
        animated(translation2Keys()).writeGltf(tmp.file("d.gltf"), GltfBuilder::Buffers::DataUri));
    for (const SceneDesc* o : {&g, &d}) {
        ASSERT_EQ(o->animations.size(), 1u);
        EXPECT_EQ(o->animations[0].samplers[0].values, a.samplers[0].values);
    }
}

TEST(AnimationLoad, AllPathsAndInterpolations) {
    TempDir tmp;
    FixtureAnimation anim{
        .name = "all",
        .samplers = {vec3Keys({0.f, 1.f, 2.f}, {vec3(1), vec3(2), vec3(3)}, "STEP"),
                     quatKeys({0.5f, 1.5f}, {glm::quat(1, 0, 0, 0), glm::quat(kS45, 0, 0, kS45)},
                              "LINEAR"),
                     vec3Keys({0.f, 2.f},
                              {vec3(99), vec3(0), vec3(1, 0, 0), vec3(0, 3, 0), vec3(2), vec3(-99)},
                              "CUBICSPLINE")},
        .channels = {{.sampler = 0, .node = 0, .path = "scale"},
                     {.sampler = 1, .node = 0, .path = "rotation"},
                     {.sampler = 2, .node = 2, .path = "translation"}}};
    SceneDesc s = loadGltf(animated(anim).writeGltf(tmp.file("a.gltf")));
    ASSERT_EQ(s.animations.size(), 1u);
    const AnimationDesc& a = s.animations[0];
    EXPECT_EQ(a.samplers[0].interp, Interpolation::Step);
    EXPECT_EQ(a.samplers[1].interp, Interpolation::Linear);
    EXPECT_EQ(a.samplers[2].interp, Interpolation::CubicSpline);
    EXPECT_EQ(a.samplers[2].values.size(), 6u);
    EXPECT_EQ(a.start, 0.f);
    EXPECT_EQ(a.end, 2.f);
    SceneDesc p = s;
    applyAnimations(p, 1.f);
    expectVec3(p.nodes[0].scale, vec3(2));
    EXPECT_NEAR(p.nodes[0].rotation.z, kS225, 1e-5f);
    EXPECT_NEAR(p.nodes[0].rotation.w, kC225, 1e-5f);
    expectVec3(p.nodes[2].translation, vec3(1.25f, 0.25f, 1.f));
    expectVec3(p.nodes[1].translation, vec3(0, 0, 3));  // camera node: not animated
}

TEST(AnimationLoad, NonUnitRotationKeysAreNormalisedWithAWarning) {
    TempDir tmp;
    FixtureAnimation anim{.samplers = {quatKeys({0.f, 1.f}, {glm::quat(2, 0, 0, 0),
                                                             glm::quat(3 * kS45, 0, 0, 3 * kS45)})},
                          .channels = {{.sampler = 0, .node = 0, .path = "rotation"}}};
    const int before = log::warningCount();
    SceneDesc s = loadGltf(animated(anim).writeGltf(tmp.file("a.gltf")));
    EXPECT_EQ(log::warningCount() - before, 1);
    const auto& v = s.animations[0].samplers[0].values;
    expectVec(v[0], vec4(0, 0, 0, 1));
    expectVec(v[1], vec4(0, 0, kS45, kS45));
    vec4 q = sampleAnimation(s.animations[0].samplers[0], AnimPath::Rotation, 0.5f);
    expectUnit(q);
    expectVec(q, vec4(0, 0, kS225, kC225));
    // Nearly unit keys (written with 3 decimals, as in AnimatedTriangle) do not warn.
    anim.samplers[0] =
        quatKeys({0.f, 1.f}, {glm::quat(1, 0, 0, 0), glm::quat(0.707f, 0, 0, 0.707f)});
    const int before2 = log::warningCount();
    loadGltf(animated(anim).writeGltf(tmp.file("b.gltf")));
    EXPECT_EQ(log::warningCount() - before2, 0);
}

TEST(AnimationLoad, CubicSplineRotationTangentsAreNotNormalised) {
    TempDir tmp;
    FixtureAnimation anim{
        .samplers = {{.times = {0.f, 1.f},
                      .values = {vec4(0, 0, 0, 5), vec4(0, 0, 0, 2), vec4(0, 0, 0.5f, 0),
                                 vec4(0.25f, 0, 0, 0), vec4(0, 0, 0, 1), vec4(0.f)},
                      .interpolation = "CUBICSPLINE",
                      .outputType = "VEC4"}},
        .channels = {{.sampler = 0, .node = 0, .path = "rotation"}}};
    SceneDesc s = loadGltf(animated(anim).writeGltf(tmp.file("a.gltf")));
    const auto& v = s.animations[0].samplers[0].values;
    ASSERT_EQ(v.size(), 6u);
    expectVec(v[0], vec4(0, 0, 0, 5));  // tangents as given
    expectVec(v[1], vec4(0, 0, 0, 1));  // value normalised
    expectVec(v[2], vec4(0, 0, 0.5f, 0));
    expectVec(v[3], vec4(0.25f, 0, 0, 0));
}

TEST(AnimationLoad, NormalizedIntegerRotations) {
    TempDir tmp;
    for (int type : {gl::kShort, gl::kByte, gl::kUnsignedShort, gl::kUnsignedByte}) {
        SCOPED_TRACE(type);
        FixtureAnimSampler k =
            quatKeys({0.f, 1.f}, {glm::quat(1, 0, 0, 0), glm::quat(kS45, 0, 0, kS45)});
        k.outputComponentType = type;
        FixtureAnimation anim{.samplers = {k},
                              .channels = {{.sampler = 0, .node = 0, .path = "rotation"}}};
        SceneDesc s = loadGltf(animated(anim).writeGltf(tmp.file("a.gltf")));
        const float eps = type == gl::kByte || type == gl::kUnsignedByte ? 1e-2f : 1e-4f;
        vec4 q = sampleAnimation(s.animations[0].samplers[0], AnimPath::Rotation, 0.5f);
        expectUnit(q);
        expectVec(q, vec4(0, 0, kS225, kC225), eps);
    }
}

TEST(AnimationLoad, UnsupportedTargetsAreSkippedWithAWarning) {
    TempDir tmp;
    FixtureAnimation anim{.name = "mixed",
                          .samplers = {vec3Keys({0.f, 1.f}, {vec3(0), vec3(1)}),
                                       {.times = {0.f, 1.f},
                                        .values = {vec4(0.f), vec4(1.f)},
                                        .outputType = "SCALAR"}},
                          .channels = {{.sampler = 0, .node = 0, .path = "translation"},
                                       {.sampler = 0, .node = 2, .path = "pointer"}}};
    const int before = log::warningCount();
    SceneDesc s = loadGltf(animated(anim).writeGltf(
        tmp.file("a.gltf"), GltfBuilder::Buffers::ExternalBin, [](json& d) {
            // A node-less (extension) target.
            d["animations"][0]["channels"].push_back(
                {{"sampler", 0}, {"target", {{"path", "pointer"}}}});
        }));
    // Unknown path, node-less target (+ tinygltf's own note about the latter). (Morph
    // "weights" channels are supported: tests/morph_test.cpp.)
    EXPECT_GE(log::warningCount() - before, 2);
    ASSERT_EQ(s.animations.size(), 1u);
    const AnimationDesc& a = s.animations[0];
    ASSERT_EQ(a.channels.size(), 1u);
    EXPECT_EQ(a.channels[0].path, AnimPath::Translation);
    ASSERT_EQ(a.samplers.size(), 2u);  // indices kept
    EXPECT_TRUE(a.samplers[1].values.empty());
    EXPECT_EQ(a.samplers[1].times.size(), 2u);
}

TEST(AnimationLoad, SharedSamplerAndSeveralAnimations) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    b.addAnimation({.name = "a",
                    .samplers = {vec3Keys({0.5f, 1.f}, {vec3(0), vec3(1)})},
                    .channels = {{.sampler = 0, .node = 0, .path = "translation"},
                                 {.sampler = 0, .node = 0, .path = "scale"},
                                 {.sampler = 0, .node = 2, .path = "translation"}}});
    b.addAnimation({.name = "b",
                    .samplers = {vec3Keys({0.25f, 3.f}, {vec3(0), vec3(1)})},
                    .channels = {{.sampler = 0, .node = 0, .path = "translation"}}});
    SceneDesc s = loadGltf(b.writeGltf(tmp.file("a.gltf")));
    ASSERT_EQ(s.animations.size(), 2u);
    EXPECT_EQ(s.animations[0].channels.size(), 3u);
    EXPECT_EQ(animationTimeRange(s), std::make_pair(0.25f, 3.f));
    EXPECT_EQ(findAnimation(s, "b"), 1);
}

// ---- loading errors ------------------------------------------------------------------------

TEST(AnimationLoadErrors, EachBadCaseNamesItsJsonPath) {
    TempDir tmp;
    const FixtureAnimation move = translation2Keys();
    auto rotation = [](std::vector<glm::quat> q, std::vector<float> t = {0.f, 1.f}) {
        return FixtureAnimation{.samplers = {quatKeys(t, q)},
                                .channels = {{.sampler = 0, .node = 0, .path = "rotation"}}};
    };
    auto withTimes = [&](std::vector<float> times) {
        FixtureAnimation a = move;
        a.samplers[0].times = times;
        a.samplers[0].values.resize(times.size(), vec4(0.f));
        return a;
    };
    struct Case {
        std::string name;
        FixtureAnimation anim;
        GltfBuilder::Edit edit;
        std::string expect;
    };
    const std::string s0 = "animations[0].samplers[0]", c0 = "animations[0].channels[0]";
    std::vector<Case> cases = {
        {"input_not_float", move, [](json& d) { d["accessors"][4]["componentType"] = 5123; },
         s0 + ".input: accessor 4 is UNSIGNED_SHORT SCALAR, expected FLOAT SCALAR"},
        {"input_not_scalar", move, [](json& d) { d["accessors"][4]["type"] = "VEC2"; },
         s0 + ".input: accessor 4 is FLOAT VEC2, expected FLOAT SCALAR"},
        {"input_index", move, [](json& d) { d["animations"][0]["samplers"][0]["input"] = 40; },
         s0 + ".input: accessor 40 out of range"},
        {"input_repeated", withTimes({0.f, 1.f, 1.f}), {}, s0 + ".input: key times must be strictly increasing"},
        {"input_decreasing", withTimes({0.f, 2.f, 1.f}), {}, s0 + ".input: key times must be strictly increasing"},
        {"input_nan", withTimes({0.f, std::nanf("")}), {}, s0 + ".input: element 1 of accessor 4 is not finite"},
        {"input_inf", withTimes({0.f, INFINITY}), {}, s0 + ".input: element 1 of accessor 4 is not finite"},
        {"input_negative", withTimes({-1.f, 1.f}), {}, s0 + ".input: key time 0 is negative"},
        {"translation_vec4",
         {.samplers = {quatKeys({0.f, 1.f}, {glm::quat(1, 0, 0, 0), glm::quat(1, 0, 0, 0)})},
          .channels = {{.sampler = 0, .node = 0, .path = "translation"}}},
         {},
         s0 + ".output: accessor 5 is FLOAT VEC4, expected FLOAT VEC3 (translation, as animated "
              "by channels[0])"},
        {"scale_normalized_short", move,
         [](json& d) {
             d["accessors"][5]["componentType"] = 5122;
             d["accessors"][5]["normalized"] = true;
         },
         s0 + ".output: accessor 5 is normalized SHORT VEC3, expected FLOAT VEC3"},
        {"rotation_vec3",
         {.samplers = {vec3Keys({0.f, 1.f}, {vec3(0), vec3(1)})},
          .channels = {{.sampler = 0, .node = 0, .path = "rotation"}}},
         {},
         s0 + ".output: accessor 5 is FLOAT VEC3, expected VEC4 of FLOAT or normalized"},
        {"rotation_short_not_normalized", rotation({glm::quat(1, 0, 0, 0), glm::quat(1, 0, 0, 0)}),
         [](json& d) { d["accessors"][5]["componentType"] = 5122; },
         s0 + ".output: accessor 5 is SHORT VEC4, expected VEC4 of FLOAT or normalized"},
        {"rotation_zero", rotation({glm::quat(1, 0, 0, 0), glm::quat(0, 0, 0, 0)}), {},
         s0 + ".output: rotation key 1 is a zero quaternion"},
        {"output_nan", withTimes({0.f, 1.f}), {},  // replaced below
         s0 + ".output: element 1 of accessor 5 is not finite"},
        {"output_index", move, [](json& d) { d["animations"][0]["samplers"][0]["output"] = 40; },
         s0 + ".output: accessor 40 out of range"},
        {"output_count_linear", move, [](json& d) { d["accessors"][5]["count"] = 1; },
         s0 + ".output: accessor 5 has 1 element, expected 2 (one per key; 2 keys in accessor 4)"},
        {"output_count_step", move,
         [](json& d) {
             d["animations"][0]["samplers"][0]["interpolation"] = "STEP";
             d["accessors"][4]["count"] = 1;
         },
         s0 + ".output: accessor 5 has 2 elements, expected 1"},
        {"output_count_cubic", move,
         [](json& d) { d["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE"; },
         s0 + ".output: accessor 5 has 2 elements, expected 6 (3 per key for CUBICSPLINE"},
        {"interpolation_unknown", move,
         [](json& d) { d["animations"][0]["samplers"][0]["interpolation"] = "SMOOTH"; },
         s0 + ".interpolation: invalid value 'SMOOTH'"},
        {"interpolation_lowercase", move,
         [](json& d) { d["animations"][0]["samplers"][0]["interpolation"] = "linear"; },
         s0 + ".interpolation: invalid value 'linear'"},
        {"node_range", move,
         [](json& d) { d["animations"][0]["channels"][0]["target"]["node"] = 9; },
         c0 + ".target.node: node 9 out of range (3 nodes)"},
        {"node_negative", move,
         [](json& d) { d["animations"][0]["channels"][0]["target"]["node"] = -3; },
         c0 + ".target.node: node -3 out of range"},
        {"weights_node_range", move,
         [](json& d) {
             d["animations"][0]["channels"][0]["target"] = {{"node", 9}, {"path", "weights"}};
         },
         c0 + ".target.node: node 9 out of range"},
        {"sampler_range", move, [](json& d) { d["animations"][0]["channels"][0]["sampler"] = 3; },
         c0 + ".sampler: sampler 3 out of range (1 sampler in animations[0])"},
        {"matrix_node", move,
         [](json& d) {
             d["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
         },
         c0 + ".target.node: node 0 has a matrix"},
        {"duplicate_target", move,
         [](json& d) {
             d["animations"][0]["channels"].push_back(d["animations"][0]["channels"][0]);
         },
         "animations[0].channels[1].target: the translation of node 0 is already animated by "
         "animations[0].channels[0]"},
        {"shared_sampler_kinds", move,
         [](json& d) {
             d["animations"][0]["channels"].push_back(
                 {{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}});
         },
         s0 + ".output: accessor 5 is FLOAT VEC3, expected VEC4 of FLOAT or normalized BYTE, "
              "UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT (rotation, as animated by channels[1])"},
        {"channel_no_sampler", move,
         [](json& d) { d["animations"][0]["channels"][0].erase("sampler"); },
         c0 + ".sampler: missing or not an integer"},
        {"channel_sampler_string", move,
         [](json& d) { d["animations"][0]["channels"][0]["sampler"] = "0"; },
         c0 + ".sampler: not an integer"},
        {"channel_no_target", move,
         [](json& d) { d["animations"][0]["channels"][0].erase("target"); },
         c0 + ".target: missing or not a JSON object"},
        {"channel_no_path", move,
         [](json& d) { d["animations"][0]["channels"][0]["target"].erase("path"); },
         c0 + ".target.path: missing or not a string"},
        {"channel_node_string", move,
         [](json& d) { d["animations"][0]["channels"][0]["target"]["node"] = "0"; },
         c0 + ".target.node: not an integer"},
        {"channel_after_nodeless", move,
         [](json& d) {
             auto& ch = d["animations"][0]["channels"];
             ch.push_back({{"sampler", 7}, {"target", {{"node", 0}, {"path", "scale"}}}});
             ch[0]["target"].erase("node");  // skipped: channels[1] keeps its index
         },
         "animations[0].channels[1].sampler: sampler 7 out of range"},
        {"sampler_no_input", move,
         [](json& d) { d["animations"][0]["samplers"][0].erase("input"); },
         s0 + ".input: missing or not an integer"},
        {"sampler_no_output", move,
         [](json& d) { d["animations"][0]["samplers"][0].erase("output"); },
         s0 + ".output: missing or not an integer"},
        {"second_animation", move,
         [](json& d) {
             d["animations"].push_back(d["animations"][0]);
             d["animations"][1]["channels"][0]["target"]["node"] = 5;
         },
         "animations[1].channels[0].target.node: node 5 out of range"},
    };
    for (auto& c : cases)
        if (c.name == "output_nan") c.anim.samplers[0].values[1] = vec4(0, std::nanf(""), 0, 0);
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string path = animated(c.anim).writeGltf(
            tmp.file(c.name + ".gltf"), GltfBuilder::Buffers::ExternalBin, c.edit);
        const std::string msg = loadError(path);
        EXPECT_CONTAINS(msg, c.expect);
        EXPECT_CONTAINS(msg, c.name + ".gltf: ");
    }
}

TEST(AnimationLoadErrors, LoadErrorCarriesThePath) {
    TempDir tmp;
    const std::string path =
        animated(translation2Keys())
            .writeGltf(tmp.file("a.gltf"), GltfBuilder::Buffers::ExternalBin, [](json& d) {
                d["animations"][0]["channels"][0]["target"]["node"] = 1;
                d["nodes"][1].erase("translation");  // a matrix excludes TRS
                d["nodes"][1]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
            });
    try {
        loadGltf(path);
        FAIL() << "expected a LoadError";
    } catch (const LoadError& e) {
        EXPECT_EQ(e.jsonPath(), "animations[0].channels[0].target.node");
        EXPECT_EQ(e.file(), path);
    }
}

// ---- Khronos samples -----------------------------------------------------------------------

TEST(AnimationSamples, AnimatedTriangle) {
    const std::string file = testDataDir() + "/gltf-samples/AnimatedTriangle/AnimatedTriangle.gltf";
    const int before = log::warningCount();
    SceneDesc s = loadGltf(file);
    EXPECT_EQ(log::warningCount() - before, 0);
    ASSERT_EQ(s.animations.size(), 1u);
    const AnimationDesc& a = s.animations[0];
    EXPECT_EQ(a.start, 0.f);
    EXPECT_EQ(a.end, 1.f);
    ASSERT_EQ(a.channels.size(), 1u);
    EXPECT_EQ(a.channels[0].path, AnimPath::Rotation);
    EXPECT_EQ(findAnimation(s, "0"), 0);
    // Keys every 0.25 s: 0°, 90°, 180°, 270°, 360° about Z (written as 0.707 pairs).
    const AnimationSampler& smp = a.samplers[a.channels[0].sampler];
    auto at = [&](float t) { return sampleAnimation(smp, AnimPath::Rotation, t); };
    expectSameRotation(at(0.125f), vec4(0, 0, kS225, kC225), 1e-4f);   // 45°
    expectSameRotation(at(0.25f), vec4(0, 0, kS45, kS45), 1e-4f);      // 90°
    expectSameRotation(at(0.625f), vec4(0, 0, kC225, -kS225), 1e-4f);  // 225°
    // The last segment's keys have a negative dot product: shortest path gives 315°.
    expectSameRotation(at(0.875f), vec4(0, 0, kS225, -kC225), 1e-4f);
    for (float t = -0.5f; t <= 1.5f; t += 0.03125f) expectUnit(at(t));
    auto inst = flattenNodesAt(s, 0.125f, 0);
    ASSERT_FALSE(inst.empty());
    // 45° about Z maps +X to (cos 45°, sin 45°, 0).
    expectVec3(vec3(inst[0].world * vec4(1, 0, 0, 0)), vec3(kS45, kS45, 0), 1e-4f);
}

TEST(AnimationSamples, AnimatedCube) {
    const std::string file = testDataDir() + "/gltf-samples/AnimatedCube/AnimatedCube.gltf";
    SceneDesc s = loadGltf(file);
    ASSERT_EQ(s.animations.size(), 1u);
    const AnimationDesc& a = s.animations[0];
    EXPECT_EQ(a.name, "animation_AnimatedCube");
    EXPECT_EQ(findAnimation(s, "animation_AnimatedCube"), 0);
    EXPECT_EQ(a.start, 0.f);
    EXPECT_EQ(a.end, 2.f);
    ASSERT_EQ(a.channels.size(), 1u);
    EXPECT_EQ(a.channels[0].node, 0);
    // Keys at 0, 1, 2 s: identity, (0, 1, 0, -4.4e-8) = 180° about Y, (0, -8.7e-8, 0, -1) =
    // identity. Both segments' dot products are about -4.4e-8 < 0, so the shortest-path rule
    // negates the second key and the cube turns through -90° about Y at 0.5 s and +90°
    // (= -270°) at 1.5 s, as in other viewers.
    const AnimationSampler& smp = a.samplers[a.channels[0].sampler];
    auto at = [&](float t) { return sampleAnimation(smp, AnimPath::Rotation, t); };
    expectSameRotation(at(0.5f), vec4(0, -kS45, 0, kS45), 1e-5f);
    expectSameRotation(at(1.f), vec4(0, 1, 0, 0), 1e-5f);
    expectSameRotation(at(1.5f), vec4(0, kS45, 0, kS45), 1e-5f);
    for (float t = 0.f; t <= 2.f; t += 0.125f) {
        SceneDesc p = s;
        applyAnimations(p, t);
        EXPECT_NEAR(glm::length(p.nodes[0].rotation), 1.f, 1e-6f);
        EXPECT_FALSE(flattenNodes(p).empty());
    }
}

/// Truncations and byte flips of an animated file: loading returns or throws LoadError, never
/// crashes, and whatever loads can be sampled.
TEST(AnimationLoadErrors, MutatedFilesNeverCrash) {
    TempDir tmp;
    GltfBuilder b = quadScene();
    b.addAnimation(
        {.samplers = {vec3Keys({0.f, 1.f, 2.f}, {vec3(0), vec3(1), vec3(2)}, "STEP"),
                      quatKeys({0.f, 2.f}, {glm::quat(1, 0, 0, 0), glm::quat(0, 0, 1, 0)}),
                      vec3Keys({0.f, 1.f}, {vec3(0), vec3(1), vec3(2), vec3(3), vec3(4), vec3(5)},
                               "CUBICSPLINE")},
         .channels = {{.sampler = 0, .node = 0, .path = "translation"},
                      {.sampler = 1, .node = 0, .path = "rotation"},
                      {.sampler = 2, .node = 2, .path = "scale"}}});
    const std::vector<uint8_t> base =
        readBytes(b.writeGltf(tmp.file("base.gltf"), GltfBuilder::Buffers::DataUri));
    std::mt19937 rng(99);
    int loaded = 0, errors = 0;
    auto tryLoad = [&](const std::vector<uint8_t>& bytes) {
        const std::string path = tmp.file("m.gltf");
        writeBytes(path, bytes);
        try {
            SceneDesc s = loadGltf(path);
            for (float t : {-1.f, 0.f, 0.5f, 1.f, 3.f}) applyAnimations(s, t);
            ++loaded;
        } catch (const LoadError&) {
            ++errors;
        }
    };
    for (size_t cut = 0; cut < base.size(); cut += std::max<size_t>(1, base.size() / 40))
        tryLoad(std::vector<uint8_t>(base.begin(), base.begin() + cut));
    // Flip bytes in the JSON's "animations" part mostly, where the interesting structure is.
    const std::string text(base.begin(), base.end());
    const size_t from = text.find("\"animations\""), to = text.find("\"asset\"");
    ASSERT_NE(from, std::string::npos);
    for (int k = 0; k < 300; ++k) {
        std::vector<uint8_t> m = base;
        const int flips = 1 + static_cast<int>(rng() % 3);
        for (int f = 0; f < flips; ++f) {
            size_t at = k % 2 && to != std::string::npos && to > from ? from + rng() % (to - from)
                                                                      : rng() % m.size();
            m[at] = static_cast<uint8_t>(k % 3 ? "0123456789-.eE,:[]{}\""[rng() % 20] : rng());
        }
        tryLoad(m);
    }
    EXPECT_GT(errors, 0);
    EXPECT_GT(loaded, 0);
}
