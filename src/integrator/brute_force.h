#pragma once
// The brute-force reference: every gather point of a pixel against every light point, each
// non-zero pair with a shadow ray. Slow, but exact for its light points and gather points:
//
//   pixel = Σ_j S_j · ( Le_j + Σ_i M_ji G_ji V_ji I_i )
//
// Every faster method is tested against it.

#include "integrator/integrator.h"
#include "integrator/method.h"

namespace mdlc::integrator {

class BruteForceIntegrator final : public Integrator {
  public:
    std::unique_ptr<PixelWorker> makeWorker(const RenderContext& ctx) const override;
};

/// The factory entry (no options).
MethodInfo bruteForceMethod();

}  // namespace mdlc::integrator
