#pragma once
// Lightcuts (Walter et al. 2005): one cut through the light trees per gather point.
//
// For a gather point x, a cut is a set of light-tree nodes partitioning the light points. Each
// node C is estimated from its representative j: L_C ≈ M_j G_j V_j · I_C (one shadow ray), and
// bounded by err_ub(C) = M_ub G_ub I_C (bounds.h). Starting from the roots, the node with the
// largest bound is replaced by its children until that bound is at most the per-cluster
// threshold × the current total (Weber's law; under the default pixel rule the per-cluster
// threshold is kLightcutsPixelFraction × --threshold, cut_rule.h) or the cut has maxCut nodes.
// The total is the estimate plus the gather point's own emission, at least kRadianceFloor. The
// child that inherited the parent's representative reuses its evaluation, so a refinement costs
// one new evaluation and at most one shadow ray.
//
// Pixel = Σ_j S_j (Le_j + Σ_{C ∈ cut_j} L_C). Reported cut size of a pixel: the sum of the sizes
// of its gather points' cuts (= the cut size at 1 gather point per pixel).

#include "integrator/integrator.h"
#include "light/light_sets.h"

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
    std::string name() const override { return "lightcuts"; }
    void prepare(const RenderContext& ctx) override;
    std::unique_ptr<PixelWorker> makeWorker(const RenderContext& ctx) const override;
    nlohmann::json settings() const override;

  private:
    LightcutsSettings settings_;
    light::InstantLightSets sets_;
};

}  // namespace mdlc::integrator
