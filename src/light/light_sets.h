#pragma once
// Light points grouped by time instant for the cut methods (motion blur). Only pairs of the same
// instant interact, and a cluster's representative must share its gather point's instant, so
// the static lights (kAllInstants) get one forest, and the copies of moving lights one forest
// per instant. A gather point at instant k is cut against the static forest and forest k; every
// representative is then valid for it, and the estimates stay unbiased. Without moving lights
// there is only the static set, over the light points themselves (no copy).

#include <memory>
#include <vector>

#include "light/light_tree.h"

namespace mdlc::light {

struct LightSet {
    uint16_t instant = kAllInstants;
    const LightPoints* points = nullptr;  ///< the set's lights (owned below, or the caller's)
    LightForest forest;
    std::unique_ptr<LightPoints> owned;
};

class InstantLightSets {
  public:
    /// Splits `all` by instant and builds the forests; `all` must outlive this object.
    void build(const LightPoints& all, const LightTreeOptions& opts);
    /// The static set (always present, possibly empty).
    const LightSet& staticSet() const { return *sets_[0]; }
    /// The set of moving lights at instant k, or nullptr.
    const LightSet* movingSet(uint16_t k) const {
        return k < setOfInstant_.size() && setOfInstant_[k] >= 0 ? sets_[setOfInstant_[k]].get()
                                                                 : nullptr;
    }
    bool hasMovingLights() const { return sets_.size() > 1; }

  private:
    std::vector<std::unique_ptr<LightSet>> sets_;
    std::vector<int> setOfInstant_;
};

}  // namespace mdlc::light
