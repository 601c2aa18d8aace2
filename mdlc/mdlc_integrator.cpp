#include "mdlc/mdlc_integrator.h"

#include "integrator/black_level.h"
#include "integrator/cut_options.h"

namespace mdlc::md {

nlohmann::json MdlcIntegrator::settings() const {
    integrator::CutStop stop = settings_.stop;
    stop.floor = floor_;
    nlohmann::json j = integrator::cutSettings(stop);
    if (settings_.stop.rule == integrator::StopRule::Pixel)
        j["cluster_threshold_one_gather_point"] = settings_.stopFor(1).clusterThreshold();
    j["moving_lights"] = settings_.clusterMovingLights ? "clustered" : "per-instant";
    return j;
}

std::vector<std::string> MdlcIntegrator::summaryLines() const {
    const bool pixelRule = settings_.stop.rule == integrator::StopRule::Pixel;
    integrator::CutStop stop = settings_.stop;
    stop.floor = floor_;
    return {integrator::cutSummaryLine(
        stop, pixelRule ? static_cast<double>(settings_.stopFor(1).clusterThreshold()) : -1.0)};
}

namespace {

class MdlcWorker final : public integrator::PixelWorker {
  public:
    MdlcWorker(const integrator::RenderContext& ctx, const MdlcSettings& s)
        : ctx_(ctx), kernel_(ctx.scene.accel(), ctx.trees(), s) {}

    integrator::PixelResult renderPixel(int px, int py) override {
        integrator::PixelResult r;
        gather::makeGatherPoints(ctx_.scene, ctx_.camera, ctx_.gather, px, py, gps_);
        Rgb emitted(0.f);
        for (const auto& gp : gps_) emitted += gp.emission * gp.strength;
        r.counters.gatherPoints = gps_.size();
        r.color = emitted;
        r.color += kernel_.cut(gps_, emitted, ctx_.seed, px, py, r.counters);
        r.bound = kernel_.lastBound();
        r.variance = kernel_.lastVariance();
        return r;
    }

  private:
    const integrator::RenderContext& ctx_;
    ProductCutKernel kernel_;
    std::vector<gather::GatherPoint> gps_;
};

}  // namespace

namespace {
/// The probe's cut cap per pixel (integrator/black_level.h): a level, not an image, is wanted.
constexpr int kMdlcProbeCap = 128;
}  // namespace

MdlcSettings withBlackFloor(const MdlcSettings& s, const integrator::RenderContext& ctx,
                            PixelCounters* totals) {
    MdlcSettings out = s;
    if (!integrator::needsBlackLevelProbe(s.stop)) return out;
    MdlcSettings ps = s;
    ps.stop = integrator::probeStop(s.stop, kMdlcProbeCap);
    const integrator::LevelProbe probe = integrator::probeImageLevel(MdlcIntegrator(ps), ctx);
    if (totals) *totals += probe.counters;
    out.stop.floor = integrator::blackFloor(s.stop, probe.meanLuminance);
    return out;
}

image::Image MdlcIntegrator::render(const integrator::RenderContext& ctx,
                                    const integrator::RenderTarget& target,
                                    PixelCounters* totals) const {
    const MdlcSettings s = withBlackFloor(settings_, ctx, totals);
    floor_ = s.stop.floor;
    return MdlcIntegrator(s).Integrator::render(ctx, target, totals);
}

std::unique_ptr<integrator::PixelWorker> MdlcIntegrator::makeWorker(
    const integrator::RenderContext& ctx) const {
    return std::make_unique<MdlcWorker>(ctx, settings_);
}

integrator::MethodInfo mdlcMethod() {
    integrator::MethodInfo m;
    m.name = "mdlc";
    m.description =
        "Multidimensional Lightcuts (2006): one cut per pixel through gather tree x light trees";
    m.options = integrator::cutOptions(kMdlcMaxCut, "per pixel", true);
    m.options.push_back(integrator::OptionSpec::choice(
        "moving-lights",
        "lights that move during the shutter: per-instant = one light tree per instant, paired "
        "with the pixel's gather points of that instant only; clustered = one light tree over "
        "every instant, each node with its intensity per instant, paired with the pixel's "
        "whole gather tree (the paper's design: measured 1.5x fewer pairs and 1.16x faster at "
        "128 instants and 256 gather points, 1.3-1.6x slower at 1-16 gather points and slower "
        "at 8 instants; docs/mdlc.md, \"Moving lights\")",
        "per-instant", {"per-instant", "clustered"}));
    m.options.push_back(integrator::freshEstimatesOption());
    m.needs.lightTrees = true;
    m.aovs = integrator::cutBoundAovs();
    m.make = [](const integrator::MethodOptions& o) {
        MdlcSettings s{integrator::cutStop(o, kMdlcPixelFraction)};
        s.clusterMovingLights = o.word("moving-lights") == "clustered";
        return std::make_unique<MdlcIntegrator>(s);
    };
    return m;
}

void registerMdlcMethods(integrator::MethodTable& table) {
    table.add(mdlcMethod());
}

}  // namespace mdlc::md
