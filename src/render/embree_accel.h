#pragma once
// The only module that talks to Embree (3.13). It owns the device and the scene and answers
// two queries: the closest hit along a ray, and whether a segment is blocked.
//
// Shadow-ray robustness: rays start from offsetRayOrigin(), which moves the origin off the
// surface along the geometric normal by an amount that scales with the position's magnitude
// (floating-point error of the hit point grows with it), so a ray neither re-hits its own
// surface nor starts on the far side of it. shadowRayTo() shortens the far end by the same
// relative amount so the ray does not hit the light's own surface (area-light samples).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/math.h"

namespace mdlc::render {

struct Ray {
    vec3 org{0.f};
    vec3 dir{0.f, 0.f, -1.f};  ///< need not be unit; t is in units of |dir|
    float tnear = 0.f;
    float tfar = kInf;
    float time = 0.f;  ///< shutter-relative time in [0, 1] (motion blur)
};

struct Hit {
    float t = kInf;
    float u = 0.f, v = 0.f;  ///< barycentrics of vertices 1 and 2 (Embree's convention)
    uint32_t geomId = 0, primId = 0;
    vec3 ng{0.f};  ///< geometric normal, unnormalised, world space (Embree: (v1-v0)x(v2-v0))
};

/// Decides whether a candidate hit at (primId, u, v) is a real surface (alpha MASK cut-outs).
/// Must be thread-safe and cheap; called from Embree's filter callbacks.
using AlphaTest = std::function<bool(uint32_t primId, float u, float v)>;

class EmbreeAccel {
  public:
    EmbreeAccel();  ///< creates the device; its errors go to the logger
    ~EmbreeAccel();
    EmbreeAccel(const EmbreeAccel&) = delete;
    EmbreeAccel& operator=(const EmbreeAccel&) = delete;

    /// Adds a triangle mesh and returns its geometry id (consecutive from 0).
    /// positionsPerStep holds one vertex array per motion time step (1 = static); Embree
    /// interpolates linearly between steps spread evenly over ray time [0, 1].
    /// alpha, when set, is consulted for every candidate hit of this mesh.
    uint32_t addMesh(const std::vector<std::span<const vec3>>& positionsPerStep,
                     std::span<const uint32_t> indices, AlphaTest alpha = {});
    /// Builds the acceleration structure; call once after the last addMesh.
    void commit();

    std::optional<Hit> intersect(const Ray& ray) const;
    /// True when something blocks the ray within (tnear, tfar).
    bool occluded(const Ray& ray) const;

    Bounds3 bounds() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Origin moved off the surface at p (geometric normal ng, any length) to the side of dir.
vec3 offsetRayOrigin(const vec3& p, const vec3& ng, const vec3& dir);

/// Segment from the surface point p (geometric normal ng) to target, for a shadow ray.
/// The far end stops just short of target. dir is target - origin, so t runs over (0, 1).
Ray shadowRayTo(const vec3& p, const vec3& ng, const vec3& target, float time = 0.f);

/// Ray from the surface point p toward a direction at infinity (directional lights).
Ray shadowRayToward(const vec3& p, const vec3& ng, const vec3& dir, float time = 0.f);

}  // namespace mdlc::render
