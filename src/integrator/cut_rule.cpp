#include "integrator/cut_rule.h"

#include "core/error.h"

namespace mdlc::integrator {

StopRule parseStopRule(const std::string& name) {
    if (name == "pixel") return StopRule::Pixel;
    if (name == "max") return StopRule::Max;
    if (name == "rss") return StopRule::Rss;
    if (name == "variance") return StopRule::Variance;
    throw Error("--stop-rule: unknown rule '" + name + "' (expected pixel, max, rss or variance)");
}

const char* stopRuleName(StopRule r) {
    switch (r) {
        case StopRule::Pixel:
            return "pixel";
        case StopRule::Max:
            return "max";
        case StopRule::Variance:
            return "variance";
        case StopRule::Rss:
            break;
    }
    return "rss";
}

}  // namespace mdlc::integrator
