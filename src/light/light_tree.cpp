#include "light/light_tree.h"

#include <algorithm>
#include <memory>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/sampling.h"
#include "light/bounds.h"
#include "light/kd_tree.h"

#include <tbb/parallel_for.h>

namespace mdlc::light {

namespace {

// ---- Build state ------------------------------------------------------------------------

Cluster merged(const Cluster& a, const Cluster& b, bool oriented) {
    Cluster m;
    m.box = unionOf(a.box, b.box);
    m.cone = oriented ? coneUnion(a.cone, b.cone) : Cone{};
    m.lum = a.lum + b.lum;
    return m;
}

struct Setup {
    std::vector<Cluster> leaves;
    std::vector<LightNode> nodes;
    float c = 0.f;
    bool oriented = false;
};

/// c = kAngularScale × the diagonal of the light points' bounds (see light_tree.h).
constexpr float kAngularScale = 1.f / 16.f;

Setup makeLeaves(const LightPoints& lights, LightType type) {
    Setup s;
    s.oriented = type == LightType::Oriented;
    auto addLeaf = [&](vec3 p, Rgb intensity, uint32_t index, Cone cone) {
        LightNode n;
        n.box = Bounds3(p);
        n.intensity = intensity;
        n.rep = index;
        n.coneAxis = cone.axis;
        n.coneCos = cone.cosTheta;
        s.nodes.push_back(n);
        Cluster cl;
        cl.box = n.box;
        cl.cone = cone;
        cl.lum = std::max(intensity.luminance(), 1e-30f);
        cl.node = static_cast<int32_t>(index);
        s.leaves.push_back(cl);
    };
    switch (type) {
        case LightType::Omni:
            for (uint32_t i = 0; i < lights.omni.size(); ++i)
                addLeaf(lights.omni[i].position, lights.omni[i].intensity, i, Cone{});
            break;
        case LightType::Oriented: {
            Bounds3 all;
            for (uint32_t i = 0; i < lights.oriented.size(); ++i) {
                const auto& l = lights.oriented[i];
                // A cosine emitter's cone is its normal alone; a spot's is its outer cone, so
                // that the node cone's widened cosine bounds the spot profile (≤ 1 inside the
                // outer cone, 0 outside) as it bounds max(0, cos φ) for cosine emitters.
                float cosOuter = l.profile == Profile::Spot ? -l.spotOffset / l.spotScale : 1.f;
                addLeaf(l.position, l.intensity, i, Cone{l.direction, cosOuter});
                s.nodes.back().clampDist2 = l.clampDist2;
                all.grow(l.position);
            }
            s.c = all.empty() ? 0.f : all.diagonal() * kAngularScale;
            break;
        }
        case LightType::Directional:
            for (uint32_t i = 0; i < lights.directional.size(); ++i)
                addLeaf(lights.directional[i].direction, lights.directional[i].irradiance, i,
                        Cone{});
            break;
    }
    return s;
}

/// Appends the parent of clusters a and b; picks its representative ∝ luminance.
Cluster mergeInto(std::vector<LightNode>& nodes, bool oriented, const Cluster& a, const Cluster& b,
                  Rng& rng) {
    Cluster m = merged(a, b, oriented);
    LightNode n;
    n.box = m.box;
    n.coneAxis = m.cone.axis;
    n.coneCos = m.cone.cosTheta;
    const LightNode& na = nodes[a.node];
    const LightNode& nb = nodes[b.node];
    n.intensity = na.intensity + nb.intensity;
    n.left = a.node;
    n.right = b.node;
    n.clampDist2 = std::min(na.clampDist2, nb.clampDist2);
    // P(rep = a's rep) = I_a / (I_a + I_b): unrolled, P(leaf i) = I_i / I_C.
    n.rep = rng.uniform() * (a.lum + b.lum) < a.lum ? na.rep : nb.rep;
    nodes.push_back(n);
    m.node = static_cast<int32_t>(nodes.size()) - 1;
    return m;
}

LightTree finish(Setup& s, LightType type, int32_t root) {
    LightTree t;
    t.type = type;
    t.nodes = std::move(s.nodes);
    t.root = root;
    t.c = s.c;
    const size_t n = t.nodes.size();
    size_t lights = 0;
    for (const LightNode& nd : t.nodes) lights += nd.isLeaf();
    t.numLights = static_cast<int32_t>(lights);
    // The descent table (drawMember): children and P(left) of each internal node.
    t.descent.resize(n - lights);
    for (size_t i = lights; i < n; ++i) {
        const LightNode& nd = t.nodes[i];
        const float wl = std::max(t.nodes[nd.left].intensity.luminance(), 1e-30f);
        const float wr = std::max(t.nodes[nd.right].intensity.luminance(), 1e-30f);
        t.descent[i - lights] = {nd.left, nd.right, wl / (wl + wr)};
    }
    // Depth-first leaf positions and node ranges (iterative: trees may be deep).
    t.rangeBegin.assign(n, 0);
    t.rangeEnd.assign(n, 0);
    t.leafPos.assign(lights, 0);
    if (root >= 0) {
        uint32_t next = 0;
        std::vector<std::pair<int32_t, bool>> stack{{root, false}};
        while (!stack.empty()) {
            auto [ni, done] = stack.back();
            stack.pop_back();
            const LightNode& nd = t.nodes[ni];
            if (nd.isLeaf()) {
                t.leafPos[ni] = next;  // leaf node i is light i
                t.rangeBegin[ni] = next;
                t.rangeEnd[ni] = ++next;
            } else if (done) {
                t.rangeBegin[ni] = t.rangeBegin[nd.left];
                t.rangeEnd[ni] = t.rangeEnd[nd.right];
            } else {
                stack.push_back({ni, true});
                stack.push_back({nd.right, false});
                stack.push_back({nd.left, false});
            }
        }
    }
    return t;
}

/// Locally-ordered agglomerative clustering (Walter et al. 2008, Fig. 2) of `clusters` until at
/// most `stopAt` clusters remain: walk nearest-neighbour chains; when A and B are each other's
/// nearest neighbour, merge them. New nodes are appended to `nodes` (the clusters' node indices
/// refer to it). Returns the remaining clusters in a deterministic order.
std::vector<Cluster> agglomerate(std::vector<Cluster> clusters, std::vector<LightNode>& nodes,
                                 size_t stopAt, float c, bool oriented, Rng& rng) {
    const int n = static_cast<int>(clusters.size());
    if (n <= static_cast<int>(std::max<size_t>(stopAt, 1))) return clusters;
    clusters.reserve(2 * static_cast<size_t>(n));  // every merge appends one
    std::vector<int> live(n);
    std::iota(live.begin(), live.end(), 0);
    auto kd = std::make_unique<KdTree>(clusters, live, c, oriented);
    int lastBuildCount = n;
    std::vector<char> alive(static_cast<size_t>(n), 1);
    alive.reserve(2 * static_cast<size_t>(n));
    float cost;
    int a = 0;
    int b = kd->nearest(a, &cost);
    int liveCount = n;
    const int stop = static_cast<int>(std::max<size_t>(stopAt, 1));
    while (liveCount > stop) {
        float costC;
        int cc = kd->nearest(b, &costC);
        if (cc == a) {
            Cluster m = mergeInto(nodes, oriented, clusters[a], clusters[b], rng);
            clusters.push_back(m);
            int mid = static_cast<int>(clusters.size()) - 1;
            kd->remove(b);
            kd->replace(a, mid);
            --liveCount;
            alive[a] = alive[b] = 0;
            alive.push_back(1);
            if (liveCount <= stop) break;
            if (liveCount * 2 < lastBuildCount && liveCount > 64) {
                // Rebuild so that node bounds stay tight (they only grow between rebuilds);
                // halving the count each time keeps the total rebuild cost O(N log N).
                std::vector<int> ids;
                ids.reserve(static_cast<size_t>(liveCount));
                for (int id = 0; id < static_cast<int>(clusters.size()); ++id)
                    if (alive[id]) ids.push_back(id);
                kd = std::make_unique<KdTree>(clusters, ids, c, oriented);
                lastBuildCount = liveCount;
            }
            a = mid;
            b = kd->nearest(a, &cost);
        } else {
            a = b;
            b = cc;
        }
    }
    std::vector<Cluster> rest;
    rest.reserve(static_cast<size_t>(liveCount));
    for (int id = 0; id < static_cast<int>(clusters.size()); ++id)
        if (alive[id]) rest.push_back(clusters[id]);
    return rest;
}

/// Orders leaf indices [begin, end) into spatially coherent chunks by recursive median splits
/// on the widest axis of the positions, `depth` levels deep.
void splitChunks(const std::vector<Cluster>& leaves, std::vector<int>& ids, size_t begin,
                 size_t end, int depth, std::vector<std::pair<size_t, size_t>>& chunks) {
    if (depth == 0) {
        chunks.push_back({begin, end});
        return;
    }
    Bounds3 b;
    for (size_t i = begin; i < end; ++i) b.grow(leaves[ids[i]].box.center());
    vec3 e = b.extent();
    int axis = (e.x >= e.y && e.x >= e.z) ? 0 : (e.y >= e.z ? 1 : 2);
    size_t mid = (begin + end) / 2;
    std::nth_element(ids.begin() + static_cast<long>(begin), ids.begin() + static_cast<long>(mid),
                     ids.begin() + static_cast<long>(end), [&](int x, int y) {
                         float cx = leaves[x].box.center()[axis], cy = leaves[y].box.center()[axis];
                         return cx < cy || (cx == cy && x < y);
                     });
    splitChunks(leaves, ids, begin, mid, depth - 1, chunks);
    splitChunks(leaves, ids, mid, end, depth - 1, chunks);
}

}  // namespace

float clusterCost(const LightNode& n, float c) {
    return clusterCost(n.box, Cone{n.coneAxis, n.coneCos}, n.intensity.luminance(), c);
}

LightTree buildLightTree(const LightPoints& lights, LightType type, const LightTreeOptions& opts) {
    Setup s = makeLeaves(lights, type);
    const size_t n = s.leaves.size();
    if (n == 0) return finish(s, type, -1);
    if (n == 1) return finish(s, type, 0);
    const uint64_t typeSeed = streamSeed(opts.seed, static_cast<uint64_t>(Stream::LightTree),
                                         static_cast<uint64_t>(type));
    Rng rng(typeSeed);
    // Below the threshold: one locally-ordered build, which gives the greedy build's clusters.
    // From it on, the bulk of the merges is local, so 16 spatial chunks are clustered in
    // parallel, each down to 1/64 of its size, then what remains of all chunks together; no
    // merge joins two chunks before that, so the tree is no longer the greedy one. The
    // chunking depends only on the lights, so the tree is the same for any thread count.
    constexpr size_t kParallelThreshold = 1u << 16;
    std::vector<Cluster> remaining;
    if (n < kParallelThreshold) {
        remaining = s.leaves;
    } else {
        std::vector<int> ids(n);
        std::iota(ids.begin(), ids.end(), 0);
        std::vector<std::pair<size_t, size_t>> chunks;
        splitChunks(s.leaves, ids, 0, n, 4, chunks);
        struct ChunkResult {
            std::vector<LightNode> nodes;  // the chunk's leaves, then its merges
            std::vector<Cluster> rest;
        };
        std::vector<ChunkResult> results(chunks.size());
        tbb::parallel_for(size_t(0), chunks.size(), [&](size_t q) {
            auto [b0, b1] = chunks[q];
            ChunkResult& r = results[q];
            std::vector<Cluster> local;
            local.reserve(b1 - b0);
            for (size_t i = b0; i < b1; ++i) {
                r.nodes.push_back(s.nodes[ids[i]]);
                Cluster cl = s.leaves[ids[i]];
                cl.node = static_cast<int32_t>(i - b0);
                local.push_back(cl);
            }
            Rng crng(streamSeed(typeSeed, 0xC4u, q));
            r.rest = agglomerate(std::move(local), r.nodes, (b1 - b0) / 64, s.c, s.oriented, crng);
        });
        // Splice the chunks' merges into the global node array, in chunk order.
        for (size_t q = 0; q < chunks.size(); ++q) {
            // Not a structured binding: clang before 16 cannot capture one in the lambda below.
            const size_t b0 = chunks[q].first, b1 = chunks[q].second;
            const size_t leavesInChunk = b1 - b0;
            const auto offset = static_cast<int32_t>(s.nodes.size() - leavesInChunk);
            auto remap = [&](int32_t local) {
                return local < static_cast<int32_t>(leavesInChunk) ? ids[b0 + local]
                                                                   : offset + local;
            };
            for (size_t j = leavesInChunk; j < results[q].nodes.size(); ++j) {
                LightNode nd = results[q].nodes[j];
                nd.left = remap(nd.left);
                nd.right = remap(nd.right);
                s.nodes.push_back(nd);
            }
            for (Cluster cl : results[q].rest) {
                cl.node = remap(cl.node);
                remaining.push_back(cl);
            }
        }
    }
    agglomerate(std::move(remaining), s.nodes, 1, s.c, s.oriented, rng);
    return finish(s, type, static_cast<int32_t>(s.nodes.size()) - 1);
}

LightTree buildLightTreeGreedy(const LightPoints& lights, LightType type,
                               const LightTreeOptions& opts) {
    Setup s = makeLeaves(lights, type);
    const int n = static_cast<int>(s.leaves.size());
    if (n == 0) return finish(s, type, -1);
    Rng rng(streamSeed(opts.seed, static_cast<uint64_t>(Stream::LightTree),
                       static_cast<uint64_t>(type)));
    std::vector<Cluster> live = s.leaves;
    while (live.size() > 1) {
        size_t bi = 0, bj = 1;
        float best = kInf;
        for (size_t i = 0; i < live.size(); ++i)
            for (size_t j = i + 1; j < live.size(); ++j) {
                float c = mergeCost(live[i], live[j], s.c, s.oriented);
                if (c < best) {
                    best = c;
                    bi = i;
                    bj = j;
                }
            }
        Cluster m = mergeInto(s.nodes, s.oriented, live[bi], live[bj], rng);
        live[bi] = m;
        live.erase(live.begin() + static_cast<long>(bj));
    }
    return finish(s, type, static_cast<int32_t>(s.nodes.size()) - 1);
}

LightForest buildLightForest(const LightPoints& lights, const LightTreeOptions& opts) {
    LightForest f;
    for (int t = 0; t < kNumLightTypes; ++t)
        f.trees[t] = buildLightTree(lights, static_cast<LightType>(t), opts);
    return f;
}

std::string checkLightTree(const LightTree& tree, const LightPoints& lights) {
    const size_t n = lights.count(tree.type);
    std::ostringstream err;
    if (n == 0) return tree.root < 0 ? "" : "root set for an empty tree";
    if (tree.nodes.size() != 2 * n - 1) {
        err << "expected " << 2 * n - 1 << " nodes, found " << tree.nodes.size();
        return err.str();
    }
    std::vector<int> seen(n, 0);
    // Iterative post-order: collect leaves below each node.
    std::vector<std::pair<int32_t, bool>> stack{{tree.root, false}};
    std::vector<int> parentOf(tree.nodes.size(), -1);
    while (!stack.empty()) {
        auto [ni, expanded] = stack.back();
        stack.pop_back();
        const LightNode& nd = tree.nodes[ni];
        if (nd.isLeaf()) {
            if (ni >= static_cast<int32_t>(n)) return "leaf with index >= light count";
            if (nd.rep != static_cast<uint32_t>(ni)) return "leaf representative is not itself";
            ++seen[ni];
            continue;
        }
        if (expanded) continue;
        stack.push_back({ni, true});
        for (int32_t c : {nd.left, nd.right}) {
            const LightNode& ch = tree.nodes[c];
            parentOf[c] = ni;
            // Intensity: parent = sum of children (relative tolerance for float sums).
            for (int k = 0; k < 3; ++k) {
                float sum = tree.nodes[nd.left].intensity[k] + tree.nodes[nd.right].intensity[k];
                if (std::abs(nd.intensity[k] - sum) > 1e-5f * std::max(1.f, std::abs(sum))) {
                    err << "node " << ni << ": intensity is not the sum of its children";
                    return err.str();
                }
            }
            for (int k = 0; k < 3; ++k)
                if (ch.box.lo[k] < nd.box.lo[k] || ch.box.hi[k] > nd.box.hi[k]) {
                    err << "node " << c << ": box not inside its parent " << ni;
                    return err.str();
                }
            if (tree.type == LightType::Oriented && nd.coneCos > -1.f) {
                double parentAngle = std::acos(static_cast<double>(nd.coneCos));
                double childAngle = std::acos(static_cast<double>(ch.coneCos));
                double between = angleBetween(nd.coneAxis, ch.coneAxis);
                if (between + childAngle > parentAngle + 1e-6) {
                    err << "node " << c << ": cone not inside its parent " << ni;
                    return err.str();
                }
            }
            stack.push_back({c, false});
        }
        // The representative is a leaf of this subtree: it must be one child's representative.
        if (nd.rep != tree.nodes[nd.left].rep && nd.rep != tree.nodes[nd.right].rep) {
            err << "node " << ni << ": representative is neither child's";
            return err.str();
        }
    }
    for (size_t i = 0; i < n; ++i)
        if (seen[i] != 1) {
            err << "light " << i << " appears " << seen[i] << " times";
            return err.str();
        }
    // Leaf ranges: a node's range is its children's, back to back; a leaf's holds itself.
    if (tree.leafPos.size() != n || tree.rangeBegin.size() != tree.nodes.size() ||
        tree.rangeEnd.size() != tree.nodes.size())
        return "leaf ranges missing";
    for (int32_t ni = 0; ni < static_cast<int32_t>(tree.nodes.size()); ++ni) {
        const LightNode& nd = tree.nodes[ni];
        const bool ok = nd.isLeaf() ? tree.rangeBegin[ni] == tree.leafPos[ni] &&
                                          tree.rangeEnd[ni] == tree.leafPos[ni] + 1
                                    : tree.rangeBegin[ni] == tree.rangeBegin[nd.left] &&
                                          tree.rangeEnd[nd.left] == tree.rangeBegin[nd.right] &&
                                          tree.rangeEnd[ni] == tree.rangeEnd[nd.right];
        if (!ok) {
            err << "node " << ni << ": leaf range is not its children's";
            return err.str();
        }
    }
    if (tree.rangeBegin[tree.root] != 0 || tree.rangeEnd[tree.root] != n)
        return "root range does not hold every light";
    // The descent table mirrors the internal nodes.
    if (tree.numLights != static_cast<int32_t>(n) || tree.descent.size() != n - 1)
        return "descent table missing";
    for (size_t i = n; i < tree.nodes.size(); ++i) {
        const LightTree::Descent& d = tree.descent[i - n];
        if (d.left != tree.nodes[i].left || d.right != tree.nodes[i].right ||
            !(d.pLeft > 0.f && d.pLeft <= 1.f)) {
            err << "node " << i << ": descent entry does not match the node";
            return err.str();
        }
    }
    return "";
}

}  // namespace mdlc::light
