#include "light/light_tree.h"

#include <algorithm>
#include <memory>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/sampling.h"
#include "light/bounds.h"

#include <tbb/parallel_for.h>

namespace mdlc::light {

namespace {

// ---- Cones -------------------------------------------------------------------------------

struct Cone {
    vec3 axis{0.f, 0.f, 1.f};
    float cosTheta = 1.f;  // −1: the whole sphere
};

/// Angle between two unit vectors, accurate near 0 and π (atan2 of |a×b| and a·b).
double angleBetween(const vec3& a, const vec3& b) {
    glm::dvec3 da(a), db(b);
    return std::atan2(glm::length(glm::cross(da, db)), glm::dot(da, db));
}

/// The largest float cosine whose angle is at least theta: a stored cone never shrinks by
/// rounding (near 1, float cosines are 6e-8 apart, i.e. 3.5e-4 rad).
float cosAtLeast(double theta) {
    if (theta >= M_PI) return -1.f;
    auto c = static_cast<float>(std::cos(theta));
    while (c > -1.f && std::acos(static_cast<double>(c)) < theta) c = std::nextafter(c, -2.f);
    return c;
}

/// Smallest cone containing both (Barequet & Elber's construction, as pbrt-v4's
/// DirectionCone Union): angles add along the great circle through the two axes. Computed in
/// double; the result is widened by 1e-6 rad for the float axis' error.
Cone coneUnion(const Cone& a, const Cone& b) {
    if (a.cosTheta <= -1.f || b.cosTheta <= -1.f) return {a.axis, -1.f};
    // Same axis (all samples of one emitter share their normal): the wider cone contains both.
    if (a.axis == b.axis) return {a.axis, std::min(a.cosTheta, b.cosTheta)};
    const double ta = std::acos(static_cast<double>(a.cosTheta));
    const double tb = std::acos(static_cast<double>(b.cosTheta));
    const double td = angleBetween(a.axis, b.axis);
    if (std::min(td + tb, M_PI) <= ta) return a;
    if (std::min(td + ta, M_PI) <= tb) return b;
    const double to = 0.5 * (ta + td + tb);
    if (to >= M_PI) return {a.axis, -1.f};
    const double tr = to - ta;  // rotate a.axis toward b.axis by tr
    glm::dvec3 da(a.axis), db(b.axis);
    glm::dvec3 w = glm::cross(da, db);
    double wl = glm::length(w);
    if (wl < 1e-12) {
        // Antiparallel axes (parallel ones returned above): any great circle through them.
        w = glm::cross(da, std::abs(da.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
        wl = glm::length(w);
    }
    w /= wl;
    // Rodrigues' rotation of a.axis about w by tr (w ⟂ a.axis).
    glm::dvec3 v = da * std::cos(tr) + glm::cross(w, da) * std::sin(tr);
    return {vec3(glm::normalize(v)), cosAtLeast(to + 1e-6)};
}

// ---- Build state ------------------------------------------------------------------------

struct Cluster {
    Bounds3 box;
    Cone cone;
    float lum = 0.f;
    int32_t node = -1;  // index of the LightNode it corresponds to
};

float costOf(const Bounds3& box, const Cone& cone, float lum, float c) {
    vec3 e = box.extent();
    float a2 = glm::dot(e, e);
    float ang = c > 0.f ? c * (1.f - cone.cosTheta) : 0.f;
    return lum * (a2 + ang * ang);
}

Cluster merged(const Cluster& a, const Cluster& b, bool oriented) {
    Cluster m;
    m.box = unionOf(a.box, b.box);
    m.cone = oriented ? coneUnion(a.cone, b.cone) : Cone{};
    m.lum = a.lum + b.lum;
    return m;
}

/// Cost of merging a and b. When the cost surely exceeds `cutoff` (from the box term and the
/// wider of the two cones, both lower bounds of the union's), returns +inf without computing the
/// cone union, which is the expensive part.
float mergeCost(const Cluster& a, const Cluster& b, float c, bool oriented, float cutoff = kInf) {
    Bounds3 box = unionOf(a.box, b.box);
    float lum = a.lum + b.lum;
    if (!oriented) return costOf(box, Cone{}, lum, 0.f);
    if (cutoff < kInf) {
        float wider = std::min(a.cone.cosTheta, b.cone.cosTheta);
        if (costOf(box, Cone{a.cone.axis, wider}, lum, c) > cutoff) return kInf;
    }
    return costOf(box, coneUnion(a.cone, b.cone), lum, c);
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

// ---- kd-tree over clusters for nearest-neighbour queries (Walter et al. 2008) ------------

class KdTree {
  public:
    KdTree(const std::vector<Cluster>& clusters, const std::vector<int>& live, float c,
           bool oriented)
        : clusters_(clusters), c_(c), oriented_(oriented) {
        items_ = live;
        slotOf_.assign(clusters.size(), -1);
        nodes_.reserve(2 * items_.size() / kLeafSize + 2);
        build(0, static_cast<int>(items_.size()));
        for (int i = 0; i < static_cast<int>(items_.size()); ++i) slotOf_[items_[i]] = i;
        leafOfSlot_.assign(items_.size(), -1);
        for (int n = 0; n < static_cast<int>(nodes_.size()); ++n)
            if (nodes_[n].left < 0)
                for (int i = nodes_[n].begin; i < nodes_[n].end; ++i) leafOfSlot_[i] = n;
    }

    int liveCount() const { return nodes_.empty() ? 0 : nodes_[0].live; }

    /// Removes cluster id (its slot becomes empty).
    void remove(int id) {
        int slot = slotOf_[id];
        items_[slot] = -1;
        slotOf_[id] = -1;
        for (int n = leafOfSlot_[slot]; n >= 0; n = nodes_[n].parent) --nodes_[n].live;
    }

    /// Puts cluster id into the slot of removed cluster old (used for a merge result that
    /// replaces one of its parts); the node bounds grow so they stay conservative.
    void replace(int old, int id) {
        int slot = slotOf_[old];
        items_[slot] = id;
        slotOf_[old] = -1;
        if (static_cast<int>(slotOf_.size()) <= id) slotOf_.resize(id + 1, -1);
        slotOf_[id] = slot;
        const Cluster& cl = clusters_[id];
        for (int n = leafOfSlot_[slot]; n >= 0; n = nodes_[n].parent) {
            nodes_[n].box.grow(cl.box);
            nodes_[n].axisBox.grow(cl.cone.axis);
            nodes_[n].minLum = std::min(nodes_[n].minLum, cl.lum);
            nodes_[n].maxConeCos = std::max(nodes_[n].maxConeCos, cl.cone.cosTheta);
            nodes_[n].minConeAngle =
                std::acos(static_cast<double>(std::min(1.f, nodes_[n].maxConeCos)));
        }
    }

    /// The live cluster (other than self) whose union with self costs least; ties go to the
    /// smaller id. Returns -1 if self is alone.
    int nearest(int self, float* bestCost) const {
        const Cluster& a = clusters_[self];
        Query q{a,
                a.cone.cosTheta <= -1.f ? M_PI : std::acos(static_cast<double>(a.cone.cosTheta))};
        int best = -1;
        float bestC = kInf;
        // Depth-first, nearer child first, pruning by the lower bound.
        int stack[128];
        int sp = 0;
        stack[sp++] = 0;
        while (sp > 0) {
            int ni = stack[--sp];
            const Node& n = nodes_[ni];
            if (n.live == 0) continue;
            if (lowerBound(q, n, bestC) > bestC) continue;
            if (n.left < 0) {
                for (int i = n.begin; i < n.end; ++i) {
                    int id = items_[i];
                    if (id < 0 || id == self) continue;
                    float cst = mergeCost(a, clusters_[id], c_, oriented_, bestC);
                    if (cst < bestC || (cst == bestC && id < best)) {
                        bestC = cst;
                        best = id;
                    }
                }
                continue;
            }
            float lbL = lowerBound(q, nodes_[n.left]), lbR = lowerBound(q, nodes_[n.right]);
            // Push the farther first so the nearer is explored first.
            if (lbL < lbR) {
                stack[sp++] = n.right;
                stack[sp++] = n.left;
            } else {
                stack[sp++] = n.left;
                stack[sp++] = n.right;
            }
        }
        *bestCost = bestC;
        return best;
    }

  private:
    static constexpr int kLeafSize = 8;
    static constexpr bool kSplitOnAxes = false;
    struct Node {
        Bounds3 box;      // union of the boxes of every cluster ever in the subtree
        Bounds3 axisBox;  // box of the cone axes (unit vectors), oriented lights only
        float minLum = kInf;
        float maxConeCos = -1.f;
        double minConeAngle = 0.0;  // acos(maxConeCos), cached
        int left = -1, right = -1, parent = -1;
        int begin = 0, end = 0;
        int live = 0;
    };

    int build(int begin, int end) {
        int ni = static_cast<int>(nodes_.size());
        nodes_.push_back(Node{});
        Bounds3 box, centroids, axes;
        float minLum = kInf, maxCos = -1.f;
        for (int i = begin; i < end; ++i) {
            const Cluster& cl = clusters_[items_[i]];
            box.grow(cl.box);
            centroids.grow(cl.box.center());
            axes.grow(cl.cone.axis);
            minLum = std::min(minLum, cl.lum);
            maxCos = std::max(maxCos, cl.cone.cosTheta);
        }
        Node n;
        n.box = box;
        n.axisBox = axes;
        n.minLum = minLum;
        n.maxConeCos = maxCos;
        n.minConeAngle = std::acos(static_cast<double>(std::clamp(maxCos, -1.f, 1.f)));
        n.begin = begin;
        n.end = end;
        n.live = end - begin;
        if (end - begin > kLeafSize) {
            // Split the widest dimension, at the median. Dimensions 3..5 (c · cone axis) would
            // let orientation steer the partition, but (1 − cos β)² is quartic in small angles,
            // so position dominates the cost of near neighbours; splitting on position alone
            // was measured to prune far better. Node axis boxes still tighten the bound.
            const int dim = widestOfSix(centroids.extent(),
                                        oriented_ && kSplitOnAxes ? axes.extent() * c_ : vec3(0.f));
            auto key = [&](int id) {
                const Cluster& cl = clusters_[id];
                return dim < 3 ? cl.box.center()[dim] : cl.cone.axis[dim - 3];
            };
            int mid = (begin + end) / 2;
            std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                             [&](int x, int y) {
                                 float kx = key(x), ky = key(y);
                                 return kx < ky || (kx == ky && x < y);
                             });
            int l = build(begin, mid);
            int r = build(mid, end);
            n.left = l;
            n.right = r;
            nodes_[l].parent = ni;
            nodes_[r].parent = ni;
        }
        nodes_[ni] = n;
        // Children were built before this node's record was final; fix their parent links.
        if (n.left >= 0) {
            nodes_[n.left].parent = ni;
            nodes_[n.right].parent = ni;
        }
        return ni;
    }

    struct Query {
        const Cluster& a;
        double angle;  // a's cone half-angle
    };

    /// A lower bound of mergeCost(a, b) for every cluster b in node n: the union's box is at
    /// least a's box stretched to reach n's box on each axis, its luminance at least
    /// a.lum + n.minLum, and its cone half-angle at least max(β_a, β_b, (β_a + θ + β_b)/2)
    /// with θ the angle between the axes, here at least the angle from a's axis to n's box of
    /// axes and β_b at least n's narrowest cone.
    float lowerBound(const Query& q, const Node& n, float cutoff = kInf) const {
        const Cluster& a = q.a;
        vec3 ext = a.box.extent();
        vec3 gap = glm::max(vec3(0.f), glm::max(n.box.lo - a.box.hi, a.box.lo - n.box.hi));
        vec3 e = ext + gap;
        float a2 = glm::dot(e, e);
        float ang = 0.f;
        if (oriented_ && c_ > 0.f) {
            // Cheap first: the union is at least as wide as a's own cone.
            float angA = c_ * (1.f - a.cone.cosTheta);
            float cheap = (a.lum + n.minLum) * (a2 + angA * angA) * (1.f - 1e-5f);
            if (cheap > cutoff) return cheap;
            double betaB = n.minConeAngle;
            // Angle to the node's axes: unit vectors v in the axis box are at least the box
            // distance d from a's axis, and the chord |a − v| = 2 sin(θ/2) ≥ d.
            double d = std::sqrt(static_cast<double>(n.axisBox.distance2(a.cone.axis)));
            double theta = d > 0.0 ? 2.0 * std::asin(std::min(1.0, 0.5 * d)) : 0.0;
            double beta = std::max({q.angle, betaB, 0.5 * (q.angle + theta + betaB)});
            ang = c_ * static_cast<float>(1.0 - std::cos(std::min(beta, M_PI)));
        }
        return (a.lum + n.minLum) * (a2 + ang * ang) * (1.f - 1e-5f);
    }

    const std::vector<Cluster>& clusters_;
    float c_;
    bool oriented_;
    std::vector<int> items_;       // slot -> cluster id (-1 = empty)
    std::vector<int> slotOf_;      // cluster id -> slot
    std::vector<int> leafOfSlot_;  // slot -> kd leaf
    std::vector<Node> nodes_;
};

}  // namespace

float clusterCost(const LightNode& n, float c) {
    return costOf(n.box, Cone{n.coneAxis, n.coneCos}, n.intensity.luminance(), c);
}

namespace {

/// Locally-ordered agglomerative clustering (Walter et al. 2008, Fig. 2) of `start` until at
/// most `stopAt` clusters remain: walk nearest-neighbour chains; when A and B are each other's
/// nearest neighbour, merge them. New nodes are appended to `nodes` (the clusters' node indices
/// refer to it). Returns the remaining clusters in a deterministic order.
std::vector<Cluster> agglomerate(std::vector<Cluster> clusters, std::vector<LightNode>& nodes,
                                 size_t stopAt, float c, bool oriented, Rng& rng) {
    const int n = static_cast<int>(clusters.size());
    if (n <= static_cast<int>(std::max<size_t>(stopAt, 1))) return clusters;
    clusters.reserve(2 * static_cast<size_t>(n));  // no reallocation: the kd-tree refers to it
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

LightTree buildLightTree(const LightPoints& lights, LightType type, const LightTreeOptions& opts) {
    Setup s = makeLeaves(lights, type);
    const size_t n = s.leaves.size();
    if (n == 0) return finish(s, type, -1);
    if (n == 1) return finish(s, type, 0);
    const uint64_t typeSeed = streamSeed(opts.seed, static_cast<uint64_t>(Stream::LightTree),
                                         static_cast<uint64_t>(type));
    Rng rng(typeSeed);
    // Large sets: the bulk of the merges is local, so build 16 spatial chunks in parallel down
    // to 1/64 of their size, then cluster what remains of all chunks together. The chunking
    // depends only on the lights, so the tree is the same for any thread count. Below the
    // threshold the build is the plain (exact-greedy-equivalent) algorithm.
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
            auto [b0, b1] = chunks[q];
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
