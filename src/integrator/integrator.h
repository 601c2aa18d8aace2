#pragma once
// The integrator interface. Every algorithm (brute force, lightcuts, MDLC, reconstruction cuts)
// is a settings struct, a driver (an Integrator) and a per-pixel worker (a PixelWorker per
// thread, holding its scratch memory). They are peers chosen by name from one factory table
// (integrator/method.h: each layer registers its methods with their options, counters and
// AOVs; app/integrators.cpp assembles the table).
//
// Per-image data (the render scene, light points, light trees) is built before the render and
// handed in through the RenderContext (job/frame.h builds and keeps it), so several methods can
// render from the same data and a caller can keep it for the next render.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/color.h"
#include "core/stats.h"
#include "gather/pixel_gather.h"
#include "image/image.h"
#include "integrator/method.h"
#include "light/light_points.h"
#include "light/light_sets.h"
#include "render/camera.h"
#include "render/render_scene.h"

namespace mdlc::integrator {

/// Everything a render reads; all of it is immutable during the render.
struct RenderContext {
    const render::RenderScene& scene;
    const render::Camera& camera;
    const light::LightPoints& lights;
    const gather::GatherOptions& gather;
    uint64_t seed = 0;
    /// The light forests over `lights`, for methods that declare MethodNeeds::lightTrees
    /// (nullptr otherwise).
    const light::InstantLightSets* lightTrees = nullptr;

    /// *lightTrees; throws mdlc::Error when the caller did not build them.
    const light::InstantLightSets& trees() const;
};

/// Per-pixel output: the pixel value, its counters and the values of the method's own AOVs.
struct PixelResult {
    static constexpr int kMaxMethodValues = 8;
    Rgb color{0.f};
    PixelCounters counters;
    /// Cut methods: the luminance of the error bounds left in the pixel's final cut(s), in the
    /// pixel's units (Σ over gather points of strength × bound for per-point cuts); what the
    /// cut promises where every light is unblocked. Read by the `bound` AOVs (cutBoundAovs).
    float bound = 0.f;
    /// Cut methods: the estimated variance of the pixel's luminance, Σ ρ ub² over its final
    /// cut(s) (integrator/cut_rule.h, the variance rule; Σ strength² × it over gather points
    /// for per-point cuts, whose errors are independent). Read by the `stddev` AOVs.
    float variance = 0.f;
    std::array<float, kMaxMethodValues> values{};  ///< read by the method's AovSpecs
};

/// Renders pixels; one per thread, never shared, so it may keep scratch buffers.
class PixelWorker {
  public:
    virtual ~PixelWorker() = default;
    /// The value of pixel (px, py) in display coordinates. Must depend only on the context and
    /// (px, py), never on which thread or in which order pixels are rendered.
    virtual PixelResult renderPixel(int px, int py) = 0;
};

/// What to render: the pixels and the channels beyond R, G, B.
struct RenderTarget {
    image::Window window;       ///< pixels to render (display coordinates)
    std::vector<AovSpec> aovs;  ///< extra channels, in order
    bool progress = true;       ///< show progress on stderr
};

class Integrator {
  public:
    virtual ~Integrator() = default;
    virtual std::unique_ptr<PixelWorker> makeWorker(const RenderContext& ctx) const = 0;

    /// Renders the target's window. The image has channels R, G, B and one per AOV; its display
    /// window is the camera's full frame. Adds the counters of every pixel to *totals. By
    /// default the tile driver (render_driver.h) runs a worker per thread over the pixels; a
    /// method that makes passes over the image overrides it. Everything it does is timed as
    /// render. Must give the same image for any thread count.
    virtual image::Image render(const RenderContext& ctx, const RenderTarget& target,
                                PixelCounters* totals) const;

    /// The method's settings, recorded in the output's metadata.
    virtual nlohmann::json settings() const { return nlohmann::json::object(); }
    /// Lines for the end-of-render summary (how the method stopped, ...).
    virtual std::vector<std::string> summaryLines() const { return {}; }
};

}  // namespace mdlc::integrator
