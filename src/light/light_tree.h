#pragma once
// Light trees (Lightcuts, Walter et al. 2005 §4): one binary tree per light type, traversed as
// one tree with three roots. A node is a cluster of light points with
//   - its total intensity I_C (RGB),
//   - a bounding box of its lights' positions (omni, oriented) or of their travel directions as
//     points on the unit sphere (directional),
//   - for oriented lights, a cone bounding their directions,
//   - a representative light, one of its children's representatives chosen with probability
//     proportional to the children's intensities (luminance), so that every leaf is the
//     representative with probability I_i / I_C and the cluster estimate is unbiased.
//
// Build: agglomerative clustering, merging pairs of clusters whose union has the least
//   cost(C) = I_C · (α_C² + c² (1 − cos β_C)²)
// (I_C as its luminance, α_C the box diagonal, β_C the cone half-angle, c = 1/16 of the oriented
// light points' bounding-box diagonal, 0 for the other types). buildLightTree() uses the
// locally-ordered algorithm of Walter et al. 2008, merging mutual nearest neighbours found with
// a k-d tree (kd_tree.h). Because the cost never decreases when a cluster grows, below 65,536
// lights this gives the clusters of the greedy build, which always merges the cheapest pair
// (buildLightTreeGreedy(), the test oracle). From 65,536 lights on, it does not: the lights are
// split into 16 spatial chunks of equal count (four levels of median splits on the widest axis
// of their positions), the same locally-ordered merging runs in each chunk until ⌊m/64⌋
// clusters are left of its m lights, and then once more over the clusters left of all chunks.
// No merge before that last stage joins two chunks.
//
// Memory: 68 bytes per node, 2N − 1 nodes per N lights; for MDLC's own representatives also
// 8 bytes per node and 4 per light for the depth-first leaf ranges (LightTree::contains) and 12
// per internal node for the descent (LightTree::drawMember): about 84 bytes per node in all.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "core/color.h"
#include "core/math.h"
#include "light/light_points.h"

namespace mdlc::light {

struct LightNode {
    Bounds3 box;                   ///< positions, or directions for directional lights
    vec3 coneAxis{0.f, 0.f, 1.f};  ///< oriented lights: unit axis of the direction cone
    float coneCos = 1.f;           ///< cosine of the cone's half-angle (−1 = any direction)
    Rgb intensity{0.f};
    int32_t left = -1, right = -1;  ///< children; -1 for a leaf
    uint32_t rep = 0;               ///< representative: index into the type's light array
    float clampDist2 = 0.f;  ///< smallest VPL distance clamp of its members (0 if any unclamped)
    bool isLeaf() const { return left < 0; }
};
static_assert(sizeof(LightNode) == 68);

struct LightTree {
    LightType type = LightType::Omni;
    std::vector<LightNode> nodes;  ///< leaves first (node i < N is light i), then merges
    int32_t root = -1;             ///< -1 when there are no lights of this type
    float c = 0.f;                 ///< the angular weight used by the build
    /// Depth-first leaf order: light i is at position leafPos[i]; node n's lights are the
    /// positions [rangeBegin[n], rangeEnd[n]).
    std::vector<uint32_t> leafPos, rangeBegin, rangeEnd;

    /// True when light `light` is a member of node `node`.
    bool contains(int32_t node, uint32_t light) const {
        const uint32_t p = leafPos[light];
        return p >= rangeBegin[node] && p < rangeEnd[node];
    }
    /// A member of `node` drawn with probability ∝ luminance from the caller's stream, as the
    /// build draws the representatives: descending with P(left) = lum(I_left) / lum(I_node).
    /// MDLC gives each pair of its cut its own light representative this way. The descent reads
    /// only `descent` (12 bytes a node, a fifth of the nodes' size: a large tree's nodes do not
    /// stay in cache).
    template <class Rng>
    uint32_t drawMember(int32_t node, Rng& rng) const {
        while (node >= numLights) {
            const Descent& d = descent[node - numLights];
            // Branch-free choice: the direction is a coin flip, which a branch mispredicts half
            // of the time at every level (the descent was ~12% of an MDLC render in perf).
            const int32_t right = -static_cast<int32_t>(!(rng.uniform() < d.pLeft));
            node = d.left ^ ((d.left ^ d.right) & right);
        }
        return static_cast<uint32_t>(node);  // leaf node i is light i
    }
    /// Per internal node (index − numLights): its children and lum(I_left) / lum(I_node).
    struct Descent {
        int32_t left, right;
        float pLeft;
    };
    std::vector<Descent> descent;
    int32_t numLights = 0;
};

/// The three trees, one per light type (an empty one has root -1).
struct LightForest {
    LightTree trees[kNumLightTypes];
    const LightTree& tree(LightType t) const { return trees[static_cast<int>(t)]; }
};

struct LightTreeOptions {
    uint64_t seed = 0;  ///< drives the representative choices
};

/// Locally-ordered agglomerative build (Walter et al. 2008), in spatial chunks from 65,536
/// lights on (see above). Deterministic in the seed, for any thread count.
LightTree buildLightTree(const LightPoints& lights, LightType type, const LightTreeOptions& opts);
/// Exact greedy build, O(N³): the oracle for small sets.
LightTree buildLightTreeGreedy(const LightPoints& lights, LightType type,
                               const LightTreeOptions& opts);
LightForest buildLightForest(const LightPoints& lights, const LightTreeOptions& opts);

/// The clustering cost of a node: I·(α² + c²(1 − cos β)²) with I the luminance.
float clusterCost(const LightNode& n, float c);

/// Checks a tree's invariants and returns a description of the first violation, or "":
/// every light appears exactly once as a leaf; a node's intensity is the sum of its children's;
/// children's boxes lie in their parent's and their cones within the parent's cone; every
/// representative is a leaf of its subtree; the leaf ranges nest (a node's range is its
/// children's, back to back).
std::string checkLightTree(const LightTree& tree, const LightPoints& lights);

}  // namespace mdlc::light
