#pragma once
// Occlusion culling of cut nodes (#12, "dark pixels"): a proof that no light of a cluster
// reaches any point of a gather cluster, so the pair contributes exactly 0 and is never refined.
//
// The bounds ignore visibility (V_ub = 1), so a pixel whose lights are all blocked keeps bounds
// as large as if they were not, against an estimate of 0, and refines to the cap. But when a
// node's representative ray is blocked, the triangle that blocks it (or the flat convex quad it
// makes with a neighbour of its mesh) may block the whole node: if every segment from the
// gather cluster's box to the light cluster's box crosses that one polygon (opaque, static:
// render/embree_accel.h opaqueBlocker), every shadow ray of the node's pairs is blocked, and its
// contribution is exactly 0 (V_ub = 0). The test is exact for the segments between the two
// boxes (polygonBlocksAllSegments in core/math.h), so it is conservative for every pair the
// node holds; it needs one closest-hit ray per tested node.
//
// A cut tests a node when it is about to refine it (it reached the top of the heap) and its
// representative pair was blocked: a culled node leaves the cut as an exact 0 (its estimate was
// 0 already), and nothing below it is evaluated. Exhaustive cuts are unchanged (a culled node's
// leaves are all blocked, so brute force sums 0 for them too).

#include <array>

#include "core/stats.h"
#include "gather/gather_point.h"
#include "integrator/pair_eval.h"
#include "light/light_tree.h"
#include "render/embree_accel.h"

namespace mdlc::integrator {

/// How far a directional light's shadow rays must be followed: past the scene's extent.
inline float occlusionReach(const render::EmbreeAccel& accel) {
    return 2.f * accel.bounds().diagonal() + 1.f;
}

/// What one cut has learnt about its blockers. The last polygons found (most recent first):
/// a pixel's blocked clusters are often behind the same few, which are tried before a ray is
/// cast for a new one. And how often a ray's blocker proved its node blocked: where the
/// occluders are small (lights that shadow each other, foliage) it rarely does, so once a
/// cut's misses reach kMissesAllowed + 16 × its proofs, only one candidate in kProbeEvery
/// still gets a ray (a cut whose large clusters fail before its small ones succeed keeps
/// finding out). Without that, the extra rays cost 29% more rays on the floating panels of
/// docs/benchmarks.md for 0.1% more pixels within 2%.
struct BlockerCache {
    static constexpr int kSize = 2;
    static constexpr int kMissesAllowed = 8;
    static constexpr int kProbeEvery = 8;
    /// A blocker prepared for the test, with the largest coordinate of its corners (for the
    /// test's margin).
    struct Entry {
        ConvexBlocker blocker;
        float scale = 0.f;
        BlockerPolygon corners;  ///< as opaqueBlocker returned it
        bool sameAs(const BlockerPolygon& p) const {
            if (p.count != corners.count) return false;
            for (int k = 0; k < p.count; ++k)
                if (p.v[k] != corners.v[k]) return false;
            return true;
        }
    };
    std::array<Entry, kSize> blockers;
    int count = 0;
    int proofs = 0, misses = 0, skipped = 0;
    void clear() { count = proofs = misses = skipped = 0; }
    /// Whether the next candidate gets a ray (counts the ones that do not).
    bool worthARay() {
        if (misses < kMissesAllowed + 16 * proofs) return true;
        return ++skipped % kProbeEvery == 0;
    }
};

/// True when no light of node `node` (of `type`, in `lights`) reaches any point of `from`: a
/// cached blocker, or the triangle that first blocks the shadow ray from gather point gp to
/// light `rep`, blocks every segment from `from` to the node's lights. `from` must hold gp.
/// Counts the ray it casts.
bool nodeProvedBlocked(const render::EmbreeAccel& accel, const gather::GatherPoint& gp,
                       const light::LightPoints& lights, light::LightType type, uint32_t rep,
                       const Bounds3& from, const light::LightNode& node, float reach,
                       BlockerCache& cache, PixelCounters& c);

/// A box holding every shadow ray from a point of `from` to a light of `node` (of `type`):
/// the node's box, or for directional lights, whose box holds travel directions d, the box
/// from.lo − reach·d.hi .. from.hi − reach·d.lo (the rays leave along −d, and the segments
/// to that box hold them as far as `reach`, past the scene).
inline Bounds3 shadowTargets(const Bounds3& from, light::LightType type,
                             const light::LightNode& node, float reach) {
    if (type != light::LightType::Directional) return node.box;
    return Bounds3(from.lo - reach * node.box.hi, from.hi - reach * node.box.lo);
}

}  // namespace mdlc::integrator
