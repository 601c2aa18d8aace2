// The Embree module: closest hits, misses, occlusion within the ray's extent, alpha cut-outs,
// and shadow rays that neither hit their own surface nor leak through a closed box.

#include <gtest/gtest.h>

#include <set>

#include "core/sampling.h"
#include "render/embree_accel.h"

using namespace mdlc;
using namespace mdlc::render;

namespace {
// Unit quad in the z = zPos plane, [-1,1]², counter-clockwise seen from +Z.
struct Quad {
    std::vector<vec3> p;
    std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
    explicit Quad(float z) : p{{-1, -1, z}, {1, -1, z}, {1, 1, z}, {-1, 1, z}} {}
};
}  // namespace

TEST(Embree, HitAndMiss) {
    EmbreeAccel accel;
    Quad near(0.f), far(-2.f);
    EXPECT_EQ(accel.addMesh({std::span<const vec3>(near.p)}, near.idx), 0u);
    EXPECT_EQ(accel.addMesh({std::span<const vec3>(far.p)}, far.idx), 1u);
    accel.commit();
    Ray r;
    r.org = vec3(0.2f, 0.3f, 5.f);
    r.dir = vec3(0.f, 0.f, -1.f);
    auto h = accel.intersect(r);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->geomId, 0u);
    EXPECT_NEAR(h->t, 5.f, 1e-5f);
    EXPECT_GT(h->ng.z, 0.f);  // counter-clockwise seen from +Z: normal +Z
    r.org = vec3(3.f, 0.f, 5.f);
    EXPECT_FALSE(accel.intersect(r));
    r.org = vec3(0.2f, 0.3f, -1.f);  // between the quads: sees the far one
    h = accel.intersect(r);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->geomId, 1u);
    EXPECT_NEAR(h->t, 1.f, 1e-5f);
    Bounds3 b = accel.bounds();
    EXPECT_FLOAT_EQ(b.lo.z, -2.f);
    EXPECT_FLOAT_EQ(b.hi.x, 1.f);
}

TEST(Embree, OccludedRespectsExtent) {
    EmbreeAccel accel;
    Quad q(0.f);
    accel.addMesh({std::span<const vec3>(q.p)}, q.idx);
    accel.commit();
    Ray r;
    r.org = vec3(0.f, 0.f, 1.f);
    r.dir = vec3(0.f, 0.f, -1.f);
    r.tfar = 0.99f;
    EXPECT_FALSE(accel.occluded(r));  // stops before the quad
    r.tfar = 1.01f;
    EXPECT_TRUE(accel.occluded(r));
    r.tnear = 1.01f;
    r.tfar = 5.f;
    EXPECT_FALSE(accel.occluded(r));  // starts beyond it
    r.tnear = 0.f;
    r.dir = vec3(0.f, 0.f, 1.f);
    r.tfar = kInf;
    EXPECT_FALSE(accel.occluded(r));  // pointing away
}

TEST(Embree, AlphaTestCutsHoles) {
    EmbreeAccel accel;
    Quad q(0.f);
    // Triangle 0 is a hole, triangle 1 is solid.
    accel.addMesh({std::span<const vec3>(q.p)}, q.idx,
                  [](uint32_t prim, float, float) { return prim != 0; });
    accel.commit();
    Ray r;
    r.dir = vec3(0.f, 0.f, -1.f);
    r.org = vec3(0.5f, -0.5f, 1.f);  // over triangle 0 (below the diagonal y = x)
    EXPECT_FALSE(accel.intersect(r));
    EXPECT_FALSE(accel.occluded(r));
    r.org = vec3(-0.5f, 0.5f, 1.f);  // over triangle 1
    EXPECT_TRUE(accel.intersect(r));
    EXPECT_TRUE(accel.occluded(r));
}

TEST(Embree, ShadowRaysNeitherSelfHitNorLeak) {
    // A closed box [-1,1]³ with inward-facing normals doesn't matter: points on its faces must
    // see each other through the inside without hitting their own face, and the outside must
    // never be seen from inside.
    std::vector<vec3> p;
    std::vector<uint32_t> idx;
    for (int axis = 0; axis < 3; ++axis) {
        for (float s : {-1.f, 1.f}) {
            uint32_t base = static_cast<uint32_t>(p.size());
            for (int k = 0; k < 4; ++k) {
                vec3 v(0.f);
                v[axis] = s;
                v[(axis + 1) % 3] = (k == 1 || k == 2) ? 1.f : -1.f;
                v[(axis + 2) % 3] = (k >= 2) ? 1.f : -1.f;
                p.push_back(v * 7.f);  // away from the origin to stress the epsilon
            }
            idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        }
    }
    EmbreeAccel accel;
    accel.addMesh({std::span<const vec3>(p)}, idx);
    accel.commit();
    Rng rng(7);
    int blocked = 0, leaked = 0;
    for (int i = 0; i < 20000; ++i) {
        auto randomOnFace = [&](int face, vec3* n) {
            int axis = face / 2;
            float s = (face % 2) ? 1.f : -1.f;
            vec3 v(0.f);
            v[axis] = 7.f * s;
            v[(axis + 1) % 3] = 7.f * (2.f * rng.uniform() - 1.f) * 0.999f;
            v[(axis + 2) % 3] = 7.f * (2.f * rng.uniform() - 1.f) * 0.999f;
            *n = vec3(0.f);
            (*n)[axis] = -s;  // inward
            return v;
        };
        int fa = static_cast<int>(rng.below(6)), fb = static_cast<int>(rng.below(6));
        if (fa == fb) continue;
        vec3 na, nb;
        vec3 a = randomOnFace(fa, &na), b = randomOnFace(fb, &nb);
        if (glm::dot(b - a, na) <= 1e-3f) continue;  // only pairs facing each other
        if (accel.occluded(shadowRayTo(a, na, b))) ++blocked;
        // From inside, a ray toward the outside must hit the box (never leak).
        vec3 out =
            glm::normalize(vec3(rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f));
        if (!accel.intersect(Ray{a + na * 0.01f, out})) ++leaked;
    }
    EXPECT_EQ(blocked, 0);
    EXPECT_EQ(leaked, 0);
}
