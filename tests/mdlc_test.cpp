// Multidimensional lightcuts against brute force over the same gather and light points, and its
// pair bounds against exact pair sums.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include <tbb/task_arena.h>

#include "core/sampling.h"
#include "image/compare.h"
#include "integrator/pair_eval.h"
#include "light/light_sets.h"
#include "mdlc/gather_tree.h"
#include "mdlc/pair_bounds.h"
#include "support/desc_builder.h"

using namespace mdlc;

namespace {

scene::SceneDesc testScene(int numPoints, float roughness, bool grey = false) {
    return test::manyLightTestScene({numPoints, roughness, false, grey});
}

double fractionWithin(const image::Image& a, const image::Image& ref, double rel, double floor) {
    return image::compareImages(a, ref, {rel, floor}).fractionWithin();
}

}  // namespace

TEST(Mdlc, ExhaustiveCutEqualsBruteForceWithAntialiasingAndDepthOfField) {
    auto p = test::prepare(testScene(150, 0.3f), 16, 12, 8, 48, 4);
    p.camera.lensRadius = 0.05f;
    p.camera.focusDistance = 4.f;
    p.gather.filter = gather::PixelFilter::Gaussian;
    PixelCounters cb, cm;
    image::Image ref = test::renderWith(p, "brute", {}, &cb);
    const image::CompareResult c = test::compareExhaustive(p, "mdlc", ref, &cm);
    EXPECT_EQ(c.fractionWithin(), 1.0) << "max rel " << c.maxRelError;
    EXPECT_LE(cm.pairsEvaluated, cb.pairsEvaluated);
}

TEST(Mdlc, CheaperThanPerGatherPointLightcutsAtManySamples) {
    auto p = test::prepare(testScene(1000, 0.3f), 16, 12, 32, 128, 2);
    PixelCounters cl, cm, cb;
    image::Image ref = test::renderWith(p, "brute", {}, &cb);
    image::Image lc = test::renderWith(p, "lightcuts", {}, &cl);
    image::Image md = test::renderWith(p, "mdlc", {}, &cm);
    double fl = fractionWithin(lc, ref, 0.02, 1e-3), fm = fractionWithin(md, ref, 0.02, 1e-3);
    std::cout << "32 spp: lightcuts " << cl.pairsEvaluated / 192.0 << " pairs/px, " << 100 * fl
              << "% within 2%; mdlc " << cm.pairsEvaluated / 192.0 << " pairs/px, " << 100 * fm
              << "% within 2%\n";
    EXPECT_LT(cm.pairsEvaluated * 5, cl.pairsEvaluated);
    // At the defaults (the pixel rule, integrator/cut_rule.h) at least 99% of pixels are within
    // 2%, and 99.5% within 6%. A pixel's outcome is random (its gather points, the light points,
    // the trees' representatives), so the claim is a rate: p <= 1% outside 2%. One seed's 192
    // pixels cannot test it without a margin: at p = 1% they hold Binomial(192, 0.01) failures,
    // 1.9 on average, and "at least 99%" (at most one) would fail 57% of the time. So the
    // failures are pooled over 4 seeds (768 pixels, less correlated than one image's) and held
    // to the 99.9% quantile at the claimed rate: at p = 1%, P(X >= 18) < 0.001, so at most 17
    // outside 2%; at p = 0.5%, P(X >= 12) < 0.001, so at most 11 outside 6%. A regression to 3%
    // outside 2% still fails with probability 0.88, to 5% with 0.9999; to 2% outside 6%, 0.84
    // (the paper's rule below has 17% outside 2%). Measured over seeds 6..45: 27 of 7680 pixels
    // outside 2% (0.35%), none outside 6%; 7 of those 40 seeds had 2 or 3 of 192 outside 2%.
    int pixels = 0, outside2 = 0, outside6 = 0;
    auto countOutside = [&](const image::Image& img, const image::Image& r) {
        const image::CompareResult c2 = image::compareImages(img, r, {0.02, 1e-3});
        pixels += c2.pixels;
        outside2 += c2.pixels - c2.within;
        outside6 += c2.pixels - image::compareImages(img, r, {0.06, 1e-3}).within;
    };
    countOutside(md, ref);
    for (uint64_t seed = 3; seed <= 5; ++seed) {
        auto q = test::prepare(testScene(1000, 0.3f), 16, 12, 32, 128, seed);
        countOutside(test::renderWith(q, "mdlc"), test::renderWith(q, "brute"));
    }
    std::cout << "mdlc over 4 seeds: " << outside2 << " of " << pixels << " pixels outside 2%, "
              << outside6 << " outside 6%\n";
    ASSERT_EQ(pixels, 4 * 192);
    EXPECT_LE(outside2, 17);
    EXPECT_LE(outside6, 11);
    // With the paper's rule at τ = 0.02 the pixel error is a few τ (docs/lightcuts.md,
    // "Accuracy"): cheaper, and still far within 6%.
    integrator::MethodOptions paper;
    paper.set("stop-rule", "max");
    PixelCounters cp;
    image::Image mdp = test::renderWith(p, "mdlc", paper, &cp);
    const double fp = fractionWithin(mdp, ref, 0.02, 1e-3),
                 fp6 = fractionWithin(mdp, ref, 0.06, 1e-3);
    std::cout << "mdlc, rule max: " << cp.pairsEvaluated / 192.0 << " pairs/px, " << 100 * fp
              << "% within 2%, " << 100 * fp6 << "% within 6%\n";
    EXPECT_GE(fp6, 0.85);
    EXPECT_LT(cp.pairsEvaluated, cm.pairsEvaluated);
}

TEST(Mdlc, OneGatherPointPerPixelCostsWhatLightcutsDoes) {
    // At one gather point per pixel the MDLC cut is a lightcut: it takes lightcuts' per-cluster
    // fraction of the threshold (not the eighth that one cut over many gather points needs), so
    // it evaluates about as many pairs, and is as accurate.
    auto p = test::prepare(testScene(1000, 0.3f), 32, 24, 1, 128, 8);
    PixelCounters cl, cm;
    image::Image ref = test::renderWith(p, "brute");
    const double fl = fractionWithin(test::renderWith(p, "lightcuts", {}, &cl), ref, 0.02, 1e-3);
    const double fm = fractionWithin(test::renderWith(p, "mdlc", {}, &cm), ref, 0.02, 1e-3);
    std::cout << "1 gather point: lightcuts " << cl.pairsEvaluated / 768.0 << " pairs/px, "
              << 100 * fl << "% within 2%; mdlc " << cm.pairsEvaluated / 768.0 << " pairs/px, "
              << 100 * fm << "%\n";
    EXPECT_GE(fm, 0.99);
    EXPECT_LT(cm.pairsEvaluated, 1.2 * cl.pairsEvaluated);
    EXPECT_GT(cm.pairsEvaluated, 0.8 * cl.pairsEvaluated);
}

TEST(Mdlc, DefaultsAreWithinTwoPercentWithDepthOfField) {
    // A thin lens focused at 4 m with a Gaussian pixel filter, 32 gather points per pixel: at
    // the defaults at least 99% of pixels are within 2% of brute force (floor 1e-3).
    auto p = test::prepare(testScene(1000, 0.3f), 16, 12, 32, 128, 6);
    p.camera.lensRadius = 0.08f;
    p.camera.focusDistance = 4.f;
    p.gather.filter = gather::PixelFilter::Gaussian;
    image::Image ref = test::renderWith(p, "brute");
    const double f = fractionWithin(test::renderWith(p, "mdlc"), ref, 0.02, 1e-3);
    std::cout << "depth of field: mdlc at the defaults " << 100 * f << "% within 2%\n";
    EXPECT_GE(f, 0.99);
}

TEST(Mdlc, PixelsAcrossMaterialEdgesStaySplit) {
    // A floor of thin brass and black stripes (several per pixel) under many lights: a gather
    // cluster mixing both materials must not lend one representative to every light cluster
    // (its error would repeat in every pair). With the coherence split the pixel error stays
    // of the order of the threshold.
    scene::SceneDesc d;
    int red = test::addMaterial(d, Rgb(0.95f, 0.75f, 0.35f), 1.f, 0.3f);  // brass
    int black = test::addMaterial(d, Rgb(0.03f), 0.f, 0.6f);
    for (int i = 0; i < 120; ++i)
        test::addQuad(d, 0.0125f, 1.5f, i % 2 ? red : black,
                      vec3(-1.5f + 0.025f * (i + 0.5f), 0.f, 0.f),
                      glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    Rng rng(8);
    for (int i = 0; i < 600; ++i) {
        scene::PunctualLightDesc l;
        l.intensity = 0.01f + 0.03f * rng.uniform();
        test::addLight(
            d, l,
            vec3(3.f * rng.uniform() - 1.5f, 0.8f + rng.uniform(), 3.f * rng.uniform() - 1.5f));
    }
    test::addPerspectiveCamera(d, 0.6f, vec3(0.f, 2.5f, 2.f), vec3(0.f));
    auto p = test::prepare(std::move(d), 20, 15, 16, 0, 3);
    image::Image ref = test::renderWith(p, "brute");
    image::Image md = test::renderWith(p, "mdlc");
    image::CompareResult c = image::compareImages(md, ref, {0.02, 1e-3});
    image::CompareResult cl =
        image::compareImages(test::renderWith(p, "lightcuts"), ref, {0.02, 1e-3});
    std::cout << "stripes: mdlc " << 100 * c.fractionWithin() << "% within 2%, mean rel "
              << c.meanRelError << ", max " << c.maxRelError << "; lightcuts "
              << 100 * cl.fractionWithin() << "%, mean " << cl.meanRelError << "\n";
    EXPECT_LT(c.meanRelError, 0.04);  // 0.15 without the coherence split
    EXPECT_LT(c.maxRelError, 0.15);
}

TEST(Mdlc, MeanOverRepresentativeSeedsConvergesToBruteForce) {
    // The estimate is unbiased over the representatives' choice (grey lights, so the colour
    // caveat of docs/lightcuts.md does not apply): averaging K renders that differ only in the
    // representatives' seed (trees and pairs) shrinks the error like 1/sqrt(K). Measured here: the
    // RMS error of the mean of 16 must be below 0.4 of a single render's (1/sqrt(16) = 0.25, plus
    // margin).
    auto p = test::prepare(testScene(600, 0.3f, true), 12, 9, 16, 64, 2);
    image::Image ref = test::renderWith(p, "brute");
    const int K = 16;
    const auto [singleRmse, meanRmse] = test::rmseOverSeeds(p, "mdlc", ref, K, 1000u);
    std::cout << "rmse: single render " << singleRmse << ", mean of " << K << " " << meanRmse
              << "\n";
    EXPECT_GT(singleRmse, 0.0);
    EXPECT_LT(meanRmse, 0.4 * singleRmse);
}

TEST(Mdlc, IdenticalForOneAndTwoThreads) {
    auto p = test::prepare(testScene(200, 0.3f), 16, 12, 4, 32, 9);
    image::Image one, two;
    tbb::task_arena(1).execute([&] { one = test::renderWith(p, "mdlc"); });
    tbb::task_arena(2).execute([&] { two = test::renderWith(p, "mdlc"); });
    EXPECT_EQ(0,
              std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(float)));
}

TEST(MdlcBounds, PairBoundIsNeverBelowTheExactPairSum) {
    // Random gather clusters (from a real pixel's gather points, perturbed) against random light
    // clusters of a real tree: the bound covers the exact sum over all member pairs (V = 1), and
    // so does the deferred bound a pair gets from either parent (mdlc/pair_bounds.h).
    Rng rng(3);
    double worst = 0;
    int checked = 0, checkedDeferred = 0;
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<gather::GatherPoint> gps;
        vec3 base(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1, rng.uniform() * 2 - 1);
        vec3 nAxis = glm::normalize(vec3(rng.uniform() - 0.5f, 1.f, rng.uniform() - 0.5f));
        float spread = 0.5f * rng.uniform();
        int n = 1 + static_cast<int>(rng.below(12));
        for (int j = 0; j < n; ++j) {
            gather::GatherPoint gp;
            gp.surface = true;
            gp.position = base + spread * vec3(rng.uniform(), rng.uniform(), rng.uniform());
            gp.ns = glm::normalize(nAxis + spread * vec3(rng.uniform() - 0.5f, rng.uniform() - 0.5f,
                                                         rng.uniform() - 0.5f));
            gp.ng = gp.ns;
            vec3 wo = glm::normalize(
                gp.ns +
                vec3(rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f) * 1.5f);
            if (glm::dot(wo, gp.ns) < 0.05f) wo = gp.ns;
            gp.wo = wo;
            gp.brdf = makeBrdfParams(Rgb(rng.uniform(), rng.uniform(), rng.uniform()),
                                     rng.uniform() < 0.3f ? 1.f : rng.uniform(),
                                     0.05f + 0.95f * rng.uniform() * rng.uniform());
            gp.strength = 0.1f + rng.uniform();
            gps.push_back(gp);
        }
        md::GatherTree gt;
        std::vector<uint32_t> scratch;
        md::buildGatherTree(gps, gt, scratch);
        light::LightPoints L;
        vec3 lc(rng.uniform() * 6 - 3, 2.f + rng.uniform() * 2, rng.uniform() * 6 - 3);
        for (int i = 0; i < 16; ++i) {
            vec3 pos = lc + vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 0.8f;
            Rgb I(0.2f + rng.uniform(), 0.2f + rng.uniform(), 0.2f + rng.uniform());
            L.omni.push_back({pos, I});
            light::OrientedLight o;
            o.position = pos;
            o.direction = glm::normalize(vec3(rng.uniform() - 0.5f, -1.f, rng.uniform() - 0.5f));
            o.intensity = I;
            L.oriented.push_back(o);
            L.directional.push_back(
                {glm::normalize(vec3(rng.uniform() - 0.5f, -1.f, rng.uniform() - 0.5f)), I});
        }
        for (int t = 0; t < light::kNumLightTypes; ++t) {
            auto type = static_cast<light::LightType>(t);
            light::LightTree tree = light::buildLightTree(L, type, {1});
            // Parents, for the deferred keys: a pair's bound built from its parent's parts on
            // either side (childPairUpperBound) must cover its exact sum too.
            std::vector<int32_t> gParent(gt.nodes.size(), -1), lParent(tree.nodes.size(), -1);
            for (size_t i = 0; i < gt.nodes.size(); ++i)
                if (!gt.nodes[i].isLeaf())
                    gParent[gt.nodes[i].left] = gParent[gt.nodes[i].right] = int32_t(i);
            for (size_t i = 0; i < tree.nodes.size(); ++i)
                if (!tree.nodes[i].isLeaf())
                    lParent[tree.nodes[i].left] = lParent[tree.nodes[i].right] = int32_t(i);
            // Every (gather node, light node) pair against its exact sum.
            for (size_t gi = 0; gi < gt.nodes.size(); ++gi) {
                const auto& g = gt.nodes[gi];
                // Members of g.
                std::vector<uint32_t> members, stack{static_cast<uint32_t>(gi)};
                while (!stack.empty()) {
                    auto k = stack.back();
                    stack.pop_back();
                    if (gt.nodes[k].isLeaf())
                        members.push_back(gt.nodes[k].rep);
                    else {
                        stack.push_back(gt.nodes[k].left);
                        stack.push_back(gt.nodes[k].right);
                    }
                }
                // The member ranges (GatherTree::contains) are the subtrees.
                if (t == 0) {
                    for (uint32_t j = 0; j < gps.size(); ++j) {
                        ASSERT_EQ(gt.contains(g, j),
                                  std::find(members.begin(), members.end(), j) != members.end());
                    }
                }
                for (size_t li = 0; li < tree.nodes.size(); ++li) {
                    const auto& l = tree.nodes[li];
                    std::vector<uint32_t> lights, ls{static_cast<uint32_t>(li)};
                    while (!ls.empty()) {
                        auto k = ls.back();
                        ls.pop_back();
                        if (tree.nodes[k].isLeaf())
                            lights.push_back(k);
                        else {
                            ls.push_back(tree.nodes[k].left);
                            ls.push_back(tree.nodes[k].right);
                        }
                    }
                    Rgb exact(0.f);
                    for (auto j : members)
                        for (auto i : lights) {
                            Rgb resp;
                            render::Ray ray;
                            if (integrator::evalResponse(gps[j], L, type, i, &resp, &ray))
                                exact +=
                                    resp * integrator::intensityOf(L, type, i) * gps[j].strength;
                        }
                    Rgb ub = md::pairUpperBound(g, l, type);
                    for (int k = 0; k < 3; ++k) {
                        if (exact[k] <= 0.f) continue;
                        ++checked;
                        worst = std::max(worst, static_cast<double>(exact[k] / ub[k]));
                        ASSERT_LE(exact[k], ub[k] * 1.00001f)
                            << "type " << t << " trial " << trial << " gather node " << gi;
                    }
                    md::PairBoundParts parts;
                    if (gParent[gi] >= 0) {  // split from (parent gather node, l)
                        md::pairUpperBound(gt.nodes[gParent[gi]], l, type, &parts);
                        const Rgb d = md::childPairUpperBound(g, l, type, parts);
                        for (int k = 0; k < 3; ++k) {
                            if (exact[k] <= 0.f) continue;
                            ++checkedDeferred;
                            ASSERT_LE(exact[k], d[k] * 1.00001f)
                                << "deferred, gather side: type " << t << " trial " << trial;
                        }
                    }
                    if (lParent[li] >= 0) {  // split from (g, parent light node)
                        md::pairUpperBound(g, tree.nodes[lParent[li]], type, &parts);
                        const Rgb d = md::childPairUpperBound(g, l, type, parts);
                        for (int k = 0; k < 3; ++k) {
                            if (exact[k] <= 0.f) continue;
                            ++checkedDeferred;
                            ASSERT_LE(exact[k], d[k] * 1.00001f)
                                << "deferred, light side: type " << t << " trial " << trial;
                        }
                    }
                }
            }
        }
    }
    std::cout << checked << " pair sums checked, worst exact/bound " << worst << "; "
              << checkedDeferred << " against their deferred bounds\n";
    EXPECT_GT(checked, 10000);
    EXPECT_GT(checkedDeferred, 10000);
}

TEST(GatherTree, PairsWithClusteredMovingLightsWeighAndDrawOnlyEqualInstants) {
    // A gather tree's per-instant strengths (buildGatherInstants) and the clustered moving
    // lights' per-instant intensities give a pair's weight W(g, l) = Σ_t S_g(t) I_l(t), the sum
    // over its pairs of equal instants; drawing an instant ∝ S_g(t) lum I_l(t) and then a
    // member of each side at it draws the pair (j, i) ∝ S_j lum I_i among those pairs
    // (product_cut.h, "Moving lights"). Checked against the members, with Pearson's chi-square
    // against its 99.99% quantile (Wilson–Hilferty, z = 3.72).
    Rng rng(41);
    std::vector<gather::GatherPoint> gps(24);
    for (size_t j = 0; j < gps.size(); ++j) {
        auto& gp = gps[j];
        gp.position = vec3(rng.uniform(), rng.uniform(), 0.f);
        gp.surface = true;
        gp.strength = 0.2f + rng.uniform();
        gp.instant = static_cast<uint16_t>(j % 4);
    }
    md::GatherTree tree;
    std::vector<uint32_t> scratch;
    md::buildGatherTree(gps, tree, scratch);
    md::buildGatherInstants(gps, tree);
    light::LightPoints L;
    for (int i = 0; i < 12; ++i) {
        light::OmniLight o;
        o.position = vec3(rng.uniform(), rng.uniform(), 1.f);
        o.intensity = Rgb(0.5f + rng.uniform(), 1.f, 0.3f);
        o.instant = static_cast<uint16_t>(i % 3);  // instant 3 has no light
        L.omni.push_back(o);
    }
    light::InstantLightSets sets;
    sets.build(L, {});
    const light::LightSet& c = *sets.clusteredMoving();
    const light::LightTree& lt = c.forest.tree(light::LightType::Omni);
    const light::InstantTable<Rgb>& ltab = c.instantTable(light::LightType::Omni);
    const int32_t g = tree.root, l = lt.root;
    // The weight against the members.
    Rgb expected(0.f);
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    for (uint32_t j = 0; j < gps.size(); ++j)
        for (uint32_t i = 0; i < L.omni.size(); ++i)
            if (gps[j].instant == c.points->omni[i].instant) {
                expected += c.points->omni[i].intensity * gps[j].strength;
                pairs.emplace_back(j, i);
            }
    Rgb w;
    std::vector<light::CommonInstant> common;
    const float z = light::pairWeight(tree.instants, g, ltab, l, w, &common);
    EXPECT_NEAR(w.r, expected.r, 1e-4f * expected.r);
    EXPECT_NEAR(w.b, expected.b, 1e-4f * expected.b);
    EXPECT_NEAR(z, expected.luminance(), 1e-4f * expected.luminance());
    EXPECT_EQ(common.size(), 3u);
    // The joint draw, over all the pairs of equal instants.
    std::map<uint64_t, int> count;
    const int draws = 400 * static_cast<int>(pairs.size());
    for (int k = 0; k < draws; ++k) {
        const light::CommonInstant& t = light::drawPairInstant(common, z, rng.uniform());
        const uint32_t j = md::drawGatherMemberAt(tree, t.gatherEntry, rng);
        const uint32_t i = light::drawMemberAt(c, light::LightType::Omni, t.lightEntry, rng);
        ASSERT_EQ(gps[j].instant, c.points->omni[i].instant);
        ++count[uint64_t{j} << 32 | i];
    }
    double total = 0, chi2 = 0;
    for (auto [j, i] : pairs) total += gps[j].strength * c.points->omni[i].intensity.luminance();
    for (auto [j, i] : pairs) {
        const double e = draws * gps[j].strength * c.points->omni[i].intensity.luminance() / total;
        const double seen = count[uint64_t{j} << 32 | i];
        chi2 += (seen - e) * (seen - e) / e;
    }
    const double df = static_cast<double>(pairs.size()) - 1.0, h = 2.0 / (9.0 * df);
    EXPECT_LT(chi2, df * std::pow(1.0 - h + 3.72 * std::sqrt(h), 3.0));
    // A gather node of instant 3 alone shares no instant with the lights: W = 0.
    for (int32_t n = 0; n < static_cast<int32_t>(tree.nodes.size()); ++n) {
        if (!tree.nodes[n].isLeaf() || gps[tree.nodes[n].rep].instant != 3) continue;
        EXPECT_EQ(light::pairWeight(tree.instants, n, ltab, l, w), 0.f);
        EXPECT_TRUE(w.isBlack());
    }
}
