#pragma once
// The options both cut methods (lightcuts, MDLC) declare, and how they become a CutStop, the
// recorded settings and the summary line. Each method declares them with its own cap and scope
// (a cap per gather point for lightcuts, per pixel for MDLC).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "integrator/cut_rule.h"
#include "integrator/method.h"

namespace mdlc::integrator {

/// --threshold, --max-cut (default `defaultMaxCut`; `capScope` says what one cut covers, e.g.
/// "per gather point") and --stop-rule.
/// cullByDefault: the default of --occlusion-culling (integrator/occlusion.h).
std::vector<OptionSpec> cutOptions(int defaultMaxCut, const std::string& capScope,
                                   bool cullByDefault = false);

/// --fresh-estimates (CutStop::freshEstimates), for the methods whose kernels re-estimate their
/// final cut (lightcuts and mdlc; a method without it keeps freshEstimates off).
OptionSpec freshEstimatesOption();

/// A cut method's stopping settings from its resolved options, with its pixel-rule fraction.
CutStop cutStop(const MethodOptions& o, float pixelFraction);

/// The cut methods' settings as recorded in the output's metadata.
nlohmann::json cutSettings(const CutStop& s);

/// One summary line for a cut's stopping settings, e.g.
/// "  cut: threshold 0.02, rule pixel (each cluster within 0.005 of the total), max 1000";
/// oneGatherPoint, when >= 0, is the per-cluster threshold of pixels with one gather point.
std::string cutSummaryLine(const CutStop& s, double oneGatherPoint = -1.0);

/// The cut methods' error-bound AOVs, read from PixelResult::bound:
///   bound      the luminance of the error bounds left in the pixel's final cut(s): what the
///              cut can promise with visibility ignored (an upper bound on |estimate − exact|
///              wherever every light of the pixel is unblocked);
///   bound_rel  bound / max(luminance of the pixel, kRadianceFloor): the same as a fraction of
///              what the pixel shows, to hold against --threshold;
///   stddev     √(PixelResult::variance): the estimated standard deviation of the pixel's
///              luminance (the variance rule's σ̂, cut_rule.h), visibility included;
///   stddev_rel stddev / max(luminance of the pixel, kRadianceFloor).
std::vector<AovSpec> cutBoundAovs();

}  // namespace mdlc::integrator
