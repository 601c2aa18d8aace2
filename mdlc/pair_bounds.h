#pragma once
// Bounds of a product-graph node (gather cluster g, light cluster l) (MDLC §5):
//
//   err_ub(g, l) = S_g · I_l · M_ub(g, l) · G_ub(g, l),   V_ub = 1
//
// The box-to-box problem collapses to the point-to-box one through the Minkowski difference:
// every direction from a gather point in g toward a light in l lies in the vector box
// [l.lo − g.hi, l.hi − g.lo], and the distance between them is at least the boxes' distance.
// M_ub then bounds f_r·cos θ for every member of g at once (docs/bounds.md, "Gather clusters"):
//   diffuse   ≤ max((1−m)(1−0.04)c/π) · cos_ub(normal cone, D)
//   specular  ≤ [max(1−m)·F(vh_min) + max(m·c) + max(m(1−c))·w] · D_ub · VisCos
// with VisCos = Vis·cos θ_i at cos θ_i = cos_ub(normal cone, D), the smallest n·wo and α_min
// with D_ub = max over α ∈ [α_min, α_max] of D(δ_min; α) — for a fixed half-vector angle δ,
// D(δ; α) peaks at α = tan δ — δ_min = half the smallest angle between D and the cone of mirror
// directions, and vh_min from the widest angle between D and the cone of view directions.
// For a single gather point this is the Lightcuts bound of light/bounds.h.

#include "core/color.h"
#include "light/bounds.h"
#include "light/light_tree.h"
#include "mdlc/gather_tree.h"

namespace mdlc::md {

/// f_r·cos θ bound over every gather point of g and every direction of the vector box dirs.
Rgb gatherMaterialBound(const GatherNode& g, const Bounds3& dirs);
/// The same from the rotated directions' frame cosines (light::frameCosines).
Rgb gatherMaterialBound(const GatherNode& g, const light::FrameCosines& dirs);

/// What a pair's bound is made of, kept for its children's deferred keys (integrator/
/// cut_heap.h): the material bound M_ub over the pair's directions and the emission-cone factor
/// (oriented lights; 1 for the others). Both hold for any g' ⊆ g and l' ⊆ l, whose directions
/// and cones lie within the pair's, so a child pair's sum is at most
/// S_g' · I_l' · M_ub · cone / d²(g', l') with the child's own box distance: far cheaper than
/// the material bound, and tighter than the parent's distance.
struct PairBoundParts {
    Rgb material{0.f};
    float cone = 0.f;
};

/// The whole pair bound S_g · I_l · M_ub · G_ub (RGB); +inf components when the boxes of an
/// omni or oriented light cluster and the gather cluster touch (and no VPL clamp applies).
/// parts, when given, receives what the bound is made of (above). weight, when given, replaces
/// S_g · I_l: for a light cluster over the shutter, W(g, l) = Σ_t S_g(t) · I_l(t)
/// (light/instant_table.h), the weight of the pairs of equal instants alone, since every pair's
/// M G is at most M_ub G_ub whatever its instant.
Rgb pairUpperBound(const GatherNode& g, const light::LightNode& l, light::LightType type,
                   PairBoundParts* parts = nullptr, const Rgb* weight = nullptr);

/// The bound of a child pair (g', l') of a pair whose bound was made of `parent`:
/// pairUpperBound's formula with the parent's material and cone factors and the child's own
/// distance, strength and intensity. At least the child pair's sum (the parent's directions
/// hold the child's), the deferred key of the cut (integrator/cut_heap.h).
Rgb childPairUpperBound(const GatherNode& g, const light::LightNode& l, light::LightType type,
                        const PairBoundParts& parent, const Rgb* weight = nullptr);

}  // namespace mdlc::md
