#include "integrator/render_driver.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/cancel.h"
#include "core/error.h"
#include "core/fork_join.h"
#include "core/progress.h"

namespace mdlc::integrator {

const light::InstantLightSets& RenderContext::trees() const {
    if (!lightTrees) throw Error("the light trees were not built for this render");
    return *lightTrees;
}

image::Image Integrator::render(const RenderContext& ctx, const RenderTarget& target,
                                PixelCounters* totals) const {
    return renderTiles(
        ctx, target, [&] { return makeWorker(ctx); }, totals);
}

image::Image makeTargetImage(const RenderContext& ctx, const RenderTarget& target) {
    const image::Window full{0, 0, ctx.camera.width, ctx.camera.height};
    std::vector<std::string> channels{"R", "G", "B"};
    for (const AovSpec& a : target.aovs) channels.push_back(a.name);
    return image::Image::make(full, target.window, channels);
}

void storePixel(image::Image& img, const RenderTarget& target, int x, int y, const PixelResult& r) {
    float* px = &img.at(x - target.window.x0, y - target.window.y0, 0);
    px[0] = r.color.r;
    px[1] = r.color.g;
    px[2] = r.color.b;
    for (size_t a = 0; a < target.aovs.size(); ++a) px[3 + a] = target.aovs[a].value(r);
}

image::Image renderTiles(const RenderContext& ctx, const RenderTarget& target,
                         const std::function<std::unique_ptr<PixelWorker>()>& makeWorker,
                         PixelCounters* totals) {
    image::Image img = makeTargetImage(ctx, target);
    const image::Window win = target.window;

    constexpr int kTile = 16;
    const int tilesX = (win.width() + kTile - 1) / kTile;
    const int tilesY = (win.height() + kTile - 1) / kTile;
    const int numTiles = tilesX * tilesY;
    std::vector<PixelCounters> tileCounters(static_cast<size_t>(numTiles));

    tbb::enumerable_thread_specific<std::unique_ptr<PixelWorker>> workers(makeWorker);
    Progress progress("render", static_cast<uint64_t>(win.width()) * win.height(), "px",
                      target.progress);
    ForkJoin fj;
    tbb::parallel_for(tbb::blocked_range<int>(0, numTiles, 1),
                      fj.body([&](const tbb::blocked_range<int>& range) {
                          PixelWorker& worker = *workers.local();
                          for (int t = range.begin(); t < range.end(); ++t) {
                              const int tx0 = win.x0 + (t % tilesX) * kTile;
                              const int ty0 = win.y0 + (t / tilesX) * kTile;
                              const int tx1 = std::min(tx0 + kTile, win.x1);
                              const int ty1 = std::min(ty0 + kTile, win.y1);
                              PixelCounters tc;
                              for (int y = ty0; y < ty1; ++y) {
                                  // A stop request ends the loop within a row of a tile: TBB
                                  // cancels the other tiles and rethrows Cancelled to the
                                  // caller (core/cancel.h).
                                  throwIfCancelled();
                                  for (int x = tx0; x < tx1; ++x) {
                                      const PixelResult r = worker.renderPixel(x, y);
                                      storePixel(img, target, x, y, r);
                                      tc += r.counters;
                                  }
                              }
                              tileCounters[static_cast<size_t>(t)] = tc;
                              progress.advance(static_cast<uint64_t>(tx1 - tx0) * (ty1 - ty0));
                          }
                      }),
                      tbb::simple_partitioner());
    fj.join();
    progress.finish();
    // Summed in tile order: integer sums, identical for any schedule anyway.
    for (const auto& tc : tileCounters) *totals += tc;
    return img;
}

}  // namespace mdlc::integrator
