#pragma once
// The brute-force reference: every gather point of a pixel against every light point, each
// non-zero pair with a shadow ray. Slow, but exact for its light points and gather points:
//
//   pixel = Σ_j S_j · ( Le_j + Σ_i M_ji G_ji V_ji I_i )
//
// Every faster method is tested against it.

#include "integrator/integrator.h"

namespace mdlc::integrator {

struct BruteForceSettings {};

class BruteForceIntegrator final : public Integrator {
  public:
    explicit BruteForceIntegrator(BruteForceSettings s = {}) : settings_(s) {}
    std::string name() const override { return "brute"; }
    std::unique_ptr<PixelWorker> makeWorker(const RenderContext& ctx) const override;

  private:
    BruteForceSettings settings_;
};

}  // namespace mdlc::integrator
