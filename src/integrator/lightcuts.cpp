#include "integrator/lightcuts.h"

#include <algorithm>

#include "light/bounds.h"
#include "light/light_eval.h"

namespace mdlc::integrator {

void LightcutsIntegrator::prepare(const RenderContext& ctx) {
    light::LightTreeOptions o;
    o.seed = ctx.seed;
    forest_ = light::buildLightForest(ctx.lights, o);
}

nlohmann::json LightcutsIntegrator::settings() const {
    return {{"threshold", settings_.stop.threshold},
            {"max_cut", settings_.stop.maxCut},
            {"stop_rule", integrator::stopRuleName(settings_.stop.rule)}};
}

namespace {

struct CutNode {
    float key;  ///< luminance of the error bound (heap order)
    Rgb est;    ///< M G V (rep) · I_C
    Rgb resp;   ///< M G V of the representative (reused by the child that inherits it)
    int32_t node;
    light::LightType type;
    bool operator<(const CutNode& o) const { return key < o.key; }
};

class LightcutsWorker final : public PixelWorker {
  public:
    LightcutsWorker(const RenderContext& ctx, const light::LightForest& forest,
                    const LightcutsSettings& s)
        : ctx_(ctx), forest_(forest), s_(s) {}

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
    Rgb evaluate(const gather::GatherPoint& gp, light::LightType type, uint32_t rep,
                 PixelCounters& c) {
        ++c.pairsEvaluated;
        Rgb resp;
        render::Ray shadow;
        if (!light::evalResponse(gp, ctx_.lights, type, rep, &resp, &shadow)) return Rgb(0.f);
        ++c.shadowRays;
        return ctx_.scene.accel().occluded(shadow) ? Rgb(0.f) : resp;
    }

    /// Adds a node to the cut: exact nodes (leaves, zero bounds) go to the fixed sum, the others
    /// to the heap.
    void add(const gather::GatherPoint& gp, const light::ShadingBoundFrame& sb,
             light::LightType type, int32_t ni, const Rgb& resp) {
        const light::LightNode& n = forest_.tree(type).nodes[ni];
        // L_C ≈ M_j G_j V_j · I_C (Lightcuts eq. 2). With lights of different colours this is
        // unbiased only up to the members' chromaticity spread (the representative is chosen by
        // luminance); I_rep · lum(I_C)/lum(I_rep) would be unbiased per channel but was measured
        // far noisier (docs/lightcuts.md).
        Rgb est = resp * n.intensity;
        float key = n.isLeaf() ? 0.f : light::clusterUpperBound(sb, n, type).luminance();
        if (key > 0.f) {
            heap_.push_back({key, est, resp, ni, type});
            std::push_heap(heap_.begin(), heap_.end());
            heapSum_ += est;
            sumSq_ += static_cast<double>(key) * key;
        } else {
            exact_ += est;
        }
    }

    Rgb cut(const gather::GatherPoint& gp, PixelCounters& c) {
        heap_.clear();
        exact_ = Rgb(0.f);
        heapSum_ = Rgb(0.f);
        sumSq_ = 0;
        const light::ShadingBoundFrame sb = light::makeShadingBoundFrame(gp);
        size_t cutSize = 0;
        for (int t = 0; t < light::kNumLightTypes; ++t) {
            const auto type = static_cast<light::LightType>(t);
            const light::LightTree& tree = forest_.tree(type);
            if (tree.root < 0) continue;
            Rgb resp = evaluate(gp, type, tree.nodes[tree.root].rep, c);
            add(gp, sb, type, tree.root, resp);
            ++cutSize;
        }
        while (!heap_.empty()) {
            const CutNode& top = heap_.front();
            // Weber's law: stop once the largest bound is within τ of the current total.
            const float total = (exact_ + heapSum_).luminance();
            if (s_.stop.needsExactSum(top.key, sumSq_, total, cutSize)) {
                sumSq_ = 0;
                for (const auto& e : heap_) sumSq_ += static_cast<double>(e.key) * e.key;
            }
            if (s_.stop.done(top.key, sumSq_, total, cutSize)) break;
            CutNode n = top;
            std::pop_heap(heap_.begin(), heap_.end());
            heap_.pop_back();
            heapSum_ -= n.est;
            sumSq_ -= static_cast<double>(n.key) * n.key;
            const light::LightTree& tree = forest_.tree(n.type);
            const light::LightNode& node = tree.nodes[n.node];
            const uint32_t rep = node.rep;
            for (int32_t child : {node.left, node.right}) {
                const light::LightNode& ch = tree.nodes[child];
                // The child holding the parent's representative reuses its evaluation.
                Rgb resp = ch.rep == rep ? n.resp : evaluate(gp, n.type, ch.rep, c);
                add(gp, sb, n.type, child, resp);
            }
            ++cutSize;
        }
        c.cutSize += cutSize;
        // Final value: the exact part plus the remaining clusters, summed afresh (the running
        // heap sum only steers the stopping test).
        Rgb total = exact_;
        for (const auto& e : heap_) total += e.est;
        return total;
    }

    const RenderContext& ctx_;
    const light::LightForest& forest_;
    LightcutsSettings s_;
    std::vector<gather::GatherPoint> gps_;
    std::vector<CutNode> heap_;
    Rgb exact_, heapSum_;
    double sumSq_ = 0;  // Σ key² over the heap (the rss stopping rule)
};

}  // namespace

std::unique_ptr<PixelWorker> LightcutsIntegrator::makeWorker(const RenderContext& ctx) const {
    return std::make_unique<LightcutsWorker>(ctx, forest_, settings_);
}

}  // namespace mdlc::integrator
