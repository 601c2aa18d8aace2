#include "recon/anchors.h"

#include <algorithm>
#include <unordered_map>

#include "integrator/cut_heap.h"
#include "integrator/pair_eval.h"

namespace mdlc::recon {

SurfaceSummary summarise(const std::vector<gather::GatherPoint>& gps,
                         const render::RenderScene& scene) {
    SurfaceSummary s;
    std::vector<std::pair<uint32_t, float>> meshes;
    std::vector<std::pair<int32_t, float>> materials;
    uint64_t instantBits[4] = {0, 0, 0, 0};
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
        if (gp.mesh < scene.meshes().size() && scene.meshes()[gp.mesh].moving()) s.moving = true;
        if (gp.instant < 256) instantBits[gp.instant / 64] |= uint64_t{1} << (gp.instant % 64);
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
    for (uint64_t b : instantBits) s.instants += static_cast<uint32_t>(__builtin_popcountll(b));
    return s;
}

const AnchorNode* Anchor::find(uint32_t key) const {
    auto it = std::lower_bound(nodes.begin(), nodes.end(), key,
                               [](const AnchorNode& n, uint32_t k) { return n.key < k; });
    return it != nodes.end() && it->key == key ? &*it : nullptr;
}

void collectNodes(const md::ProductCutRecord& record, const md::GatherTree& tree,
                  const std::vector<gather::GatherPoint>& gps, const light::InstantLightSets& sets,
                  Anchor& a) {
    a.nodes.clear();
    const light::LightSet& statics = sets.staticSet();
    std::unordered_map<uint32_t, AnchorNode> map;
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
            AnchorNode& d = map[nodeKey(p.type, n)];
            d.key = nodeKey(p.type, n);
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
    a.nodes.reserve(map.size());
    const float inv = a.surface.surface > 0.f ? 1.f / a.surface.surface : 0.f;
    for (auto& [k, d] : map) {
        d.irr *= inv;
        a.nodes.push_back(d);
    }
    std::sort(a.nodes.begin(), a.nodes.end(),
              [](const AnchorNode& x, const AnchorNode& y) { return x.key < y.key; });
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
