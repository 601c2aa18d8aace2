#pragma once
// The frozen render scene: world-space triangle meshes with their materials and textures, the
// Embree accelerator over them, the punctual lights and the list of emissive triangles, all at
// one time. Built once from a SceneDesc (data flows one way: file -> SceneDesc -> RenderScene);
// immutable and thread-safe to query afterwards.

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/color.h"
#include "core/math.h"
#include "render/brdf.h"
#include "render/embree_accel.h"
#include "render/environment.h"
#include "scene/scene_desc.h"

namespace mdlc::render {

/// One glTF primitive placed by one node: one Embree geometry (geomId = index in meshes).
struct MeshInstance {
    std::vector<vec3> positions;  ///< world space
    std::vector<vec3> normals;    ///< world space, unit
    std::vector<vec2> uvs;        ///< may be empty
    std::vector<vec4> tangents;   ///< world space xyz + handedness; may be empty
    std::vector<uint32_t> indices;
    int material = 0;      ///< index into RenderScene::materials (always valid)
    bool flipped = false;  ///< node transform has negative determinant (winding reversed)
    std::string name;      ///< "nodes[i] meshes[j].primitives[k]" for diagnostics
    /// Motion blur: when the mesh moves during the shutter, its pose at each Embree time step
    /// (RenderScene::steps(), spread evenly from the first instant to the last; Embree
    /// interpolates linearly between them, and so does surfaceAt); empty for a static mesh. The
    /// arrays above are the pose at the frame time.
    std::vector<std::vector<vec3>> stepPositions, stepNormals;
    std::vector<std::vector<vec4>> stepTangents;
    bool moving() const { return !stepPositions.empty(); }
};

/// Two adjacent motion steps and the weight of the second, for a ray time.
struct StepBlend {
    int s0 = 0, s1 = 0;
    float w = 0.f;
};

/// A punctual light in world space. intensity = colour × glTF intensity.
struct PunctualLight {
    scene::PunctualType type = scene::PunctualType::Point;
    vec3 position{0.f};
    vec3 direction{0.f, 0.f, -1.f};        ///< unit; the way the light shines (node's -Z)
    Rgb intensity{1.f};                    ///< cd (point, spot) or lux (directional), used as given
    float range = 0.f;                     ///< 0 = unlimited
    float cosInner = 1.f, cosOuter = 0.f;  ///< spot cone cosines
    std::string name;
    int instant = -1;  ///< motion blur: the instant of this copy of a moving light; -1 = static
};

/// An emitting triangle (its material has a non-black emissive factor).
struct EmissiveTriangle {
    uint32_t mesh = 0, prim = 0;
    float area = 0.f;
    Rgb power{0.f};    ///< estimated emitted flux π·L̄e·A (× 2 when double-sided)
    int instant = -1;  ///< motion blur: one copy per instant on a moving mesh; -1 = static
};

/// Everything the integrators need about a surface point seen along a ray.
struct SurfacePoint {
    vec3 position{0.f};
    vec3 ng{0.f, 0.f, 1.f};  ///< unit geometric normal, flipped to the side of wo
    vec3 ns{0.f, 0.f, 1.f};  ///< unit shading normal (normal map applied), same side as ng
    vec3 wo{0.f, 0.f, 1.f};  ///< unit, toward the ray's origin
    vec2 uv{0.f};
    BrdfParams brdf;
    Rgb emission{0.f};  ///< radiance emitted toward wo
    bool frontFace = true;
};

class RenderScene {
  public:
    /// Freezes the scene description posed by `framePose` (scene::flattenNodes or
    /// scene::flattenNodesAt: the node instances at the frame time, in hierarchy order). The
    /// render scene copies everything it reads (textures included) and keeps no reference into
    /// desc. Throws mdlc::Error when nothing renderable remains.
    /// env, when given, is the background seen by escaping rays and a source of light points.
    /// instantPoses, when given, holds the flattened nodes (same order as framePose) at each
    /// time instant of the shutter: meshes whose pose changes get one Embree time step per
    /// instant (motion blur); punctual lights and emissive triangles that move get one copy per
    /// instant, each with the instant's pose and the full power (only gather points of the same
    /// instant see it).
    /// stepPoses, when given, are the poses at the Embree time steps of moving meshes (spread
    /// evenly from the first instant's time to the last's; at most 129, Embree's limit); by
    /// default the instants themselves are the steps.
    ///
    /// Static meshes (rigid, not animated by any of the file's animations, and not moving
    /// over the shutter) of a scene that also has meshes that move or deform are frozen into an
    /// Embree mesh set of their own, which the scene instances with the identity. previous,
    /// when given, is a scene built from the same description (the batch renderer's last
    /// frame): when its static meshes stand where this frame's do, this scene shares them,
    /// their emitters, their acceleration structure, the textures and the environment instead
    /// of rebuilding them, so a frame costs what moves. The result does not depend on
    /// `previous` (the same meshes, ids and structure either way).
    static std::unique_ptr<RenderScene> build(
        const scene::SceneDesc& desc, std::unique_ptr<Environment> env,
        const std::vector<scene::NodeInstance>& framePose,
        const std::vector<std::vector<scene::NodeInstance>>* instantPoses = nullptr,
        const std::vector<std::vector<scene::NodeInstance>>* stepPoses = nullptr,
        const RenderScene* previous = nullptr);
    /// The same at the description's own pose (scene::flattenNodes(desc)).
    static std::unique_ptr<RenderScene> build(const scene::SceneDesc& desc,
                                              std::unique_ptr<Environment> env = nullptr);

    /// Number of Embree time steps of moving meshes (1 without motion blur).
    int steps() const { return steps_; }
    /// The steps around ray time `time` and the blend weight (exact steps snap to w = 0).
    StepBlend stepAt(float time) const;
    /// The three corners of triangle prim of mesh at ray time `time`.
    void trianglePositions(const MeshInstance& m, uint32_t prim, float time, vec3 out[3]) const;

    /// Number of time instants (1 without motion blur).
    int instants() const { return instants_; }
    /// Embree ray time of instant k: the instants are the Embree time steps, k / (K − 1).
    float rayTime(int k) const { return instants_ > 1 ? float(k) / float(instants_ - 1) : 0.f; }
    /// The instant whose ray time is nearest to `time`.
    int instantOf(float time) const {
        if (instants_ <= 1) return 0;
        int k = static_cast<int>(std::lround(time * float(instants_ - 1)));
        return std::clamp(k, 0, instants_ - 1);
    }
    /// The environment, or nullptr (black background).
    const Environment* environment() const { return env_.get(); }

    const EmbreeAccel& accel() const { return *accel_; }
    /// The mesh instances; index = Embree geometry id (Hit::geomId).
    size_t meshCount() const { return meshes_.size(); }
    const MeshInstance& mesh(size_t i) const { return *meshes_[i]; }
    const std::vector<scene::MaterialDesc>& materials() const { return materials_; }
    const std::vector<PunctualLight>& punctualLights() const { return punctual_; }
    const std::vector<EmissiveTriangle>& emissiveTriangles() const { return emissive_; }
    const Bounds3& bounds() const { return bounds_; }
    /// Skinned and morphed meshes (scene/deform.h): how many node instances deform, how many
    /// primitive poses were computed (one per primitive, plus one per Embree step for those
    /// whose deformation changes over the shutter), and the seconds spent computing them.
    int deformedMeshes() const { return deformedMeshes_; }
    int deformations() const { return deformations_; }
    double deformSeconds() const { return deformSeconds_; }
    /// The decoded texture images materials refer to (MaterialDesc's TextureRef::image).
    const std::vector<scene::TextureImage>& images() const { return *images_; }
    /// Static meshes in the shared mesh set (0 when the scene has no such split), and how many
    /// of them this scene took from `previous` instead of building them.
    int staticMeshes() const;
    int sharedMeshes() const { return sharedMeshes_; }

    /// Resolves the surface hit by ray (textures, normal map, two-sided shading).
    SurfacePoint surfaceAt(const Ray& ray, const Hit& hit) const;

    /// Emitted radiance of triangle (mesh, prim) at barycentrics (u, v) (front side).
    Rgb emissionAt(uint32_t mesh, uint32_t prim, float u, float v) const;
    /// World position and unit geometric normal (front side) at barycentrics (u, v), at time
    /// instant `instant` (-1: the frame-time pose).
    void pointOn(uint32_t mesh, uint32_t prim, float u, float v, vec3* p, vec3* n,
                 int instant = -1) const;
    /// Texture coordinate at barycentrics (u, v) of triangle prim of mesh (0 when absent).
    vec2 uvAt(const MeshInstance& m, uint32_t prim, float u, float v) const;

  private:
    RenderScene() = default;
    struct StaticPart;  // the shared static meshes (render_scene.cpp)

    // Copied from the description, or shared with `previous`; the alpha tests of shared meshes
    // hold them too, so they outlive the scene that made them.
    std::shared_ptr<const std::vector<scene::TextureImage>> images_;
    std::unique_ptr<EmbreeAccel> accel_;
    std::shared_ptr<const Environment> env_;
    std::vector<std::shared_ptr<const MeshInstance>> meshes_;
    std::shared_ptr<const StaticPart> static_;
    int sharedMeshes_ = 0;
    std::vector<scene::MaterialDesc> materials_;
    std::vector<PunctualLight> punctual_;
    std::vector<EmissiveTriangle> emissive_;
    Bounds3 bounds_;
    int instants_ = 1;
    int steps_ = 1;
    int deformedMeshes_ = 0, deformations_ = 0;
    double deformSeconds_ = 0;
};

}  // namespace mdlc::render
