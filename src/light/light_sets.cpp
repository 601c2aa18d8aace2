#include "light/light_sets.h"

#include <tbb/task_arena.h>

#include "core/sampling.h"

namespace mdlc::light {

namespace {
template <class L>
void split(const std::vector<L>& all, std::vector<L>& statics,
           std::vector<std::unique_ptr<LightPoints>>& moving, std::vector<L> LightPoints::*member) {
    for (const L& l : all) {
        if (l.instant == kAllInstants) {
            statics.push_back(l);
            continue;
        }
        if (moving.size() <= l.instant) moving.resize(l.instant + 1u);
        if (!moving[l.instant]) moving[l.instant] = std::make_unique<LightPoints>();
        ((*moving[l.instant]).*member).push_back(l);
    }
}

bool anyMoving(const LightPoints& all) {
    for (const auto& l : all.omni)
        if (l.instant != kAllInstants) return true;
    for (const auto& l : all.oriented)
        if (l.instant != kAllInstants) return true;
    for (const auto& l : all.directional)
        if (l.instant != kAllInstants) return true;
    return false;
}

/// The per-instant intensities of one tree of the clustered set: leaves from their lights,
/// merges bottom-up (a node's children precede it: light_tree.h).
template <class L>
void buildInstants(const LightTree& tree, const std::vector<L>& lights, InstantTable<Rgb>& t) {
    t.reset(tree.nodes.size());
    for (int32_t n = 0; n < static_cast<int32_t>(tree.nodes.size()); ++n) {
        const LightNode& node = tree.nodes[n];
        if (node.isLeaf()) {
            const Rgb i = node.intensity;
            t.setLeaf(n, lights[static_cast<size_t>(n)].instant, i, i.luminance(),
                      static_cast<uint32_t>(n));
        } else {
            t.setMerge(n, node.left, node.right);
        }
    }
    t.makeInstantMajor();
}
}  // namespace

void InstantLightSets::build(const LightPoints& all, const LightTreeOptions& opts) {
    sets_.clear();
    setOfInstant_.clear();
    clustered_.reset();
    opts_ = opts;
    auto first = std::make_unique<LightSet>();
    if (!anyMoving(all)) {
        first->points = &all;
        first->forest = buildLightForest(all, opts);
        sets_.push_back(std::move(first));
        return;
    }
    first->owned = std::make_unique<LightPoints>();
    std::vector<std::unique_ptr<LightPoints>> moving;
    split(all.omni, first->owned->omni, moving, &LightPoints::omni);
    split(all.oriented, first->owned->oriented, moving, &LightPoints::oriented);
    split(all.directional, first->owned->directional, moving, &LightPoints::directional);
    first->points = first->owned.get();
    first->forest = buildLightForest(*first->points, opts);
    sets_.push_back(std::move(first));
    setOfInstant_.assign(moving.size(), -1);
    for (size_t k = 0; k < moving.size(); ++k) {
        if (!moving[k]) continue;
        auto set = std::make_unique<LightSet>();
        set->instant = static_cast<uint16_t>(k);
        set->owned = std::move(moving[k]);
        set->points = set->owned.get();
        LightTreeOptions o = opts;
        o.seed = streamSeed(opts.seed, static_cast<uint64_t>(Stream::LightTree), 0x1A57u, k);
        set->forest = buildLightForest(*set->points, o);
        setOfInstant_[k] = static_cast<int>(sets_.size());
        sets_.push_back(std::move(set));
    }
}

const LightSet* InstantLightSets::clusteredMoving() const {
    if (!hasMovingLights()) return nullptr;
    // Built on first use (a method that cuts moving lights per instant never pays for it), once
    // for all the threads that share this object; the same seed gives the same forest.
    std::lock_guard<std::mutex> lock(clusteredMutex_);
    if (clustered_) return clustered_.get();
    // Every moving copy in one forest, clustered across instants.
    clustered_ = std::make_unique<LightSet>();
    clustered_->clustered = true;
    clustered_->owned = std::make_unique<LightPoints>();
    for (size_t k = 1; k < sets_.size(); ++k) {
        const LightPoints& m = *sets_[k]->points;
        LightPoints& c = *clustered_->owned;
        c.omni.insert(c.omni.end(), m.omni.begin(), m.omni.end());
        c.oriented.insert(c.oriented.end(), m.oriented.begin(), m.oriented.end());
        c.directional.insert(c.directional.end(), m.directional.begin(), m.directional.end());
    }
    clustered_->points = clustered_->owned.get();
    LightTreeOptions o = opts_;
    o.seed = streamSeed(opts_.seed, static_cast<uint64_t>(Stream::LightTree), 0xC105u, 0u);
    // Isolated: the build's parallel_for must not steal a task of the caller's (a pixel whose
    // kernel asks for this set), which would wait on the lock this thread holds.
    tbb::this_task_arena::isolate(
        [&] { clustered_->forest = buildLightForest(*clustered_->points, o); });
    const LightPoints& c = *clustered_->points;
    buildInstants(clustered_->forest.tree(LightType::Omni), c.omni, clustered_->instants[0]);
    buildInstants(clustered_->forest.tree(LightType::Oriented), c.oriented,
                  clustered_->instants[1]);
    buildInstants(clustered_->forest.tree(LightType::Directional), c.directional,
                  clustered_->instants[2]);
    return clustered_.get();
}

}  // namespace mdlc::light
