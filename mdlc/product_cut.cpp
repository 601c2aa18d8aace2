#include "mdlc/product_cut.h"

#include <algorithm>
#include <array>

#include "integrator/lightcuts.h"
#include "integrator/occlusion.h"
#include "mdlc/pair_bounds.h"

namespace mdlc::md {

integrator::CutStop MdlcSettings::stopFor(uint32_t surfacePoints) const {
    integrator::CutStop s = stop;
    if (surfacePoints == 1) s.pixelFraction = integrator::kLightcutsPixelFraction;
    return s;
}

namespace {
/// Chord length of a cone's half-angle: a size comparable to a box of unit directions.
float coneChord(const DirCone& c) {
    return 2.f * std::sin(0.5f * std::min(c.angle, kPi));
}
}  // namespace

Rgb ProductCutKernel::evaluate(uint32_t gpIndex, const light::LightSet& set, light::LightType type,
                               uint32_t lightIndex, PixelCounters& c, integrator::Visibility* vis) {
    return integrator::evalVisibleResponse((*gps_)[gpIndex], *set.points, type, lightIndex, accel_,
                                           c, vis);
}

void ProductCutKernel::add(int32_t gi, uint32_t gRep, const light::LightSet& set, int32_t li,
                           uint32_t lRep, light::LightType type, const Rgb& resp,
                           integrator::Visibility vis, ProductCutRecord* record,
                           const PairBoundParts* parent, const Rgb* w, float rho) {
    const GatherNode& g = treeOf(set).nodes[gi];
    const light::LightNode& l = set.forest.tree(type).nodes[li];
    const Rgb est = w ? resp * *w : resp * l.intensity * g.strength;
    // A pair of leaves is exact. Another pair's key is deferred when its parent's bound is
    // known: the parent's material and cone factors hold for the pair's directions
    // (pair_bounds.h).
    // A moving-light pair of no common instant is an exact 0.
    const bool exact = (g.isLeaf() && l.isLeaf()) || (w && !(w->luminance() > 0.f));
    // (Not under the rules whose test sums every key: all would be resolved at each test.)
    const bool deferred = !exact && parent && !s_.stop.sumsEveryKey();
    PairBoundParts parts;
    float key = 0.f;
    if (deferred)
        key = childPairUpperBound(g, l, type, *parent, w).luminance();
    else if (!exact)
        key = pairUpperBound(g, l, type, &parts, w).luminance();
    // Exact pairs never leave the cut: the record keeps them as they come.
    if (record && !(key > 0.f))
        record->pairs.push_back({gi, &set, type, li, gRep, lRep, est, resp, 0.f, vis});
    const Rgb weight = w ? *w : Rgb(0.f);
    const Entry e{key, est, resp, weight, parts, gi, li, gRep, lRep, type, vis, &set, rho};
    if (deferred)
        cut_.addDeferred(e);
    else
        cut_.add(e);
}

bool ProductCutKernel::drawPair(int32_t gi, const light::LightSet& set, light::LightType type,
                                int32_t li, uint32_t& gRep, uint32_t& lRep, Rgb& w) {
    if (!set.clustered) {
        gRep = drawGatherRep(treeOf(set), gi);
        lRep = set.forest.tree(type).drawMember(li, rng_);
        return true;
    }
    const float z = light::pairWeight(tree_.instants, gi, set.instantTable(type), li, w, &common_);
    if (!(z > 0.f)) return false;  // no instant in common: nothing of the pair interacts
    const light::CommonInstant& t = light::drawPairInstant(common_, z, rng_.uniform());
    gRep = drawGatherMemberAt(tree_, t.gatherEntry, rng_);
    lRep = light::drawMemberAt(set, type, t.lightEntry, rng_);
    return true;
}

ProductCutKernel::Fresh ProductCutKernel::drawFresh(int32_t gi, const light::LightSet& set,
                                                    light::LightType type, int32_t li,
                                                    PixelCounters& c) {
    Fresh f;
    f.any = drawPair(gi, set, type, li, f.gRep, f.lRep, f.w);
    if (f.any) f.resp = evaluate(f.gRep, set, type, f.lRep, c, &f.vis);
    return f;
}

void ProductCutKernel::addFresh(int32_t gi, const light::LightSet& set, light::LightType type,
                                int32_t li, const Fresh& f, ProductCutRecord* record,
                                const PairBoundParts* parent, float rho) {
    // A clustered pair of no common instant is added as an exact 0 (W = 0), with no ray.
    add(gi, f.gRep, set, li, f.lRep, type, f.resp, f.vis, record, f.any ? parent : nullptr,
        set.clustered ? &f.w : nullptr, rho);
}

Rgb ProductCutKernel::reestimate(const Entry& e, PixelCounters& c) {
    uint32_t gRep = 0, lRep = 0;
    Rgb w(0.f);
    if (!drawPair(e.g, *e.set, e.type, e.l, gRep, lRep, w)) return Rgb(0.f);
    integrator::Visibility vis;
    const Rgb resp = evaluate(gRep, *e.set, e.type, lRep, c, &vis);
    if (e.set->clustered) return resp * w;
    return resp * e.set->forest.tree(e.type).nodes[e.l].intensity *
           treeOf(*e.set).nodes[e.g].strength;
}

/// A member of gather node gi drawn ∝ strength (descending with P(left) = S_left / S).
uint32_t ProductCutKernel::drawGatherRep(const GatherTree& tree, int32_t gi) {
    // On the compact descent table, branch-free (as LightTree::drawMember).
    const GatherTree::Descent* d = &tree.descent[gi];
    while (d->left >= 0) {
        const int32_t right =
            -static_cast<int32_t>(!(rng_.uniform() * d->strength < tree.descent[d->left].strength));
        d = &tree.descent[d->left ^ ((d->left ^ d->right) & right)];
    }
    return static_cast<uint32_t>(d->right);
}

void ProductCutKernel::coherentFrontier(const GatherTree& tree, int32_t root) {
    stack_.assign(1, root);
    while (!stack_.empty()) {
        int32_t gi = stack_.back();
        stack_.pop_back();
        const GatherNode& g = tree.nodes[gi];
        if (g.coherent) {
            frontier_.push_back(gi);
        } else {
            stack_.push_back(g.right);
            stack_.push_back(g.left);
        }
    }
}

bool ProductCutKernel::splitLight(const GatherNode& g, const light::LightNode& l,
                                  light::LightType type) const {
    if (l.isLeaf()) return false;
    if (g.isLeaf()) return true;
    if (type == light::LightType::Directional) return l.box.diagonal() >= coneChord(g.normals);
    // Compare what each side spans as seen across the gap: the light cluster's extent
    // against the gather cluster's extent plus the spread its normals sweep at that
    // distance (a pixel straddling an edge must split on the gather side).
    float d = std::max(1e-6f, glm::length(l.box.center() - g.box.center()));
    float gatherSize = g.box.diagonal() + d * coneChord(g.normals);
    return l.box.diagonal() >= gatherSize;
}

void ProductCutKernel::start(const std::vector<gather::GatherPoint>& gps, uint64_t seed, int px,
                             int py, ProductCutRecord* record) {
    if (record) record->pairs.clear();
    lastBound_ = lastVariance_ = 0.f;
    gps_ = &gps;
    buildGatherTree(gps, tree_, scratch_);
    if (clustered())
        buildGatherInstants(gps, tree_);
    else if (sets_.hasMovingLights())
        buildInstantGatherTrees(gps, instTree_, scratch_);
    rng_ = Rng(streamSeed(seed, static_cast<uint64_t>(Stream::PairReps), static_cast<uint64_t>(px),
                          static_cast<uint64_t>(py)));
}

Rgb ProductCutKernel::cut(const std::vector<gather::GatherPoint>& gps, const Rgb& emitted,
                          uint64_t seed, int px, int py, PixelCounters& c,
                          ProductCutRecord* record) {
    start(gps, seed, px, py, record);
    if (tree_.root < 0) return Rgb(0.f);
    return refine(emitted, c, record, nullptr);
}

Rgb ProductCutKernel::cutFrom(const std::vector<gather::GatherPoint>& gps, const Rgb& known,
                              uint64_t seed, int px, int py,
                              const std::vector<LightRef>& staticStart, PixelCounters& c,
                              ProductCutRecord* record) {
    start(gps, seed, px, py, record);
    if (tree_.root < 0) return Rgb(0.f);
    return refine(known, c, record, &staticStart);
}

/// The pixel's cut; known: radiance outside the cut (the gather points' emission Σ S_j Le_j,
/// and what a caller estimated another way), part of the total the threshold is relative to.
Rgb ProductCutKernel::refine(const Rgb& known, PixelCounters& c, ProductCutRecord* record,
                             const std::vector<LightRef>* staticStart) {
    cut_.clear(known);
    blockers_.clear();
    // The initial cut pairs every light root with the topmost coherent gather nodes: a
    // gather representative is shared by every light cluster it is paired with, so its
    // error does not average out across them; members that differ in material or normal
    // must not share one (a pixel across a texture or a crease starts split).
    frontier_.clear();
    coherentFrontier(tree_, tree_.root);
    const light::LightSet& statics = sets_.staticSet();
    auto addPair = [&](int32_t gi, const light::LightSet& set, light::LightType type, int32_t li) {
        addFresh(gi, set, type, li, drawFresh(gi, set, type, li, c), record, nullptr,
                 integrator::kRootVarianceRatio);
    };
    auto addRoots = [&](int32_t gi, const light::LightSet& set) {
        for (int t = 0; t < light::kNumLightTypes; ++t) {
            const auto type = static_cast<light::LightType>(t);
            const int32_t root = set.forest.tree(type).root;
            if (root >= 0) addPair(gi, set, type, root);
        }
    };
    const light::LightSet* moving = clustered();
    for (int32_t gi : frontier_) {
        if (!staticStart) {
            addRoots(gi, statics);
        } else {
            for (const LightRef& r : *staticStart) addPair(gi, statics, r.type, r.node);
        }
        // Lights moving during the shutter, clustered across instants: the same gather nodes.
        if (moving) addRoots(gi, *moving);
    }
    // Or per instant: instant k's gather tree against instant k's forest, from the coherent
    // nodes of that tree as above.
    for (size_t k = 0; !moving && k < instTree_.instantRoots.size() && sets_.hasMovingLights();
         ++k) {
        const light::LightSet* set = sets_.movingSet(static_cast<uint16_t>(k));
        if (!set || instTree_.instantRoots[k] < 0) continue;
        frontier_.clear();
        coherentFrontier(instTree_, instTree_.instantRoots[k]);
        for (int32_t gi : frontier_) addRoots(gi, *set);
    }
    // Every pair of the cut has its own representatives (gather ∝ strength, light ∝
    // luminance): pairs that share a gather or a light cluster would otherwise share its
    // representative's error, which then adds up across them instead of averaging out (a
    // light cluster split from many gather clusters errs the same way in all of them). A
    // refinement's child that holds both of the parent's representatives keeps its
    // evaluation; the other child draws its own pair, so each refinement still costs one
    // evaluation, and each pair's estimate stays unbiased for its rectangle of G × L.
    // The eighth is for the errors that add up when one cut serves many gather points; a
    // pixel with one surface gather point has a lightcut (MdlcSettings::stopFor).
    const GatherNode& root = tree_.nodes[tree_.root];
    const integrator::CutStop stop = s_.stopFor(root.end - root.begin);
    auto ownBound = [&](Entry& e) {
        return pairUpperBound(treeOf(*e.set).nodes[e.g], e.set->forest.tree(e.type).nodes[e.l],
                              e.type, &e.parts, e.set->clustered ? &e.w : nullptr)
            .luminance();
    };
    while (!cut_.done(stop, ownBound)) {
        const Entry n = cut_.pop();
        const GatherTree& gt = treeOf(*n.set);
        const GatherNode& g = gt.nodes[n.g];
        const light::LightTree& lt = n.set->forest.tree(n.type);
        const light::LightNode& l = lt.nodes[n.l];
        // A pair whose representative pair is blocked may be blocked whole
        // (integrator/occlusion.h): it then stays in the cut as an exact 0, unrefined.
        if (n.vis == integrator::Visibility::Blocked && stop.cullOccluded &&
            integrator::nodeProvedBlocked(accel_, (*gps_)[n.gRep], *n.set->points, n.type, n.lRep,
                                          g.box, l, reach_, blockers_, c)) {
            ++c.culled;
            if (record)
                record->pairs.push_back(
                    {n.g, n.set, n.type, n.l, n.gRep, n.lRep, n.est, n.resp, 0.f, n.vis});
            Entry e = n;
            e.key = 0.f;
            cut_.add(e);
            continue;
        }
        const bool lightSide = splitLight(g, l, n.type);
        const std::array<int32_t, 2> children =
            lightSide ? std::array{l.left, l.right} : std::array{g.left, g.right};
        // The child that does not hold the parent's representative pair (one, in valid trees)
        // draws and evaluates its own first; the children are then added in order.
        std::array<bool, 2> inherits{};
        std::array<Fresh, 2> fresh{};
        float rho = n.rho;
        bool observed = false;
        for (int k = 0; k < 2; ++k) {
            const int32_t child = children[k];
            const int32_t gi = lightSide ? n.g : child, li = lightSide ? child : n.l;
            inherits[k] =
                lightSide ? lt.contains(child, n.lRep) : gt.contains(gt.nodes[child], n.gRep);
            if (inherits[k]) continue;
            fresh[k] = drawFresh(gi, *n.set, n.type, li, c);
            // The variance rule (integrator/cut_rule.h): the parent's estimate from its pair
            // against the same from the fresh pair, (W_P f(j, i) − W_P f(j', i'))² / 2 over
            // ub_P², W_P = S_g I_l, or W(g, l) for a clustered moving-light pair.
            // (Kept under every rule: the stddev AOVs read it.)
            if (!observed && fresh[k].any) {
                const Rgb wp = n.set->clustered ? n.w : l.intensity * g.strength;
                rho = integrator::varianceRatio(((n.resp - fresh[k].resp) * wp).luminance(), n.key,
                                                rho);
                observed = true;
            }
        }
        for (int k = 0; k < 2; ++k) {
            const int32_t child = children[k];
            const int32_t gi = lightSide ? n.g : child, li = lightSide ? child : n.l;
            if (!inherits[k]) {
                addFresh(gi, *n.set, n.type, li, fresh[k], record, &n.parts, rho);
            } else if (!n.set->clustered) {
                add(gi, n.gRep, *n.set, li, n.lRep, n.type, n.resp, n.vis, record, &n.parts,
                    nullptr, rho);
            } else {
                // The child's own weight; its pair (j, i) stays drawn ∝ S_j lum I_i within it.
                Rgb w;
                light::pairWeight(tree_.instants, gi, n.set->instantTable(n.type), li, w);
                add(gi, n.gRep, *n.set, li, n.lRep, n.type, n.resp, n.vis, record, &n.parts, &w,
                    rho);
            }
        }
    }
    // Fresh estimates, independent of the stop (see the header).
    if (stop.freshEstimates)
        cut_.reestimateInexact([&](const Entry& e) { return reestimate(e, c); });
    c.cutSize += cut_.size();
    c.nonFinite += cut_.nonFinite();
    c.unbounded += cut_.unbounded();
    lastBound_ = cut_.boundLeft();
    lastVariance_ = static_cast<float>(cut_.varianceLeft());
    if (record)
        cut_.forEachInexact([&](const Entry& e) {
            record->pairs.push_back(
                {e.g, e.set, e.type, e.l, e.gRep, e.lRep, e.est, e.resp, e.key, e.vis});
        });
    return cut_.estimate();
}

}  // namespace mdlc::md
