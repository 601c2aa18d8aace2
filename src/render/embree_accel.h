#pragma once
// The only module that talks to Embree (3.13). It owns the device and the scene and answers
// two queries: the closest hit along a ray, and whether a segment is blocked.
//
// Shadow-ray robustness: rays start from offsetRayOrigin(), which moves the origin off the
// surface along the geometric normal by an amount that scales with the position's magnitude
// (floating-point error of the hit point grows with it), so a ray neither re-hits its own
// surface nor starts on the far side of it. shadowRayTo() shortens the far end by the same
// relative amount so the ray does not hit the light's own surface (area-light samples).

#include <array>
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

namespace detail {
struct EmbreeDevice;  ///< the process's Embree device, shared by every scene (embree_accel.cpp)
}

/// Static meshes committed once into an Embree scene of their own, which several accelerators
/// can include (instanced with the identity transform, so rays and hits are unchanged): the
/// geometry that no animation moves, built once for a frame range instead of once per frame.
/// Immutable after commit(); share it through std::shared_ptr<const EmbreeMeshSet>.
class EmbreeMeshSet {
  public:
    EmbreeMeshSet();
    ~EmbreeMeshSet();
    EmbreeMeshSet(const EmbreeMeshSet&) = delete;
    EmbreeMeshSet& operator=(const EmbreeMeshSet&) = delete;

    /// Adds a static triangle mesh under geometry id `id` (the id its hits report; unique among
    /// the ids of every accelerator that includes the set). alpha as for EmbreeAccel::addMesh;
    /// it must not refer to anything that dies before the set.
    void addMesh(uint32_t id, std::span<const vec3> positions, std::span<const uint32_t> indices,
                 AlphaTest alpha = {});
    void commit();  ///< builds the set's acceleration structure; call once after the last addMesh
    size_t size() const;  ///< meshes added

  private:
    friend class EmbreeAccel;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

class EmbreeAccel {
  public:
    EmbreeAccel();  ///< uses the process's device (created on first use; errors to the logger)
    ~EmbreeAccel();
    EmbreeAccel(const EmbreeAccel&) = delete;
    EmbreeAccel& operator=(const EmbreeAccel&) = delete;

    /// Adds a triangle mesh under geometry id `id` (the id its hits report; unique).
    /// positionsPerStep holds one vertex array per motion time step (1 = static); Embree
    /// interpolates linearly between steps spread evenly over ray time [0, 1].
    /// alpha, when set, is consulted for every candidate hit of this mesh.
    void addMesh(uint32_t id, const std::vector<std::span<const vec3>>& positionsPerStep,
                 std::span<const uint32_t> indices, AlphaTest alpha = {});
    /// Includes a committed mesh set (its meshes hit with their own ids); `instanceId` is an id
    /// no mesh of this accelerator or of the set uses. The accelerator keeps the set alive.
    void addMeshSet(std::shared_ptr<const EmbreeMeshSet> set, uint32_t instanceId);
    /// Builds the acceleration structure; call once after the last addMesh.
    void commit();

    std::optional<Hit> intersect(const Ray& ray) const;
    /// True when something blocks the ray within (tnear, tfar).
    bool occluded(const Ray& ray) const;
    /// The first triangle that blocks the ray within (tnear, tfar), when that triangle blocks
    /// every ray that crosses it at any time: a mesh without an alpha test and with one time
    /// step. Where the triangle and a neighbour of its mesh (sharing an edge, flat to 1e-4 of
    /// the edge, same facing) make a convex quad, the quad: its corners in the order of
    /// core/math.h's polygonBlocksAllSegments (count 4), else the triangle's (count 3). nullopt
    /// when nothing blocks the ray, or what blocks it first is not such a triangle (the
    /// occlusion culling of integrator/occlusion.h). World space.
    std::optional<BlockerPolygon> opaqueBlocker(const Ray& ray) const;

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
