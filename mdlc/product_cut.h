#pragma once
// The MDLC product cut of one pixel (Walter et al. 2006), callable on its own: the mdlc
// integrator runs it for every pixel, and other methods (reconstruction cuts) run it where they
// need a full cut, optionally keeping the cut it made.
//
//   pixel = Σ_j S_j Le_j + Σ_{(g,l) ∈ cut} S_g · M G V(rep_g, rep_l) · I_l
//
// A product-graph node (g, l) stands for every pair of a gather point of g and a light of l; its
// estimate evaluates its own representative pair once (one shadow ray: a gather point of g
// drawn ∝ strength, a light of l drawn ∝ luminance, from the pixel's stream) and is unbiased
// over that choice. The cut starts at (coherent gather nodes, each light root); the node with
// the largest bound S_g I_l M_ub G_ub (pair_bounds.h) is replaced by its two children on the
// gather side or the light side (refinement heuristic below, docs/mdlc.md), until the largest
// bound is ≤ threshold × the pixel estimate (the threshold as integrator/cut_rule.h applies it:
// under the default pixel rule, kMdlcPixelFraction of --threshold), or the cut holds maxCut
// nodes (kMdlcMaxCut unless set). The child that holds both of the parent's representatives
// reuses its evaluation; the other draws its own pair, so pairs that share a cluster do not
// share its error. A child's bound is deferred (its parent's material bound at
// its own distance, strength and intensity) until the child reaches the top of the heap
// (integrator/cut_heap.h): the cut is the same, and most final-cut pairs never get a bound of their
// own.
//
// Refinement side: a leaf can only be split on the other side; otherwise the light side is split
// when its cluster is larger than the gather cluster — box diagonals for omni and oriented
// lights, and for directional lights the chord of their direction box against the chord of the
// gather cluster's normal cone — and the gather side otherwise.
//
// Moving lights (motion blur): static lights form one light forest shared by every instant.
// With MdlcSettings::clusterMovingLights the lights that move form one more forest, over their
// copies at every instant,
// clustered by position across instants, whose nodes keep their intensity per instant
// (light/light_sets.h, clusteredMoving; the paper's design, Walter et al. 2006 §2.4). It pairs
// with the pixel's gather tree as the static forests do; only pairs of equal instants interact,
// so a pair (g, l) weighs
//   W(g, l) = Σ_t S_g(t) · I_l(t)                     (light/instant_table.h)
// in place of S_g · I_l, in its estimate and in its bound, and its representatives are drawn
// together: an instant t ∝ S_g(t) · lum I_l(t), then a gather point of g at t ∝ strength and a
// light of l at t ∝ luminance, i.e. a pair (j, i) of equal instants ∝ S_j · lum I_i. Its
// estimate W(g, l) · M G V(j, i) is unbiased over that draw (as a static pair's is, with the
// same colour convention), and a child pair that holds (j, i) keeps it unbiasedly on either side
// of a split: conditioned on the child, (j, i) is still drawn ∝ S_j · lum I_i within it. A pair
// with no instant in common is an exact 0.
//
// The stop: the cut is chosen against the running estimate, which makes the pixel's expected
// value depend on the draws that steered the stop (a pair whose draw came out large stops its
// pixel early). Measured, it is small: at the defaults below the noise of 64 seeds on the
// moving-lights test scene, +0.24% ± 0.07% at threshold 0.8 (tests/motion_blur_test.cpp,
// docs/mdlc.md). --fresh-estimates (CutStop::freshEstimates) removes it: once the cut is fixed,
// every inexact pair is estimated again from a fresh, independent draw, so the pixel is a sum of
// estimates unbiased given the cut, at one more shadow ray per inexact pair of the final cut. (A
// first attempt at light clusters over time, biased by +5% near a moving light, drew the gather
// representative alone ∝ S_j and weighed it by S_g · I_l(t_j), and let a light-side child keep
// a pair drawn from its parent, which is biased once the child's share of the parent varies
// over instants; the joint draw above has neither problem.)
//
// Without it (the default), instant k's forest of moving lights pairs with a gather tree over
// the pixel's gather points at instant k alone (buildInstantGatherTrees), which shares nothing
// across instants but keeps each cut in one instant's small tree: measured on the roulette
// with 256 lights on its spinning wheel (docs/mdlc.md, "Moving lights"), clustering evaluates
// 1.5x fewer pairs at 256 gather points over 128 instants and is 1.16x faster there, but
// 1.3-1.6x slower at 1-16 gather points (a descent through the clustered tree of every
// instant's copies misses the cache where one instant's tree stays in it), and at the default
// 8 instants it evaluates more pairs (2,250 against 1,952 at 256 gather points).

#include <vector>

#include "core/color.h"
#include "core/sampling.h"
#include "core/stats.h"
#include "gather/gather_point.h"
#include "integrator/cut_heap.h"
#include "integrator/cut_rule.h"
#include "integrator/occlusion.h"
#include "integrator/pair_eval.h"
#include "light/light_sets.h"
#include "mdlc/gather_tree.h"
#include "mdlc/pair_bounds.h"
#include "render/embree_accel.h"

namespace mdlc::md {

/// Default cap of a pixel's cut. Larger than lightcuts' 1000 per gather point: one cut serves
/// all of a pixel's gather points, and the paper's own averages (821 and 936 pairs in two of its
/// scenes, Walter et al. 2006, results table) would be clipped by 1000; at 64 gather points and
/// --threshold 0.005 a 1000 cap held the roulette crop to 94% of pixels within 2% instead of 99.6%
/// (docs/mdlc.md).
inline constexpr int kMdlcMaxCut = 10000;

/// The pixel rule's per-cluster fraction of τ (integrator/cut_rule.h). Smaller than lightcuts'
/// quarter: one cut serves all of a pixel's gather points, so the pixel's error is the sum over
/// one cut's clusters, where lightcuts averages the independent errors of one cut per gather
/// point, and the more clusters the cut holds the more errors add: measured on
/// tests/mdlc_test.cpp's scene at 32 gather points, the 99th percentile of the pixel error is
/// 4.9× the per-cluster threshold at τ/4 (2.4%), 6.1× at τ/6 (2.0%) and 7.3× at τ/8 (1.8%).
/// A pixel with a single surface gather point takes lightcuts' fraction: its cut is a lightcut.
inline constexpr float kMdlcPixelFraction = 1.f / 8.f;

struct MdlcSettings {
    integrator::CutStop stop;  ///< threshold, max cut and stopping rule (integrator/cut_rule.h)
    /// Moving lights in one forest across instants (see the header), or per instant (the
    /// default: faster on the benchmark at the default 8 instants, docs/mdlc.md).
    bool clusterMovingLights = false;

    /// The stop of a pixel with `surfacePoints` surface gather points: with one, the cut is a
    /// lightcut and takes lightcuts' pixel fraction instead of kMdlcPixelFraction.
    integrator::CutStop stopFor(uint32_t surfacePoints) const;
};

/// One pair (product-graph node) of a finished cut.
struct ProductCutPair {
    /// Index in the kernel's gatherTree().nodes (static lights and the clustered moving set) or
    /// instantGatherTree().nodes (lights of a per-instant moving set).
    int32_t gatherNode = -1;
    const light::LightSet* set = nullptr;
    light::LightType type = light::LightType::Omni;
    int32_t lightNode = -1;  ///< index in set->forest.tree(type).nodes
    uint32_t gatherRep = 0;  ///< the pair's gather point (index into the pixel's points)
    uint32_t lightRep = 0;   ///< the pair's light point (index into set->points)
    Rgb estimate{0.f};       ///< S_g · M G V (reps) · I_l (W(g, l) · M G V for moving lights)
    Rgb response{0.f};       ///< M G V of the representative pair
    float bound = 0.f;       ///< luminance of the pair's bound; 0 for exact pairs
    integrator::Visibility visibility = integrator::Visibility::Zero;
};

/// The cut a kernel made, when asked for it.
struct ProductCutRecord {
    std::vector<ProductCutPair> pairs;
};

class ProductCutKernel {
  public:
    /// accel and sets must outlive the kernel.
    ProductCutKernel(const render::EmbreeAccel& accel, const light::InstantLightSets& sets,
                     const MdlcSettings& s)
        : accel_(accel),
          sets_(sets),
          s_(s),
          reach_(integrator::occlusionReach(accel)),
          clustered_(s.clusterMovingLights ? sets.clusteredMoving() : nullptr) {}

    /// The reflected part of pixel (px, py): the gather tree over gps' surface points, then the
    /// product cut. emitted = Σ S_j Le_j of gps (not included in the result; it counts in the
    /// total the threshold is relative to). seed: the render's seed (the pixel's streams are
    /// hashed from it and (px, py)). Counts pairs, rays and the cut size in c; record, when
    /// given, receives the final cut. gps must stay alive and unchanged while the record's
    /// gather nodes are read through gatherTree().
    Rgb cut(const std::vector<gather::GatherPoint>& gps, const Rgb& emitted, uint64_t seed, int px,
            int py, PixelCounters& c, ProductCutRecord* record = nullptr);

    /// A light-tree node of the static set, where cutFrom starts.
    struct LightRef {
        light::LightType type;
        int32_t node;
    };

    /// As cut(), but the static lights' part of the cut starts at `staticStart` (nodes of the
    /// static set's trees that cover the lights the caller leaves to the cut; the others it
    /// has estimated itself) instead of at the trees' roots; lights moving during the shutter
    /// are cut as in cut(). known: radiance the caller adds to the pixel besides the result
    /// (the emission, and its own estimates of the other lights); it counts in the total the
    /// threshold is relative to. With staticStart = the roots and known = emitted this is cut().
    Rgb cutFrom(const std::vector<gather::GatherPoint>& gps, const Rgb& known, uint64_t seed,
                int px, int py, const std::vector<LightRef>& staticStart, PixelCounters& c,
                ProductCutRecord* record = nullptr);
    /// The luminance of the error bounds left in the last cut (Σ over its inexact pairs), in
    /// the pixel's units: an upper bound on its error where every light is unblocked
    /// (visibility is not bounded). 0 after a pixel without surface gather points.
    float lastBound() const { return lastBound_; }
    /// The variance rule's estimate of the last cut's variance (Σ ρ ub², integrator/
    /// cut_rule.h), whatever the stop rule.
    float lastVariance() const { return lastVariance_; }

    /// The gather tree of the last pixel cut.
    const GatherTree& gatherTree() const { return tree_; }
    /// The per-instant gather trees of the last pixel cut (built when lights move).
    const GatherTree& instantGatherTree() const { return instTree_; }

  private:
    struct Entry {
        float key;             ///< luminance of the bound (heap order)
        Rgb est;               ///< S_g · resp · I_l, or W(g, l) · resp (moving lights)
        Rgb resp;              ///< M G V of the representative pair
        Rgb w;                 ///< W(g, l) of a clustered moving-light pair (unused otherwise)
        PairBoundParts parts;  ///< of the pair's own bound (its children's deferred keys)
        int32_t g, l;
        uint32_t gRep;  ///< the pair's gather representative (a member of g, drawn ∝ strength)
        uint32_t lRep;  ///< the pair's light representative (a member of l, drawn ∝ luminance)
        light::LightType type;
        integrator::Visibility vis;
        const light::LightSet* set;
        float rho;  ///< the variance rule's ratio (integrator/cut_rule.h)
    };

    /// A fresh pair's representatives, drawn and evaluated (drawFresh).
    struct Fresh {
        bool any = false;  ///< false: a clustered pair of no common instant (nothing drawn)
        uint32_t gRep = 0, lRep = 0;
        Rgb w{0.f};
        Rgb resp{0.f};
        integrator::Visibility vis = integrator::Visibility::Zero;
    };

    Rgb evaluate(uint32_t gpIndex, const light::LightSet& set, light::LightType type,
                 uint32_t lightIndex, PixelCounters& c, integrator::Visibility* vis);
    /// parent: what the parent pair's bound was made of, for a deferred key
    /// (integrator/cut_heap.h); nullptr for the initial cut.
    /// w: W(g, l) for a pair of the clustered moving set, nullptr otherwise.
    void add(int32_t gi, uint32_t gRep, const light::LightSet& set, int32_t li, uint32_t lRep,
             light::LightType type, const Rgb& resp, integrator::Visibility vis,
             ProductCutRecord* record, const PairBoundParts* parent, const Rgb* w, float rho);
    /// Draws a pair's representatives from the pixel's stream: gather ∝ strength and light ∝
    /// luminance, or, for the clustered moving set, jointly at one shared instant (see the
    /// header), with w = W(g, l). False when a clustered pair shares no instant (nothing drawn).
    bool drawPair(int32_t gi, const light::LightSet& set, light::LightType type, int32_t li,
                  uint32_t& gRep, uint32_t& lRep, Rgb& w);
    /// A fresh pair (gi, li): draws its representatives and evaluates them.
    Fresh drawFresh(int32_t gi, const light::LightSet& set, light::LightType type, int32_t li,
                    PixelCounters& c);
    /// Adds a fresh pair drawn by drawFresh. For the clustered moving set, a pair of no common
    /// instant is added as an exact 0, with no draw or ray.
    void addFresh(int32_t gi, const light::LightSet& set, light::LightType type, int32_t li,
                  const Fresh& f, ProductCutRecord* record, const PairBoundParts* parent,
                  float rho);
    /// The pair's representatives drawn afresh and evaluated: its estimate S_g · M G V · I_l, or
    /// W · M G V for a clustered moving-light pair (CutStop::freshEstimates).
    Rgb reestimate(const Entry& e, PixelCounters& c);
    uint32_t drawGatherRep(const GatherTree& tree, int32_t gi);
    /// The gather tree a set's pairs refer to: tree_ for the static and the clustered moving
    /// set, instTree_ for a per-instant one.
    const GatherTree& treeOf(const light::LightSet& set) const {
        return &set == &sets_.staticSet() || set.clustered ? tree_ : instTree_;
    }
    /// The clustered moving set when this kernel cuts with it, else nullptr.
    const light::LightSet* clustered() const { return clustered_; }
    /// Appends to frontier_ the topmost coherent nodes of tree's subtree at root.
    void coherentFrontier(const GatherTree& tree, int32_t root);
    bool splitLight(const GatherNode& g, const light::LightNode& l, light::LightType type) const;
    Rgb refine(const Rgb& known, PixelCounters& c, ProductCutRecord* record,
               const std::vector<LightRef>* staticStart);
    void start(const std::vector<gather::GatherPoint>& gps, uint64_t seed, int px, int py,
               ProductCutRecord* record);

    const render::EmbreeAccel& accel_;
    const light::InstantLightSets& sets_;
    MdlcSettings s_;
    float reach_;                       ///< integrator::occlusionReach
    const light::LightSet* clustered_;  ///< clustered() (sets_.clusteredMoving() when used)
    integrator::BlockerCache blockers_;
    const std::vector<gather::GatherPoint>* gps_ = nullptr;
    GatherTree tree_, instTree_;
    std::vector<uint32_t> scratch_;
    integrator::CutHeap<Entry> cut_;
    float lastBound_ = 0.f;
    float lastVariance_ = 0.f;
    std::vector<int32_t> frontier_, stack_;
    std::vector<light::CommonInstant> common_;  ///< pairWeight's shared instants, for a draw
    Rng rng_{0};
};

}  // namespace mdlc::md
