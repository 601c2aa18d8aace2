#include "integrator/black_level.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/fork_join.h"

namespace mdlc::integrator {

LevelProbe probeImageLevel(const Integrator& probe, const RenderContext& ctx) {
    // Pixel centres of the grid, offset by half a spacing so that a frame smaller than the
    // spacing still gets its middle pixel.
    const int W = ctx.camera.width, H = ctx.camera.height;
    std::vector<std::pair<int, int>> pixels;
    for (int y = std::min(kProbeSpacing / 2, (H - 1) / 2); y < H; y += kProbeSpacing)
        for (int x = std::min(kProbeSpacing / 2, (W - 1) / 2); x < W; x += kProbeSpacing)
            pixels.emplace_back(x, y);
    std::vector<PixelResult> results(pixels.size());
    tbb::enumerable_thread_specific<std::unique_ptr<PixelWorker>> workers(
        [&] { return probe.makeWorker(ctx); });
    ForkJoin fj;
    tbb::parallel_for(size_t{0}, pixels.size(), fj.body([&](size_t i) {
        results[i] = workers.local()->renderPixel(pixels[i].first, pixels[i].second);
    }));
    fj.join();
    LevelProbe p;
    double sum = 0;
    for (const PixelResult& r : results) {  // in pixel order: the same for any thread count
        sum += r.color.luminance();
        p.counters += r.counters;
    }
    p.pixels = static_cast<int>(results.size());
    p.meanLuminance = results.empty() ? 0.0 : sum / static_cast<double>(results.size());
    return p;
}

float blackFloor(const CutStop& s, double meanLuminance) {
    const double f = static_cast<double>(s.blackLevel) * meanLuminance;
    return std::isfinite(f) ? std::max(kRadianceFloor, static_cast<float>(f)) : kRadianceFloor;
}

CutStop probeStop(CutStop s, int probeCap) {
    s.maxCut = probeCap;
    s.floor = kRadianceFloor;
    return s;
}

}  // namespace mdlc::integrator
