#pragma once
// Evaluation of one (gather point, light point) pair: the unoccluded term M·G·I and the shadow
// ray that decides V. Every integrator goes through these functions, so brute force and the
// cut-based methods compute each pair identically (an exhaustive cut equals brute force).
//
//   M = f_r(wo, wi) · cos θ_s     (shading normal)
//   G = 1/d² · W(d)               (omni), P(cos φ)/d² · W(d) (oriented), 1 (directional)
//
// A light below the geometric surface (cos θ_g <= 0) is blocked by the surface itself: the pair
// is zero and needs no ray.

#include "gather/gather_point.h"
#include "light/light_points.h"
#include "render/embree_accel.h"

namespace mdlc::light {

/// Returns false when the pair is exactly zero (no ray needed); otherwise sets *value to M·G·I
/// and *shadow to the ray that must be unoccluded for the pair to count.
inline bool evalPoint(const gather::GatherPoint& gp, const vec3& lightPos, vec3* wiOut,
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

inline bool evalLight(const gather::GatherPoint& gp, const OmniLight& l, Rgb* value,
                      render::Ray* shadow) {
    vec3 wi;
    float d2;
    if (!evalPoint(gp, l.position, &wi, &d2)) return false;
    float g = rangeWindow(d2, l.range) / d2;
    if (!(g > 0.f)) return false;
    *value = evalBrdf(gp.brdf, gp.ns, gp.wo, wi) * (glm::dot(gp.ns, wi) * g) * l.intensity;
    *shadow = render::shadowRayTo(gp.position, gp.ng, l.position, gp.time);
    return !value->isBlack();
}

inline bool evalLight(const gather::GatherPoint& gp, const OrientedLight& l, Rgb* value,
                      render::Ray* shadow) {
    vec3 wi;
    float d2;
    if (!evalPoint(gp, l.position, &wi, &d2)) return false;
    float p = spotProfile(l, -glm::dot(l.direction, wi));
    float g = p * rangeWindow(d2, l.range) / d2;
    if (!(g > 0.f)) return false;
    *value = evalBrdf(gp.brdf, gp.ns, gp.wo, wi) * (glm::dot(gp.ns, wi) * g) * l.intensity;
    *shadow = render::shadowRayTo(gp.position, gp.ng, l.position, gp.time);
    return !value->isBlack();
}

inline bool evalLight(const gather::GatherPoint& gp, const DirectionalLight& l, Rgb* value,
                      render::Ray* shadow) {
    vec3 wi = -l.direction;
    if (glm::dot(gp.ng, wi) <= 0.f) return false;
    float cs = glm::dot(gp.ns, wi);
    if (cs <= 0.f) return false;
    *value = evalBrdf(gp.brdf, gp.ns, gp.wo, wi) * cs * l.irradiance;
    *shadow = render::shadowRayToward(gp.position, gp.ng, wi, gp.time);
    return !value->isBlack();
}

}  // namespace mdlc::light
