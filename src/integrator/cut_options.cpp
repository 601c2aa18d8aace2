#include "integrator/cut_options.h"

#include <algorithm>
#include <cmath>

#include "integrator/cut_heap.h"
#include "integrator/integrator.h"

#include <cstdio>
#include <limits>

namespace mdlc::integrator {

namespace {
/// --stop-rule's help. The figures are docs/benchmarks.md's, "The error contract".
constexpr const char* kVarianceHelp =
    "variance (the default): the pixel rule, then on until 2.576 x the cut's standard deviation, "
    "estimated from the spread its refinements saw, is <= threshold x estimate; measured at the "
    "defaults with lightcuts and mdlc, 99.8-100% of pixels within the threshold of brute force on "
    "four scenes, 89% on "
    "panels that shadow each other everywhere and 86% of the lit pixels of a floor lit through "
    "an opening, where the --max-cut cap binds (99.45% and 99.4% with --max-cut 0) "
    "(docs/benchmarks.md, \"The error contract\"); ";
constexpr const char* kPixelHelp =
    "pixel: stop when every cluster bound <= a fraction of threshold x estimate (1/4 for "
    "lightcuts, 1/8 for mdlc at several samples); measured, 98.9-99.6% of pixels within the "
    "threshold of brute force on three scenes, 78% on panels that shadow each other everywhere, "
    "78-100% of the lit pixels of a floor lit through an opening (docs/benchmarks.md); ";
constexpr const char* kOtherRulesHelp =
    "max: <= threshold x estimate (the paper's Weber test); rss: when the root-sum-square of "
    "the bounds is <= threshold x estimate";
}  // namespace

std::vector<OptionSpec> cutOptions(int defaultMaxCut, const std::string& capScope,
                                   bool cullByDefault) {
    return {
        OptionSpec::real("threshold",
                         "relative error target of a pixel for the cut methods (see --stop-rule)",
                         0.02, 0.0, 1.0),
        OptionSpec::integer("max-cut", "largest cut, " + capScope + "; 0 = none", defaultMaxCut, 0,
                            std::numeric_limits<int>::max()),
        OptionSpec::choice("stop-rule", std::string(kVarianceHelp) + kPixelHelp + kOtherRulesHelp,
                           "variance", {"pixel", "max", "rss", "variance"}),
        OptionSpec::real(
            "black-level",
            "a pixel darker than this fraction of the image's mean luminance is held "
            "to the absolute error of a pixel at that level (at 0.1, a few 8-bit "
            "steps near black when the mean is shown at middle grey), so that shadowed "
            "pixels stop earlier; 0 = off, an absolute floor of 1e-5 "
            "(docs/lightcuts.md, \"Dark pixels\")",
            0.0, 0.0, 1.0),
        OptionSpec::choice(
            "occlusion-culling",
            "on: a cut node whose representative is blocked, and whose every shadow ray one "
            "opaque static triangle or flat quad provably blocks, is kept as an exact 0 instead "
            "of refined, "
            "so shadowed pixels stop early (integrator/occlusion.h, docs/lightcuts.md "
            "\"Occlusion culling\"); off: every node is refined by its bound alone",
            cullByDefault ? "on" : "off", {"on", "off"}),
    };
}

OptionSpec freshEstimatesOption() {
    return OptionSpec::choice(
        "fresh-estimates",
        "on: once a cut is fixed, every inexact cluster is estimated again from a fresh draw of "
        "its representatives, independent of the stop, so the stop cannot bias the result "
        "(measured without it: below the noise of 48-64 seeds at the defaults; at coarse "
        "thresholds +0.24% +- 0.07% for mdlc at 0.8, +0.68% +- 0.49% for lightcuts at max 0.3; "
        "docs/mdlc.md, \"The stop's bias, and fresh estimates\"), at one more shadow ray per "
        "inexact cluster",
        "off", {"on", "off"});
}

CutStop cutStop(const MethodOptions& o, float pixelFraction) {
    CutStop s;
    s.threshold = static_cast<float>(o.real("threshold"));
    s.maxCut = static_cast<int>(o.integer("max-cut"));
    s.rule = parseStopRule(o.word("stop-rule"));
    s.pixelFraction = pixelFraction;
    s.blackLevel = static_cast<float>(o.real("black-level"));
    s.cullOccluded = o.word("occlusion-culling") == "on";
    s.freshEstimates = o.has("fresh-estimates") && o.word("fresh-estimates") == "on";
    return s;
}

nlohmann::json cutSettings(const CutStop& s) {
    nlohmann::json j = {
        {"threshold", s.threshold}, {"max_cut", s.maxCut}, {"stop_rule", stopRuleName(s.rule)}};
    if (s.rule != StopRule::Rss) j["cluster_threshold"] = s.clusterThreshold();
    j["black_level"] = s.blackLevel;
    j["floor"] = s.floor;
    j["occlusion_culling"] = s.cullOccluded;
    j["fresh_estimates"] = s.freshEstimates;
    return j;
}

std::string cutSummaryLine(const CutStop& s, double oneGatherPoint) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "  cut: threshold %g, rule %s", static_cast<double>(s.threshold),
                  stopRuleName(s.rule));
    std::string line = buf;
    if (s.rule != StopRule::Rss) {
        std::snprintf(buf, sizeof buf, " (each cluster within %g of the total",
                      static_cast<double>(s.clusterThreshold()));
        line += buf;
        if (oneGatherPoint >= 0.0) {
            std::snprintf(buf, sizeof buf, "; %g in pixels of one gather point", oneGatherPoint);
            line += buf;
        }
        line += ")";
    }
    line += s.maxCut > 0 ? ", max " + std::to_string(s.maxCut) : ", no cap";
    std::snprintf(buf, sizeof buf, ", floor %g", static_cast<double>(s.floor));
    line += buf;
    if (s.blackLevel > 0.f) {
        std::snprintf(buf, sizeof buf, " (black level %g of the image's mean)",
                      static_cast<double>(s.blackLevel));
        line += buf;
    }
    return line;
}

std::vector<AovSpec> cutBoundAovs() {
    const auto stddev = [](const PixelResult& r) { return std::sqrt(std::max(r.variance, 0.f)); };
    return {
        {"bound",
         "luminance of the error bounds left in the pixel's cut(s): what the cut promises with "
         "visibility ignored",
         [](const PixelResult& r) { return r.bound; }},
        {"bound_rel", "bound as a fraction of the pixel's luminance (compare with --threshold)",
         [](const PixelResult& r) {
             return r.bound / std::max(r.color.luminance(), kRadianceFloor);
         }},
        {"stddev",
         "estimated standard deviation of the pixel's luminance, from the spread its cut's "
         "refinements saw (visibility included; an estimate, not a bound)",
         stddev},
        {"stddev_rel",
         "stddev as a fraction of the pixel's luminance (2.576 x it against "
         "--threshold is the variance rule's test)",
         [stddev](const PixelResult& r) {
             return stddev(r) / std::max(r.color.luminance(), kRadianceFloor);
         }},
    };
}

}  // namespace mdlc::integrator
