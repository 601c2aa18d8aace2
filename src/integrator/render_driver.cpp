#include "integrator/render_driver.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <sstream>

#include "core/error.h"
#include "core/progress.h"

namespace mdlc::integrator {

std::vector<Aov> parseAovs(const std::string& list) {
    std::vector<Aov> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
        if (item.empty()) continue;
        Aov a;
        if (item == "cutsize")
            a = Aov::CutSize;
        else if (item == "rays")
            a = Aov::Rays;
        else if (item == "pairs")
            a = Aov::Pairs;
        else
            throw Error("--aov: unknown output '" + item + "' (expected cutsize, rays, pairs)");
        out.push_back(a);
    }
    return out;
}

const char* aovChannelName(Aov a) {
    switch (a) {
        case Aov::CutSize:
            return "cutsize";
        case Aov::Rays:
            return "rays";
        case Aov::Pairs:
            return "pairs";
    }
    return "?";
}

image::Image renderImage(const RenderContext& ctx, const Integrator& integrator,
                         const DriverOptions& opts, PixelCounters* totals) {
    const image::Window full{0, 0, ctx.camera.width, ctx.camera.height};
    const image::Window win = opts.window;
    std::vector<std::string> channels{"R", "G", "B"};
    for (Aov a : opts.aovs) channels.push_back(aovChannelName(a));
    image::Image img = image::Image::make(full, win, channels);
    const int nc = static_cast<int>(channels.size());

    constexpr int kTile = 16;
    const int tilesX = (win.width() + kTile - 1) / kTile;
    const int tilesY = (win.height() + kTile - 1) / kTile;
    const int numTiles = tilesX * tilesY;
    std::vector<PixelCounters> tileCounters(static_cast<size_t>(numTiles));

    tbb::enumerable_thread_specific<std::unique_ptr<PixelWorker>> workers(
        [&] { return integrator.makeWorker(ctx); });
    Progress progress("render", static_cast<uint64_t>(win.width()) * win.height(), "px",
                      opts.progress);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, numTiles, 1),
        [&](const tbb::blocked_range<int>& range) {
            PixelWorker& worker = *workers.local();
            for (int t = range.begin(); t < range.end(); ++t) {
                const int tx0 = win.x0 + (t % tilesX) * kTile;
                const int ty0 = win.y0 + (t / tilesX) * kTile;
                const int tx1 = std::min(tx0 + kTile, win.x1);
                const int ty1 = std::min(ty0 + kTile, win.y1);
                PixelCounters tc;
                for (int y = ty0; y < ty1; ++y) {
                    for (int x = tx0; x < tx1; ++x) {
                        PixelResult r = worker.renderPixel(x, y);
                        float* px = &img.at(x - win.x0, y - win.y0, 0);
                        px[0] = r.color.r;
                        px[1] = r.color.g;
                        px[2] = r.color.b;
                        for (size_t a = 0; a < opts.aovs.size(); ++a) {
                            float v = 0.f;
                            switch (opts.aovs[a]) {
                                case Aov::CutSize:
                                    v = static_cast<float>(r.counters.cutSize);
                                    break;
                                case Aov::Rays:
                                    v = static_cast<float>(r.counters.shadowRays);
                                    break;
                                case Aov::Pairs:
                                    v = static_cast<float>(r.counters.pairsEvaluated);
                                    break;
                            }
                            px[3 + a] = v;
                        }
                        tc += r.counters;
                    }
                }
                tileCounters[static_cast<size_t>(t)] = tc;
                progress.advance(static_cast<uint64_t>(tx1 - tx0) * (ty1 - ty0));
            }
        },
        tbb::simple_partitioner());
    progress.finish();
    (void)nc;
    // Summed in tile order: integer sums, identical for any schedule anyway.
    for (const auto& tc : tileCounters) *totals += tc;
    return img;
}

}  // namespace mdlc::integrator
