// The error-bound AOVs of the cut methods (integrator/cut_options.h cutBoundAovs) and the cut
// heap's handling of non-finite bounds and estimates and of deferred keys (integrator/
// cut_heap.h).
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
    EXPECT_EQ(h.unbounded(), 0u);
    h.clear();
    EXPECT_EQ(h.nonFinite(), 0u);
}

// A bound of +inf (a gather point inside a cluster's box) is a bound, not a defect: it is
// counted apart from the NaN ones, refined first, and never exact.
TEST(CutHeap, InfiniteBoundsAreCountedAsUnboundedNotAsDefects) {
    integrator::CutHeap<E> h;
    h.clear();
    h.add({0.5f, Rgb(0.25f)});
    h.add({std::numeric_limits<float>::infinity(), Rgb(0.5f)});
    h.add({-std::numeric_limits<float>::infinity(), Rgb(0.125f)});  // not a bound: a defect
    EXPECT_EQ(h.unbounded(), 1u);
    EXPECT_EQ(h.nonFinite(), 1u);
    const E top = h.pop();
    EXPECT_EQ(top.key, std::numeric_limits<float>::max());
    EXPECT_TRUE(top.est.r == 0.5f || top.est.r == 0.125f);
    h.clear();
    EXPECT_EQ(h.unbounded(), 0u);
}

namespace {
/// A node of a random binary "tree" for the heap trials: its own key, a deferred key at least
/// as large, and its estimate, all drawn from the node's id (children of i: 2i + 1, 2i + 2).
struct TrialNode {
    float key;
    Rgb est;
    uint32_t id;
};
TrialNode trialNode(uint64_t seed, uint32_t id, float parentKey, float* deferredKey) {
    Rng r(streamSeed(seed, id));
    TrialNode n;
    n.id = id;
    // A child's own bound is a random share of its parent's; about one in twenty is exactly 0,
    // and leaves (depth 12) are exact.
    const bool leaf = id >= (1u << 12) - 1;
    n.key = leaf || r.uniform() < 0.05f ? 0.f : parentKey * (0.2f + 0.75f * r.uniform());
    n.est = Rgb(n.key * r.uniform(), n.key * r.uniform(), n.key * r.uniform()) + Rgb(1e-3f);
    // The deferred key: mostly above the own key (up to 3× it), sometimes below it (a tighter
    // bound of another make), exactly it, or infinite.
    const float u = r.uniform();
    *deferredKey = u < 0.05f  ? std::numeric_limits<float>::infinity()
                   : u < 0.1f ? n.key
                   : u < 0.3f ? n.key * (0.5f + 0.5f * r.uniform())
                              : n.key * (1.f + 2.f * r.uniform());
    return n;
}
}  // namespace

TEST(CutHeap, DeferredKeysRefineTheSameNodesInTheSameOrder) {
    // The same random refinement run twice: every node keyed up front by min(deferred, own),
    // and every child's key deferred (its own bound asked for only at the top). They must pop
    // the same nodes in the same order and stop at the same cut; the deferred run must ask for
    // fewer own bounds than it adds nodes under the max-bound rules.
    for (integrator::StopRule rule :
         {integrator::StopRule::Pixel, integrator::StopRule::Max, integrator::StopRule::Rss}) {
        for (uint64_t seed = 0; seed < 40; ++seed) {
            integrator::CutStop stop;
            stop.rule = rule;
            stop.threshold = 0.002f * static_cast<float>(1 + seed % 5);
            stop.pixelFraction = 0.25f;
            stop.maxCut = seed % 7 == 0 ? 60 : 0;
            std::vector<uint32_t> order[2];
            Rgb estimate[2];
            size_t size[2] = {0, 0}, own = 0, added = 0;
            // A node's own key is drawn from its parent's own key: the chain from the root.
            auto ownKeyOf = [&](uint32_t id) {  // the parent's own key of node id
                std::vector<uint32_t> path;
                for (uint32_t i = id; i > 0; i = (i - 1) / 2) path.push_back((i - 1) / 2);
                float k = 10.f, d;
                for (auto it = path.rbegin(); it != path.rend(); ++it)
                    k = trialNode(seed, *it, k, &d).key;
                return k;
            };
            for (int deferred = 0; deferred < 2; ++deferred) {
                integrator::CutHeap<TrialNode> h;
                h.clear(Rgb(0.5f));
                float unused;
                h.add(trialNode(seed, 0, 10.f, &unused));  // the root's key is its own
                auto ownBound = [&](TrialNode& n) {
                    ++own;
                    float d;
                    return trialNode(seed, n.id, ownKeyOf(n.id), &d).key;
                };
                while (!h.done(stop, ownBound)) {
                    const TrialNode n = h.pop();
                    order[deferred].push_back(n.id);
                    for (uint32_t c : {2 * n.id + 1, 2 * n.id + 2}) {
                        float d;
                        TrialNode child = trialNode(seed, c, ownKeyOf(c), &d);
                        if (deferred) {
                            ++added;
                            child.key = d;
                            h.addDeferred(child);
                        } else {
                            child.key = std::min(child.key, d);
                            h.add(child);
                        }
                    }
                }
                estimate[deferred] = h.estimate();
                size[deferred] = h.size();
                EXPECT_EQ(h.nonFinite(), 0u);
            }
            ASSERT_EQ(order[0], order[1])
                << "rule " << integrator::stopRuleName(rule) << " seed " << seed;
            EXPECT_EQ(size[0], size[1]);
            EXPECT_NEAR(estimate[0].r, estimate[1].r, 1e-5f * estimate[0].r);
            if (rule != integrator::StopRule::Rss && added > 100) {
                EXPECT_LT(own, added);
            }
        }
    }
}

namespace {
struct VarEntry {
    float key;
    Rgb est;
    float rho;
};
}  // namespace

TEST(CutHeap, VarianceRuleStopsOnThePixelRuleAndTheCutsVariance) {
    // The variance rule (integrator/cut_rule.h): the pixel rule's test, then z² Σ ρ ub² ≤
    // (τ · total)². The heap keeps Σ ρ ub² over its nodes as they come and go.
    integrator::CutStop stop;
    stop.rule = integrator::StopRule::Variance;
    stop.threshold = 0.02f;
    stop.pixelFraction = 0.25f;
    stop.maxCut = 0;
    // The rule alone.
    EXPECT_FALSE(stop.done(0.006f, 0.0, 0.0, 1.f, 10));  // a bound above τ/4 of the total
    EXPECT_TRUE(stop.done(0.005f, 0.0, 0.0, 1.f, 10));
    const double limit = 0.02 / integrator::kVarianceZ;
    EXPECT_TRUE(stop.done(0.005f, 1.0, limit * limit * 0.999, 1.f, 10));
    EXPECT_FALSE(stop.done(0.005f, 1.0, limit * limit * 1.001, 1.f, 10));
    EXPECT_FALSE(stop.done(0.005f, 0.0, std::numeric_limits<double>::quiet_NaN(), 1.f, 10));
    EXPECT_TRUE(stop.needsExactSum(0.005f, 0.0, 0.0, 1.f, 10));
    // Through the heap: 100 nodes of bound 0.004 (below τ/4) and ρ ¼ hold
    // Σ ρ ub² = 100 · ¼ · 0.004² = 4e-4, above limit² ≈ 6.03e-5 for a total of 1.
    integrator::CutHeap<VarEntry> h;
    h.clear();
    for (int i = 0; i < 100; ++i) h.add({0.004f, Rgb(0.01f), 0.25f});
    EXPECT_FALSE(h.done(stop));
    // 90 of them popped, each replaced by an exact node: the ten left hold
    // 10 · ¼ · 1.6e-5 = 4e-5 ≤ 6.03e-5 (the total is still 1): done.
    for (int i = 0; i < 90; ++i) {
        (void)h.pop();
        h.add({0.f, Rgb(0.01f), 0.f});
    }
    EXPECT_TRUE(h.done(stop));
    // Six more nodes of ρ ½ add 6 · ½ · 1.6e-5 = 4.8e-5: 8.8e-5, no longer done.
    for (int i = 0; i < 6; ++i) h.add({0.004f, Rgb(0.f), 0.5f});
    EXPECT_FALSE(h.done(stop));
}
