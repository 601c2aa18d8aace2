#pragma once
// Light points grouped by time instant for the cut methods (motion blur). Only pairs of the same
// instant interact, and a cluster's representative must share its gather point's instant, so
// the static lights (kAllInstants) get one forest, and the copies of moving lights one forest
// per instant. A gather point at instant k is cut against the static forest and forest k; every
// representative is then valid for it, and the estimates stay unbiased. Without moving lights
// there is only the static set, over the light points themselves (no copy).
//
// MDLC also gets the moving lights of every instant in one set (clusteredMoving()): one forest
// over all their copies, clustered by position across instants, with each node's intensity per
// instant (instant_table.h), so that one light cluster over the shutter can pair with one
// gather cluster over the shutter (Walter et al. 2006 §2.4; mdlc/product_cut.h). Lightcuts cuts
// one gather point, of one instant, and keeps the per-instant sets.

#include <memory>
#include <mutex>
#include <vector>

#include "light/instant_table.h"
#include "light/light_tree.h"

namespace mdlc::light {

struct LightSet {
    uint16_t instant = kAllInstants;
    const LightPoints* points = nullptr;  ///< the set's lights (owned below, or the caller's)
    LightForest forest;
    std::unique_ptr<LightPoints> owned;
    /// Of the clustered moving set only: per light type, each node's intensity at each instant
    /// of its members (an RGB sum and its luminance). Empty for the other sets.
    InstantTable<Rgb> instants[kNumLightTypes];
    bool clustered = false;  ///< the clustered moving set (InstantLightSets::clusteredMoving)
    const InstantTable<Rgb>& instantTable(LightType t) const {
        return instants[static_cast<int>(t)];
    }
};

/// A member of `node` of the clustered moving set's tree of `type` at one instant, drawn ∝
/// luminance among the members at that instant (descending with P(left) = lum I_left(t) /
/// lum I_node(t)), from the node's entry at the instant in set.instantTable(type).
template <class Rng>
uint32_t drawMemberAt(const LightSet& set, LightType type, uint32_t entry, Rng& rng) {
    return descendAtInstant(set.instantTable(type), entry, rng);  // leaf i is light i
}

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
    /// The moving lights of every instant in one set (see the header), or nullptr without
    /// moving lights. Built on the first call (thread-safe).
    const LightSet* clusteredMoving() const;

  private:
    std::vector<std::unique_ptr<LightSet>> sets_;
    LightTreeOptions opts_;
    mutable std::mutex clusteredMutex_;
    mutable std::unique_ptr<LightSet> clustered_;
    std::vector<int> setOfInstant_;
};

}  // namespace mdlc::light
