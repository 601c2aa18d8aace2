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
#include "light/light_tree.h"
#include "mdlc/gather_tree.h"

namespace mdlc::md {

/// f_r·cos θ bound over every gather point of g and every direction of the vector box dirs.
Rgb gatherMaterialBound(const GatherNode& g, const Bounds3& dirs);

/// The whole pair bound S_g · I_l · M_ub · G_ub (RGB); +inf components when the boxes of an
/// omni or oriented light cluster and the gather cluster touch (and no VPL clamp applies).
Rgb pairUpperBound(const GatherNode& g, const light::LightNode& l, light::LightType type);

}  // namespace mdlc::md
