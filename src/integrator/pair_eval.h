#pragma once
// Evaluation of one (gather point, light point) pair: the unoccluded response M·G (per unit
// intensity) and the shadow ray that decides V. Every integrator goes through these functions,
// so brute force and the cut-based methods compute each pair identically (an exhaustive cut
// equals brute force).
//
//   M = f_r(wo, wi) · cos θ_s     (shading normal)
//   G = 1/d² · W(d)               (omni), P(cos φ)/d² · W(d) (oriented), 1 (directional)
//   pair value = M · G · V · I
//
// A light below the geometric surface (cos θ_g <= 0) is blocked by the surface itself: the pair
// is zero and needs no ray.

#include "core/stats.h"
#include "gather/gather_point.h"
#include "light/light_points.h"
#include "render/embree_accel.h"

namespace mdlc::integrator {

using light::DirectionalLight;
using light::LightPoints;
using light::LightType;
using light::OmniLight;
using light::OrientedLight;

namespace detail {
/// Only pairs of the same time instant interact (static lights serve every instant).
inline bool sameInstant(const gather::GatherPoint& gp, uint16_t lightInstant) {
    return lightInstant == light::kAllInstants || lightInstant == gp.instant;
}

inline bool towardPoint(const gather::GatherPoint& gp, const vec3& lightPos, vec3* wiOut,
                        float* d2Out) {
    vec3 d = lightPos - gp.position;
    float d2 = glm::dot(d, d);
    if (!(d2 > 0.f)) return false;
    vec3 wi = d * (1.f / std::sqrt(d2));
    if (glm::dot(gp.ng, wi) <= 0.f || glm::dot(gp.ns, wi) <= 0.f) return false;
    *wiOut = wi;
    *d2Out = d2;
    return true;
}
}  // namespace detail

/// The pair's geometry without the material: the unit direction *wi toward the light and its
/// geometric factor *g (G of the header: 1/d² · W(d) for omni lights, P(cos φ) · W(d) / max(d²,
/// clamp) for oriented ones, 1 for directional ones). False when the pair is exactly zero
/// without looking at the material: another instant, the light behind the geometric or the
/// shading surface, or out of range. Image-space methods re-apply a pixel's own material to an
/// illumination factor I·G·V (reconstruction cuts); evalResponse is M·G on top of it.
inline bool lightGeometry(const gather::GatherPoint& gp, const OmniLight& l, vec3* wi, float* g) {
    if (!detail::sameInstant(gp, l.instant)) return false;
    float d2;
    if (!detail::towardPoint(gp, l.position, wi, &d2)) return false;
    *g = light::rangeWindow(d2, l.range) / d2;
    return *g > 0.f;
}

inline bool lightGeometry(const gather::GatherPoint& gp, const OrientedLight& l, vec3* wi,
                          float* g) {
    if (!detail::sameInstant(gp, l.instant)) return false;
    float d2;
    if (!detail::towardPoint(gp, l.position, wi, &d2)) return false;
    float p = light::spotProfile(l, -glm::dot(l.direction, *wi));
    *g = p * light::rangeWindow(d2, l.range) / std::max(d2, l.clampDist2);
    return *g > 0.f;
}

inline bool lightGeometry(const gather::GatherPoint& gp, const DirectionalLight& l, vec3* wi,
                          float* g) {
    if (!detail::sameInstant(gp, l.instant)) return false;
    *wi = -l.direction;
    if (glm::dot(gp.ng, *wi) <= 0.f) return false;
    if (glm::dot(gp.ns, *wi) <= 0.f) return false;
    *g = 1.f;
    return true;
}

/// Returns false when the pair is exactly zero (no ray needed); otherwise sets *resp to M·G
/// and *shadow to the ray that must be unoccluded for the pair to count.
inline bool evalResponse(const gather::GatherPoint& gp, const OmniLight& l, Rgb* resp,
                         render::Ray* shadow) {
    vec3 wi;
    float g;
    if (!lightGeometry(gp, l, &wi, &g)) return false;
    *resp = evalBrdf(gp.brdf, gp.ns, gp.wo, wi) * (glm::dot(gp.ns, wi) * g);
    *shadow = render::shadowRayTo(gp.position, gp.ng, l.position, gp.time);
    return !resp->isBlack();
}

inline bool evalResponse(const gather::GatherPoint& gp, const OrientedLight& l, Rgb* resp,
                         render::Ray* shadow) {
    vec3 wi;
    float g;
    if (!lightGeometry(gp, l, &wi, &g)) return false;
    *resp = evalBrdf(gp.brdf, gp.ns, gp.wo, wi) * (glm::dot(gp.ns, wi) * g);
    *shadow = render::shadowRayTo(gp.position, gp.ng, l.position, gp.time);
    return !resp->isBlack();
}

inline bool evalResponse(const gather::GatherPoint& gp, const DirectionalLight& l, Rgb* resp,
                         render::Ray* shadow) {
    vec3 wi;
    float g;
    if (!lightGeometry(gp, l, &wi, &g)) return false;
    *resp = evalBrdf(gp.brdf, gp.ns, gp.wo, wi) * glm::dot(gp.ns, wi);
    *shadow = render::shadowRayToward(gp.position, gp.ng, wi, gp.time);
    return !resp->isBlack();
}

/// lightGeometry for light `index` of the given type (dispatch over the closed set).
inline bool lightGeometry(const gather::GatherPoint& gp, const LightPoints& lights, LightType type,
                          uint32_t index, vec3* wi, float* g) {
    switch (type) {
        case LightType::Omni:
            return lightGeometry(gp, lights.omni[index], wi, g);
        case LightType::Oriented:
            return lightGeometry(gp, lights.oriented[index], wi, g);
        case LightType::Directional:
            break;
    }
    return lightGeometry(gp, lights.directional[index], wi, g);
}

inline const Rgb& intensityOf(const OmniLight& l) {
    return l.intensity;
}
inline const Rgb& intensityOf(const OrientedLight& l) {
    return l.intensity;
}
inline const Rgb& intensityOf(const DirectionalLight& l) {
    return l.irradiance;
}

/// The pair value M·G·I without visibility; false when exactly zero.
template <class Light>
inline bool evalLight(const gather::GatherPoint& gp, const Light& l, Rgb* value,
                      render::Ray* shadow) {
    if (!evalResponse(gp, l, value, shadow)) return false;
    *value *= intensityOf(l);
    return !value->isBlack();
}

/// Intensity of light `index` of the given type.
inline const Rgb& intensityOf(const LightPoints& lights, LightType type, uint32_t index) {
    switch (type) {
        case LightType::Omni:
            return lights.omni[index].intensity;
        case LightType::Oriented:
            return lights.oriented[index].intensity;
        case LightType::Directional:
            break;
    }
    return lights.directional[index].irradiance;
}

/// Response of light `index` of the given type (dispatch over the closed set).
inline bool evalResponse(const gather::GatherPoint& gp, const LightPoints& lights, LightType type,
                         uint32_t index, Rgb* resp, render::Ray* shadow) {
    switch (type) {
        case LightType::Omni:
            return evalResponse(gp, lights.omni[index], resp, shadow);
        case LightType::Oriented:
            return evalResponse(gp, lights.oriented[index], resp, shadow);
        case LightType::Directional:
            return evalResponse(gp, lights.directional[index], resp, shadow);
    }
    return false;
}

/// What an evaluated pair's visibility was: no ray needed (M·G is exactly zero), its shadow
/// ray blocked, or unblocked.
enum class Visibility : uint8_t { Zero, Blocked, Visible };

/// The response M·G·V of light `index` of `type` at the gather point: evalResponse, then one
/// shadow ray when M·G is non-zero. Counts the pair and the ray (the cut methods' evaluation of
/// a representative pair). *vis, when given, receives the pair's visibility.
inline Rgb evalVisibleResponse(const gather::GatherPoint& gp, const LightPoints& lights,
                               LightType type, uint32_t index, const render::EmbreeAccel& accel,
                               PixelCounters& c, Visibility* vis = nullptr) {
    ++c.pairsEvaluated;
    Rgb resp;
    render::Ray shadow;
    if (!evalResponse(gp, lights, type, index, &resp, &shadow)) {
        if (vis) *vis = Visibility::Zero;
        return Rgb(0.f);
    }
    ++c.shadowRays;
    const bool blocked = accel.occluded(shadow);
    if (vis) *vis = blocked ? Visibility::Blocked : Visibility::Visible;
    return blocked ? Rgb(0.f) : resp;
}

}  // namespace mdlc::integrator
