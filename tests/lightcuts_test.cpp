// Lightcuts against the brute-force reference over the same light and gather points:
//  - an exhaustive cut (threshold 0, no cap) equals brute force to float precision;
//  - at the defaults, at least 99% of pixels are within 2% (with a small absolute floor);
//    the paper's stop rule (--stop-rule max) leaves pixel errors of a few τ;
//  - identical images for 1 and 2 threads.

#include <gtest/gtest.h>

#include <algorithm>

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
    // At the defaults (τ = 0.02, the pixel rule: every cluster bound within τ/4 of the total) at
    // least 99% of pixels are within 2% of brute force. The paper's rule (every bound within τ)
    // leaves pixel errors of 2-4 τ: the errors of the many clusters near the threshold add up
    // (integrator/cut_rule.h, docs/lightcuts.md "Accuracy").
    for (float roughness : {0.1f, 0.3f, 1.f}) {
        auto p = test::prepare(manyLightScene(2000, roughness), 32, 24, 1, 256, 3);
        PixelCounters cb, cl, cp;
        image::Image ref = test::renderWith(p, "brute", {}, &cb);
        image::Image lc = test::renderWith(p, "lightcuts", {}, &cl);
        image::CompareResult c = compare(lc, ref, 0.02, 1e-3);
        integrator::MethodOptions paper;
        paper.set("stop-rule", "max");
        image::Image lp = test::renderWith(p, "lightcuts", paper, &cp);
        image::CompareResult p2 = compare(lp, ref, 0.02, 1e-3), p6 = compare(lp, ref, 0.06, 1e-3);
        std::cout << "roughness " << roughness << ": defaults " << 100 * c.fractionWithin()
                  << "% within 2%; rule max: " << 100 * p2.fractionWithin() << "% within 2%, "
                  << 100 * p6.fractionWithin() << "% within 6%\n";
        EXPECT_GE(c.fractionWithin(), 0.99) << "roughness " << roughness;
        EXPECT_GE(p2.fractionWithin(), 0.6) << "roughness " << roughness;
        EXPECT_GE(p6.fractionWithin(), 0.99) << "roughness " << roughness;
        // Far cheaper than brute force either way.
        EXPECT_LT(cl.shadowRays * 2, cb.shadowRays) << "roughness " << roughness;
        EXPECT_LT(cp.shadowRays * 4, cb.shadowRays) << "roughness " << roughness;
        EXPECT_GT(cl.cutSize, cp.cutSize) << "roughness " << roughness;
    }
}

TEST(Lightcuts, RssStopRuleMeetsTwoPercent) {
    // With the root-sum-square rule (integrator/cut_rule.h) at the default τ, at least 99% of
    // pixels are within 2% of brute force; its cuts are larger than the paper's rule's.
    auto p = test::prepare(manyLightScene(2000, 0.3f), 32, 24, 1, 256, 3);
    PixelCounters cb, cr, cm;
    image::Image ref = test::renderWith(p, "brute", {}, &cb);
    integrator::MethodOptions rss;
    rss.set("stop-rule", "rss");
    image::Image lc = test::renderWith(p, "lightcuts", rss, &cr);
    integrator::MethodOptions paper;
    paper.set("stop-rule", "max");
    image::Image lm = test::renderWith(p, "lightcuts", paper, &cm);
    image::CompareResult c = compare(lc, ref, 0.02, 1e-3);
    std::cout << "rss: " << 100 * c.fractionWithin() << "% within 2%, cut " << cr.cutSize / 768.0
              << " (rule max: " << cm.cutSize / 768.0 << ")\n";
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
    integrator::MethodOptions rss;
    rss.set("stop-rule", "rss");
    rss.set("max-cut", int64_t{0});
    for (const char* m : {"lightcuts", "mdlc"}) {
        image::CompareResult c = compare(test::renderWith(p, m, rss), ref, 0.02, 1e-3);
        EXPECT_GE(c.fractionWithin(), 0.99) << m;
        EXPECT_LT(c.maxRelError, 0.1) << m;
    }
}

/// A floor under 8,000 point lights, with a layer of small floating panels between them that
/// shadow the floor everywhere: visibility flips inside most clusters of a cut, as on the
/// benchmark's floating panels (docs/benchmarks.md), so the pixel rule falls short there.
scene::SceneDesc shadowedByPanelsScene() {
    scene::SceneDesc d;
    const int floorM = test::addMaterial(d, Rgb(0.6f), 0.f, 0.8f);
    const int panelM = test::addMaterial(d, Rgb(0.4f, 0.45f, 0.5f), 0.f, 0.6f);
    const glm::quat up = glm::angleAxis(-kPi / 2, vec3(1, 0, 0));
    test::addQuad(d, 4.f, 4.f, floorM, vec3(0.f), up);
    Rng rng(11);
    for (int i = 0; i < 90; ++i)
        test::addQuad(d, 0.12f + 0.1f * rng.uniform(), 0.12f + 0.1f * rng.uniform(), panelM,
                      vec3(5.f * rng.uniform() - 2.5f, 0.6f + 0.8f * rng.uniform(),
                           5.f * rng.uniform() - 2.5f),
                      up);
    for (int i = 0; i < 8000; ++i) {
        scene::PunctualLightDesc l;
        l.intensity = 0.00025f + 0.001f * rng.uniform();
        test::addLight(d, l,
                       vec3(5.f * rng.uniform() - 2.5f, 1.8f + 0.6f * rng.uniform(),
                            5.f * rng.uniform() - 2.5f));
    }
    test::addPerspectiveCamera(d, 0.8f, vec3(0.f, 1.4f, 2.2f), vec3(0.f, 0.f, -0.2f));
    return d;
}

TEST(Lightcuts, VarianceStopRuleMeetsTwoPercentWhereShadowsFlipInsideClusters) {
    // The variance rule (integrator/cut_rule.h) holds 99% of pixels within 2% where the pixel
    // rule, whose bounds ignore visibility, does not; on a scene without such shadows it stops
    // about where the pixel rule does. Uncapped, as the benchmark measures it.
    auto p = test::prepare(shadowedByPanelsScene(), 24, 18, 1, 0, 3);
    PixelCounters cb, cp, cv, cr;
    const image::Image ref = test::renderWith(p, "brute", {}, &cb);
    integrator::MethodOptions pixel, variance, rss;
    pixel.set("stop-rule", std::string("pixel"));
    pixel.set("max-cut", int64_t{0});
    variance.set("stop-rule", "variance");
    variance.set("max-cut", int64_t{0});
    rss.set("stop-rule", "rss");
    rss.set("max-cut", int64_t{0});
    const image::CompareResult c0 = compare(test::renderWith(p, "lightcuts", pixel, &cp), ref, 0.02,
                                            1e-3),
                               cV = compare(test::renderWith(p, "lightcuts", variance, &cv), ref,
                                            0.02, 1e-3),
                               cR = compare(test::renderWith(p, "lightcuts", rss, &cr), ref, 0.02,
                                            1e-3);
    std::cout << "shadowed: pixel " << 100 * c0.fractionWithin() << "% within 2% at "
              << cp.pairsEvaluated / 432.0 << " pairs/px; variance " << 100 * cV.fractionWithin()
              << "% at " << cv.pairsEvaluated / 432.0 << "; rss " << 100 * cR.fractionWithin()
              << "% at " << cr.pairsEvaluated / 432.0 << " (brute force "
              << cb.pairsEvaluated / 432.0 << ")\n";
    EXPECT_LT(c0.fractionWithin(), 0.99);  // the scene does what it is for
    EXPECT_GE(cV.fractionWithin(), 0.99);
    EXPECT_GT(cv.pairsEvaluated, cp.pairsEvaluated);
    EXPECT_LT(cv.pairsEvaluated, cr.pairsEvaluated);  // cheaper than the rss rule
    EXPECT_LT(cv.shadowRays * 2, cb.shadowRays);

    // MDLC's pairs keep their ratios the same way (mdlc/product_cut.cpp): one cut per pixel of
    // 4 gather points.
    {
        auto m = test::prepare(shadowedByPanelsScene(), 16, 12, 4, 0, 3);
        PixelCounters mp, mv;
        const image::Image mref = test::renderWith(m, "brute");
        const image::CompareResult m0 =
            compare(test::renderWith(m, "mdlc", pixel, &mp), mref, 0.02, 1e-3);
        const image::CompareResult mV =
            compare(test::renderWith(m, "mdlc", variance, &mv), mref, 0.02, 1e-3);
        std::cout << "shadowed, mdlc at 4 gather points: pixel " << 100 * m0.fractionWithin()
                  << "% within 2% at " << mp.pairsEvaluated / 192.0 << " pairs/px; variance "
                  << 100 * mV.fractionWithin() << "% at " << mv.pairsEvaluated / 192.0 << "\n";
        EXPECT_GE(mV.fractionWithin(), 0.99);
        EXPECT_GE(mV.fractionWithin(), m0.fractionWithin());
        EXPECT_GT(mv.pairsEvaluated, mp.pairsEvaluated);
    }

    // Without such shadows: the variance rule's cuts stay near the pixel rule's.
    auto q = test::prepare(manyLightScene(2000, 0.3f), 24, 18, 1, 256, 3);
    PixelCounters qp, qv;
    (void)test::renderWith(q, "lightcuts", pixel, &qp);
    const image::Image qref = test::renderWith(q, "brute");
    const image::CompareResult qc =
        compare(test::renderWith(q, "lightcuts", variance, &qv), qref, 0.02, 1e-3);
    std::cout << "unshadowed: variance " << 100 * qc.fractionWithin() << "% within 2% at "
              << qv.pairsEvaluated / 432.0 << " pairs/px (pixel rule " << qp.pairsEvaluated / 432.0
              << ")\n";
    EXPECT_GE(qc.fractionWithin(), 0.99);
    EXPECT_LT(qv.pairsEvaluated, qp.pairsEvaluated * 3 / 2);
}

TEST(Lightcuts, StddevAovCoversTheErrorItEstimates) {
    // The stddev AOV (integrator/cut_options.h) is the variance rule's σ̂ of each pixel: how
    // often the actual error against brute force is within 2.576 σ̂ (what a normal error would
    // be 99% of the time), under the pixel rule (larger errors, the estimate not steering the
    // stop) and the variance rule, on the shadowed scene and the unshadowed one, for both cut
    // methods. The estimate is a heuristic (cut_rule.h); the test holds it to what was measured.
    struct Case {
        const char* name;
        scene::SceneDesc desc;
        int spp;
    };
    Case cases[] = {{"shadowed", shadowedByPanelsScene(), 1},
                    {"unshadowed", manyLightScene(2000, 0.3f), 1}};
    for (Case& c : cases) {
        auto p = test::prepare(std::move(c.desc), 24, 18, c.spp, 256, 3);
        const image::Image ref = test::renderWith(p, "brute");
        for (const char* method : {"lightcuts", "mdlc"})
            for (const char* rule : {"pixel", "variance"}) {
                integrator::MethodOptions o;
                o.set("stop-rule", std::string(rule));
                const image::Image img = test::renderWith(p, method, o, nullptr, {}, std::nullopt,
                                                          {"stddev", "stddev_rel"});
                const int cs = img.channelIndex("stddev"), cr = img.channelIndex("stddev_rel");
                ASSERT_GE(cs, 0);
                ASSERT_GE(cr, 0);
                int covered = 0, n = 0;
                std::vector<double> ratios;
                for (int y = 0; y < img.height(); ++y)
                    for (int x = 0; x < img.width(); ++x) {
                        auto lum = [](const image::Image& im, int px, int py) {
                            return Rgb(im.at(px, py, 0), im.at(px, py, 1), im.at(px, py, 2))
                                .luminance();
                        };
                        const double err = std::abs(lum(img, x, y) - lum(ref, x, y));
                        const double sd = img.at(x, y, cs);
                        ++n;
                        covered += err <= 2.576 * sd + 1e-6;
                        if (sd > 0) ratios.push_back(err / sd);
                    }
                std::sort(ratios.begin(), ratios.end());
                const double median = ratios.empty() ? 0 : ratios[ratios.size() / 2];
                std::cout << c.name << " " << method << " " << rule << ": " << 100.0 * covered / n
                          << "% of pixels within 2.576 stddev, median "
                          << "|error|/stddev " << median << "\n";
                // Measured: 99.3-100% covered, medians 0.40-0.56 (a normal error's median
                // |z| is 0.674: σ̂ errs a little high, as its ρ inheritance does).
                EXPECT_GE(covered, n * 98 / 100) << c.name << " " << method << " " << rule;
                EXPECT_GT(median, 0.2) << c.name << " " << method << " " << rule;
                EXPECT_LT(median, 1.0) << c.name << " " << method << " " << rule;
            }
    }
}

TEST(Lightcuts, GatherPointsNoLightReachesDoNotRefineToTheCap) {
    // A grid of emissive panels facing down, seen from above: the camera sees their backs, in
    // the plane of every light point. No light reaches them (estimate 0) and their bounds keep
    // a float slack; with the cut's radiance floor (integrator/cut_heap.h) they stop at once
    // instead of refining to the 1000-node cap. A floor below gets light through the narrow
    // gaps.
    scene::SceneDesc d;
    const int panel = test::addMaterial(d, Rgb(0.f), 0.f, 1.f, Rgb(4.f));
    const int floorM = test::addMaterial(d, Rgb(0.6f), 0.f, 0.8f);
    const glm::quat down = glm::angleAxis(kPi / 2, vec3(1, 0, 0));  // +Z to −Y
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            test::addQuad(d, 0.24f, 0.24f, panel, vec3(-1.25f + 0.5f * i, 1.f, -1.25f + 0.5f * j),
                          down);
    test::addQuad(d, 3.f, 3.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    test::addPerspectiveCamera(d, 0.8f, vec3(0.3f, 4.f, 0.2f), vec3(0.f));
    auto p = test::prepare(std::move(d), 24, 24, 1, 2000, 7);
    PixelCounters cb, cl;
    image::Image ref = test::renderWith(p, "brute", {}, &cb);
    image::Image lc = test::renderWith(p, "lightcuts", {}, &cl);
    // Pixels that show a panel's back are black (up to rounding) in the reference and in the
    // cut.
    int backs = 0;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x)
            if (ref.at(x, y, 1) < 1e-6f) {
                ++backs;
                EXPECT_LT(lc.at(x, y, 1), 1e-6f) << x << "," << y;
            }
    EXPECT_GT(backs, 400);
    const double cutPerPixel = cl.cutSize / (24.0 * 24.0);
    std::cout << backs << " of 576 pixels on the panels' backs; average cut " << cutPerPixel
              << "\n";
    // Refined to the cap, the backs alone would average more than 400 × 1000 / 576 ≈ 690.
    EXPECT_LT(cutPerPixel, 100.0);
    EXPECT_GE(compare(lc, ref, 0.02, 1e-3).fractionWithin(), 0.99);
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

TEST(Lightcuts, StopBiasOverRepresentativeSeedsAgainstBruteForce) {
    // A cut's estimate is unbiased for a fixed cut; stopping on the running estimate is not
    // (a cut that happens to draw high stops sooner). Its size, measured: the image's total over
    // K renders that differ only in the representatives' seed, against brute force (grey
    // lights, so the colour caveat of docs/lightcuts.md does not apply), at the defaults and at
    // the paper's rule with coarse thresholds, and there with --fresh-estimates (each final
    // node estimated again from a fresh representative, independent of the stop). Printed for
    // docs/lightcuts.md ("Stop bias"); the assertions are only that the defaults' bias, and the
    // fresh estimates' at the coarsest threshold, are within 0.5% plus three standard errors.
    auto p = test::prepare(test::manyLightTestScene({600, 0.3f, true, true}), 16, 12, 1, 64, 4);
    const image::Image ref = test::renderWith(p, "brute");
    double refSum = 0;
    for (float v : ref.pixels) refSum += v;
    struct Setting {
        const char* name;
        const char* rule;
        double threshold;
        const char* fresh;
    };
    for (const Setting& s :
         {Setting{"defaults", "pixel", 0.02, "off"}, Setting{"max 0.1", "max", 0.1, "off"},
          Setting{"max 0.3", "max", 0.3, "off"}, Setting{"max 0.3 fresh", "max", 0.3, "on"}}) {
        integrator::MethodOptions o;
        o.set("stop-rule", s.rule);
        o.set("threshold", s.threshold);
        o.set("fresh-estimates", s.fresh);
        const int K = 48;
        double sum = 0, sumSq = 0;
        for (int k = 0; k < K; ++k) {
            const image::Image img = test::renderWith(p, "lightcuts", o, nullptr, {}, 500u + k);
            double t = 0;
            for (float v : img.pixels) t += v;
            const double rel = t / refSum - 1.0;
            sum += rel;
            sumSq += rel * rel;
        }
        const double bias = sum / K;
        const double se = std::sqrt(std::max(0.0, sumSq / K - bias * bias) / (K - 1));
        std::printf(
            "[ stop_bias ] lightcuts %s: image total %+.3f%% of brute force (standard "
            "error %.3f%%, %d seeds)\n",
            s.name, 100 * bias, 100 * se, K);
        if (std::string(s.name) == "defaults" || std::string(s.fresh) == "on") {
            EXPECT_LT(std::abs(bias), 0.005 + 3 * se) << s.name;
        }
    }
}
