#include "mdlc/gather_tree.h"

#include <algorithm>

#include "light/bounds.h"
#include "render/brdf.h"

namespace mdlc::md {

DirCone boundingCone(const vec3* dirs, size_t count) {
    DirCone c;
    if (count == 0) return c;
    vec3 sum(0.f);
    for (size_t i = 0; i < count; ++i) sum += dirs[i];
    float len = glm::length(sum);
    c.axis = len > 1e-6f ? sum / len : dirs[0];
    float minCos = 1.f;
    for (size_t i = 0; i < count; ++i) minCos = std::min(minCos, glm::dot(c.axis, dirs[i]));
    // Angle from the most distant member, padded for float error (the bounds rely on it).
    double a = std::acos(std::clamp(static_cast<double>(minCos), -1.0, 1.0)) + 1e-5;
    if (a >= M_PI) {
        c.angle = static_cast<float>(M_PI);
        c.cosAngle = -1.f;
    } else {
        c.angle = static_cast<float>(a);
        c.cosAngle = static_cast<float>(std::cos(a));
    }
    c.sinAngle = light::coneSine(c.cosAngle);
    return c;
}

namespace {

struct Builder {
    const std::vector<gather::GatherPoint>& gps;
    GatherTree& tree;
    std::vector<uint32_t>& idx;
    std::vector<vec3> tmpN, tmpR, tmpV;

    vec3 mirror(const gather::GatherPoint& gp) const {
        float nv = std::max(0.f, glm::dot(gp.ns, gp.wo));
        vec3 r = 2.f * nv * gp.ns - gp.wo;
        float l = glm::length(r);
        return l > 0.f ? r / l : gp.ns;
    }

    int32_t build(size_t begin, size_t end) {
        const auto ni = static_cast<int32_t>(tree.nodes.size());
        tree.nodes.emplace_back();
        GatherNode n;
        tmpN.clear();
        tmpR.clear();
        tmpV.clear();
        Bounds3 nbox;  // box of normals, for choosing the split
        for (size_t i = begin; i < end; ++i) {
            const auto& gp = gps[idx[i]];
            n.box.grow(gp.position);
            nbox.grow(gp.ns);
            tmpN.push_back(gp.ns);
            tmpR.push_back(mirror(gp));
            tmpV.push_back(gp.wo);
            n.strength += gp.strength;
            const BrdfParams& b = gp.brdf;
            n.maxDiffuse = max(n.maxDiffuse,
                               b.baseColor * ((1.f - b.metallic) * (1.f - kDielectricF0) * kInvPi));
            n.maxDielectric = std::max(n.maxDielectric, 1.f - b.metallic);
            n.maxMetalTint = max(n.maxMetalTint, b.baseColor * b.metallic);
            n.maxMetalRest = max(n.maxMetalRest, (Rgb(1.f) - b.baseColor) * b.metallic);
            float a = b.alpha();
            n.alphaMin = std::min(n.alphaMin, a);
            n.alphaMax = std::max(n.alphaMax, a);
            // Minus the float dot product's error (light/bounds.cpp, makeShadingBoundFrame).
            n.minNv = std::min(n.minNv, std::max(0.f, glm::dot(gp.ns, gp.wo) - 1e-6f));
            float dl = (b.baseColor * (1.f - b.metallic)).luminance();
            n.minDiffuseLum = std::min(n.minDiffuseLum, dl);
            n.maxDiffuseLum = std::max(n.maxDiffuseLum, dl);
            n.minMetal = std::min(n.minMetal, b.metallic);
            n.maxMetal = std::max(n.maxMetal, b.metallic);
        }
        n.normals = boundingCone(tmpN.data(), tmpN.size());
        n.mirrors = boundingCone(tmpR.data(), tmpR.size());
        n.views = boundingCone(tmpV.data(), tmpV.size());
        n.frames = light::FrameTriple(Frame::fromZ(n.normals.axis), Frame::fromZ(n.mirrors.axis),
                                      Frame::fromZ(n.views.axis));
        n.coherent =
            end - begin == 1 || (n.minDiffuseLum >= kCoherentAlbedoRatio * n.maxDiffuseLum &&
                                 n.alphaMin >= kCoherentAlphaRatio * n.alphaMax &&
                                 n.maxMetal - n.minMetal <= kCoherentMetalSpread &&
                                 n.normals.angle <= kCoherentNormalAngle);
        n.begin = static_cast<uint32_t>(begin);
        n.end = static_cast<uint32_t>(end);
        if (end - begin == 1) {
            n.rep = idx[begin];
            tree.nodes[ni] = n;
            return ni;
        }
        // Split the widest dimension: positions, or normals scaled by the box diagonal (so a
        // crease splits before a flat pixel footprint does).
        const int dim =
            widestOfSix(n.box.extent(), nbox.extent() * std::max(n.box.diagonal(), 1e-6f));
        size_t mid = (begin + end) / 2;
        std::nth_element(idx.begin() + static_cast<long>(begin),
                         idx.begin() + static_cast<long>(mid), idx.begin() + static_cast<long>(end),
                         [&](uint32_t x, uint32_t y) {
                             float kx = dim < 3 ? gps[x].position[dim] : gps[x].ns[dim - 3];
                             float ky = dim < 3 ? gps[y].position[dim] : gps[y].ns[dim - 3];
                             return kx < ky || (kx == ky && x < y);
                         });
        n.left = build(begin, mid);
        n.right = build(mid, end);
        tree.nodes[ni] = n;
        return ni;
    }
};

}  // namespace

namespace {

/// The gather points a tree is built over, in `scratch`: surface points of positive strength.
void selectMembers(const std::vector<gather::GatherPoint>& gps, GatherTree& tree,
                   std::vector<uint32_t>& scratch) {
    tree.nodes.clear();
    tree.root = -1;
    tree.instantRoots.clear();
    tree.leafOf.assign(gps.size(), -1);
    scratch.clear();
    for (uint32_t i = 0; i < gps.size(); ++i)
        if (gps[i].surface && gps[i].strength > 0.f) scratch.push_back(i);
    tree.nodes.reserve(2 * scratch.size());
}

/// Positions and leaves, once the nodes are built over `scratch`'s order.
void indexMembers(GatherTree& tree, const std::vector<uint32_t>& scratch, size_t count) {
    // Each node's members stay in its range: the splits only permute within sub-ranges.
    tree.position.assign(count, 0);
    for (uint32_t i = 0; i < scratch.size(); ++i) tree.position[scratch[i]] = i;
    tree.descent.resize(tree.nodes.size());
    for (int32_t ni = 0; ni < static_cast<int32_t>(tree.nodes.size()); ++ni) {
        const GatherNode& n = tree.nodes[ni];
        if (n.isLeaf()) tree.leafOf[n.rep] = ni;
        tree.descent[ni] = {n.left, n.isLeaf() ? static_cast<int32_t>(n.rep) : n.right, n.strength};
    }
}

}  // namespace

void buildGatherTree(const std::vector<gather::GatherPoint>& gps, GatherTree& tree,
                     std::vector<uint32_t>& scratch) {
    selectMembers(gps, tree, scratch);
    if (scratch.empty()) return;
    Builder b{gps, tree, scratch, {}, {}, {}};
    tree.root = b.build(0, scratch.size());
    indexMembers(tree, scratch, gps.size());
}

void buildInstantGatherTrees(const std::vector<gather::GatherPoint>& gps, GatherTree& tree,
                             std::vector<uint32_t>& scratch) {
    selectMembers(gps, tree, scratch);
    if (scratch.empty()) return;
    // Grouped by instant (ties by index: the order, hence the trees, depend on the points alone).
    std::sort(scratch.begin(), scratch.end(), [&](uint32_t x, uint32_t y) {
        return gps[x].instant < gps[y].instant || (gps[x].instant == gps[y].instant && x < y);
    });
    Builder b{gps, tree, scratch, {}, {}, {}};
    for (size_t begin = 0; begin < scratch.size();) {
        const uint16_t k = gps[scratch[begin]].instant;
        size_t end = begin + 1;
        while (end < scratch.size() && gps[scratch[end]].instant == k) ++end;
        if (tree.instantRoots.size() <= k) tree.instantRoots.resize(k + 1u, -1);
        tree.instantRoots[k] = b.build(begin, end);
        begin = end;
    }
    indexMembers(tree, scratch, gps.size());
}

void buildGatherInstants(const std::vector<gather::GatherPoint>& gps, GatherTree& tree) {
    tree.instants.reset(tree.nodes.size());
    // Children follow their parent (pre-order build): from the last node back, a node's
    // children are done before it.
    for (auto n = static_cast<int32_t>(tree.nodes.size()) - 1; n >= 0; --n) {
        const GatherNode& g = tree.nodes[n];
        if (g.isLeaf()) {
            const gather::GatherPoint& gp = gps[g.rep];
            tree.instants.setLeaf(n, gp.instant, gp.strength, gp.strength, g.rep);
        } else {
            tree.instants.setMerge(n, g.left, g.right);
        }
    }
}

}  // namespace mdlc::md
