#include "integrator/occlusion.h"

#include <algorithm>

namespace mdlc::integrator {

bool nodeProvedBlocked(const render::EmbreeAccel& accel, const gather::GatherPoint& gp,
                       const light::LightPoints& lights, light::LightType type, uint32_t rep,
                       const Bounds3& from, const light::LightNode& node, float reach,
                       BlockerCache& cache, PixelCounters& c) {
    const Bounds3 to = shadowTargets(from, type, node, reach);
    // Clear of the plane and the edges by several times the shadow rays' origin offset
    // (render/embree_accel.h), which scales with the coordinates' magnitude.
    float boxScale = 1.f;
    for (const vec3& p : {from.lo, from.hi, to.lo, to.hi})
        boxScale = std::max({boxScale, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    auto proves = [&](const BlockerCache::Entry& e) {
        return blocksAllSegments(e.blocker, from, to, 4e-4f * std::max(boxScale, e.scale));
    };
    for (int i = 0; i < cache.count; ++i)
        if (proves(cache.blockers[static_cast<size_t>(i)])) return true;
    if (!cache.worthARay()) return false;
    Rgb resp;
    render::Ray shadow;
    if (!evalResponse(gp, lights, type, rep, &resp, &shadow)) return false;
    ++c.shadowRays;
    const auto tri = accel.opaqueBlocker(shadow);
    if (!tri) {  // blocked by something that moves or has holes: nothing to prove with
        ++cache.misses;
        return false;
    }
    // A blocker already cached has just failed to prove it: the test would fail again.
    for (int i = 0; i < cache.count; ++i)
        if (cache.blockers[static_cast<size_t>(i)].sameAs(*tri)) {
            ++cache.misses;
            return false;
        }
    for (int i = std::min(cache.count, BlockerCache::kSize - 1); i > 0; --i)
        cache.blockers[static_cast<size_t>(i)] = cache.blockers[static_cast<size_t>(i - 1)];
    BlockerCache::Entry& fresh = cache.blockers[0];
    fresh.blocker = prepareBlocker(tri->v, tri->count);
    fresh.corners = *tri;
    fresh.scale = 0.f;
    for (int k = 0; k < tri->count; ++k)
        fresh.scale = std::max(
            {fresh.scale, std::abs(tri->v[k].x), std::abs(tri->v[k].y), std::abs(tri->v[k].z)});
    cache.count = std::min(cache.count + 1, BlockerCache::kSize);
    const bool proved = proves(fresh);
    ++(proved ? cache.proofs : cache.misses);
    return proved;
}

}  // namespace mdlc::integrator
