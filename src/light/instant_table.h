#pragma once
// Per-instant sums over the nodes of a tree (motion blur): for each node, the time instants its
// members have, sorted, and at each instant the sum of the members' values there. MDLC keeps
// one over the light tree of the moving lights of every instant (intensities, RGB) and one over
// each pixel's gather tree (strengths), so that a light cluster spanning the shutter can pair
// with a gather cluster spanning it (Walter et al. 2006 §2.4: a light node keeps an intensity
// per instant; mdlc/product_cut.h, "Moving lights").
//
// Storage: one entry (instant, value, weight) per node and instant present below it, so at most
// min(size, instants) per node: O(N log N) in all for a tree of N leaves, and a lookup is a
// binary search over a node's entries.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/color.h"

namespace mdlc::light {

template <class V>
struct InstantTable {
    /// Node n's entries are [begin[n], end[n]).
    std::vector<uint32_t> begin, end;
    std::vector<uint16_t> instant;
    std::vector<V> value;
    /// The scalar that draws ∝ use: the value's luminance (RGB) or the value itself.
    std::vector<float> weight;
    /// Per entry of an internal node, the entries of its two children at the same instant (-1
    /// where a child has none) and the first one's share of the weight; per entry of a leaf,
    /// a = −2 − the leaf's member (its light, or its gather point). A descent at one instant
    /// follows them with no search and no other table, reading 12 bytes a level (as
    /// LightTree::descent).
    struct Descent {
        int32_t a, b;
        float pA;
    };
    std::vector<Descent> descent;
    /// Entry -> its Descent's index, once makeInstantMajor() has reordered `descent` by instant
    /// (empty before: the same index).
    std::vector<uint32_t> descentOf;

    /// Where a descent from entry e starts in `descent`.
    uint32_t descentStart(uint32_t e) const { return descentOf.empty() ? e : descentOf[e]; }

    /// Reorders `descent` by instant (ties by entry), so that a descent at one instant reads one
    /// contiguous block — a large tree's per-instant descents then stay in cache as one
    /// instant's own tree would — and fills descentOf.
    void makeInstantMajor() {
        const size_t n = descent.size();
        std::vector<uint32_t> order(n);
        for (uint32_t e = 0; e < n; ++e) order[e] = e;
        std::stable_sort(order.begin(), order.end(),
                         [&](uint32_t x, uint32_t y) { return instant[x] < instant[y]; });
        descentOf.assign(n, 0);
        for (uint32_t k = 0; k < n; ++k) descentOf[order[k]] = k;
        std::vector<Descent> d(n);
        for (uint32_t k = 0; k < n; ++k) {
            Descent x = descent[order[k]];
            if (x.a >= 0) x.a = static_cast<int32_t>(descentOf[static_cast<size_t>(x.a)]);
            if (x.b >= 0) x.b = static_cast<int32_t>(descentOf[static_cast<size_t>(x.b)]);
            d[k] = x;
        }
        descent = std::move(d);
    }

    void reset(size_t nodes) {
        begin.assign(nodes, 0);
        end.assign(nodes, 0);
        instant.clear();
        value.clear();
        weight.clear();
        descent.clear();
        descentOf.clear();
    }
    size_t entries(int32_t n) const { return end[n] - begin[n]; }

    /// The entry of node n at instant t, or -1 when no member of n has instant t.
    int64_t find(int32_t n, uint16_t t) const {
        const auto first = instant.begin() + begin[n], last = instant.begin() + end[n];
        const auto it = std::lower_bound(first, last, t);
        return it != last && *it == t ? it - instant.begin() : -1;
    }

    /// A leaf: one member at instant t, `member` the index a descent returns for it.
    void setLeaf(int32_t n, uint16_t t, const V& v, float w, uint32_t member) {
        begin[n] = static_cast<uint32_t>(instant.size());
        push(t, v, w, -2 - static_cast<int32_t>(member), -1);
        end[n] = static_cast<uint32_t>(instant.size());
    }
    /// An internal node over children a and b, whose entries must be set: the merge of theirs,
    /// summed where both have an instant.
    void setMerge(int32_t n, int32_t a, int32_t b) {
        const uint32_t nb = static_cast<uint32_t>(instant.size());
        uint32_t i = begin[a], j = begin[b];
        const uint32_t ie = end[a], je = end[b];
        while (i < ie || j < je) {
            const auto ei = static_cast<int32_t>(i), ej = static_cast<int32_t>(j);
            if (j == je || (i < ie && instant[i] < instant[j])) {
                push(instant[i], value[i], weight[i], ei, -1);
                ++i;
            } else if (i == ie || instant[j] < instant[i]) {
                push(instant[j], value[j], weight[j], -1, ej);
                ++j;
            } else {
                push(instant[i], value[i] + value[j], weight[i] + weight[j], ei, ej);
                ++i;
                ++j;
            }
        }
        begin[n] = nb;
        end[n] = static_cast<uint32_t>(instant.size());
    }

  private:
    void push(uint16_t t, const V& v, float w, int32_t a, int32_t b) {
        instant.push_back(t);
        value.push_back(v);
        weight.push_back(w);
        // The share: 1 or 0 where one child alone has the instant; a zero weight goes right.
        float pA = 0.f;
        if (a >= 0) pA = b < 0 ? 1.f : (w > 0.f ? weight[static_cast<size_t>(a)] / w : 0.f);
        descent.push_back({a, b, pA});
    }
};

/// Calls f(instant, gather entry, light entry) for every instant both g and l have, in
/// increasing order: a linear merge when the lists are of similar lengths, else the shorter one
/// searched in the longer (a small cluster paired with a large one costs a few binary searches).
template <class F>
void forCommonInstants(const InstantTable<float>& gt, int32_t g, const InstantTable<Rgb>& lt,
                       int32_t l, F&& f) {
    const uint32_t ng = gt.end[g] - gt.begin[g], nl = lt.end[l] - lt.begin[l];
    if (4 * std::min(ng, nl) >= std::max(ng, nl)) {
        uint32_t i = gt.begin[g], j = lt.begin[l];
        while (i < gt.end[g] && j < lt.end[l]) {
            if (gt.instant[i] < lt.instant[j]) {
                ++i;
            } else if (lt.instant[j] < gt.instant[i]) {
                ++j;
            } else {
                f(gt.instant[i], i, j);
                ++i;
                ++j;
            }
        }
    } else if (ng <= nl) {
        for (uint32_t e = gt.begin[g]; e < gt.end[g]; ++e) {
            const int64_t k = lt.find(l, gt.instant[e]);
            if (k >= 0) f(gt.instant[e], e, static_cast<uint32_t>(k));
        }
    } else {
        for (uint32_t e = lt.begin[l]; e < lt.end[l]; ++e) {
            const int64_t k = gt.find(g, lt.instant[e]);
            if (k >= 0) f(lt.instant[e], static_cast<uint32_t>(k), e);
        }
    }
}

/// An instant that a gather cluster and a light cluster share: their entries there and the
/// running sum of S_g(t) · lum I_l(t) up to it (pairWeight's order).
struct CommonInstant {
    float cumulative;
    uint32_t gatherEntry, lightEntry;
};

/// The weight of a gather cluster g paired with a light cluster l over time:
///   W(g, l) = Σ_t S_g(t) · I_l(t)        (RGB; the sum over pairs of equal instants)
/// and its luminance Z = Σ_t S_g(t) · lum I_l(t), returned. common, when given, receives the
/// shared instants of positive weight, for drawPairInstant.
inline float pairWeight(const InstantTable<float>& gt, int32_t g, const InstantTable<Rgb>& lt,
                        int32_t l, Rgb& w, std::vector<CommonInstant>* common = nullptr) {
    w = Rgb(0.f);
    float z = 0.f;
    if (common) common->clear();
    forCommonInstants(gt, g, lt, l, [&](uint16_t, uint32_t i, uint32_t j) {
        w += lt.value[j] * gt.value[i];
        const float p = lt.weight[j] * gt.value[i];
        z += p;
        if (common && p > 0.f) common->push_back({z, i, j});
    });
    return z;
}

/// The entries of one shared instant t drawn ∝ S_g(t) · lum I_l(t), given u ∈ [0, 1), the
/// instants pairWeight listed and its z > 0: the instant of a pair (j, i) drawn ∝ S_j · lum I_i
/// among g × l's pairs of equal instants, once j (∝ S_j among g's members at t) and i (∝ lum I_i
/// among l's at t) are drawn at it.
inline const CommonInstant& drawPairInstant(const std::vector<CommonInstant>& common, float z,
                                            float u) {
    const float target = u * z;
    const auto it =
        std::upper_bound(common.begin(), common.end(), target,
                         [](float v, const CommonInstant& c) { return v < c.cumulative; });
    return it == common.end() ? common.back() : *it;  // rounding: the last one
}

/// Descends from a node's entry at one instant to a leaf's, choosing each child ∝ its weight
/// at that instant, and returns the leaf's member (setLeaf).
template <class V, class Rng>
uint32_t descendAtInstant(const InstantTable<V>& t, uint32_t e, Rng& rng) {
    uint32_t entry = t.descentStart(e);
    for (;;) {
        const typename InstantTable<V>::Descent& d = t.descent[entry];
        if (d.a <= -2) return static_cast<uint32_t>(-2 - d.a);  // a leaf's entry
        entry = static_cast<uint32_t>(rng.uniform() < d.pA ? d.a : d.b);
    }
}

}  // namespace mdlc::light
