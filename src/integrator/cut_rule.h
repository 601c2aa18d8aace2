#pragma once
// When a cut is good enough: the stopping rule shared by lightcuts and MDLC.
//
//   max (the paper's, Walter et al. 2005 §4.2): stop when the largest cluster bound is at most
//       τ × the current estimate of the total (Weber's law).
//   rss: stop when the root-sum-square of the cut's cluster bounds, sqrt(Σ ub_C²), is at most
//       τ × the estimate. Cluster errors are zero-mean over the representatives' choice and
//       each is bounded by its ub, so their sum has a standard deviation of at most
//       sqrt(Σ ub_C²)/2 or so; under "max" a pixel's error grows with the number of clusters near
//       the threshold (docs/lightcuts.md, "Accuracy"), under "rss" it does not.
// Either way the node with the largest bound is refined first, and the cut never exceeds maxCut
// nodes (0 = no cap).

#include <cmath>
#include <cstddef>
#include <string>

namespace mdlc::integrator {

enum class StopRule { Max, Rss };

/// Parses "max" or "rss"; throws mdlc::Error otherwise.
StopRule parseStopRule(const std::string& name);
const char* stopRuleName(StopRule r);

struct CutStop {
    float threshold = 0.02f;
    int maxCut = 1000;
    StopRule rule = StopRule::Max;

    /// topKey: the largest bound in the cut (luminance); sumSq: Σ of the squared bounds of the
    /// cut's inexact nodes; total: the current estimate (luminance).
    bool done(float topKey, double sumSq, float total, size_t cutSize) const {
        if (maxCut > 0 && cutSize >= static_cast<size_t>(maxCut)) return true;
        const double limit = static_cast<double>(threshold) * total;
        if (rule == StopRule::Max) return topKey <= limit;
        return sumSq <= limit * limit;  // false for NaN and +inf
    }

    /// The rss rule keeps Σ ub² incrementally, which is inexact when a huge (or infinite) bound
    /// leaves the cut: the caller recomputes the sum from the cut when this says so, i.e. when
    /// the running sum is not finite or claims the cut is done (so a stop is always decided on
    /// an exact sum).
    bool needsExactSum(float topKey, double sumSq, float total, size_t cutSize) const {
        return rule == StopRule::Rss &&
               (!std::isfinite(sumSq) || done(topKey, sumSq, total, cutSize));
    }
};

}  // namespace mdlc::integrator
