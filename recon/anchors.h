#pragma once
// What an anchor pixel of reconstruction cuts keeps (Walter et al. 2005, §5 "reconstruction
// cuts", applied to MDLC's product cuts; docs/recon.md): its full MDLC value, a summary of what
// its gather points see for the block tests, and, for every node of the static lights' trees on
// or above its cut, the node's illumination without the material.
//
// For a cut pair (g, l) with representatives (j, i): E = S_g · I_l · G(j, i) · V(j, i), the pair's
// estimate without f_r cos θ (integrator/pair_eval.h: lightGeometry). A node n on or above the
// cut holds Σ E over the pairs whose light node is n or below it, divided by the anchor's
// surface strength Σ S_j (so it is the illumination per unit of gather strength), the
// luminance-weighted mean of the representatives' directions, and whether those pairs' shadow
// rays were all unblocked, all blocked, or mixed.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/color.h"
#include "core/math.h"
#include "core/stats.h"
#include "gather/gather_point.h"
#include "light/light_sets.h"
#include "mdlc/product_cut.h"
#include "render/render_scene.h"

namespace mdlc::recon {

/// One light-tree node of the static set at an anchor. 32 bytes.
struct AnchorNode {
    uint32_t key = 0;  ///< nodeKey(type, node)
    uint8_t flags = 0;
    Rgb irr{0.f};  ///< Σ E / S_surface over the node's pairs
    /// The lum(E)-weighted mean of the pairs' unit directions ω_i, not normalised: its length
    /// is below 1 when they spread, and n · dir is then their mean cosine (a cosine is linear
    /// in ω), where the cosine of the normalised mean would overestimate it.
    vec3 dir{0.f};

    static constexpr uint8_t kVisible = 1;  ///< some pair's shadow ray was unblocked
    static constexpr uint8_t kBlocked = 2;  ///< some pair's shadow ray was blocked
    static constexpr uint8_t kZero = 4;     ///< some pair was zero without a ray
    static constexpr uint8_t kAtCut = 8;    ///< a pair of the cut has this node as its light
    bool allVisible() const { return (flags & (kVisible | kBlocked | kZero)) == kVisible; }
    bool dark() const { return !(flags & kVisible); }
};

/// A node's key: its type in the top 2 bits, its index below.
inline uint32_t nodeKey(light::LightType type, int32_t node) {
    return (static_cast<uint32_t>(type) << 30) | static_cast<uint32_t>(node);
}
/// The type and the node index of a nodeKey.
inline light::LightType keyType(uint32_t key) {
    return static_cast<light::LightType>(key >> 30);
}
inline int32_t keyNode(uint32_t key) {
    return static_cast<int32_t>(key & 0x3FFFFFFFu);
}

/// An estimate from above of the error of interpolating bilinearly, over a block whose gather
/// points lie in `block` (diagonal h), the illumination of a light node with box `lights`
/// whose largest anchor value is `hi`. Bilinear interpolation over a rectangle of sides a, b
/// errs by at most (a² + b²)/8 · max|E''| = h²/8 · max|E''|; a light at distance r gives
/// E ∝ 1/r² (omni) or cos φ/r² (an emitter's sample), whose second derivatives along any line
/// are at most 6 E/r² and 12 E/r² (the latter that of r⁻³), so with d the distance between
/// the two boxes the error is at most 1.5 · hi · (h/d)² (hi standing for the block's largest
/// value, which lies between corners when a light is nearest the block's interior). A spot's
/// cone edge varies faster than this and is left to the corners' spread test.
/// The corners' spread (max − min) cannot see curvature: four corners around the point of a
/// wall nearest a light all read less than it (Cornell's side walls at 128 px: whole blocks 6%
/// too dark, docs/recon.md). Infinite when the boxes touch; 0 for directional lights, whose
/// illumination does not vary with position.
inline float interpolationError(const Bounds3& block, light::LightType type, const Bounds3& lights,
                                float hi) {
    if (type == light::LightType::Directional) return 0.f;
    const float d2 = gap2(block, lights);
    if (!(d2 > 0.f)) return std::numeric_limits<float>::infinity();
    const vec3 e = block.extent();
    return 1.5f * hi * glm::dot(e, e) / d2;
}

/// What the block tests compare between anchors (strength-weighted over surface gather points).
struct SurfaceSummary {
    float surface = 0.f;                           ///< Σ S_j over gather points that hit a surface
    uint32_t mesh = gather::GatherPoint::kNoMesh;  ///< the mesh with the most strength
    int32_t material = -1;                         ///< the material with the most strength
    bool mixed = false;   ///< its surface gather points hit more than one material
    bool moving = false;  ///< some gather point is on a mesh that moves during the shutter
    vec3 normal{0.f};     ///< mean shading normal (unit; 0 without a surface)
    float depth = 0.f;    ///< mean distance from the camera
};

SurfaceSummary summarise(const std::vector<gather::GatherPoint>& gps,
                         const render::RenderScene& scene);

struct Anchor {
    Rgb color{0.f};  ///< the pixel's MDLC value
    PixelCounters counters;
    SurfaceSummary surface;
    std::vector<AnchorNode> nodes;  ///< sorted by key
    std::vector<uint32_t> keys;     ///< nodes[i].key, apart (the lookups' binary search)
    /// The time instants of its surface gather points, sorted, each once: a reconstructed
    /// pixel's gather point at an instant none of its anchors saw is not reconstructed.
    std::vector<uint16_t> instants;
    Bounds3 box;  ///< the positions of its surface gather points (the time test's paths)
    /// The leaf ranges (light::LightTree::rangeBegin/End, with the type in the top 2 bits of
    /// the begin) of the largest dark nodes it holds with a blocked ray among their pairs,
    /// sorted, disjoint: a node below its cut that lies inside one is dark here too (its lights
    /// are covered by blocked pairs only), e.g. under a node its cut culled as blocked.
    std::vector<std::pair<uint32_t, uint32_t>> darkRanges;
    float total = 0.f;  ///< lum(Σ irr over the roots), at least kRadianceFloor

    /// The node's data, or nullptr when the anchor holds none (below its cut, or no surface).
    const AnchorNode* find(uint32_t key) const;
    /// True when node `node` of `type` (of `tree`) lies inside one of darkRanges.
    bool darkOver(light::LightType type, const light::LightTree& tree, int32_t node) const {
        const uint32_t begin = (static_cast<uint32_t>(type) << 30) | tree.rangeBegin[node];
        auto it = std::upper_bound(
            darkRanges.begin(), darkRanges.end(), begin,
            [](uint32_t b, const std::pair<uint32_t, uint32_t>& r) { return b < r.first; });
        if (it == darkRanges.begin()) return false;
        --it;
        return (it->first >> 30) == static_cast<uint32_t>(type) &&
               tree.rangeEnd[node] <= it->second;
    }
    /// True when one of its surface gather points is at instant t.
    bool saw(uint16_t instant) const {
        return std::binary_search(instants.begin(), instants.end(), instant);
    }
};

/// Scratch of collectNodes, one per thread: a slot per light-tree node (-1: none yet).
struct CollectScratch {
    std::vector<int32_t> slot[light::kNumLightTypes];
    std::vector<std::pair<light::LightType, int32_t>> touched;
};

/// Builds an anchor's node data from its cut (the static set's pairs; lights that move are
/// never reconstructed). gps: the anchor's gather points (the record's representatives).
void collectNodes(const md::ProductCutRecord& record, const md::GatherTree& tree,
                  const std::vector<gather::GatherPoint>& gps, const light::InstantLightSets& sets,
                  Anchor& a, CollectScratch& scratch);

}  // namespace mdlc::recon
