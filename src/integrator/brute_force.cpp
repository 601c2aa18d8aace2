#include "integrator/brute_force.h"

#include "integrator/pair_eval.h"

namespace mdlc::integrator {

namespace {

class BruteForceWorker final : public PixelWorker {
  public:
    explicit BruteForceWorker(const RenderContext& ctx) : ctx_(ctx) {}

    PixelResult renderPixel(int px, int py) override {
        PixelResult r;
        gather::makeGatherPoints(ctx_.scene, ctx_.camera, ctx_.gather, px, py, gps_);
        const auto& accel = ctx_.scene.accel();
        const auto& L = ctx_.lights;
        for (const auto& gp : gps_) {
            ++r.counters.gatherPoints;
            Rgb sum = gp.emission;
            if (gp.surface) {
                // One loop per light type; each pair is M·G·I times its visibility.
                auto accumulate = [&](const auto& lights) {
                    for (const auto& l : lights) {
                        ++r.counters.pairsEvaluated;
                        Rgb value;
                        render::Ray shadow;
                        if (!evalLight(gp, l, &value, &shadow)) continue;
                        ++r.counters.shadowRays;
                        if (!accel.occluded(shadow)) sum += value;
                    }
                };
                accumulate(L.omni);
                accumulate(L.oriented);
                accumulate(L.directional);
            }
            r.color += sum * gp.strength;
        }
        r.counters.cutSize = r.counters.pairsEvaluated;
        return r;
    }

  private:
    const RenderContext& ctx_;
    std::vector<gather::GatherPoint> gps_;
};

}  // namespace

std::unique_ptr<PixelWorker> BruteForceIntegrator::makeWorker(const RenderContext& ctx) const {
    return std::make_unique<BruteForceWorker>(ctx);
}

MethodInfo bruteForceMethod() {
    MethodInfo m;
    m.name = "brute";
    m.description = "reference: every gather point x every light point, one shadow ray per pair";
    m.make = [](const MethodOptions&) { return std::make_unique<BruteForceIntegrator>(); };
    return m;
}

}  // namespace mdlc::integrator
