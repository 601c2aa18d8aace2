// Light trees: invariants, the fast agglomerative build against the exact greedy oracle, the
// build's k-d tree against a scan, and representative statistics (frequency ∝ intensity, by a
// chi-square test).

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "core/sampling.h"
#include "light/kd_tree.h"
#include "light/light_sets.h"
#include "light/light_tree.h"

using namespace mdlc;
using namespace mdlc::light;

namespace {

LightPoints randomLights(int n, uint64_t seed, bool withSpots = true) {
    Rng rng(seed);
    LightPoints L;
    auto rv = [&] { return vec3(rng.uniform(), rng.uniform(), rng.uniform()); };
    auto rdir = [&] {
        vec3 d;
        do d = 2.f * rv() - vec3(1.f);
        while (glm::dot(d, d) > 1.f || glm::dot(d, d) < 1e-4f);
        return glm::normalize(d);
    };
    for (int i = 0; i < n; ++i) {
        Rgb I(0.1f + rng.uniform(), 0.1f + rng.uniform(), 0.1f + rng.uniform());
        L.omni.push_back({rv() * 10.f, I});
        OrientedLight o;
        o.position = rv() * 10.f;
        o.direction = rdir();
        o.intensity = I * 2.f;
        if (withSpots && i % 3 == 0) {
            o.profile = Profile::Spot;
            float ci = std::cos(0.2f), co = std::cos(0.5f);
            o.spotScale = 1.f / (ci - co);
            o.spotOffset = -co * o.spotScale;
        }
        L.oriented.push_back(o);
        L.directional.push_back({rdir(), I * 0.5f});
    }
    return L;
}

/// The set of leaf sets of a tree's internal nodes: equal sets mean equal trees up to order.
std::set<std::vector<uint32_t>> clusters(const LightTree& t) {
    std::set<std::vector<uint32_t>> out;
    std::vector<std::vector<uint32_t>> leaves(t.nodes.size());
    for (size_t i = 0; i < t.nodes.size(); ++i) {  // children come before parents
        const auto& n = t.nodes[i];
        if (n.isLeaf()) {
            leaves[i] = {static_cast<uint32_t>(i)};
        } else {
            leaves[i] = leaves[n.left];
            leaves[i].insert(leaves[i].end(), leaves[n.right].begin(), leaves[n.right].end());
            std::sort(leaves[i].begin(), leaves[i].end());
            out.insert(leaves[i]);
        }
    }
    return out;
}

}  // namespace

TEST(LightTree, InvariantsHoldForEveryType) {
    for (int n : {1, 2, 3, 17, 500, 3000}) {
        LightPoints L = randomLights(n, 42 + n);
        for (int t = 0; t < kNumLightTypes; ++t) {
            auto type = static_cast<LightType>(t);
            LightTree tree = buildLightTree(L, type, {7});
            EXPECT_EQ(checkLightTree(tree, L), "") << "n=" << n << " type=" << t;
            // Root intensity = sum of all lights.
            Rgb sum(0.f);
            for (size_t i = 0; i < L.count(type); ++i) sum += tree.nodes[i].intensity;
            EXPECT_NEAR(tree.nodes[tree.root].intensity.g, sum.g, 1e-3f * sum.g);
        }
    }
    LightPoints empty;
    EXPECT_EQ(buildLightTree(empty, LightType::Omni, {}).root, -1);
}

TEST(LightTree, CheckerCatchesBrokenTrees) {
    LightPoints L = randomLights(20, 3);
    LightTree tree = buildLightTree(L, LightType::Omni, {1});
    ASSERT_EQ(checkLightTree(tree, L), "");
    LightTree bad = tree;
    bad.nodes[bad.root].intensity.r *= 1.5f;
    EXPECT_NE(checkLightTree(bad, L), "");
    bad = tree;
    bad.nodes[bad.nodes[bad.root].left].box.hi.x += 100.f;
    EXPECT_NE(checkLightTree(bad, L), "");
    bad = tree;
    bad.nodes[bad.root].rep = 12345;
    EXPECT_NE(checkLightTree(bad, L), "");
    LightTree o = buildLightTree(L, LightType::Oriented, {1});
    ASSERT_EQ(checkLightTree(o, L), "");
    o.nodes[o.root].coneCos = 0.999f;
    EXPECT_NE(checkLightTree(o, L), "");
}

TEST(LightTree, FastBuildEqualsExactGreedy) {
    // The cost never decreases when a cluster grows, so locally-ordered merging reaches the same
    // tree as always merging the globally cheapest pair (Walter et al. 2008).
    for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
        LightPoints L = randomLights(120, seed);
        for (int t = 0; t < kNumLightTypes; ++t) {
            auto type = static_cast<LightType>(t);
            LightTree fast = buildLightTree(L, type, {seed});
            LightTree exact = buildLightTreeGreedy(L, type, {seed});
            ASSERT_EQ(checkLightTree(exact, L), "");
            EXPECT_EQ(clusters(fast), clusters(exact)) << "seed " << seed << " type " << t;
        }
    }
}

TEST(LightTree, RepresentativeFrequencyFollowsIntensity) {
    // Eight lights with unequal intensities; over many seeds the root representative is light i
    // with probability I_i / I_total. Pearson's chi-square with 7 degrees of freedom: the 99.9%
    // quantile is 24.3.
    LightPoints L;
    const float w[8] = {1, 2, 3, 4, 0.5f, 6, 1.5f, 10};
    float total = 0;
    for (int i = 0; i < 8; ++i) {
        L.omni.push_back(
            {vec3(static_cast<float>(i % 4), static_cast<float>(i / 4), 0.f), Rgb(w[i])});
        total += w[i];
    }
    const int trials = 20000;
    std::vector<int> count(8, 0);
    for (int s = 0; s < trials; ++s) {
        LightTree t = buildLightTree(L, LightType::Omni, {static_cast<uint64_t>(s)});
        ++count[t.nodes[t.root].rep];
    }
    double chi2 = 0;
    for (int i = 0; i < 8; ++i) {
        double expected = trials * w[i] / total;
        chi2 += (count[i] - expected) * (count[i] - expected) / expected;
    }
    EXPECT_LT(chi2, 24.3) << "representative choice is not proportional to intensity";
    // And it can fail: a uniform choice would be far off.
    double chiUniform = 0;
    for (int i = 0; i < 8; ++i) {
        double expected = trials * w[i] / total;
        chiUniform += (trials / 8.0 - expected) * (trials / 8.0 - expected) / expected;
    }
    EXPECT_GT(chiUniform, 24.3);
}

TEST(LightTree, LeafRangesAndDrawnMembersFollowTheSubtrees) {
    // contains(n, i) agrees with walking n's subtree, and drawMember(n) returns a member of n
    // with probability I_i / I_n: Pearson's chi-square over the members of five nodes against
    // its 99.99% quantile (Wilson–Hilferty, z = 3.72), so the five pass together by chance
    // with probability > 99.9%.
    LightPoints L = randomLights(200, 5, false);
    for (size_t i = 0; i < L.omni.size(); ++i) L.omni[i].intensity = Rgb(0.2f + (i % 7));
    LightTree t = buildLightTree(L, LightType::Omni, {3});
    ASSERT_EQ(checkLightTree(t, L), "");
    Rng rng(17);
    int checked = 0;
    for (int32_t ni = static_cast<int32_t>(L.omni.size());
         ni < static_cast<int32_t>(t.nodes.size()); ++ni) {
        std::vector<uint32_t> members, stack{static_cast<uint32_t>(ni)};
        while (!stack.empty()) {
            const LightNode& nd = t.nodes[stack.back()];
            stack.pop_back();
            if (nd.isLeaf()) {
                members.push_back(nd.rep);
            } else {
                stack.push_back(static_cast<uint32_t>(nd.left));
                stack.push_back(static_cast<uint32_t>(nd.right));
            }
        }
        std::set<uint32_t> in(members.begin(), members.end());
        for (uint32_t i = 0; i < L.omni.size(); ++i) ASSERT_EQ(t.contains(ni, i), in.count(i) == 1);
        if (members.size() < 4 || members.size() > 64 || checked >= 5) continue;
        ++checked;
        const int draws = 4000 * static_cast<int>(members.size());
        std::map<uint32_t, int> count;
        for (int k = 0; k < draws; ++k) {
            const uint32_t m = t.drawMember(ni, rng);
            ASSERT_EQ(in.count(m), 1u) << "drew a light outside node " << ni;
            ++count[m];
        }
        double total = t.nodes[ni].intensity.luminance(), chi2 = 0;
        for (uint32_t m : members) {
            double expected = draws * L.omni[m].intensity.luminance() / total;
            chi2 += (count[m] - expected) * (count[m] - expected) / expected;
        }
        const double df = static_cast<double>(members.size()) - 1.0, h = 2.0 / (9.0 * df);
        const double q = df * std::pow(1.0 - h + 3.72 * std::sqrt(h), 3.0);
        EXPECT_LT(chi2, q) << "node " << ni << ", " << members.size() << " members";
    }
    EXPECT_EQ(checked, 5);
}

TEST(LightTree, LargeBuildKeepsInvariants) {
    // Not a timing test (tests/bench/ measures speed): a 100k-light build keeps every invariant.
    LightPoints L = randomLights(100000, 9, false);
    LightTree t = buildLightTree(L, LightType::Omni, {1});
    EXPECT_EQ(t.nodes.size(), 2 * L.omni.size() - 1);
    EXPECT_EQ(checkLightTree(t, L), "");
}

TEST(KdTree, NearestIsTheCheapestLiveCluster) {
    // The k-d tree's answer against a scan of the live clusters, as clusters are removed and
    // replaced by merges (the bounds loosen but must stay lower bounds).
    for (bool oriented : {false, true}) {
        Rng rng(oriented ? 11 : 12);
        auto rv = [&] { return vec3(rng.uniform(), rng.uniform(), rng.uniform()); };
        std::vector<Cluster> clusters;
        clusters.reserve(1200);
        for (int i = 0; i < 600; ++i) {
            Cluster cl;
            const vec3 p = rv() * 10.f;
            cl.box = Bounds3(p, p + rv() * 0.2f);
            cl.cone = {glm::normalize(rv() - vec3(0.5f)), 0.6f + 0.4f * rng.uniform()};
            cl.lum = 0.1f + rng.uniform();
            cl.node = i;
            clusters.push_back(cl);
        }
        const float c = oriented ? 0.6f : 0.f;
        std::vector<int> live(clusters.size());
        std::iota(live.begin(), live.end(), 0);
        KdTree kd(clusters, live, c, oriented);
        for (int step = 0; step < 400; ++step) {
            const int a = live[static_cast<size_t>(rng.uniform() * live.size()) % live.size()];
            float cost = 0.f;
            const int b = kd.nearest(a, &cost);
            int want = -1;
            float wantCost = kInf;
            for (int id : live)
                if (id != a) {
                    const float k = mergeCost(clusters[a], clusters[id], c, oriented);
                    if (k < wantCost) {
                        wantCost = k;
                        want = id;
                    }
                }
            ASSERT_EQ(b, want) << "step " << step << (oriented ? ", oriented" : "");
            ASSERT_EQ(cost, wantCost);
            // Merge them, as the build does: b leaves, the union takes a's slot.
            Cluster m;
            m.box = unionOf(clusters[a].box, clusters[b].box);
            m.cone = oriented ? coneUnion(clusters[a].cone, clusters[b].cone) : Cone{};
            m.lum = clusters[a].lum + clusters[b].lum;
            clusters.push_back(m);
            const int mid = static_cast<int>(clusters.size()) - 1;
            kd.remove(b);
            kd.replace(a, mid);
            std::erase_if(live, [&](int id) { return id == a || id == b; });
            live.push_back(mid);
        }
    }
}

namespace {
/// Pearson's chi-square of `count` against the weights of `members`, and its 99.99% quantile
/// (Wilson–Hilferty, z = 3.72).
template <class Weight>
void expectDrawsFollow(const std::vector<uint32_t>& members, const std::map<uint32_t, int>& count,
                       int draws, Weight&& weight, const std::string& what) {
    double total = 0, chi2 = 0;
    for (uint32_t m : members) total += weight(m);
    for (uint32_t m : members) {
        const double expected = draws * weight(m) / total;
        const auto it = count.find(m);
        const double seen = it == count.end() ? 0 : it->second;
        chi2 += (seen - expected) * (seen - expected) / expected;
    }
    int drawnOutside = draws;
    for (uint32_t m : members) {
        const auto it = count.find(m);
        if (it != count.end()) drawnOutside -= it->second;
    }
    EXPECT_EQ(drawnOutside, 0) << what;
    const double df = static_cast<double>(members.size()) - 1.0, h = 2.0 / (9.0 * df);
    const double q = df * std::pow(1.0 - h + 3.72 * std::sqrt(h), 3.0);
    EXPECT_LT(chi2, q) << what << ", " << members.size() << " members";
}
}  // namespace

TEST(LightTree, ClusteredMovingLightsDrawTheMembersOfOneInstantByIntensity) {
    // The clustered moving set (light_sets.h): every node's per-instant intensity is the sum
    // over its members at that instant, and drawMemberAt(n, t) returns a member of n at instant
    // t with probability lum I_i / lum I_n(t) (chi-square as above, five node-instants).
    LightPoints L = randomLights(300, 6, false);
    L.oriented.clear();
    L.directional.clear();
    for (size_t i = 0; i < L.omni.size(); ++i) {
        L.omni[i].intensity = Rgb(0.2f + (i % 7), 0.5f, 0.1f * (i % 3));
        L.omni[i].instant = i % 10 == 0 ? kAllInstants : static_cast<uint16_t>(i % 6);
    }
    InstantLightSets sets;
    sets.build(L, {3});
    const LightSet* c = sets.clusteredMoving();
    ASSERT_NE(c, nullptr);
    const LightPoints& P = *c->points;
    EXPECT_EQ(P.omni.size(), 270u);  // the moving ones, every instant
    const LightTree& t = c->forest.tree(LightType::Omni);
    const InstantTable<Rgb>& table = c->instantTable(LightType::Omni);
    Rng rng(23);
    int checked = 0;
    for (int32_t ni = 0; ni < static_cast<int32_t>(t.nodes.size()); ++ni) {
        // The table's sums, instant by instant, against the members'.
        std::map<uint16_t, Rgb> sums;
        for (uint32_t i = 0; i < P.omni.size(); ++i)
            if (t.contains(ni, i)) sums[P.omni[i].instant] += P.omni[i].intensity;
        ASSERT_EQ(table.entries(ni), sums.size()) << "node " << ni;
        for (const auto& [instant, sum] : sums) {
            const int64_t e = table.find(ni, instant);
            ASSERT_GE(e, 0);
            EXPECT_NEAR(table.value[static_cast<size_t>(e)].r, sum.r, 1e-4f * (1 + sum.r));
            EXPECT_NEAR(table.weight[static_cast<size_t>(e)], sum.luminance(),
                        1e-4f * (1 + sum.luminance()));
            std::vector<uint32_t> members;
            for (uint32_t i = 0; i < P.omni.size(); ++i)
                if (t.contains(ni, i) && P.omni[i].instant == instant) members.push_back(i);
            if (members.size() < 4 || members.size() > 40 || checked >= 5) continue;
            ++checked;
            const int draws = 4000 * static_cast<int>(members.size());
            std::map<uint32_t, int> count;
            for (int k = 0; k < draws; ++k)
                ++count[drawMemberAt(*c, LightType::Omni, static_cast<uint32_t>(e), rng)];
            expectDrawsFollow(
                members, count, draws,
                [&](uint32_t m) { return static_cast<double>(P.omni[m].intensity.luminance()); },
                "node " + std::to_string(ni) + " instant " + std::to_string(instant));
        }
    }
    EXPECT_EQ(checked, 5);
}
