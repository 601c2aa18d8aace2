#pragma once
// When a cut is good enough: the stopping rule shared by lightcuts and MDLC. τ is --threshold.
//
//   pixel (CutStop's default; the methods' --stop-rule default before session 14): stop when
//       the largest cluster bound is at most f·τ × the current estimate of the total: the
//       paper's Weber test (below) at a fraction f of τ, so that τ means what a user reads it
//       as, the pixel's relative error. Why a fraction: a pixel's
//       error is the sum of the errors of the cut's clusters, and many of them end just below
//       the per-cluster threshold, each off by up to its bound (visibility is not bounded, so
//       a representative that is visible or hidden can be off by nearly all of it). Their sum
//       does not stay below the per-cluster threshold. Each method sets f from measurements
//       (kLightcutsPixelFraction, md::kMdlcPixelFraction; docs/lightcuts.md, "Accuracy").
//   max (the paper's, Walter et al. 2005 §4.2): stop when the largest cluster bound is at most
//       τ × the current estimate (Weber's law). Pixel errors then reach 2-4 τ.
//   rss: stop when the root-sum-square of the cut's cluster bounds, sqrt(Σ ub_C²), is at most
//       τ × the estimate. Cluster errors are zero-mean over the representatives' choice and
//       each is bounded by its ub, so their sum has a standard deviation of at most
//       sqrt(Σ ub_C²)/2; it costs about twice the cut of "pixel" for the same accuracy.
//   variance (the default of lightcuts', mdlc's and recon's --stop-rule): the pixel rule, and
//       then also z · σ̂ ≤ τ × the estimate, where σ̂² = Σ_C ρ_C ub_C² estimates the variance
//       of the cut's estimate from the spread its refinements saw
//       (kVarianceZ = 2.576, the normal quantile of 99% two-sided). A cluster's estimate
//       X_C = I_C f(j) (f = M G V, j its representative) has variance I_C² Var f. When a node P
//       is split, its fresh child draws a second member k, and (I_P f(j) − I_P f(k))² / 2 is a
//       two-sample estimate of I_P² Var f (unbiased were j and k drawn alike; k is drawn within
//       the child, so it is a heuristic); ρ = that / ub_P², in [0, ½] (varianceRatio), is given
//       to both children (a child's spread is usually below its parent's; measured, σ̂ errs
//       20-40% high, docs/lightcuts.md "The stddev AOV"), and ¼ to the roots
//       (kRootVarianceRatio). Where the representatives agree
//       (no shadow edge inside the clusters, smooth M G) σ̂ is small and the rule stops where
//       "pixel" does; where visibility flips inside clusters, it refines on. MDLC's pairs do the
//       same with their representative pairs: W_P f(j, i) against W_P f(j', i'), the fresh
//       child's pair (mdlc/product_cut.cpp). Measured in docs/lightcuts.md, "The variance rule".
// Either way the node with the largest bound is refined first (under the variance rule too:
// refining the largest ρ ub² selects the ρ that came out high by chance, and σ̂ then falls
// faster than the error, docs/lightcuts.md), and the cut never exceeds maxCut nodes (0 = no cap).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace mdlc::integrator {

enum class StopRule { Pixel, Max, Rss, Variance };

/// z of the variance rule: the standard normal quantile of 0.995 (99% of a normal error within
/// ±z σ). Not a tuned constant: it is what "99% of pixels within τ" asks of a normal estimate.
inline constexpr double kVarianceZ = 2.576;

/// The variance rule's ratio ρ of a node that has not been refined from anything (a root, a
/// pair of the initial cut): ¼, the largest variance of a value in [0, ub], over ub².
inline constexpr float kRootVarianceRatio = 0.25f;

/// The variance rule's ratio ρ from one refinement (see above), given to both children:
/// d = the luminance of the parent's estimate from its representative minus the same from the
/// fresh child's (I_P f(j) − I_P f(k)), parentKey = the parent's bound luminance. d² / 2 over
/// parentKey², clamped to [0, ½] (both estimates lie in [0, ub_P], so |d| ≤ ub_P). `parentRatio`
/// (the parent's own ρ) when the parent has no finite bound (keyed the largest float,
/// cut_heap.h) or the ratio is not finite.
inline float varianceRatio(float d, float parentKey, float parentRatio) {
    if (!(parentKey > 0.f) || !(parentKey < std::numeric_limits<float>::max())) return parentRatio;
    const float r = d * d / (2.f * parentKey * parentKey);
    return std::isfinite(r) ? std::clamp(r, 0.f, 0.5f) : parentRatio;
}

/// Parses "pixel", "max", "rss" or "variance"; throws mdlc::Error otherwise.
StopRule parseStopRule(const std::string& name);
const char* stopRuleName(StopRule r);

/// The least total a cut's threshold is relative to when nothing sets another, in the scene's
/// radiance units. A gather point that no light reaches has an estimate of exactly 0 and bounds
/// that are tiny but positive (a surface in the plane of the lights, whose bounds keep a float
/// slack), so the relative test alone would refine it to the cap for nothing: with a floor,
/// bounds below τ × 1e-5 are done. The black level (CutStop::blackLevel, black_level.h) raises
/// it to a fraction of the image's level.
inline constexpr float kRadianceFloor = 1e-5f;

struct CutStop {
    float threshold = 0.02f;
    int maxCut = 1000;
    StopRule rule = StopRule::Pixel;
    float pixelFraction = 0.25f;  ///< f of the pixel rule (set by each method)
    /// --black-level: the floor is this fraction of the image's mean luminance (black_level.h);
    /// 0 (the default) = the absolute kRadianceFloor only.
    float blackLevel = 0.f;
    /// The least total the threshold is relative to (CutHeap::done): a pixel darker than this
    /// is held to the absolute error of a pixel at this level. Set per render from blackLevel.
    float floor = kRadianceFloor;
    /// --occlusion-culling: nodes proved fully blocked stay unrefined (integrator/occlusion.h).
    bool cullOccluded = false;
    /// --fresh-estimates (lightcuts, mdlc): once the cut is fixed, every inexact node is
    /// estimated again from a fresh draw of its representative, independent of the stop, so the
    /// stop cannot bias the result (docs/mdlc.md, "The stop's bias, and fresh estimates").
    bool freshEstimates = false;

    /// The bound, relative to the estimate, that each cluster must reach under the max-bound
    /// rules (pixel and max).
    float clusterThreshold() const {
        return rule == StopRule::Pixel || rule == StopRule::Variance ? threshold * pixelFraction
                                                                     : threshold;
    }
    /// True for the rules whose test sums over every node of the cut (rss, variance), so
    /// that every key must be the node's own bound when it decides.
    bool sumsEveryKey() const { return rule == StopRule::Rss || rule == StopRule::Variance; }

    /// topKey: the largest bound in the cut (luminance); sumSq: Σ of the squared bounds of the
    /// cut's inexact nodes; sumVar: Σ ρ ub² over them (the variance rule); total: the current
    /// estimate (luminance).
    bool done(float topKey, double sumSq, double sumVar, float total, size_t cutSize) const {
        if (maxCut > 0 && cutSize >= static_cast<size_t>(maxCut)) return true;
        if (rule == StopRule::Rss) {
            const double limit = static_cast<double>(threshold) * total;
            return sumSq <= limit * limit;  // false for NaN and +inf
        }
        if (!(topKey <= static_cast<double>(clusterThreshold()) * total)) return false;
        if (rule != StopRule::Variance) return true;
        const double limit = static_cast<double>(threshold) * total / kVarianceZ;
        return sumVar <= limit * limit;  // false for NaN and +inf
    }

    /// The rss and variance rules keep their sums incrementally, which is inexact when a huge
    /// (or infinite) bound leaves the cut: the caller recomputes the sums from the cut when this
    /// says so, i.e. when a running sum is not finite or claims the cut is done (so a stop is
    /// always decided on exact sums).
    bool needsExactSum(float topKey, double sumSq, double sumVar, float total,
                       size_t cutSize) const {
        return sumsEveryKey() && (!std::isfinite(sumSq) || !std::isfinite(sumVar) ||
                                  done(topKey, sumSq, sumVar, total, cutSize));
    }
};

}  // namespace mdlc::integrator
