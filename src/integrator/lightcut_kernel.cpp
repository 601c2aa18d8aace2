#include "integrator/lightcut_kernel.h"

#include "core/sampling.h"

namespace mdlc::integrator {

Rgb LightcutKernel::evaluate(const gather::GatherPoint& gp, const light::LightSet& set,
                             light::LightType type, uint32_t rep, PixelCounters& c,
                             Visibility* vis) {
    return evalVisibleResponse(gp, *set.points, type, rep, accel_, c, vis);
}

float LightcutKernel::keyOf(const light::ShadingBoundFrame& sb, const light::LightNode& n,
                            light::LightType type) const {
    return n.isLeaf() ? 0.f : light::clusterUpperBound(sb, n, type).luminance();
}

void LightcutKernel::add(const light::ShadingBoundFrame& sb, const light::LightSet& set,
                         light::LightType type, int32_t ni, const Rgb& resp, Visibility vis,
                         LightcutRecord* record, float rho) {
    const light::LightNode& n = set.forest.tree(type).nodes[ni];
    add(set, type, ni, resp, vis, record, keyOf(sb, n, type), rho);
}

void LightcutKernel::add(const light::LightSet& set, light::LightType type, int32_t ni,
                         const Rgb& resp, Visibility vis, LightcutRecord* record, float key,
                         float rho) {
    const light::LightNode& n = set.forest.tree(type).nodes[ni];
    // L_C ≈ M_j G_j V_j · I_C (Lightcuts eq. 2). With lights of different colours this is
    // unbiased only up to the members' chromaticity spread (the representative is chosen by
    // luminance); I_rep · lum(I_C)/lum(I_rep) would be unbiased per channel but was measured
    // far noisier (docs/lightcuts.md).
    const Rgb est = resp * n.intensity;
    // Exact nodes never leave the cut: the record keeps them as they come.
    if (record && !(key > 0.f)) record->nodes.push_back({&set, type, ni, est, resp, 0.f, vis});
    cut_.add({key, est, resp, ni, type, vis, &set, rho});
}

Rgb LightcutKernel::cut(const gather::GatherPoint& gp, PixelCounters& c, LightcutRecord* record,
                        uint64_t freshSeed) {
    if (record) {
        record->nodes.clear();
        record->refined.clear();
    }
    cut_.clear(gp.emission);
    blockers_.clear();
    const light::ShadingBoundFrame sb = light::makeShadingBoundFrame(gp);
    // The roots of the static lights' trees, and of the trees of the lights moving at the
    // gather point's instant (light_sets.h).
    for (const light::LightSet* set : {&sets_.staticSet(), sets_.movingSet(gp.instant)}) {
        if (!set) continue;
        for (int t = 0; t < light::kNumLightTypes; ++t) {
            const auto type = static_cast<light::LightType>(t);
            const light::LightTree& tree = set->forest.tree(type);
            if (tree.root < 0) continue;
            Visibility vis;
            const Rgb resp = evaluate(gp, *set, type, tree.nodes[tree.root].rep, c, &vis);
            add(sb, *set, type, tree.root, resp, vis, record, kRootVarianceRatio);
        }
    }
    // Weber's law: refine the worst node until every bound is within the per-cluster
    // threshold of the current total (cut_rule.h).
    while (!cut_.done(stop_)) {
        const Entry n = cut_.pop();
        const light::LightTree& tree = n.set->forest.tree(n.type);
        const light::LightNode& node = tree.nodes[n.node];
        // A node whose representative is blocked may be blocked whole (occlusion.h): then it
        // stays in the cut as an exact 0, unrefined.
        if (n.vis == Visibility::Blocked && stop_.cullOccluded &&
            nodeProvedBlocked(accel_, gp, *n.set->points, n.type, node.rep, Bounds3(gp.position),
                              node, reach_, blockers_, c)) {
            ++c.culled;
            if (record) record->nodes.push_back({n.set, n.type, n.node, n.est, n.resp, 0.f, n.vis});
            cut_.add({0.f, n.est, n.resp, n.node, n.type, n.vis, n.set, 0.f});
            continue;
        }
        if (record) record->refined.push_back({n.set, n.type, n.node});
        // The children that do not hold the parent's representative (one, in a valid tree)
        // are evaluated first; the one holding it reuses its evaluation. The bound first: a
        // cluster whose bound is exactly 0 (behind the surface, or outside its cone)
        // contributes nothing, so its representative, whose response would be 0, is not
        // evaluated. (A NaN bound is not 0: it is refined.)
        struct Fresh {
            float key = 0.f;
            Rgb resp{0.f};
            Visibility vis = Visibility::Zero;
            bool evaluated = false;
        } fresh[2];
        const int32_t children[2] = {node.left, node.right};
        const bool inherits[2] = {tree.nodes[node.left].rep == node.rep,
                                  tree.nodes[node.right].rep == node.rep};
        float rho = n.rho;
        bool observed = false;
        for (int k = 0; k < 2; ++k) {
            if (inherits[k]) continue;
            const light::LightNode& ch = tree.nodes[children[k]];
            Fresh& f = fresh[k];
            f.key = keyOf(sb, ch, n.type);
            if (f.key == 0.f && !ch.isLeaf()) continue;
            f.resp = evaluate(gp, *n.set, n.type, ch.rep, c, &f.vis);
            f.evaluated = true;
            // The variance rule (cut_rule.h): the parent's estimate from its representative j
            // against the same from the fresh one k, (I_P f(j) − I_P f(k))² / 2 over ub_P².
            // (Kept under every rule: the stddev AOVs read it.)
            if (!observed) {
                rho = varianceRatio(((n.resp - f.resp) * node.intensity).luminance(), n.key, rho);
                observed = true;
            }
        }
        for (int k = 0; k < 2; ++k) {
            const int32_t child = children[k];
            if (inherits[k])
                add(sb, *n.set, n.type, child, n.resp, n.vis, record, rho);
            else if (fresh[k].evaluated)
                add(*n.set, n.type, child, fresh[k].resp, fresh[k].vis, record, fresh[k].key, rho);
            else
                add(*n.set, n.type, child, Rgb(0.f), Visibility::Zero, record, 0.f, rho);
        }
    }
    // Fresh estimates (CutStop::freshEstimates): every inexact node's representative drawn
    // again ∝ luminance, independent of the fixed representatives that steered the stop.
    if (stop_.freshEstimates) {
        Rng rng(freshSeed);
        cut_.reestimateInexact([&](const Entry& e) {
            const light::LightTree& tree = e.set->forest.tree(e.type);
            Visibility vis;
            return evaluate(gp, *e.set, e.type, tree.drawMember(e.node, rng), c, &vis) *
                   tree.nodes[e.node].intensity;
        });
    }
    c.cutSize += cut_.size();
    c.nonFinite += cut_.nonFinite();
    c.unbounded += cut_.unbounded();
    lastBound_ = cut_.boundLeft();
    lastVariance_ = static_cast<float>(cut_.varianceLeft());
    if (record)
        cut_.forEachInexact([&](const Entry& e) {
            record->nodes.push_back({e.set, e.type, e.node, e.est, e.resp, e.key, e.vis});
        });
    return cut_.estimate();
}

}  // namespace mdlc::integrator
