#pragma once
// Lightcuts (Walter et al. 2005): one cut through the light trees per gather point
// (integrator/lightcut_kernel.h has the cut itself).
//
// Pixel = Σ_j S_j (Le_j + Σ_{C ∈ cut_j} L_C). Reported cut size of a pixel: the sum of the sizes
// of its gather points' cuts (= the cut size at 1 gather point per pixel).

#include "integrator/cut_rule.h"
#include "integrator/integrator.h"
#include "integrator/method.h"

namespace mdlc::integrator {

/// Default cut cap per gather point (Lightcuts §4.2).
inline constexpr int kLightcutsMaxCut = 1000;

/// The pixel rule's per-cluster fraction of τ (cut_rule.h). Measured over whole frames of the
/// many-lights benchmark (100k light points, 1 gather point per pixel), the 99th percentile of
/// the pixel error is 2.1× the per-cluster threshold at 0.02, 2.6× at 0.01 and 3.2× at 0.005
/// (docs/lightcuts.md, "Accuracy"): at a quarter of τ = 0.02 it is 0.8 τ.
inline constexpr float kLightcutsPixelFraction = 0.25f;

struct LightcutsSettings {
    CutStop stop;  ///< threshold, max cut and stopping rule (integrator/cut_rule.h)
};

class LightcutsIntegrator final : public Integrator {
  public:
    explicit LightcutsIntegrator(LightcutsSettings s) : settings_(s) {}
    std::unique_ptr<PixelWorker> makeWorker(const RenderContext& ctx) const override;
    /// Probes the image's level for the black floor (black_level.h), then the tile driver.
    image::Image render(const RenderContext& ctx, const RenderTarget& target,
                        PixelCounters* totals) const override;
    nlohmann::json settings() const override;
    std::vector<std::string> summaryLines() const override;

  private:
    LightcutsSettings settings_;
    mutable float floor_ = kRadianceFloor;  ///< the last render's floor (settings, summary)
};

/// The factory entry: name, options (cut_options.h), needs (light trees).
MethodInfo lightcutsMethod();

}  // namespace mdlc::integrator
