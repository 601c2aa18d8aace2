#pragma once
// Multidimensional Lightcuts (Walter et al. 2006): one cut per pixel through the product graph
// of the pixel's gather tree and the light trees (mdlc/product_cut.h has the cut itself).
//
// Statistics: cutSize = the pixel's cut size; pairsEvaluated = product-graph nodes evaluated.

#include "integrator/integrator.h"
#include "integrator/method.h"
#include "mdlc/product_cut.h"

namespace mdlc::md {

class MdlcIntegrator final : public integrator::Integrator {
  public:
    explicit MdlcIntegrator(MdlcSettings s) : settings_(s) {}
    std::unique_ptr<integrator::PixelWorker> makeWorker(
        const integrator::RenderContext& ctx) const override;
    /// Probes the image's level for the black floor (integrator/black_level.h), then the tile
    /// driver.
    image::Image render(const integrator::RenderContext& ctx,
                        const integrator::RenderTarget& target,
                        PixelCounters* totals) const override;
    nlohmann::json settings() const override;
    std::vector<std::string> summaryLines() const override;

  private:
    MdlcSettings settings_;
    mutable float floor_ = integrator::kRadianceFloor;  ///< the last render's floor
};

/// The black level's probe for MDLC-based methods (recon too): the stop `s` with its floor set
/// from a probe of the image (integrator/black_level.h), whose counters are added to *totals.
MdlcSettings withBlackFloor(const MdlcSettings& s, const integrator::RenderContext& ctx,
                            PixelCounters* totals);

/// The factory entry: name, options (integrator/cut_options.h), needs (light trees).
integrator::MethodInfo mdlcMethod();

/// This layer's methods, registered in one place: one line per method.
void registerMdlcMethods(integrator::MethodTable& table);

}  // namespace mdlc::md
