#include "integrator/lightcuts.h"

#include "core/sampling.h"
#include "integrator/black_level.h"
#include "integrator/cut_options.h"
#include "integrator/lightcut_kernel.h"

namespace mdlc::integrator {

namespace {
/// The probe's cut cap per gather point (black_level.h): a level, not an image, is wanted.
constexpr int kLightcutsProbeCap = 32;
}  // namespace

nlohmann::json LightcutsIntegrator::settings() const {
    CutStop stop = settings_.stop;
    stop.floor = floor_;
    return cutSettings(stop);
}

std::vector<std::string> LightcutsIntegrator::summaryLines() const {
    CutStop stop = settings_.stop;
    stop.floor = floor_;
    return {cutSummaryLine(stop)};
}

image::Image LightcutsIntegrator::render(const RenderContext& ctx, const RenderTarget& target,
                                         PixelCounters* totals) const {
    LightcutsSettings s = settings_;
    if (needsBlackLevelProbe(s.stop)) {
        LightcutsSettings ps = s;
        ps.stop = probeStop(s.stop, kLightcutsProbeCap);
        const LevelProbe probe = probeImageLevel(LightcutsIntegrator(ps), ctx);
        if (totals) *totals += probe.counters;
        s.stop.floor = blackFloor(s.stop, probe.meanLuminance);
    }
    floor_ = s.stop.floor;
    return LightcutsIntegrator(s).Integrator::render(ctx, target, totals);
}

namespace {

class LightcutsWorker final : public PixelWorker {
  public:
    LightcutsWorker(const RenderContext& ctx, const LightcutsSettings& s)
        : ctx_(ctx), kernel_(ctx.scene.accel(), ctx.trees(), s.stop) {}

    PixelResult renderPixel(int px, int py) override {
        PixelResult r;
        gather::makeGatherPoints(ctx_.scene, ctx_.camera, ctx_.gather, px, py, gps_);
        for (uint32_t j = 0; j < gps_.size(); ++j) {
            const gather::GatherPoint& gp = gps_[j];
            ++r.counters.gatherPoints;
            Rgb sum = gp.emission;
            if (gp.surface) {
                // The stream of --fresh-estimates, per gather point (deterministic, as the
                // gather points are).
                const uint64_t fresh =
                    streamSeed(ctx_.seed, static_cast<uint64_t>(Stream::FreshReps),
                               static_cast<uint64_t>(px), static_cast<uint64_t>(py), j);
                sum += kernel_.cut(gp, r.counters, nullptr, fresh);
                r.bound += kernel_.lastBound() * gp.strength;
                r.variance += kernel_.lastVariance() * gp.strength * gp.strength;
            }
            r.color += sum * gp.strength;
        }
        return r;
    }

  private:
    const RenderContext& ctx_;
    LightcutKernel kernel_;
    std::vector<gather::GatherPoint> gps_;
};

}  // namespace

std::unique_ptr<PixelWorker> LightcutsIntegrator::makeWorker(const RenderContext& ctx) const {
    return std::make_unique<LightcutsWorker>(ctx, settings_);
}

MethodInfo lightcutsMethod() {
    MethodInfo m;
    m.name = "lightcuts";
    m.description =
        "Lightcuts (2005): one error-bounded cut through the light trees per gather point";
    // Occlusion culling on: a lightcut's representatives are fixed, so culling leaves the cut
    // the same wherever the cap does not bind (a culled node's leaves are all 0, and every
    // other node is refined exactly when its bound exceeds the threshold), and saves the cap
    // where it does (docs/lightcuts.md, "Occlusion culling").
    m.options = cutOptions(kLightcutsMaxCut, "per gather point", true);
    m.options.push_back(freshEstimatesOption());
    m.needs.lightTrees = true;
    m.aovs = cutBoundAovs();
    m.make = [](const MethodOptions& o) {
        return std::make_unique<LightcutsIntegrator>(
            LightcutsSettings{cutStop(o, kLightcutsPixelFraction)});
    };
    return m;
}

}  // namespace mdlc::integrator
