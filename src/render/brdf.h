#pragma once
// The glTF 2.0 metallic-roughness BRDF, exactly as the glTF 2.0 Specification's Appendix B
// ("BRDF Implementation") writes it: B.3.2 Specular BRDF, B.3.3 Diffuse BRDF, B.3.4 Fresnel,
// B.3.5 Metal BRDF and Dielectric BRDF. No multiple-scattering compensation, no energy-conserving
// diffuse/specular coupling: the spec's own mix (which is knowingly not energy conserving, see
// B.3.6.3 "Coupling Diffuse and Specular Reflection" and docs/brdf.md).
//
//   α          = roughness²
//   D          = α² χ⁺(N·H) / (π ((N·H)²(α²−1) + 1)²)                  Trowbridge-Reitz / GGX
//   G          = Smith joint masking-shadowing (see SmithForm below)
//   Vis        = G / (4 |N·L| |N·V|)
//   specular   = Vis · D                                                specular_brdf(α)
//   w          = (1 − |V·H|)⁵                                           Schlick weight
//   metal      = specular · (c + (1 − c) w)                             conductor_fresnel(c, ·)
//   F          = 0.04 + 0.96 w                                          fresnel_mix(ior = 1.5)
//   dielectric = mix(c/π, specular, F) = (1 − F) c/π + F specular
//   f          = mix(dielectric, metal, metallic)
//
// Everything is evaluated from a handful of dot products: no frame is built, nothing allocated.
// The pieces (D, G1, Λ, Vis, Schlick weight) are exposed separately for the light-cut error
// bounds, which need upper bounds of each factor over cones of directions.
//
// Hot functions are inline on purpose (they are called billions of times per image).

#include <algorithm>
#include <cmath>

#include "core/color.h"
#include "core/math.h"

namespace mdlc {

/// Smallest perceptual roughness the renderer accepts; makeBrdfParams clamps inputs below it.
///
/// Why clamp at all: as roughness → 0 the GGX lobe tends to a delta. A point light reflected in a
/// delta lobe is a single-pixel (or sub-pixel) sparkle that no finite number of pixel samples
/// resolves, and the light-cut error bound of a cluster — which must bound D over every direction
/// towards the cluster's box — grows like the peak D_max = 1/(π α²) = 1/(π roughness⁴), forcing
/// cuts down to individual lights everywhere the lobe can see. The clamp keeps both finite.
///
/// Why 0.05: at α² = roughness⁴ = 6.25e-6 the peak is D_max ≈ 5.1e4, and the floor α² of D's
/// denominator sin²θ_h + α² cos²θ_h is still ~50 float ulps of 1: quantising cosθ_h to float
/// (steps of 6e-8 below 1) moves sin²θ_h by ≈ 1.2e-7, about 2 % of that floor, so even code that
/// goes through cosθ_h in float stays within a few percent at the peak (Filament clamps at 0.045
/// for the same fp32 reason; evalBrdf/evalBrdfLocal avoid the cosine route altogether). The
/// reflected lobe's angular half-width (≈ 2α ≈ 0.3°) is then about two pixels of a 256-pixel,
/// 40° field of view: a highlight is still a resolvable spot, not a sparkle. Surfaces authored
/// smoother than this render as roughness 0.05.
inline constexpr float kMinRoughness = 0.05f;

/// f0 of the dielectric Fresnel: ((1 − ior)/(1 + ior))² with the spec's fixed ior = 1.5.
inline constexpr float kDielectricF0 = 0.04f;

/// Which Smith masking-shadowing function G the specular lobe uses.
///  - HeightCorrelated: the current text of Appendix B.3.2 (KhronosGroup/glTF PR #2541, which
///    aligned the spec with the Khronos glTF-Sample-Renderer):
///        G = 2|N·L||N·V| χ⁺(H·L) χ⁺(H·V)
///            / (|N·V| sqrt(α² + (1−α²)(N·L)²) + |N·L| sqrt(α² + (1−α²)(N·V)²))
///        Vis = χ⁺(H·L) χ⁺(H·V) / (2 (|N·V| sqrt(α²+(1−α²)(N·L)²) + |N·L| sqrt(α²+(1−α²)(N·V)²)))
///  - Separable: the form printed in the ratified glTF 2.0.1 text (and in older viewers):
///        G = G1(L) G1(V),  G1(X) = 2|N·X| χ⁺(H·X) / (|N·X| + sqrt(α² + (1−α²)(N·X)²))
/// Both are ≤ 1 and ≤ min(G1(L), G1(V)); height-correlated ≥ separable (it loses less energy).
enum class SmithForm { HeightCorrelated, Separable };
/// The form evalBrdf/evalBrdfLocal use. One switch for the whole renderer.
inline constexpr SmithForm kSmithForm = SmithForm::HeightCorrelated;

/// Material parameters at a shading point. roughness is already clamped by makeBrdfParams.
struct BrdfParams {
    Rgb baseColor{1.f};
    float metallic = 0.f;
    float roughness = 1.f;
    /// GGX α = roughness² (spec B.2.3: "The mapping α = roughness² ...").
    float alpha() const { return roughness * roughness; }
};

/// Clamps metallic to [0,1] and roughness to [kMinRoughness,1]; NaN inputs become 0 (metallic)
/// and 1 (roughness). baseColor is clamped to [0,1] per channel (glTF baseColorFactor range).
BrdfParams makeBrdfParams(Rgb baseColor, float metallic, float roughness);

// ------------------------------------------------------------------------------------------
// The pieces. Cosines are signed dot products with the shading normal unless stated.

/// GGX normal distribution D(h) for a half vector at cosθ_h = N·H (spec B.3.2):
///   D = α² χ⁺(N·H) / (π ((N·H)²(α²−1) + 1)²).
/// Integrates to 1 against cosθ_h over the hemisphere. Maximum D(1) = 1/(π α²); non-increasing in
/// θ_h, so over a cone of half vectors the bound is D at the cone's smallest θ_h.
inline float ggxD(float alpha, float cosThetaH) {
    if (cosThetaH <= 0.f) return 0.f;  // χ⁺(N·H)
    float a2 = alpha * alpha;
    // (N·H)²(α²−1) + 1 = sin²θ_h + α² cos²θ_h, with sin²θ_h = (1 − c)(1 + c) (exact 1 − c near
    // the peak, where the textbook form loses the α² term to rounding for small α).
    float c = std::min(cosThetaH, 1.f);
    float t = (1.f - c) * (1.f + c) + a2 * c * c;
    return a2 / (kPi * t * t);
}

/// Same D from cos²θ_h and sin²θ_h given separately (both ≥ 0, summing to 1). Numerically
/// stable near the peak where 1 − cos² cancels: the denominator is sin² + α² cos².
inline float ggxDFromSquares(float alpha, float cos2H, float sin2H) {
    float a2 = alpha * alpha;
    float t = sin2H + a2 * cos2H;
    return a2 / (kPi * t * t);
}

/// sqrt(α² + (1 − α²) cos²θ): the recurring root of the Smith terms (= |cosθ| sqrt(1 + α² tan²θ)).
inline float smithRoot(float alpha, float cosTheta) {
    float a2 = alpha * alpha;
    return std::sqrt(a2 + (1.f - a2) * cosTheta * cosTheta);
}

/// Smith Λ for GGX: Λ(θ) = (sqrt(1 + α² tan²θ) − 1)/2 = (smithRoot/|cosθ| − 1)/2.
inline float smithLambda(float alpha, float cosTheta) {
    float c = std::abs(cosTheta);
    if (c <= 0.f) return kInf;
    return 0.5f * (smithRoot(alpha, c) / c - 1.f);
}

/// Smith monodirectional masking for GGX (the spec's separable factor, χ⁺(H·X) assumed):
///   G1 = 2|N·X| / (|N·X| + sqrt(α² + (1 − α²)(N·X)²)) = 1/(1 + Λ).
/// In (0,1], increasing in |cosθ|, decreasing in α; G1 = 1 at normal incidence.
inline float smithG1(float alpha, float cosTheta) {
    float c = std::abs(cosTheta);
    return 2.f * c / (c + smithRoot(alpha, c));
}

/// Smith joint masking-shadowing G(L, V) in the chosen form (χ⁺(H·L), χ⁺(H·V) assumed 1, as
/// they are whenever H = normalize(L + V) and L ≠ −V). cosI = N·L, cosO = N·V.
inline float smithG2(float alpha, float cosI, float cosO, SmithForm form = kSmithForm) {
    float ci = std::abs(cosI), co = std::abs(cosO);
    if (form == SmithForm::Separable) return smithG1(alpha, ci) * smithG1(alpha, co);
    float den = co * smithRoot(alpha, ci) + ci * smithRoot(alpha, co);
    return den > 0.f ? 2.f * ci * co / den : 0.f;
}

/// Visibility Vis = G / (4 |N·L| |N·V|) without the division by the cosines (finite at grazing):
///   height-correlated: 1 / (2 (|N·V| root(L) + |N·L| root(V)))
///   separable:         1 / ((|N·L| + root(L)) (|N·V| + root(V)))
/// Bounds (both forms, from G ≤ 1 and root(X) ≥ max(α, |N·X|)): Vis ≤ 1/(4|N·L||N·V|) and
/// Vis ≤ 1/(2α(|N·L| + |N·V|)) (height-correlated), Vis ≤ 1/((|N·L| + α)(|N·V| + α)) (separable).
inline float smithVisibility(float alpha, float cosI, float cosO, SmithForm form = kSmithForm) {
    float ci = std::abs(cosI), co = std::abs(cosO);
    float ri = smithRoot(alpha, ci), ro = smithRoot(alpha, co);
    if (form == SmithForm::Separable) return 1.f / ((ci + ri) * (co + ro));
    return 0.5f / (co * ri + ci * ro);
}

/// Schlick weight w = (1 − |V·H|)⁵ (spec B.3.4), clamped to [0,1]. Decreasing in |V·H|.
inline float schlickWeight(float cosVH) {
    float m = std::clamp(1.f - std::abs(cosVH), 0.f, 1.f);
    float m2 = m * m;
    return m2 * m2 * m;
}

/// Dielectric Fresnel of fresnel_mix with ior = 1.5: F = 0.04 + 0.96 (1 − |V·H|)⁵.
inline float dielectricFresnel(float cosVH) {
    return kDielectricF0 + (1.f - kDielectricF0) * schlickWeight(cosVH);
}

/// Conductor Fresnel tint of conductor_fresnel with f0 = baseColor: c + (1 − c)(1 − |V·H|)⁵.
inline Rgb conductorFresnel(const Rgb& f0, float cosVH) {
    float w = schlickWeight(cosVH);
    return f0 * (1.f - w) + Rgb(w);
}

// ------------------------------------------------------------------------------------------
// The whole BRDF.

/// The BRDF from the five scalars that determine it (both directions above the surface assumed):
///   cosO = N·V, cosI = N·L (> 0), cos2H, sin2H = cos²θ_h, sin²θ_h of H (summing to 1),
///   cosVH = V·H (= L·H). This is the form error bounds and the evaluators below share.
inline Rgb evalBrdfFromCosines(const BrdfParams& p, float cosO, float cosI, float cos2H,
                               float sin2H, float cosVH) {
    const float alpha = p.alpha();
    // specular_brdf(α) = Vis · D   (B.3.2)
    const float spec = smithVisibility(alpha, cosI, cosO) * ggxDFromSquares(alpha, cos2H, sin2H);
    // w = (1 − |V·H|)⁵;  F = 0.04 + 0.96 w   (B.3.4)
    const float w = schlickWeight(cosVH);
    const float F = kDielectricF0 + (1.f - kDielectricF0) * w;
    const float m = p.metallic;
    // f = (1−m) [(1−F) c/π + F spec] + m [spec (c + (1−c) w)]        (B.3.5)
    //   = c · [(1−m)(1−F)/π + m spec (1−w)]  +  spec · [(1−m) F + m w]
    const float kc = (1.f - m) * (1.f - F) * kInvPi + m * spec * (1.f - w);
    const float k1 = spec * ((1.f - m) * F + m * w);
    return p.baseColor * kc + Rgb(k1);
}

/// f_r(wo, wi) in the local shading frame where the normal is +Z (wo, wi unit, pointing away from
/// the surface; wo = V towards the viewer, wi = L towards the light). Returns 0 when wo.z <= 0 or
/// wi.z <= 0. Does NOT include the cosine. Reciprocal: f(wo, wi) == f(wi, wo).
inline Rgb evalBrdfLocal(const BrdfParams& p, const vec3& wo, const vec3& wi) {
    if (wo.z <= 0.f || wi.z <= 0.f) return Rgb(0.f);
    // Unnormalised half vector s = wo + wi (|s| > 0 since both are in the upper hemisphere);
    // χ⁺(N·H), χ⁺(H·L), χ⁺(H·V) are then all 1.
    const vec3 s = wo + wi;
    const float st2 = s.x * s.x + s.y * s.y;  // |s|² sin²θ_h, no cancellation
    const float sn2 = s.z * s.z;              // |s|² cos²θ_h
    const float inv = 1.f / (st2 + sn2);
    // V·H = (wo·s)/|s| = sqrt((1 + wo·wi)/2)
    const float cosVH = std::sqrt(std::max(0.f, 0.5f * (1.f + glm::dot(wo, wi))));
    return evalBrdfFromCosines(p, wo.z, wi.z, sn2 * inv, st2 * inv, cosVH);
}

/// Same with a world-space shading normal n (unit): no frame is built, only dot products.
/// Returns 0 when n·wo <= 0 or n·wi <= 0.
inline Rgb evalBrdf(const BrdfParams& p, const vec3& n, const vec3& wo, const vec3& wi) {
    const float cosO = glm::dot(n, wo), cosI = glm::dot(n, wi);
    if (cosO <= 0.f || cosI <= 0.f) return Rgb(0.f);
    const vec3 s = wo + wi;
    const vec3 t = glm::cross(n, s);  // |t|² = |s|² sin²θ_h, stable near the peak
    const float st2 = glm::dot(t, t);
    const float sn = cosO + cosI;  // n·s
    const float sn2 = sn * sn;
    const float inv = 1.f / (st2 + sn2);
    const float cosVH = std::sqrt(std::max(0.f, 0.5f * (1.f + glm::dot(wo, wi))));
    return evalBrdfFromCosines(p, cosO, cosI, sn2 * inv, st2 * inv, cosVH);
}

}  // namespace mdlc
