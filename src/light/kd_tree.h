#pragma once
// The k-d tree of the light-tree build: the live clusters of the agglomerative build, and the
// query the locally-ordered build (Walter et al. 2008, "Fast Agglomerative Clustering for
// Rendering"; light_tree.cpp, agglomerate) asks at every step of its nearest-neighbour chains:
// which live cluster is the cheapest to merge with this one.
//
// Also here: the build's clusters and their cost, which the tree's pruning bounds must agree
// with. A cluster is a box (positions, or travel directions as points for directional lights),
// a cone of directions (oriented lights; the whole build ignores it for the other types), its
// luminance and the light-tree node it stands for. Its cost is
//   I · (α² + c² (1 − cos β)²)
// with I the luminance, α the box diagonal, β the cone's half-angle and c the angular weight
// (0 for omni and directional lights).
//
// KdTree's contract:
//   - it is built over some ids of a vector of clusters that it refers to, not copies; the
//     vector must outlive it, and may grow (ids stay valid), but the clusters it holds must not
//     change;
//   - nearest(a) is exact: the live b ≠ a of least mergeCost(a, b), ties to the smaller id.
//     Nodes are pruned only by lower bounds of the cost of every cluster in them (boxes, least
//     luminance, box of cone axes and narrowest cone, less a relative 1e-5 for rounding);
//   - remove() and replace() update those bounds by growing them only, so they stay lower
//     bounds but loosen: the caller builds a new tree when they have loosened enough
//     (agglomerate does whenever the live count halves).

#include <cstdint>
#include <vector>

#include "core/math.h"

namespace mdlc::light {

/// A cone of unit directions: every member is within acos(cosTheta) of axis.
struct Cone {
    vec3 axis{0.f, 0.f, 1.f};
    float cosTheta = 1.f;  // −1: the whole sphere
};

/// Angle between two unit vectors, accurate near 0 and π (atan2 of |a×b| and a·b).
double angleBetween(const vec3& a, const vec3& b);

/// Smallest cone containing both (Barequet & Elber's construction, as pbrt-v4's
/// DirectionCone Union): angles add along the great circle through the two axes. Computed in
/// double; a new cone (neither input) is widened by 1e-6 rad for the float axis' error, and its
/// cosine is rounded down, never to a narrower cone.
Cone coneUnion(const Cone& a, const Cone& b);

/// A cluster of the light-tree build.
struct Cluster {
    Bounds3 box;
    Cone cone;
    float lum = 0.f;
    int32_t node = -1;  ///< index of the LightNode it stands for
};

/// The cost I · (α² + c² (1 − cos β)²) of a cluster with this box, cone and luminance; c = 0
/// drops the cone.
inline float clusterCost(const Bounds3& box, const Cone& cone, float lum, float c) {
    vec3 e = box.extent();
    float a2 = glm::dot(e, e);
    float ang = c > 0.f ? c * (1.f - cone.cosTheta) : 0.f;
    return lum * (a2 + ang * ang);
}

/// The cost of the union of a and b (their cones are ignored unless `oriented`). When the cost
/// surely exceeds `cutoff` (from the box term and the wider of the two cones, both lower bounds
/// of the union's), returns +inf without computing the cone union, which is the expensive part.
float mergeCost(const Cluster& a, const Cluster& b, float c, bool oriented, float cutoff = kInf);

/// Nearest-neighbour queries by merge cost over a changing set of clusters (see above).
class KdTree {
  public:
    /// A tree over clusters[id] for the ids in `live`; c and oriented as for mergeCost.
    KdTree(const std::vector<Cluster>& clusters, const std::vector<int>& live, float c,
           bool oriented);

    /// Removes cluster id (its slot becomes empty).
    void remove(int id);

    /// Puts cluster id into the slot of cluster old, which leaves the tree (for a merge result
    /// that replaces one of its parts); the node bounds grow to hold it.
    void replace(int old, int id);

    /// The live cluster other than self whose union with self costs least (that cost in
    /// *bestCost); ties go to the smaller id. Returns -1 if self is alone.
    int nearest(int self, float* bestCost) const;

  private:
    static constexpr int kLeafSize = 8;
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
    struct Query {
        const Cluster& a;
        double angle;  // a's cone half-angle
    };

    int build(int begin, int end);
    float lowerBound(const Query& q, const Node& n, float cutoff = kInf) const;

    const std::vector<Cluster>& clusters_;
    float c_;
    bool oriented_;
    std::vector<int> items_;       // slot -> cluster id (-1 = empty)
    std::vector<int> slotOf_;      // cluster id -> slot
    std::vector<int> leafOfSlot_;  // slot -> kd leaf
    std::vector<Node> nodes_;
};

}  // namespace mdlc::light
