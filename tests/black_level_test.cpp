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
    // MDLC at 4 gather points per pixel: --black-level 0.1 against 0 (the default).
    auto p = test::prepare(openingScene(), 32, 24, 4, 0, 3);
    const image::Image ref = test::renderWith(p, "brute");
    integrator::MethodOptions on;
    on.set("black-level", 0.1);
    PixelCounters cOn, cOff;
    const image::Image a = test::renderWith(p, "mdlc", on, &cOn);
    const image::Image b = test::renderWith(p, "mdlc", {}, &cOff);
    const double wa = image::compareImages(a, ref, {0.02, 1e-3}).fractionWithin();
    const double wb = image::compareImages(b, ref, {0.02, 1e-3}).fractionWithin();
    std::printf(
        "[ black_level ] mdlc pairs per pixel %.0f at 0.1, %.0f off; within 2%%: %.3f, "
        "%.3f; lit within 2%%: %.3f, %.3f\n",
        cOn.pairsEvaluated / 768.0, cOff.pairsEvaluated / 768.0, wa, wb, litWithin(a, ref, 0.02),
        litWithin(b, ref, 0.02));
    EXPECT_LE(cOn.pairsEvaluated, cOff.pairsEvaluated * 85 / 100);
    EXPECT_GE(wa, wb - 0.01);
    EXPECT_GE(litWithin(a, ref, 0.02), litWithin(b, ref, 0.02) - 0.01);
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
