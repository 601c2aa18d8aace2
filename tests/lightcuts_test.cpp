// Lightcuts against the brute-force reference over the same light and gather points:
//  - an exhaustive cut (threshold 0, no cap) equals brute force to float precision;
//  - at the defaults, at least 99% of pixels are within 2% (with a small absolute floor);
//  - identical images for 1 and 2 threads.

#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include "core/sampling.h"
#include "image/compare.h"
#include "support/desc_builder.h"

using namespace mdlc;

namespace {

/// Floor, two boxes (one glossy metal, one glossy dielectric), a back wall; lit by many small
/// point lights, a spot, an emissive quad (area samples) and a directional light.
scene::SceneDesc manyLightScene(int numPoints, float roughness) {
    return test::manyLightTestScene({numPoints, roughness, true, false});
}

/// Per-channel comparison with an absolute floor for near-black pixels (image/compare.h).
image::CompareResult compare(const image::Image& a, const image::Image& ref, double rel,
                             double absFloor) {
    return image::compareImages(a, ref, {rel, absFloor});
}

}  // namespace

TEST(Lightcuts, ExhaustiveCutEqualsBruteForce) {
    for (float roughness : {0.1f, 0.5f, 1.f}) {
        auto p = test::prepare(manyLightScene(200, roughness), 24, 18, 2, 64, 5);
        ASSERT_GT(p.lights.omni.size(), 100u);
        ASSERT_GT(p.lights.oriented.size(), 60u);  // 64 area samples + the spot
        ASSERT_EQ(p.lights.directional.size(), 1u);
        PixelCounters cb, cl;
        image::Image ref = test::renderWith(p, "brute", {}, &cb);
        image::CompareResult c = test::compareExhaustive(p, "lightcuts", ref, &cl);
        EXPECT_EQ(c.fractionWithin(), 1.0)
            << "roughness " << roughness << " max rel " << c.maxRelError;
        EXPECT_LT(c.maxRelError, 1e-4);
        // Clusters whose bound is exactly zero (behind the surface, facing away) are summed
        // without evaluation, so never more evaluations than brute force has pairs.
        EXPECT_LE(cl.pairsEvaluated, cb.pairsEvaluated);
        EXPECT_GT(cl.pairsEvaluated, cb.pairsEvaluated / 2);
    }
}

TEST(Lightcuts, ErrorAgainstBruteForceAtTheThreshold) {
    // The Weber criterion bounds each cluster's error by τ × the total; the pixel error adds the
    // errors of the clusters near the threshold, so it is of the order of τ, not far below it
    // (docs/lightcuts.md has the measurements). Measured here: at τ = 0.02 most pixels are within
    // 2% and nearly all within 3τ; at τ = 0.005 at least 99% are within 2%.
    for (float roughness : {0.1f, 0.3f, 1.f}) {
        auto p = test::prepare(manyLightScene(2000, roughness), 32, 24, 1, 256, 3);
        PixelCounters cb, cl, cs;
        image::Image ref = test::renderWith(p, "brute", {}, &cb);
        image::Image lc = test::renderWith(p, "lightcuts", {}, &cl);
        image::CompareResult c2 = compare(lc, ref, 0.02, 1e-3), c6 = compare(lc, ref, 0.06, 1e-3);
        std::cout << "roughness " << roughness << ": tau 0.02: " << 100 * c2.fractionWithin()
                  << "% within 2%, " << 100 * c6.fractionWithin() << "% within 6%; ";
        EXPECT_GE(c2.fractionWithin(), 0.6) << "roughness " << roughness;
        EXPECT_GE(c6.fractionWithin(), 0.99) << "roughness " << roughness;
        integrator::IntegratorOptions strict;
        strict.threshold = 0.005f;
        image::Image lcs = test::renderWith(p, "lightcuts", strict, &cs);
        image::CompareResult s2 = compare(lcs, ref, 0.02, 1e-3);
        std::cout << "tau 0.005: " << 100 * s2.fractionWithin() << "% within 2%\n";
        EXPECT_GE(s2.fractionWithin(), 0.99) << "roughness " << roughness;
        // Far cheaper than brute force even so.
        EXPECT_LT(cl.shadowRays * 4, cb.shadowRays) << "roughness " << roughness;
        EXPECT_LT(cs.shadowRays * 2, cb.shadowRays) << "roughness " << roughness;
    }
}

TEST(Lightcuts, RssStopRuleMeetsTwoPercent) {
    // With the root-sum-square rule (integrator/cut_rule.h) at the default τ, at least 99% of
    // pixels are within 2% of brute force.
    auto p = test::prepare(manyLightScene(2000, 0.3f), 32, 24, 1, 256, 3);
    PixelCounters cb, cr, cm;
    image::Image ref = test::renderWith(p, "brute", {}, &cb);
    integrator::IntegratorOptions rss;
    rss.stopRule = integrator::StopRule::Rss;
    image::Image lc = test::renderWith(p, "lightcuts", rss, &cr);
    image::Image lm = test::renderWith(p, "lightcuts", {}, &cm);
    image::CompareResult c = compare(lc, ref, 0.02, 1e-3);
    std::cout << "rss: " << 100 * c.fractionWithin() << "% within 2%, cut " << cr.cutSize / 768.0
              << " (max rule: " << cm.cutSize / 768.0 << ")\n";
    EXPECT_GE(c.fractionWithin(), 0.99);
    EXPECT_GT(cr.cutSize, cm.cutSize);  // stricter, so larger cuts
    EXPECT_LT(cr.shadowRays * 2, cb.shadowRays);
}

TEST(Lightcuts, RssStopRuleWithInfiniteBounds) {
    // Lights hovering just above the floor: floor points lie inside light clusters' boxes,
    // whose bounds are +inf until refined. The rss rule's running sum must not be fooled by
    // infinite bounds leaving the cut (an inf − inf once stopped cuts at two nodes).
    scene::SceneDesc d;
    int floorM = test::addMaterial(d, Rgb(0.6f), 0.f, 0.8f);
    test::addQuad(d, 3.f, 3.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    Rng rng(2);
    for (int i = 0; i < 800; ++i) {
        scene::PunctualLightDesc l;
        l.intensity = 0.002f + 0.01f * rng.uniform();
        test::addLight(d, l,
                       vec3(5.f * rng.uniform() - 2.5f, -0.25f + 0.75f * rng.uniform(),
                            5.f * rng.uniform() - 2.5f));
    }
    test::addPerspectiveCamera(d, 0.9f, vec3(0.f, 2.f, 3.f), vec3(0.f));
    auto p = test::prepare(std::move(d), 24, 18, 1, 0, 4);
    image::Image ref = test::renderWith(p, "brute");
    integrator::IntegratorOptions rss;
    rss.stopRule = integrator::StopRule::Rss;
    rss.maxCut = 0;
    for (const char* m : {"lightcuts", "mdlc"}) {
        image::CompareResult c = compare(test::renderWith(p, m, rss), ref, 0.02, 1e-3);
        EXPECT_GE(c.fractionWithin(), 0.99) << m;
        EXPECT_LT(c.maxRelError, 0.1) << m;
    }
}

TEST(Lightcuts, IdenticalForOneAndTwoThreads) {
    auto p = test::prepare(manyLightScene(300, 0.3f), 20, 16, 2, 64, 9);
    image::Image one, two;
    tbb::task_arena(1).execute([&] { one = test::renderWith(p, "lightcuts"); });
    tbb::task_arena(2).execute([&] { two = test::renderWith(p, "lightcuts"); });
    ASSERT_EQ(one.pixels.size(), two.pixels.size());
    EXPECT_EQ(0,
              std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(float)));
}
