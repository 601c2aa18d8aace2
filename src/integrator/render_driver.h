#pragma once
// The shared render loop: fixed 16×16 tiles of the window, rendered in parallel with TBB. Each
// pixel depends only on (context, pixel), and results are written to the pixel's own slot, so
// the image is bitwise identical for any thread count. Integrator::render runs it by default.

#include <functional>
#include <memory>

#include "core/stats.h"
#include "image/image.h"
#include "integrator/integrator.h"

namespace mdlc::integrator {

/// An empty image for the target: channels R, G, B and one per AOV, the data window the
/// target's, the display window the camera's full frame.
image::Image makeTargetImage(const RenderContext& ctx, const RenderTarget& target);

/// Writes pixel result r into img at display coordinates (x, y): colour and AOV values.
void storePixel(image::Image& img, const RenderTarget& target, int x, int y, const PixelResult& r);

/// Renders the target's window with one worker per thread (made by makeWorker). Adds the
/// counters of every pixel to *totals. Polls the stop flag every pixel row of a tile and throws
/// Cancelled (core/cancel.h) once it is set.
image::Image renderTiles(const RenderContext& ctx, const RenderTarget& target,
                         const std::function<std::unique_ptr<PixelWorker>()>& makeWorker,
                         PixelCounters* totals);

}  // namespace mdlc::integrator
