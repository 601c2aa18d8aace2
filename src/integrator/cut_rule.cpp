#include "integrator/cut_rule.h"

#include "core/error.h"

namespace mdlc::integrator {

StopRule parseStopRule(const std::string& name) {
    if (name == "max") return StopRule::Max;
    if (name == "rss") return StopRule::Rss;
    throw Error("--stop-rule: unknown rule '" + name + "' (expected max or rss)");
}

const char* stopRuleName(StopRule r) {
    return r == StopRule::Max ? "max" : "rss";
}

}  // namespace mdlc::integrator
