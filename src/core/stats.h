#pragma once
// Run statistics: the same keys mean the same thing for every method, so benchmarks and
// comparisons read numbers, not logs. Written as JSON (--stats) and into the EXR header.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mdlc {

/// Counters of one pixel (or of a whole image, summed). The four common ones mean the same for
/// every method; `method` holds the counters a method declares (integrator/method.h:
/// MethodInfo::counters, in declaration order).
struct PixelCounters {
    static constexpr int kMaxMethodCounters = 8;
    uint64_t gatherPoints = 0;
    uint64_t pairsEvaluated = 0;  ///< (gather, light) nodes evaluated: one M·G·I each
    uint64_t shadowRays = 0;
    uint64_t cutSize = 0;  ///< nodes in the pixel's final cut(s); brute force: pairs summed
    /// Cut nodes whose error bound was NaN or −inf, or whose estimate was not finite: such a
    /// bound is refined first and never counted as exact, such an estimate is dropped
    /// (integrator/cut_heap.h). Nonzero means a degenerate light or surface somewhere.
    uint64_t nonFinite = 0;
    /// Cut nodes whose error bound was +inf, by design where a gather point lies inside an omni
    /// or oriented cluster's box (light/bounds.h): refined first. Normal in scenes whose lights
    /// are among their surfaces; not a defect.
    uint64_t unbounded = 0;
    /// Cut nodes proved fully blocked by one triangle and left unrefined, as exact zeros
    /// (integrator/occlusion.h).
    uint64_t culled = 0;
    std::array<uint64_t, kMaxMethodCounters> method{};
    PixelCounters& operator+=(const PixelCounters& o) {
        gatherPoints += o.gatherPoints;
        pairsEvaluated += o.pairsEvaluated;
        shadowRays += o.shadowRays;
        cutSize += o.cutSize;
        nonFinite += o.nonFinite;
        unbounded += o.unbounded;
        culled += o.culled;
        for (int i = 0; i < kMaxMethodCounters; ++i) method[i] += o.method[i];
        return *this;
    }
};

struct RenderStats {
    std::string scene, method;
    int width = 0, height = 0;  ///< the full frame
    int cropX0 = 0, cropY0 = 0, cropX1 = 0, cropY1 = 0;
    int spp = 0;
    uint64_t lightPoints = 0;
    uint64_t pixels = 0;  ///< pixels rendered (the crop's)
    PixelCounters totals;
    std::vector<std::string> methodCounterNames;  ///< names of totals.method[0..n)
    double timeLoad = 0, timeBuild = 0, timeRender = 0, timeTotal = 0;
    /// Part of timeBuild: computing the vertices of skinned and morphed meshes (per pose).
    double timeDeform = 0;
    int deformedMeshes = 0, deformations = 0;
    int threads = 0;
    uint64_t seed = 0;

    /// gather points × light points over the rendered pixels.
    uint64_t pairsTotal() const { return totals.gatherPoints * lightPoints; }
    double avgCutSize() const {
        return pixels ? static_cast<double>(totals.cutSize) / static_cast<double>(pixels) : 0.0;
    }
    nlohmann::json toJson() const;
    /// Human-readable lines for the end-of-run summary.
    std::string summary() const;
};

}  // namespace mdlc
