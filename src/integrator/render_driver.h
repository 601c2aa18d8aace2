#pragma once
// The shared render loop: fixed 16×16 tiles of the window, rendered in parallel with TBB. Each
// pixel depends only on (context, pixel), and results are written to the pixel's own slot, so
// the image is bitwise identical for any thread count.

#include <string>
#include <vector>

#include "core/stats.h"
#include "image/image.h"
#include "integrator/integrator.h"

namespace mdlc::integrator {

/// Extra output channels (--aov).
enum class Aov { CutSize, Rays, Pairs };
/// Parses a comma-separated list ("cutsize,rays,pairs"); throws mdlc::Error for unknown names.
std::vector<Aov> parseAovs(const std::string& list);
const char* aovChannelName(Aov a);

struct DriverOptions {
    image::Window window;  ///< pixels to render (display coordinates)
    std::vector<Aov> aovs;
    bool progress = true;
};

/// Renders the window. The image has channels R, G, B and one per AOV; its display window is
/// the camera's full frame. Adds the counters of every pixel to *totals.
image::Image renderImage(const RenderContext& ctx, const Integrator& integrator,
                         const DriverOptions& opts, PixelCounters* totals);

}  // namespace mdlc::integrator
