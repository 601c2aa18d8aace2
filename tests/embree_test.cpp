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
    accel.addMesh(0, {std::span<const vec3>(near.p)}, near.idx);
    accel.addMesh(1, {std::span<const vec3>(far.p)}, far.idx);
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

// A mesh set shared by two accelerators (the batch renderer's static meshes): hits through the
// set report the set's ids and the same t, normal and barycentrics as the mesh added directly;
// the set's alpha test works, and the set outlives the accelerator that made it.
TEST(Embree, SharedMeshSetHitsLikeDirectMeshes) {
    Quad near(0.f), far(-2.f), holed(-1.f);
    auto set = std::make_shared<EmbreeMeshSet>();
    set->addMesh(0, near.p, near.idx);
    // Holes where u > 0.5: a ray through the hole sees the far quad.
    set->addMesh(2, holed.p, holed.idx, [](uint32_t, float u, float) { return u <= 0.5f; });
    set->commit();
    EXPECT_EQ(set->size(), 2u);
    EmbreeAccel direct;
    direct.addMesh(0, {std::span<const vec3>(near.p)}, near.idx);
    direct.addMesh(1, {std::span<const vec3>(far.p)}, far.idx);
    direct.addMesh(2, {std::span<const vec3>(holed.p)}, holed.idx,
                   [](uint32_t, float u, float) { return u <= 0.5f; });
    direct.commit();
    auto first = std::make_unique<EmbreeAccel>();
    first->addMeshSet(set, 3);
    first->addMesh(1, {std::span<const vec3>(far.p)}, far.idx);
    first->commit();
    EmbreeAccel second;
    second.addMesh(1, {std::span<const vec3>(far.p)}, far.idx);
    second.addMeshSet(set, 3);
    second.commit();
    first.reset();
    set.reset();  // the accelerator keeps it alive
    Rng rng(7);
    int throughHole = 0, onNear = 0;
    for (int i = 0; i < 400; ++i) {
        Ray r;
        r.org = vec3(2.f * rng.uniform() - 1.f, 2.f * rng.uniform() - 1.f,
                     rng.uniform() < 0.5f ? 5.f : -0.5f);
        r.dir = vec3(0.1f * (rng.uniform() - 0.5f), 0.1f * (rng.uniform() - 0.5f), -1.f);
        const auto a = direct.intersect(r), b = second.intersect(r);
        ASSERT_EQ(bool(a), bool(b));
        if (!a) continue;
        EXPECT_EQ(a->geomId, b->geomId);
        EXPECT_EQ(a->primId, b->primId);
        EXPECT_EQ(a->t, b->t);
        EXPECT_EQ(a->u, b->u);
        EXPECT_EQ(a->v, b->v);
        EXPECT_EQ(a->ng, b->ng);
        EXPECT_EQ(direct.occluded(r), second.occluded(r));
        throughHole += a->geomId == 1u && r.org.z < 0.f;
        onNear += a->geomId == 0u;
    }
    EXPECT_GT(throughHole, 20);
    EXPECT_GT(onNear, 20);
}

TEST(Embree, OccludedRespectsExtent) {
    EmbreeAccel accel;
    Quad q(0.f);
    accel.addMesh(0, {std::span<const vec3>(q.p)}, q.idx);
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
    accel.addMesh(0, {std::span<const vec3>(q.p)}, q.idx,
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

TEST(Embree, OpaqueBlockerIsTheFirstBlockingTriangleOfAStaticSolidMesh) {
    // The occlusion culling's blocker (integrator/occlusion.h): the corners of the first
    // triangle the ray meets, from a direct mesh or an instanced set; none for a mesh with an
    // alpha test or with motion, whose triangle does not block every ray that crosses it.
    Quad solid(0.f), holed(-1.f), moving(-2.f), far(-3.f);
    auto set = std::make_shared<EmbreeMeshSet>();
    set->addMesh(1, far.p, far.idx);
    set->commit();
    EmbreeAccel accel;
    accel.addMesh(0, {std::span<const vec3>(solid.p)}, solid.idx);
    accel.addMesh(2, {std::span<const vec3>(holed.p)}, holed.idx,
                  [](uint32_t, float, float) { return true; });
    std::vector<vec3> shifted = moving.p;
    for (auto& v : shifted) v.x += 0.01f;
    accel.addMesh(3, {std::span<const vec3>(moving.p), std::span<const vec3>(shifted)}, moving.idx);
    accel.addMeshSet(set, 4);
    accel.commit();
    Ray r;
    r.dir = vec3(0.f, 0.f, -1.f);
    r.org = vec3(-0.5f, 0.5f, 1.f);  // over triangle 1 of each quad
    const auto t = accel.opaqueBlocker(r);
    ASSERT_TRUE(t);
    // The quad's two triangles make one convex blocker: its four corners, counter-clockwise
    // about the normal of the first three (what polygonBlocksAllSegments expects).
    ASSERT_EQ(t->count, 4);
    for (int k = 0; k < t->count; ++k) EXPECT_EQ(t->v[k].z, 0.f);
    const vec3 n = glm::cross(t->v[1] - t->v[0], t->v[2] - t->v[0]);
    for (int k = 0; k < 4; ++k)
        EXPECT_GT(glm::dot(glm::cross(t->v[(k + 1) % 4] - t->v[k], t->v[(k + 2) % 4] - t->v[k]), n),
                  0.f)
            << "corner " << k;
    r.org.z = -0.5f;  // below the solid quad: the holed one is first
    EXPECT_TRUE(accel.occluded(r));
    EXPECT_FALSE(accel.opaqueBlocker(r));
    r.org.z = -1.5f;  // the moving one
    EXPECT_FALSE(accel.opaqueBlocker(r));
    r.org.z = -2.5f;  // the set's far quad
    const auto f = accel.opaqueBlocker(r);
    ASSERT_TRUE(f);
    ASSERT_EQ(f->count, 4);
    for (int k = 0; k < f->count; ++k) EXPECT_EQ(f->v[k].z, -3.f);
    r.org.z = -3.5f;  // nothing below
    EXPECT_FALSE(accel.opaqueBlocker(r));
}

TEST(Embree, OpaqueBlockerIsAQuadOnlyWhereTheTwoTrianglesAreFlatAndConvex) {
    // Pairs of triangles sharing the edge (0,0,0)-(1,1,0), each hit from above at the first
    // triangle (0,0,0), (1,0,0), (1,1,0): the blocker is their quad only when the second
    // triangle lies in the same plane and the four corners make a convex quad; otherwise the
    // first triangle alone (culling must never prove a block behind a region the mesh does not
    // cover).
    auto blocker = [](const vec3& fourth) {
        const std::vector<vec3> p{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, fourth};
        const std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
        EmbreeAccel accel;
        accel.addMesh(0, {std::span<const vec3>(p)}, idx);
        accel.commit();
        Ray r;
        r.org = vec3(0.7f, 0.2f, 1.f);
        r.dir = vec3(0.f, 0.f, -1.f);
        const auto b = accel.opaqueBlocker(r);
        EXPECT_TRUE(b);
        return b ? b->count : 0;
    };
    EXPECT_EQ(blocker(vec3(0, 1, 0)), 4);        // the unit square
    EXPECT_EQ(blocker(vec3(0, 1, 1e-6f)), 4);    // flat to float precision: the test allows it
    EXPECT_EQ(blocker(vec3(0, 1, 0.2f)), 3);     // folded along the diagonal
    EXPECT_EQ(blocker(vec3(0.6f, 0.9f, 0)), 4);  // any convex quad
    EXPECT_EQ(blocker(vec3(-1, -0.5f, 0)), 3);   // a dart: reflex at (0, 0, 0)
    EXPECT_EQ(blocker(vec3(2, 3, 0)), 3);        // reflex at (1, 1, 0)
    EXPECT_EQ(blocker(vec3(1, -1, 0)), 3);       // on the first triangle's side: overlapping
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
    accel.addMesh(0, {std::span<const vec3>(p)}, idx);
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
