// The error-bound AOVs of the cut methods (integrator/cut_options.h cutBoundAovs) and the cut
// heap's handling of non-finite bounds and estimates (integrator/cut_heap.h).
//
// `bound` is the luminance of the bounds left in a pixel's final cut(s). Where no light of a
// pixel is blocked, each remaining cluster's estimate and exact contribution both lie in
// [0, its bound] per channel, so |estimate − exact| is at most the bound: checked here against
// brute force over the same gather points and light points, on an open scene (nothing between
// the floor and the lights) with point and spot lights and a glossy floor.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/sampling.h"
#include "integrator/cut_heap.h"
#include "support/desc_builder.h"

using namespace mdlc;

namespace {

scene::SceneDesc openScene() {
    scene::SceneDesc d;
    const int floorM = test::addMaterial(d, Rgb(0.7f, 0.6f, 0.5f), 0.f, 0.35f);
    test::addQuad(d, 3.f, 3.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    Rng rng(11);
    for (int i = 0; i < 600; ++i) {
        scene::PunctualLightDesc l;
        l.color = Rgb(0.3f + 0.7f * rng.uniform(), 0.3f + 0.7f * rng.uniform(),
                      0.3f + 0.7f * rng.uniform());
        l.intensity = 0.02f + 0.05f * rng.uniform();
        vec3 p(6.f * rng.uniform() - 3.f, 0.3f + 2.f * rng.uniform(), 6.f * rng.uniform() - 3.f);
        if (i % 5 == 0) {
            l.type = scene::PunctualType::Spot;
            l.outerConeAngle = 0.6f;
            l.innerConeAngle = 0.3f;
            test::addLight(d, l, p, vec3(0.f, -1.f, 0.f));
        } else {
            test::addLight(d, l, p);
        }
    }
    test::addPerspectiveCamera(d, 0.9f, vec3(0.f, 2.5f, 3.5f), vec3(0.f));
    return d;
}

float lum(const image::Image& img, int x, int y) {
    return Rgb(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)).luminance();
}

}  // namespace

TEST(BoundAov, AtLeastTheErrorWhereNoLightIsBlocked) {
    auto p = test::prepare(openScene(), 20, 16, 4, 16, 3);
    const image::Image ref = test::renderWith(p, "brute");
    for (const std::string method : {"lightcuts", "mdlc"}) {
        SCOPED_TRACE(method);
        const image::Image img =
            test::renderWith(p, method, {}, nullptr, {}, std::nullopt, {"bound", "bound_rel"});
        const int cb = img.channelIndex("bound"), cr = img.channelIndex("bound_rel");
        ASSERT_GE(cb, 0);
        ASSERT_GE(cr, 0);
        int withBound = 0, pixels = 0;
        double meanRel = 0;
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x) {
                const float bound = img.at(x, y, cb),
                            err = std::abs(lum(img, x, y) - lum(ref, x, y));
                ++pixels;
                withBound += bound > 0.f;
                meanRel += img.at(x, y, cr);
                // Float rounding of the sums: 1e-5 relative.
                EXPECT_GE(bound * (1.f + 1e-5f) + 1e-7f, err) << x << "," << y;
                EXPECT_NEAR(img.at(x, y, cr), bound / std::max(lum(img, x, y), 1e-5f),
                            1e-5f * img.at(x, y, cr) + 1e-9f);
            }
        // The cuts stopped at a threshold: most pixels keep clusters. What they promise is far
        // looser than the threshold (the bounds assume the worst of every cluster at once:
        // 0.3 of the pixel for lightcuts and 0.5 for MDLC here, measured), but finite.
        EXPECT_GT(withBound, pixels / 2);
        std::cout << method << ": mean bound_rel " << meanRel / pixels << "\n";
        EXPECT_TRUE(std::isfinite(meanRel));
    }
}

TEST(BoundAov, ZeroForAnExhaustiveCut) {
    auto p = test::prepare(openScene(), 8, 6, 2, 16, 3);
    for (const std::string method : {"lightcuts", "mdlc"}) {
        const image::Image img = test::renderWith(p, method, test::exhaustiveOptions(), nullptr, {},
                                                  std::nullopt, {"bound"});
        const int cb = img.channelIndex("bound");
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x) EXPECT_EQ(img.at(x, y, cb), 0.f) << method;
    }
}

namespace {
struct E {
    float key;
    Rgb est;
};
}  // namespace

TEST(CutHeap, NonFiniteBoundsAreRefinedFirstAndNeverExact) {
    integrator::CutHeap<E> h;
    h.clear();
    h.add({0.f, Rgb(1.f)});                                       // exact
    h.add({0.5f, Rgb(0.25f)});                                    // inexact
    h.add({std::numeric_limits<float>::quiet_NaN(), Rgb(0.5f)});  // a NaN bound
    h.add({0.1f, Rgb(std::numeric_limits<float>::infinity())});   // an infinite estimate
    EXPECT_EQ(h.nonFinite(), 2u);
    EXPECT_EQ(h.size(), 4u);
    // The NaN-bound node is not exact: it is the first to be refined.
    const E top = h.pop();
    EXPECT_EQ(top.key, std::numeric_limits<float>::max());
    EXPECT_EQ(top.est.r, 0.5f);
    // The infinite estimate was dropped; the rest sums as given.
    EXPECT_FLOAT_EQ(h.estimate().r, 1.25f);
    EXPECT_FLOAT_EQ(h.boundLeft(), 0.6f);
    h.clear();
    EXPECT_EQ(h.nonFinite(), 0u);
}
