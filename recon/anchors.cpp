#include "recon/anchors.h"

#include <algorithm>

#include "integrator/cut_heap.h"
#include "integrator/pair_eval.h"

namespace mdlc::recon {

SurfaceSummary summarise(const std::vector<gather::GatherPoint>& gps,
                         const render::RenderScene& scene) {
    SurfaceSummary s;
    std::vector<std::pair<uint32_t, float>> meshes;
    std::vector<std::pair<int32_t, float>> materials;
    for (const auto& gp : gps) {
        if (!gp.surface) continue;
        s.surface += gp.strength;
        s.normal += gp.ns * gp.strength;
        s.depth += gp.depth * gp.strength;
        auto addTo = [&](auto& list, auto id) {
            for (auto& e : list)
                if (e.first == id) return void(e.second += gp.strength);
            list.push_back({id, gp.strength});
        };
        addTo(meshes, gp.mesh);
        addTo(materials, gp.material);
        if (gp.mesh < scene.meshCount() && scene.mesh(gp.mesh).moving()) s.moving = true;
    }
    if (s.surface > 0.f) {
        const float l = glm::length(s.normal);
        s.normal = l > 0.f ? s.normal / l : vec3(0.f);
        s.depth /= s.surface;
    }
    auto heaviest = [](const auto& list, auto none) {
        auto best = none;
        float w = -1.f;
        for (const auto& e : list)
            if (e.second > w) best = e.first, w = e.second;
        return best;
    };
    s.mesh = heaviest(meshes, gather::GatherPoint::kNoMesh);
    s.material = heaviest(materials, int32_t{-1});
    s.mixed = materials.size() > 1;
    return s;
}

const AnchorNode* Anchor::find(uint32_t key) const {
    // A branchless binary search (the halving step is a select, not a branch): the walk asks
    // four anchors for every node it visits, in no order the predictor can learn, and
    // std::lower_bound's mispredicted branches were half of a reconstructed pixel's walk.
    if (keys.empty()) return nullptr;
    const uint32_t* base = keys.data();
    size_t n = keys.size();
    while (n > 1) {
        const size_t half = n / 2;
        base = base[half] <= key ? base + half : base;
        n -= half;
    }
    return *base == key ? &nodes[static_cast<size_t>(base - keys.data())] : nullptr;
}

void collectNodes(const md::ProductCutRecord& record, const md::GatherTree& tree,
                  const std::vector<gather::GatherPoint>& gps, const light::InstantLightSets& sets,
                  Anchor& a, CollectScratch& scratch) {
    a.nodes.clear();
    const light::LightSet& statics = sets.staticSet();
    for (int t = 0; t < light::kNumLightTypes; ++t) {
        const size_t n = statics.forest.tree(static_cast<light::LightType>(t)).nodes.size();
        if (scratch.slot[t].size() != n) scratch.slot[t].assign(n, -1);
    }
    scratch.touched.clear();
    for (const md::ProductCutPair& p : record.pairs) {
        if (p.set != &statics) continue;
        const light::LightTree& lt = statics.forest.tree(p.type);
        const light::LightNode& l = lt.nodes[p.lightNode];
        // E = S_g · I_l · G · V at the pair's representatives.
        Rgb e(0.f);
        vec3 wi(0.f);
        uint8_t vis = AnchorNode::kZero;
        if (p.visibility != integrator::Visibility::Zero) {
            float g = 0.f;
            integrator::lightGeometry(gps[p.gatherRep], *statics.points, p.type, p.lightRep, &wi,
                                      &g);
            vis = AnchorNode::kBlocked;
            if (p.visibility == integrator::Visibility::Visible) {
                e = l.intensity * (g * tree.nodes[p.gatherNode].strength);
                vis = AnchorNode::kVisible;
            }
        }
        const float w = e.luminance();
        // Down the tree from the root to the pair's light node: every node on the way is on or
        // above the cut and holds this pair (the leaf ranges say which child does).
        const uint32_t first = lt.rangeBegin[p.lightNode];
        int32_t n = lt.root;
        while (true) {
            int32_t& slot = scratch.slot[static_cast<int>(p.type)][static_cast<size_t>(n)];
            if (slot < 0) {
                slot = static_cast<int32_t>(a.nodes.size());
                a.nodes.emplace_back();
                a.nodes.back().key = nodeKey(p.type, n);
                scratch.touched.push_back({p.type, n});
            }
            AnchorNode& d = a.nodes[static_cast<size_t>(slot)];
            d.irr += e;
            d.dir += wi * w;
            d.flags |= vis;
            if (n == p.lightNode) {
                d.flags |= AnchorNode::kAtCut;
                break;
            }
            const light::LightNode& cur = lt.nodes[n];
            n = lt.rangeBegin[cur.left] <= first && first < lt.rangeEnd[cur.left] ? cur.left
                                                                                  : cur.right;
        }
    }
    for (const auto& [type, n] : scratch.touched)
        scratch.slot[static_cast<int>(type)][static_cast<size_t>(n)] = -1;
    const float inv = a.surface.surface > 0.f ? 1.f / a.surface.surface : 0.f;
    for (AnchorNode& d : a.nodes) {
        const float sum = d.irr.luminance();  // Σ lum(E): d.irr is still Σ E here
        d.dir = sum > 0.f ? d.dir / sum : vec3(0.f);
        d.irr *= inv;
    }
    std::sort(a.nodes.begin(), a.nodes.end(),
              [](const AnchorNode& x, const AnchorNode& y) { return x.key < y.key; });
    // The largest dark nodes with a blocked ray: sorted by begin, longest first, then each kept
    // unless it lies inside the last one kept (cut nodes nest or are disjoint).
    a.darkRanges.clear();
    for (const AnchorNode& d : a.nodes) {
        if (!d.dark() || !(d.flags & AnchorNode::kBlocked)) continue;
        const light::LightType type = keyType(d.key);
        const light::LightTree& lt = statics.forest.tree(type);
        const int32_t n = keyNode(d.key);
        a.darkRanges.push_back(
            {(static_cast<uint32_t>(type) << 30) | lt.rangeBegin[n], lt.rangeEnd[n]});
    }
    std::sort(a.darkRanges.begin(), a.darkRanges.end(), [](const auto& x, const auto& y) {
        return x.first < y.first || (x.first == y.first && x.second > y.second);
    });
    size_t kept = 0;
    for (const auto& r : a.darkRanges)
        if (kept == 0 || (r.first >> 30) != (a.darkRanges[kept - 1].first >> 30) ||
            r.second > a.darkRanges[kept - 1].second)
            a.darkRanges[kept++] = r;
    a.darkRanges.resize(kept);
    a.nodes.shrink_to_fit();
    a.keys.resize(a.nodes.size());
    for (size_t i = 0; i < a.nodes.size(); ++i) a.keys[i] = a.nodes[i].key;
    Rgb total(0.f);
    for (int t = 0; t < light::kNumLightTypes; ++t) {
        const auto type = static_cast<light::LightType>(t);
        const int32_t root = statics.forest.tree(type).root;
        if (root < 0) continue;
        if (const AnchorNode* d = a.find(nodeKey(type, root))) total += d->irr;
    }
    a.total = std::max(total.luminance(), integrator::kRadianceFloor);
}

}  // namespace mdlc::recon
