#pragma once
// Reconstruction cuts over MDLC (Walter et al. 2005 §5, on top of Walter et al. 2006;
// docs/recon.md): full MDLC cuts at anchor pixels on a grid `spacing` pixels apart, the grid
// refined where the anchors of a block disagree, and every other pixel reconstructed from its
// block's four corner anchors.
//
// A reconstructed pixel keeps its own gather points (its antialiasing, motion blur, depth of
// field, materials and textures). It walks the static lights' trees top-down and sorts each
// node n by what its block's anchors hold for it:
//   - dark at every anchor (no unblocked shadow ray): skipped, no ray;
//   - unblocked at every anchor and smooth, lum(max − min of the anchors' illumination)
//     ≤ smooth · τ · (the smallest anchor total), and near-linear across the block
//     (interpolationError in recon/anchors.h within the same tolerance): its illumination is
//     interpolated bilinearly
//     by the pixel's position in the block and the pixel's own material is applied at the
//     interpolated mean direction, Σ_j S_j f_r(ω) cos θ_j · Ẽ; no ray;
//   - on or below an anchor's cut, a leaf, or small (lum(max) ≤ smooth · τ · total): evaluated
//     as MDLC does, with shadow rays (the pixel's product cut starts there);
//   - anything else: refined.
// A node an anchor holds nothing about (below its cut, or an anchor without a surface) falls
// back to MDLC below it. Lights that move during the shutter are always left to MDLC.
//
// Blocks: a block is split in four (down to 2×2 pixels, where every pixel is an anchor) when its
// corner anchors see different meshes or materials, a pixel of mixed materials, normals more
// than normalAngle apart, depths more than depthRatio apart, the background at some corner but
// not at another, moving geometry, or a share of more than `visibility` of one anchor's light
// in nodes that another anchor sees fully blocked. A reconstructed pixel whose own gather
// points hit a mesh none of its anchors hit, face away from theirs, or move, is rendered with
// full MDLC. When geometry moves during the shutter and one of the pixel's gather points is at
// an instant not all four anchors saw, a node keeps the anchors' values only if no shadow ray
// from the block to it can cross the box a moving mesh sweeps (docs/recon.md, "Time").

#include "integrator/integrator.h"
#include "integrator/method.h"
#include "mdlc/product_cut.h"

namespace mdlc::recon {

struct ReconSettings {
    md::MdlcSettings mdlc;        ///< the anchors' cuts and the cuts below evaluated nodes
    int spacing = 8;              ///< anchor grid spacing, a power of two >= 2
    float normalAngle = 0.5236f;  ///< radians (30°)
    float depthRatio = 0.2f;      ///< split when max depth > (1 + depthRatio) · min depth
    float visibility = 0.1f;      ///< share of an anchor's light another sees blocked
    float smooth = 0.04f;         ///< the interpolation and "small" tolerances, a fraction of τ
    float minRoughness = 0.5f;    ///< interpolate only where every gather point is this rough
    bool interpolate = true;      ///< off: no node is interpolated (a test hook)
    bool skip = true;             ///< off: no node is skipped (a test hook)
};

class ReconIntegrator final : public integrator::Integrator {
  public:
    explicit ReconIntegrator(ReconSettings s) : s_(s) {}
    std::unique_ptr<integrator::PixelWorker> makeWorker(
        const integrator::RenderContext& ctx) const override;
    image::Image render(const integrator::RenderContext& ctx,
                        const integrator::RenderTarget& target,
                        PixelCounters* totals) const override;
    nlohmann::json settings() const override;
    std::vector<std::string> summaryLines() const override;

  private:
    ReconSettings s_;
    mutable PixelCounters last_;  ///< the last render's totals, for the summary
    mutable float floor_ = integrator::kRadianceFloor;  ///< the last render's black floor
};

/// Counter slots (MethodInfo::counters order).
enum ReconCounter {
    kAnchorPixels,
    kReconstructedPixels,
    kAnchorRays,
    kReconstructedRays,
    kNodesSkipped,
    kNodesInterpolated,
    kNodesEvaluated,
    kNodesRefined,
};

integrator::MethodInfo reconMethod();

}  // namespace mdlc::recon
