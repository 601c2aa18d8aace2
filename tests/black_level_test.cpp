// The black level (--black-level, integrator/black_level.h): a floor relative to the image's
// mean, so that shadowed pixels stop earlier; lit pixels keep their relative threshold, the
// floor follows the image and not the scene's radiance scale, and it is off by default.
//
// The scene: a floor under a roof with one 0.8 m opening, 4,000 point lights just above the
// opening. The camera, under the roof, sees only the floor, lit through the opening around its
// centre and shadowed further out, while the bounds of the lights (which ignore visibility) stay
// large everywhere.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/sampling.h"
#include "image/compare.h"
#include "support/desc_builder.h"

using namespace mdlc;

namespace {

float lum(const image::Image& img, int x, int y) {
    return Rgb(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)).luminance();
}

scene::SceneDesc openingScene(float intensityScale = 1.f) {
    scene::SceneDesc d;
    const int floorM = test::addMaterial(d, Rgb(0.7f), 0.f, 0.6f);
    const int roofM = test::addMaterial(d, Rgb(0.5f), 0.f, 0.9f);
    const glm::quat up = glm::angleAxis(-kPi / 2, vec3(1, 0, 0));   // +Z to +Y
    const glm::quat down = glm::angleAxis(kPi / 2, vec3(1, 0, 0));  // +Z to -Y
    test::addQuad(d, 12.f, 12.f, floorM, vec3(0.f), up);
    // The roof at y = 1.5: an 8 × 8 m slab with a 0.8 × 0.8 m opening at the centre, as four
    // strips around it.
    const float h = 1.5f, hole = 0.4f, half = 12.f;
    const float strip = (half - hole) / 2.f;  // half-width of the side strips
    test::addQuad(d, strip, half, roofM, vec3(-hole - strip, h, 0.f), down);
    test::addQuad(d, strip, half, roofM, vec3(hole + strip, h, 0.f), down);
    test::addQuad(d, hole, strip, roofM, vec3(0.f, h, -hole - strip), down);
    test::addQuad(d, hole, strip, roofM, vec3(0.f, h, hole + strip), down);
    Rng rng(7);
    for (int i = 0; i < 4000; ++i) {
        scene::PunctualLightDesc l;
        l.intensity = intensityScale * (0.002f + 0.006f * rng.uniform());
        test::addLight(
            d, l, vec3(2.f * rng.uniform() - 1.f, 1.7f + rng.uniform(), 2.f * rng.uniform() - 1.f));
    }
    // Under the roof, looking down at the floor: no camera ray reaches the roof.
    test::addPerspectiveCamera(d, 0.7f, vec3(0.f, 1.2f, 2.5f), vec3(0.f, 0.f, 0.f));
    return d;
}

/// Fraction of the lit pixels (reference ≥ half the mean) within `tol` of the reference.
double litWithin(const image::Image& img, const image::Image& ref, double tol) {
    double mean = 0;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x) mean += lum(ref, x, y);
    mean /= static_cast<double>(ref.width()) * ref.height();
    int n = 0, ok = 0;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x) {
            if (lum(ref, x, y) < 0.5 * mean) continue;
            ++n;
            bool within = true;
            for (int c = 0; c < 3; ++c)
                if (std::abs(img.at(x, y, c) - ref.at(x, y, c)) > tol * std::abs(ref.at(x, y, c)))
                    within = false;
            ok += within;
        }
    return n ? static_cast<double>(ok) / n : 0.0;
}

}  // namespace

TEST(BlackLevel, FewerPairsAtTheSameAccuracyAgainstBruteForce) {
    // MDLC at 4 gather points per pixel: --black-level 0.1 against 0 (the default), under the
    // pixel rule (the README's figure) and under the default variance rule, whose extra
    // refinement is mostly in the lit region, where the black level changes nothing (measured
    // 1643 against 1852 pairs per pixel there, 0.89).
    auto p = test::prepare(openingScene(), 32, 24, 4, 0, 3);
    const image::Image ref = test::renderWith(p, "brute");
    for (const char* rule : {"pixel", "variance"}) {
        integrator::MethodOptions on, off;
        on.set("stop-rule", std::string(rule));
        off.set("stop-rule", std::string(rule));
        on.set("black-level", 0.1);
        PixelCounters cOn, cOff;
        const image::Image a = test::renderWith(p, "mdlc", on, &cOn);
        const image::Image b = test::renderWith(p, "mdlc", off, &cOff);
        const double wa = image::compareImages(a, ref, {0.02, 1e-3}).fractionWithin();
        const double wb = image::compareImages(b, ref, {0.02, 1e-3}).fractionWithin();
        std::printf(
            "[ black_level ] %s rule: mdlc pairs per pixel %.0f at 0.1, %.0f off; within 2%%: "
            "%.3f, %.3f; lit within 2%%: %.3f, %.3f\n",
            rule, cOn.pairsEvaluated / 768.0, cOff.pairsEvaluated / 768.0, wa, wb,
            litWithin(a, ref, 0.02), litWithin(b, ref, 0.02));
        EXPECT_LE(cOn.pairsEvaluated,
                  cOff.pairsEvaluated * (std::string(rule) == "pixel" ? 85 : 95) / 100)
            << rule;
        EXPECT_GE(wa, wb - 0.01) << rule;
        EXPECT_GE(litWithin(a, ref, 0.02), litWithin(b, ref, 0.02) - 0.01) << rule;
    }
}

TEST(BlackLevel, OffByDefault) {
    // The default is the absolute floor: the same image as --black-level 0, bit for bit.
    auto p = test::prepare(openingScene(), 16, 12, 1, 0, 3);
    integrator::MethodOptions off;
    off.set("black-level", 0.0);
    for (const char* method : {"lightcuts", "mdlc", "recon"}) {
        const image::Image a = test::renderWith(p, method);
        const image::Image b = test::renderWith(p, method, off);
        EXPECT_EQ(image::compareImages(a, b, {0.0, 0.0}).maxRelError, 0.0) << method;
    }
}

TEST(BlackLevel, TheFloorFollowsTheImageNotTheRadianceScale) {
    // The same scene with every light 1000× brighter: the same cuts, the image 1000× brighter.
    auto p1 = test::prepare(openingScene(1.f), 24, 18, 1, 0, 5);
    auto p2 = test::prepare(openingScene(1000.f), 24, 18, 1, 0, 5);
    integrator::MethodOptions on;
    on.set("black-level", 0.1);
    for (const char* method : {"lightcuts", "mdlc"}) {
        const image::Image a = test::renderWith(p1, method, on, nullptr, {}, {}, {"cutsize"});
        const image::Image b = test::renderWith(p2, method, on, nullptr, {}, {}, {"cutsize"});
        const int cut = a.channelIndex("cutsize");
        int sameCuts = 0;
        for (int y = 0; y < a.height(); ++y)
            for (int x = 0; x < a.width(); ++x) {
                sameCuts += a.at(x, y, cut) == b.at(x, y, cut);
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(b.at(x, y, c), 1000.f * a.at(x, y, c),
                                4e-2f * 1000.f * std::abs(a.at(x, y, c)) + 1e-6f)
                        << method << " pixel " << x << "," << y;
            }
        // Float rounding of the 1000× intensities may flip a near-tie in a few cuts, whose
        // pixels then differ within the threshold (2τ allowed above); the rest are identical.
        EXPECT_GE(sameCuts, a.width() * a.height() * 95 / 100) << method;
    }
}

TEST(BlackLevel, ExhaustiveCutsIgnoreItAndEqualBruteForce) {
    auto p = test::prepare(openingScene(), 16, 12, 2, 0, 9);
    const image::Image ref = test::renderWith(p, "brute");
    for (const char* method : {"lightcuts", "mdlc", "recon"}) {
        const image::CompareResult c = test::compareExhaustive(p, method, ref);
        EXPECT_EQ(c.fractionWithin(), 1.0) << method;
    }
}

TEST(OcclusionCulling, ExhaustiveCutsStillEqualBruteForce) {
    // A culled node's lights are all blocked, so an exhaustive cut with culling still sums what
    // brute force does (recon: its anchors' cuts stop at culled nodes, and its blocks must still
    // split at the shadow's edge, Anchor::darkRanges: without it recon had 97.4% of this
    // frame's pixels within 1e-4; 12×9 pixels do not show it).
    auto p = test::prepare(openingScene(), 16, 12, 2, 0, 9);
    const image::Image ref = test::renderWith(p, "brute");
    integrator::MethodOptions o = test::exhaustiveOptions();
    o.set("occlusion-culling", "on");
    for (const char* method : {"lightcuts", "mdlc", "recon"}) {
        PixelCounters cc;
        const image::CompareResult d =
            image::compareImages(test::renderWith(p, method, o, &cc), ref, {1e-4, 1e-7});
        EXPECT_EQ(d.fractionWithin(), 1.0) << method;
        EXPECT_GT(cc.culled, 0u) << method;
    }
}

TEST(OcclusionCulling, DarkPixelsStopWhereOnePolygonBlocksTheirClusters) {
    // The floor under the roof with an opening (4,000 lights above it), MDLC and lightcuts at
    // their defaults, with occlusion culling (--occlusion-culling on) and without it (the
    // default): pairs per pixel in the
    // dark pixels (brute force below 2% of the image's mean) against the lit ones (at least half
    // the mean), and the accuracy where the floor is lit. A node whose representative is blocked
    // and whose every shadow ray one roof triangle provably blocks stays in the cut as an exact 0
    // (integrator/occlusion.h), so the dark pixels stop long before the cap, and the lit ones
    // lose nothing (measured at 32x24, 4 gather points: mdlc 2,304 pairs per dark pixel against
    // 10,000, the cap, without culling, and 1,139 per lit pixel against 2,651; lightcuts 2,488
    // against 4,000, the cap, and 2,548 against 3,971, its lit pixels within 2% 93.5% of the
    // time against 82.1% without: the cap no longer cuts them short).
    auto p = test::prepare(openingScene(), 32, 24, 4, 0, 3);
    const image::Image ref = test::renderWith(p, "brute");
    integrator::MethodOptions off, culling;
    off.set("occlusion-culling", "off");
    culling.set("occlusion-culling", "on");
    for (const char* method : {"mdlc", "lightcuts"}) {
        PixelCounters cOn, cOff;
        const image::Image on = test::renderWith(p, method, culling, &cOn, {}, {}, {"pairs"});
        const image::Image no = test::renderWith(p, method, off, &cOff, {}, {}, {"pairs"});
        const int pc = on.channelIndex("pairs");
        double darkOn = 0, darkOff = 0, litOn = 0, litOff = 0, mean = 0;
        int dark = 0, lit = 0;
        for (int y = 0; y < ref.height(); ++y)
            for (int x = 0; x < ref.width(); ++x) mean += lum(ref, x, y);
        mean /= ref.width() * ref.height();
        for (int y = 0; y < ref.height(); ++y)
            for (int x = 0; x < ref.width(); ++x) {
                if (lum(ref, x, y) < 0.02 * mean) {
                    ++dark;
                    darkOn += on.at(x, y, pc);
                    darkOff += no.at(x, y, pc);
                } else if (lum(ref, x, y) >= 0.5 * mean) {
                    ++lit;
                    litOn += on.at(x, y, pc);
                    litOff += no.at(x, y, pc);
                }
            }
        ASSERT_GT(dark, 50);
        ASSERT_GT(lit, 50);
        darkOn /= dark, darkOff /= dark, litOn /= lit, litOff /= lit;
        const double wOn = litWithin(on, ref, 0.02), wOff = litWithin(no, ref, 0.02);
        std::printf(
            "  %s: %d dark pixels %.0f pairs each (%.0f without culling), %d lit %.0f (%.0f); "
            "%llu nodes culled; lit within 2%%: %.3f (%.3f)\n",
            method, dark, darkOn, darkOff, lit, litOn, litOff,
            static_cast<unsigned long long>(cOn.culled), wOn, wOff);
        EXPECT_GT(cOn.culled, 0u);
        EXPECT_EQ(cOff.culled, 0u);
        EXPECT_LT(darkOn, 0.7 * darkOff) << method;
        EXPECT_LT(darkOn, 3.0 * litOn) << method;
        EXPECT_GE(wOn, wOff - 0.01) << method;
    }
}

TEST(OcclusionCulling, AProofHoldsForEverySampledSegment) {
    // triangleBlocksAllSegments (core/math.h) is what culling trusts: whenever it says a
    // triangle blocks every segment between two boxes, every sampled segment must cross the
    // triangle (Möller-Trumbore, in double), and it must say so often enough to matter.
    Rng rng(23);
    auto u = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
    int proofs = 0, segments = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        // A large triangle near the plane y = 0, a box below it and one above it.
        const vec3 tri[3] = {vec3(u(-3.f, -1.f), u(-0.2f, 0.2f), u(-3.f, -1.f)),
                             vec3(u(1.f, 3.f), u(-0.2f, 0.2f), u(-2.f, 0.f)),
                             vec3(u(-1.f, 1.f), u(-0.2f, 0.2f), u(1.f, 3.f))};
        const vec3 ca(u(-1.f, 1.f), u(-2.f, -0.5f), u(-1.f, 1.f));
        const vec3 cb(u(-1.f, 1.f), u(0.5f, 2.f), u(-1.f, 1.f));
        // A quarter of the a boxes and an eighth of the b boxes are points (a gather point, one
        // light), which the test takes through its one-corner path.
        const vec3 ha = vec3(u(0.f, 0.4f), u(0.f, 0.2f), u(0.f, 0.4f)) * (trial % 4 ? 1.f : 0.f);
        const vec3 hb =
            vec3(u(0.f, 0.8f), u(0.f, 0.3f), u(0.f, 0.8f)) * (trial % 8 == 1 ? 0.f : 1.f);
        const Bounds3 a(ca - ha, ca + ha), b(cb - hb, cb + hb);
        if (!triangleBlocksAllSegments(tri, a, b, 1e-4f)) continue;
        ++proofs;
        for (int i = 0; i < 200; ++i) {
            const glm::dvec3 o(u(a.lo.x, a.hi.x), u(a.lo.y, a.hi.y), u(a.lo.z, a.hi.z));
            const glm::dvec3 e(u(b.lo.x, b.hi.x), u(b.lo.y, b.hi.y), u(b.lo.z, b.hi.z));
            // Möller-Trumbore: o + t (e - o) = v0 + s (v1 - v0) + r (v2 - v0), t in (0, 1).
            const glm::dvec3 v0(tri[0]), e1 = glm::dvec3(tri[1]) - v0, e2 = glm::dvec3(tri[2]) - v0,
                                         d = e - o;
            const glm::dvec3 pv = glm::cross(d, e2);
            const double det = glm::dot(e1, pv);
            const glm::dvec3 tv = o - v0;
            const double s = glm::dot(tv, pv) / det;
            const glm::dvec3 qv = glm::cross(tv, e1);
            const double r = glm::dot(d, qv) / det, t = glm::dot(e2, qv) / det;
            ++segments;
            ASSERT_TRUE(s >= 0 && r >= 0 && s + r <= 1 && t > 0 && t < 1)
                << "trial " << trial << " segment " << i;
        }
    }
    std::printf("  %d proofs of 4000 trials, %d sampled segments all blocked\n", proofs, segments);
    EXPECT_GT(proofs, 200);
}

TEST(OcclusionCulling, AQuadProofHoldsForEverySampledSegmentWhenTheQuadIsNotQuiteFlat) {
    // polygonBlocksAllSegments with a quad of two triangles (v0, v1, v2), (v0, v2, v3) whose
    // fourth corner is off the first triangle's plane by up to 0.15 (a mesh's flat quad is
    // flat to float precision only; the test allows for the bend): whenever it says the quad
    // blocks every segment between two boxes, every sampled segment must cross one of the two
    // triangles (Möller-Trumbore, in double). Quads also prove what neither triangle can.
    Rng rng(29);
    auto u = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
    auto crosses = [](const glm::dvec3& o, const glm::dvec3& e, const vec3& a, const vec3& b,
                      const vec3& c) {
        const glm::dvec3 v0(a), e1 = glm::dvec3(b) - v0, e2 = glm::dvec3(c) - v0, d = e - o;
        const glm::dvec3 pv = glm::cross(d, e2);
        const double det = glm::dot(e1, pv);
        if (det == 0.0) return false;
        const glm::dvec3 tv = o - v0;
        const double s = glm::dot(tv, pv) / det;
        const glm::dvec3 qv = glm::cross(tv, e1);
        const double r = glm::dot(d, qv) / det, t = glm::dot(e2, qv) / det;
        return s >= 0 && r >= 0 && s + r <= 1 && t > 0 && t < 1;
    };
    int proofs = 0, onlyAsQuad = 0, segments = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        // A convex quad about the plane y = 0: corners in order around a circle (the test takes
        // its orientation from (v0, v1, v2)), the fourth lifted off the plane.
        vec3 q[4];
        for (int k = 0; k < 4; ++k) {
            const float ang = (static_cast<float>(k) + u(-0.3f, 0.3f)) * kPi / 2.f;
            const float r = u(1.2f, 2.5f);
            q[k] = vec3(r * std::cos(ang), 0.f, -r * std::sin(ang));
        }
        q[3].y = u(-0.15f, 0.15f);
        // Boxes close to the plane and apart sideways: segments at a shallow angle, which
        // cross the bend's slab over a long stretch (ignoring the bend fails here).
        const vec3 ca(u(-2.f, 2.f), u(-0.6f, -0.2f), u(-2.f, 2.f));
        const vec3 cb(u(-2.f, 2.f), u(0.2f, 0.6f), u(-2.f, 2.f));
        const vec3 ha(u(0.f, 0.2f), u(0.f, 0.04f), u(0.f, 0.2f));
        const vec3 hb(u(0.f, 0.3f), u(0.f, 0.04f), u(0.f, 0.3f));
        const Bounds3 a(ca - ha, ca + ha), b(cb - hb, cb + hb);
        if (!polygonBlocksAllSegments(q, 4, a, b, 1e-4f)) continue;
        ++proofs;
        const vec3 t1[3] = {q[0], q[1], q[2]}, t2[3] = {q[0], q[2], q[3]};
        if (!triangleBlocksAllSegments(t1, a, b, 1e-4f) &&
            !triangleBlocksAllSegments(t2, a, b, 1e-4f))
            ++onlyAsQuad;
        for (int i = 0; i < 200; ++i) {
            const glm::dvec3 o(u(a.lo.x, a.hi.x), u(a.lo.y, a.hi.y), u(a.lo.z, a.hi.z));
            const glm::dvec3 e(u(b.lo.x, b.hi.x), u(b.lo.y, b.hi.y), u(b.lo.z, b.hi.z));
            ++segments;
            ASSERT_TRUE(crosses(o, e, q[0], q[1], q[2]) || crosses(o, e, q[0], q[2], q[3]))
                << "trial " << trial << " segment " << i;
        }
    }
    std::printf(
        "  %d quad proofs of 4000 trials (%d that neither triangle proves), %d sampled "
        "segments all blocked\n",
        proofs, onlyAsQuad, segments);
    EXPECT_GT(proofs, 200);
    EXPECT_GT(onlyAsQuad, 50);
}
