#pragma once
// Run statistics: the same keys mean the same thing for every method, so benchmarks and
// comparisons read numbers, not logs. Written as JSON (--stats) and into the EXR header.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace mdlc {

/// Counters of one pixel (or of a whole image, summed).
struct PixelCounters {
    uint64_t gatherPoints = 0;
    uint64_t pairsEvaluated = 0;  ///< (gather, light) nodes evaluated: one M·G·I each
    uint64_t shadowRays = 0;
    uint64_t cutSize = 0;  ///< nodes in the pixel's final cut(s); brute force: pairs summed
    PixelCounters& operator+=(const PixelCounters& o) {
        gatherPoints += o.gatherPoints;
        pairsEvaluated += o.pairsEvaluated;
        shadowRays += o.shadowRays;
        cutSize += o.cutSize;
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
    double timeLoad = 0, timeBuild = 0, timeRender = 0, timeTotal = 0;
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
