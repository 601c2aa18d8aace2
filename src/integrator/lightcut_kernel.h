#pragma once
// The lightcut of one gather point (Walter et al. 2005), callable on its own: the lightcuts
// integrator runs it for every gather point of a pixel, and other methods (reconstruction cuts)
// run it where they need a full cut, optionally keeping the cut it made.
//
// For a gather point x, a cut is a set of light-tree nodes partitioning the light points. Each
// node C is estimated from its representative j: L_C ≈ M_j G_j V_j · I_C (one shadow ray), and
// bounded by err_ub(C) = M_ub G_ub I_C (light/bounds.h). Starting from the roots, the node with
// the largest bound is replaced by its children until that bound is at most the per-cluster
// threshold × the current total (Weber's law; under the default pixel rule the per-cluster
// threshold is kLightcutsPixelFraction × --threshold, cut_rule.h) or the cut has maxCut nodes.
// The total is the estimate plus the gather point's own emission, at least kRadianceFloor. The
// child that inherited the parent's representative reuses its evaluation, so a refinement costs
// one new evaluation and at most one shadow ray, and none when the other child's bound is
// exactly 0 (its representative's response would be 0: measured 0.25-0.3% of the evaluations on
// the benchmark's ceiling and a 20,000-light room, the same images).

#include <vector>

#include "core/color.h"
#include "core/stats.h"
#include "gather/gather_point.h"
#include "integrator/cut_heap.h"
#include "integrator/cut_rule.h"
#include "integrator/occlusion.h"
#include "integrator/pair_eval.h"
#include "light/bounds.h"
#include "light/light_sets.h"
#include "render/embree_accel.h"

namespace mdlc::integrator {

/// One node of a finished lightcut.
struct LightcutNode {
    const light::LightSet* set = nullptr;  ///< the forest the node is in
    light::LightType type = light::LightType::Omni;
    int32_t node = -1;  ///< index in set->forest.tree(type).nodes
    Rgb estimate{0.f};  ///< M G V (representative) · I_C
    Rgb response{0.f};  ///< M G V of the representative
    float bound = 0.f;  ///< luminance of the node's error bound; 0 for leaves and exact nodes
    Visibility visibility = Visibility::Zero;  ///< of the representative's shadow ray
};

/// The cut a kernel made, when asked for it.
struct LightcutRecord {
    std::vector<LightcutNode> nodes;
    /// The nodes the cut refined (split into their children), in the order it refined them
    /// (the micro-benchmark's replay of a cut's work, tests/bench/micro_bench.cpp).
    struct Refined {
        const light::LightSet* set;
        light::LightType type;
        int32_t node;
    };
    std::vector<Refined> refined;
};

class LightcutKernel {
  public:
    /// accel and sets must outlive the kernel.
    LightcutKernel(const render::EmbreeAccel& accel, const light::InstantLightSets& sets,
                   const CutStop& stop)
        : accel_(accel), reach_(occlusionReach(accel)), sets_(sets), stop_(stop) {}

    /// The reflected radiance Σ_{C ∈ cut} L_C at gather point gp (a surface point; its emission
    /// is not included, though it counts in the total the threshold is relative to). Counts
    /// pairs, rays and the cut's size in c. When record is given, it receives the final cut.
    /// freshSeed seeds the fresh representatives of stop.freshEstimates (CutStop): the caller's
    /// stream for this gather point.
    Rgb cut(const gather::GatherPoint& gp, PixelCounters& c, LightcutRecord* record = nullptr,
            uint64_t freshSeed = 0);
    /// The luminance of the error bounds left in the last cut (Σ over its inexact nodes): an
    /// upper bound on its error where every light is unblocked (visibility is not bounded).
    float lastBound() const { return lastBound_; }
    /// The variance rule's estimate of the last cut's variance (Σ ρ ub², cut_rule.h), whatever
    /// the stop rule: what the cut's spread says its error is, visibility included.
    float lastVariance() const { return lastVariance_; }

  private:
    struct Entry {
        float key;  ///< luminance of the error bound (heap order)
        Rgb est;    ///< M G V (rep) · I_C
        Rgb resp;   ///< M G V of the representative (reused by the child that inherits it)
        int32_t node;
        light::LightType type;
        Visibility vis;
        const light::LightSet* set;
        float rho;  ///< the variance rule's ratio (cut_rule.h); 0 under the other rules' use
    };

    Rgb evaluate(const gather::GatherPoint& gp, const light::LightSet& set, light::LightType type,
                 uint32_t rep, PixelCounters& c, Visibility* vis);
    /// rho: the node's variance ratio (the variance rule, cut_rule.h).
    void add(const light::ShadingBoundFrame& sb, const light::LightSet& set, light::LightType type,
             int32_t ni, const Rgb& resp, Visibility vis, LightcutRecord* record, float rho);
    /// add() with the node's key already computed.
    void add(const light::LightSet& set, light::LightType type, int32_t ni, const Rgb& resp,
             Visibility vis, LightcutRecord* record, float key, float rho);
    /// The node's key: the luminance of its error bound, 0 for a leaf (exact).
    float keyOf(const light::ShadingBoundFrame& sb, const light::LightNode& n,
                light::LightType type) const;

    const render::EmbreeAccel& accel_;
    float reach_;  ///< occlusionReach (integrator/occlusion.h)
    BlockerCache blockers_;
    const light::InstantLightSets& sets_;
    CutStop stop_;
    CutHeap<Entry> cut_;
    float lastBound_ = 0.f;
    float lastVariance_ = 0.f;
};

}  // namespace mdlc::integrator
