#pragma once
// The gather tree of one pixel (Multidimensional Lightcuts §4): a binary tree over the pixel's
// surface gather points, built per pixel and discarded after it. A node holds
//   - the total strength S_g of its gather points (the cut draws a representative for each of
//     its pairs ∝ strength, descending from the node: mdlc_integrator.cpp),
//   - the bounding box of their positions,
//   - cones of their shading normals, mirror directions and view directions,
//   - the maxima of the material terms the pair bound needs (pair_bounds.h), so that the bound
//     holds for every member, glTF GGX included.
// Build: top-down median splits on the widest of position and orientation (normal scaled by
// the box diagonal), O(N log N) per pixel — cheap next to the cut.

#include <cstdint>
#include <vector>

#include "core/color.h"
#include "core/math.h"
#include "gather/gather_point.h"
#include "light/bounds.h"
#include "light/instant_table.h"

namespace mdlc::md {

/// A cone of unit directions: every member is within `angle` of `axis`.
struct DirCone {
    vec3 axis{0.f, 0.f, 1.f};
    float cosAngle = 1.f;
    float angle = 0.f;
    float sinAngle = 0.f;  ///< light::coneSine(cosAngle), kept for light::coneWiden
};

struct GatherNode {
    Bounds3 box;
    DirCone normals, mirrors, views;
    /// +Z = the three cones' axes, for gatherMaterialBound's box-cosine bounds
    light::FrameTriple frames;
    float strength = 0.f;
    Rgb maxDiffuse{0.f};      ///< max over members of (1 − m)(1 − 0.04) c/π
    float maxDielectric = 0;  ///< max (1 − m)
    Rgb maxMetalTint{0.f};    ///< max m·c
    Rgb maxMetalRest{0.f};    ///< max m·(1 − c)
    float alphaMin = 1, alphaMax = 0;
    float minDiffuseLum = kInf, maxDiffuseLum = 0;  ///< luminance of (1 − m) c over members
    float minMetal = 1, maxMetal = 0;
    /// Members alike enough to share one representative across all light clusters: similar
    /// diffuse albedo, roughness, metalness and normals (see mdlc_integrator.h).
    bool coherent = true;
    float minNv = 1;  ///< a lower bound of n·wo over members (≥ 0; for the Vis·cos bound)
    int32_t left = -1, right = -1;
    uint32_t rep = 0;  ///< a leaf's gather point (index into the pixel's); 0 for internal nodes
    /// Members: the gather points j with begin <= GatherTree::position[j] < end.
    uint32_t begin = 0, end = 0;
    bool isLeaf() const { return left < 0; }
};

struct GatherTree {
    std::vector<GatherNode> nodes;
    int32_t root = -1;  ///< -1 when the pixel has no surface gather point
    /// Of a tree built by buildInstantGatherTrees: instant k -> the root of the subtree over the
    /// gather points at instant k (-1: none). Empty for a tree built by buildGatherTree.
    std::vector<int32_t> instantRoots;
    std::vector<int32_t> leafOf;  ///< gather point index -> its leaf node (-1: not in the tree)
    /// Per node, what drawing a member ∝ strength reads (12 bytes against a node's 300, so a
    /// descent stays in cache): children and strength; a leaf has left = -1 and its gather
    /// point in `right`.
    struct Descent {
        int32_t left, right;
        float strength;
    };
    std::vector<Descent> descent;
    std::vector<uint32_t> position;  ///< gather point index -> its position in the order
    /// Per node, its strength at each instant of its members (buildGatherInstants; for the
    /// pairs with the clustered moving lights, light/light_sets.h). Empty unless built.
    light::InstantTable<float> instants;

    /// True when gather point j (in the tree) is a member of node n.
    bool contains(const GatherNode& n, uint32_t j) const {
        return position[j] >= n.begin && position[j] < n.end;
    }
};

/// Builds the tree over the gather points whose `surface` flag is set and whose strength is
/// positive. Reuses `tree`'s storage. The tree depends on the gather points alone (no random
/// choice: the cut draws each pair's representatives itself).
void buildGatherTree(const std::vector<gather::GatherPoint>& gps, GatherTree& tree,
                     std::vector<uint32_t>& scratch);

/// A forest of one tree per time instant, over the same gather points as buildGatherTree
/// (tree.instantRoots[k] is instant k's root; tree.root is -1): the gather side of the pairs
/// with moving lights, whose light points exist per instant (light/light_sets.h), so that a
/// pair's representatives always share an instant while gather clusters of one instant still
/// share their light clusters (product_cut.h, "Motion blur"). Each subtree is built as
/// buildGatherTree builds a tree.
void buildInstantGatherTrees(const std::vector<gather::GatherPoint>& gps, GatherTree& tree,
                             std::vector<uint32_t>& scratch);

/// Fills tree.instants for a tree built by buildGatherTree over gps: S_g(t) = Σ S_j over the
/// members j of g at instant t.
void buildGatherInstants(const std::vector<gather::GatherPoint>& gps, GatherTree& tree);

/// A member of node g at one instant drawn ∝ strength among g's members at that instant
/// (descending with P(left) = S_left(t) / S_g(t)), from g's entry at the instant in
/// tree.instants (buildGatherInstants).
template <class Rng>
uint32_t drawGatherMemberAt(const GatherTree& tree, uint32_t entry, Rng& rng) {
    return light::descendAtInstant(tree.instants, entry, rng);  // a leaf's gather point
}

/// Thresholds of GatherNode::coherent.
inline constexpr float kCoherentAlbedoRatio = 0.85f;  ///< min/max diffuse luminance
inline constexpr float kCoherentAlphaRatio = 0.8f;    ///< α_min / α_max
inline constexpr float kCoherentMetalSpread = 0.1f;
inline constexpr float kCoherentNormalAngle = 0.2f;  ///< radians

/// Smallest cone (approximately: axis = normalised mean, angle = widest member) around dirs.
DirCone boundingCone(const vec3* dirs, size_t count);

}  // namespace mdlc::md
