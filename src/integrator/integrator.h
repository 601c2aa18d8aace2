#pragma once
// The integrator interface. Every algorithm (brute force, lightcuts, MDLC, reconstruction cuts)
// is a settings struct, a driver (an Integrator: prepare() builds per-image data such as light
// trees) and a per-pixel worker (a PixelWorker per thread, holding its scratch memory). They are
// peers chosen by name from one factory table (app/integrators.cpp assembles it from each
// layer's entries, since the core does not know the layers above it).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/color.h"
#include "core/stats.h"
#include "gather/pixel_gather.h"
#include "integrator/cut_rule.h"
#include "light/light_points.h"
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
};

/// Per-pixel output: the pixel value and its counters.
struct PixelResult {
    Rgb color{0.f};
    PixelCounters counters;
};

/// Renders pixels; one per thread, never shared, so it may keep scratch buffers.
class PixelWorker {
  public:
    virtual ~PixelWorker() = default;
    /// The value of pixel (px, py) in display coordinates. Must depend only on the context and
    /// (px, py), never on which thread or in which order pixels are rendered.
    virtual PixelResult renderPixel(int px, int py) = 0;
};

class Integrator {
  public:
    virtual ~Integrator() = default;
    virtual std::string name() const = 0;
    /// Per-image preparation (light trees...). Timed as the build phase.
    virtual void prepare(const RenderContext& ctx) {}
    virtual std::unique_ptr<PixelWorker> makeWorker(const RenderContext& ctx) const = 0;
    /// The algorithm's settings, recorded in the output's metadata.
    virtual nlohmann::json settings() const { return nlohmann::json::object(); }
};

/// Algorithm parameters from the command line. Each factory copies what its settings struct
/// needs; unused fields are ignored by that method.
struct IntegratorOptions {
    float threshold = 0.02f;  ///< relative error target of the cut methods (cut_rule.h)
    int maxCut = -1;  ///< cut size cap of the cut methods: 0 = none, < 0 = the method's default
    StopRule stopRule = StopRule::Pixel;  ///< how the threshold is applied (cut_rule.h)
};

/// The method's cap unless the options set one.
inline int maxCutOr(const IntegratorOptions& o, int methodDefault) {
    return o.maxCut < 0 ? methodDefault : o.maxCut;
}

/// A cut method's stopping settings from the options: its own cap and pixel-rule fraction
/// unless the options set a cap.
inline CutStop cutStop(const IntegratorOptions& o, int methodMaxCut, float pixelFraction) {
    CutStop s;
    s.threshold = o.threshold;
    s.maxCut = maxCutOr(o, methodMaxCut);
    s.rule = o.stopRule;
    s.pixelFraction = pixelFraction;
    return s;
}

/// The cut methods' settings as recorded in the output's metadata.
inline nlohmann::json cutSettings(const CutStop& s) {
    nlohmann::json j = {
        {"threshold", s.threshold}, {"max_cut", s.maxCut}, {"stop_rule", stopRuleName(s.rule)}};
    if (s.rule != StopRule::Rss) j["cluster_threshold"] = s.clusterThreshold();
    return j;
}

struct IntegratorEntry {
    std::string name;
    std::string description;
    std::function<std::unique_ptr<Integrator>(const IntegratorOptions&)> make;
};

/// The core layer's integrators (brute force, ...).
std::vector<IntegratorEntry> coreIntegrators();

}  // namespace mdlc::integrator
