#pragma once
// Conservative error bounds of light clusters at a gather point (Lightcuts, Walter et al. 2005
// §4.1):
//
//   err_ub(C) = M_ub · G_ub · V_ub · I_C,   V_ub = 1
//
// where M_ub bounds f_r(wo, wi)·cos θ_i and G_ub the geometric term over every direction wi from
// the gather point toward the cluster. None of them may ever be below the exact value of any
// member; tests/bounds_test.cpp checks this over millions of random trials.
//
// The derivation of the glTF GGX bound is in docs/bounds.md. In short, with n the shading
// normal, R = 2(n·wo)n − wo the mirror direction and D the set of directions to the cluster:
//   diffuse   ≤ (1 − m)(1 − 0.04) c/π · cos_ub(n, D)
//   specular  ≤ [(1 − m) F_ub + m F_m,ub] · D(θ_R,min / 2) · VisCos(cos_ub(n, D))
// using angle(wi, R) ≤ 2·angle(h, n) (a half vector h at angle δ from n reflects wo to wi, and
// two half-turns compose to a rotation by 2δ), Vis·cos θ_i ≤ VisCos(cos θ_i) =
// cos θ_i / (2 (n·wo root(cos θ_i) + cos θ_i root(n·wo))) for both Smith forms, increasing in
// cos θ_i, and the Fresnel terms bounded at the smallest V·H = sqrt((1 + cos_lb(wo, D))/2).

#include "core/color.h"
#include "core/math.h"
#include "gather/gather_point.h"
#include "light/light_points.h"
#include "light/light_tree.h"

namespace mdlc::light {

/// Upper bound of cos(angle(axis, v)) over every vector v in the box (vectors, not points):
/// the box is rotated into the axis' frame (its AABB there contains it), then the largest
/// z / |v| is at z = z_max with the smallest x², y² (Lightcuts footnote 1). 1 if the box holds 0;
/// exactly 0 if every vector is at or below the axis' horizon (so it bounds max(0, cos)).
/// Includes an absolute float slack of 1e-6 (docs/bounds.md §7).
float cosUpperBound(const Bounds3& dirs, const Frame& axisFrame);
/// Lower bound of the same cosine: at z = z_min with the largest x², y² when z_min ≥ 0, with the
/// smallest when z_min < 0. −1 if the box holds 0. Minus the same 1e-6 slack.
float cosLowerBound(const Bounds3& dirs, const Frame& axisFrame);

/// Widens a cosine bound by a cone of half-angle β around the axis: cos(max(0, θ_min − β)),
/// clamped to [0, 1], with a float slack relative to the terms (exact for β = 0).
float coneWiden(float cosThetaMin, float cosBeta);
/// The same with the cone's sine given: sinBeta must be coneSine(cosBeta) (hot loops keep it
/// per cone instead of taking a square root per bound).
float coneWiden(float cosThetaMin, float cosBeta, float sinBeta);
/// sin β from cos β as coneWiden computes it: √((1 − c)(1 + c)), no cancellation near ±1.
inline float coneSine(float cosBeta) {
    return std::sqrt(std::max(0.f, (1.f - cosBeta) * (1.f + cosBeta)));
}

/// Three frames laid out to rotate one box of vectors into all of them at once: the rows of
/// frames 0..2 as structure-of-arrays padded to 12 lanes, lane 4·axis + f holding row `axis`
/// (t, b, n) of frame f, so that the rotation is three 4-wide passes instead of three scalar
/// ones and its result has each axis of the four frames in one 4-wide lane group (lanes 3, 7
/// and 11, frame 3, are zero here; rotateBox fills them). The material bounds rotate every
/// cluster's direction box into a normal, a mirror and a view frame.
struct FrameTriple {
    alignas(16) float rx[12] = {}, ry[12] = {}, rz[12] = {};
    FrameTriple() = default;
    FrameTriple(const Frame& f0, const Frame& f1, const Frame& f2);
};

/// A box of vectors rotated into the three frames of a FrameTriple, and into an optional fourth
/// in the padding lanes: lo/hi[4·axis + f] is the AABB, in frame f's coordinates, of the rotated
/// box (exactly what cosUpperBound and cosLowerBound compute per frame, padded the same way).
struct RotatedBoxes {
    alignas(16) float lo[12], hi[12];
    vec3 lower(int f) const { return {lo[f], lo[4 + f], lo[8 + f]}; }
    vec3 upper(int f) const { return {hi[f], hi[4 + f], hi[8 + f]}; }
};
/// fourth, when given, is frame 3 (the emission cone of an oriented cluster: its rotation costs
/// nothing next to the three others'); without it, frame 3 holds zeros.
RotatedBoxes rotateBox(const Bounds3& dirs, const FrameTriple& frames,
                       const Frame* fourth = nullptr);
/// The frame with every axis reversed: rotating v into it gives the coordinates of −v in f, so
/// the box of directions gather point → light rotated into reversed(fromZ(axis)) is the box of
/// directions light → gather point in fromZ(axis), bit for bit (negation is exact).
inline Frame reversed(const Frame& f) {
    return Frame(-f.t, -f.b, -f.n);
}

/// cosUpperBound and cosLowerBound of a box already rotated into the axis' frame (its AABB
/// there, lo..hi): cosUpperBound(dirs, f) is cosUpperBoundLocal of dirs' box in f.
float cosUpperBoundLocal(const vec3& lo, const vec3& hi);
float cosLowerBoundLocal(const vec3& lo, const vec3& hi);
/// Lower bound of sin²(θ_min / 2), θ_min the smallest angle between the frame's axis and the
/// vectors of a box given as its AABB lo..hi in the frame, without cancellation near θ = 0
/// (bounds.cpp): the GGX bound's half-vector angle. 0 if the box holds 0; just under ½ if it lies
/// at or below the horizon.
float sin2HalfMinLowerBoundLocal(const vec3& lo, const vec3& hi);

/// The cosine bounds of a rotated box in its four frames that the material bounds need,
/// computed in one 4-lane pass (one square root and two divisions for the four frames), bit for
/// bit the scalar functions': cosUpperBoundLocal in frames 0 (the normal), 1 (the mirror
/// direction) and 3 (an oriented cluster's cone), cosLowerBoundLocal in frame 2 (the view), and
/// sin2HalfMinLowerBoundLocal in frame 1.
struct FrameCosines {
    float normalUb, mirrorUb, coneUb;
    float viewLb;
    float mirrorSin2Half;
};
FrameCosines frameCosines(const RotatedBoxes& r);
/// The same one frame at a time in scalar code: what frameCosines runs without SSE2, and what
/// the tests hold the SIMD pass to.
FrameCosines frameCosinesScalar(const RotatedBoxes& r);
/// frameCosines(rotateBox(dirs, frames, fourth)).
FrameCosines frameCosines(const Bounds3& dirs, const FrameTriple& frames,
                          const Frame* fourth = nullptr);

/// Per-gather-point data reused by every cluster bound at that point.
struct ShadingBoundFrame {
    vec3 position;
    /// +Z = the shading normal, the reflection of wo, and wo (normal, mirror, view frames)
    FrameTriple frames;
    Rgb diffuseUb;  ///< (1 − m)(1 − 0.04) c/π
    Rgb fresnelF0;  ///< metal's f0 = c, weighted
    float metallic = 0, alpha = 1;
    float nDotWo = 0;  ///< a lower bound of n·wo (≥ 0)
    float rootWo = 1;  ///< root(nDotWo) = sqrt(α² + (1−α²) nDotWo²)
    bool valid = false;
};
ShadingBoundFrame makeShadingBoundFrame(const gather::GatherPoint& gp);

/// Upper bound of f_r(wo, wi)·cos θ_i (RGB) over the directions of the vector box dirs.
Rgb materialUpperBound(const ShadingBoundFrame& s, const Bounds3& dirs);
/// The same from the rotated directions' frame cosines (frameCosines).
Rgb materialUpperBound(const ShadingBoundFrame& s, const FrameCosines& c);

/// Upper bound of the cluster's contribution M·G·I (RGB) at the gather point; +inf components
/// when the gather point lies inside an omni/oriented cluster's box.
Rgb clusterUpperBound(const ShadingBoundFrame& s, const LightNode& node, LightType type);

/// Slack that absorbs float rounding in the bound arithmetic (bounds must never be below the
/// exact value; the trials test against double-checked evaluations). Shared by the cluster
/// bounds here and MDLC's pair bounds (mdlc/pair_bounds.cpp).
inline constexpr float kBoundSlack = 1.f + 1e-4f;

/// The geometric factor of the bounds of omni and oriented clusters: cone / max(d², clamp),
/// with the float slack of the bounds, +inf when the boxes touch (d = 0) and nothing clamps.
inline float distanceFactor(float cone, float d2, float clampDist2) {
    d2 = std::max(d2, clampDist2);
    return d2 > 0.f ? cone / (d2 / kBoundSlack) : kInf;
}

/// ub[k] = M[k] · I[k] · scale · g, 0 where M[k] · I[k] · scale is 0 (no 0 · ∞).
inline Rgb scaledBound(const Rgb& m, const Rgb& intensity, float scale, float g) {
    Rgb ub;
    for (int k = 0; k < 3; ++k) {
        const float mi = m[k] * intensity[k] * scale;
        ub[k] = mi > 0.f ? mi * g : 0.f;
    }
    return ub;
}

}  // namespace mdlc::light
