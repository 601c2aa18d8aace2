#pragma once
// Multidimensional Lightcuts (Walter et al. 2006): one cut per pixel through the product graph
// of the pixel's gather tree and the light trees.
//
//   pixel = Σ_j S_j Le_j + Σ_{(g,l) ∈ cut} S_g · M G V(rep_g, rep_l) · I_l
//
// A product-graph node (g, l) stands for every pair of a gather point of g and a light of l; its
// estimate evaluates its own representative pair once (one shadow ray: a gather point of g
// drawn ∝ strength, a light of l drawn ∝ luminance, from the pixel's stream) and is unbiased
// over that choice. The cut starts at (coherent gather nodes, each light root); the node with
// the largest bound S_g I_l M_ub G_ub (pair_bounds.h) is replaced by its two children on the
// gather side or the light side (refinement heuristic below, docs/mdlc.md), until the largest
// bound is ≤ threshold × the pixel estimate (the threshold as integrator/cut_rule.h applies it:
// under the default pixel rule, kMdlcPixelFraction of --threshold), or the cut holds maxCut
// nodes (kMdlcMaxCut unless set). The child that holds both of the parent's representatives reuses
// its evaluation; the other draws its own pair, so pairs that share a cluster do not share its
// error.
//
// Refinement side: a leaf can only be split on the other side; otherwise the light side is split
// when its cluster is larger than the gather cluster — box diagonals for omni and oriented
// lights, and for directional lights the chord of their direction box against the chord of the
// gather cluster's normal cone — and the gather side otherwise.
//
// Statistics: cutSize = the pixel's cut size; pairsEvaluated = product-graph nodes evaluated.
//
// Motion blur: static lights form one light forest shared by every instant; lights that move
// have one forest per instant (light_sets.h), and each gather point is paired, as a leaf, with
// the forest of its own instant, so every representative pair shares an instant. (Moving
// lights therefore cost like per-gather-point lightcuts; per-instant representatives inside one
// light tree, as the paper keeps, would let gather clusters share them.)

#include "integrator/integrator.h"
#include "light/light_sets.h"

namespace mdlc::md {

/// Default cap of a pixel's cut. Larger than lightcuts' 1000 per gather point: one cut serves
/// all of a pixel's gather points, and the paper's own averages (821 and 936 pairs, digest §2.12)
/// would be clipped by 1000; at 64 gather points and --threshold 0.005 a 1000 cap held the
/// roulette crop to 94% of pixels within 2% instead of 99.6%.
inline constexpr int kMdlcMaxCut = 10000;

/// The pixel rule's per-cluster fraction of τ (integrator/cut_rule.h). Smaller than lightcuts'
/// quarter: one cut serves all of a pixel's gather points, so the pixel's error is the sum over
/// one cut's clusters, where lightcuts averages the independent errors of one cut per gather
/// point, and the more clusters the cut holds the more errors add: measured on
/// tests/mdlc_test.cpp's scene at 32 gather points, the 99th percentile of the pixel error is
/// 4.9× the per-cluster threshold at τ/4 (2.4%), 6.1× at τ/6 (2.0%) and 7.3× at τ/8 (1.8%).
/// A pixel with a single surface gather point takes lightcuts' fraction: its cut is a lightcut.
inline constexpr float kMdlcPixelFraction = 1.f / 8.f;

struct MdlcSettings {
    integrator::CutStop stop;  ///< threshold, max cut and stopping rule (integrator/cut_rule.h)

    /// The stop of a pixel with `surfacePoints` surface gather points: with one, the cut is a
    /// lightcut and takes lightcuts' pixel fraction instead of kMdlcPixelFraction.
    integrator::CutStop stopFor(uint32_t surfacePoints) const;
};

class MdlcIntegrator final : public integrator::Integrator {
  public:
    explicit MdlcIntegrator(MdlcSettings s) : settings_(s) {}
    std::string name() const override { return "mdlc"; }
    void prepare(const integrator::RenderContext& ctx) override;
    std::unique_ptr<integrator::PixelWorker> makeWorker(
        const integrator::RenderContext& ctx) const override;
    nlohmann::json settings() const override;

  private:
    MdlcSettings settings_;
    light::InstantLightSets sets_;
};

/// This layer's entries for the factory table.
std::vector<integrator::IntegratorEntry> integrators();

}  // namespace mdlc::md
