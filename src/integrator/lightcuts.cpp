#include "integrator/lightcuts.h"

#include <algorithm>

#include "integrator/cut_heap.h"
#include "light/bounds.h"
#include "light/light_eval.h"

namespace mdlc::integrator {

void LightcutsIntegrator::prepare(const RenderContext& ctx) {
    light::LightTreeOptions o;
    o.seed = ctx.seed;
    sets_.build(ctx.lights, o);
}

nlohmann::json LightcutsIntegrator::settings() const {
    return cutSettings(settings_.stop);
}

namespace {

struct CutNode {
    float key;  ///< luminance of the error bound (heap order)
    Rgb est;    ///< M G V (rep) · I_C
    Rgb resp;   ///< M G V of the representative (reused by the child that inherits it)
    int32_t node;
    light::LightType type;
    const light::LightSet* set;
    bool operator<(const CutNode& o) const { return key < o.key; }
};

class LightcutsWorker final : public PixelWorker {
  public:
    LightcutsWorker(const RenderContext& ctx, const light::InstantLightSets& sets,
                    const LightcutsSettings& s)
        : ctx_(ctx), sets_(sets), s_(s) {}

    PixelResult renderPixel(int px, int py) override {
        PixelResult r;
        gather::makeGatherPoints(ctx_.scene, ctx_.camera, ctx_.gather, px, py, gps_);
        for (const auto& gp : gps_) {
            ++r.counters.gatherPoints;
            Rgb sum = gp.emission;
            if (gp.surface) sum += cut(gp, r.counters);
            r.color += sum * gp.strength;
        }
        return r;
    }

  private:
    /// Evaluates the representative of a node: response M·G·V (one shadow ray if non-zero).
    Rgb evaluate(const gather::GatherPoint& gp, const light::LightSet& set, light::LightType type,
                 uint32_t rep, PixelCounters& c) {
        return light::evalVisibleResponse(gp, *set.points, type, rep, ctx_.scene.accel(), c);
    }

    /// Adds a node to the cut: exact nodes (leaves, zero bounds) go to the fixed sum, the others
    /// to the heap.
    void add(const light::ShadingBoundFrame& sb, const light::LightSet& set, light::LightType type,
             int32_t ni, const Rgb& resp) {
        const light::LightNode& n = set.forest.tree(type).nodes[ni];
        // L_C ≈ M_j G_j V_j · I_C (Lightcuts eq. 2). With lights of different colours this is
        // unbiased only up to the members' chromaticity spread (the representative is chosen by
        // luminance); I_rep · lum(I_C)/lum(I_rep) would be unbiased per channel but was measured
        // far noisier (docs/lightcuts.md).
        Rgb est = resp * n.intensity;
        float key = n.isLeaf() ? 0.f : light::clusterUpperBound(sb, n, type).luminance();
        cut_.add({key, est, resp, ni, type, &set});
    }

    Rgb cut(const gather::GatherPoint& gp, PixelCounters& c) {
        cut_.clear(gp.emission);
        const light::ShadingBoundFrame sb = light::makeShadingBoundFrame(gp);
        // The roots of the static lights' trees, and of the trees of the lights moving at the
        // gather point's instant (light_sets.h).
        for (const light::LightSet* set : {&sets_.staticSet(), sets_.movingSet(gp.instant)}) {
            if (!set) continue;
            for (int t = 0; t < light::kNumLightTypes; ++t) {
                const auto type = static_cast<light::LightType>(t);
                const light::LightTree& tree = set->forest.tree(type);
                if (tree.root < 0) continue;
                Rgb resp = evaluate(gp, *set, type, tree.nodes[tree.root].rep, c);
                add(sb, *set, type, tree.root, resp);
            }
        }
        // Weber's law: refine the worst node until every bound is within the per-cluster
        // threshold of the current total (cut_rule.h).
        while (!cut_.done(s_.stop)) {
            const CutNode n = cut_.pop();
            const light::LightTree& tree = n.set->forest.tree(n.type);
            const light::LightNode& node = tree.nodes[n.node];
            for (int32_t child : {node.left, node.right}) {
                const light::LightNode& ch = tree.nodes[child];
                // The child holding the parent's representative reuses its evaluation.
                Rgb resp = ch.rep == node.rep ? n.resp : evaluate(gp, *n.set, n.type, ch.rep, c);
                add(sb, *n.set, n.type, child, resp);
            }
        }
        c.cutSize += cut_.size();
        return cut_.estimate();
    }

    const RenderContext& ctx_;
    const light::InstantLightSets& sets_;
    LightcutsSettings s_;
    std::vector<gather::GatherPoint> gps_;
    CutHeap<CutNode> cut_;
};

}  // namespace

std::unique_ptr<PixelWorker> LightcutsIntegrator::makeWorker(const RenderContext& ctx) const {
    return std::make_unique<LightcutsWorker>(ctx, sets_, settings_);
}

}  // namespace mdlc::integrator
