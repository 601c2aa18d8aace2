#pragma once
// Builds small scene descriptions in memory (no file, no loader) for render tests, and renders
// them with any integrator in-process.

#include <memory>
#include <optional>
#include <string>

#include "core/stats.h"
#include "gather/pixel_gather.h"
#include "image/compare.h"
#include "image/image.h"
#include "integrator/method.h"
#include "job/frame.h"
#include "light/light_points.h"
#include "render/render_scene.h"
#include "scene/scene_desc.h"

namespace mdlc::test {

/// Appends a material; returns its index.
int addMaterial(scene::SceneDesc& d, Rgb base, float metallic, float roughness,
                Rgb emissive = Rgb(0.f), bool doubleSided = false);

/// Appends an axis-aligned quad [-hx,hx]×[-hy,hy] in the z = 0 plane of a node at translation
/// t and rotation r, facing +Z locally; returns the node index (added as a root).
int addQuad(scene::SceneDesc& d, float hx, float hy, int material, vec3 t = vec3(0.f),
            glm::quat r = glm::quat(1.f, 0.f, 0.f, 0.f));

/// Appends a unit cube [-0.5,0.5]³ scaled by s at translation t (outward normals).
int addBox(scene::SceneDesc& d, vec3 size, int material, vec3 t = vec3(0.f));

/// Appends a punctual light node at position p pointing along dir (spot/directional).
int addLight(scene::SceneDesc& d, scene::PunctualLightDesc light, vec3 p,
             vec3 dir = vec3(0.f, 0.f, -1.f));

/// Appends a camera node at eye looking at target (up +Y unless degenerate).
int addCamera(scene::SceneDesc& d, scene::CameraDesc cam, vec3 eye, vec3 target,
              vec3 up = vec3(0.f, 1.f, 0.f));
/// The same for a perspective camera of vertical field of view yfov (radians).
int addPerspectiveCamera(scene::SceneDesc& d, float yfov, vec3 eye, vec3 target);

/// The comparison tests' many-light scene: a floor, a glossy metal box and a glossy plastic box
/// (the given roughness), an emissive quad overhead, `points` small coloured point lights
/// (grey with greyLights) above them, a directional light, and optionally a back wall and a
/// spot light; a perspective camera in front.
struct ManyLightSceneOptions {
    int points = 1000;
    float roughness = 0.3f;
    bool backWallAndSpot = true;
    bool greyLights = false;
};
scene::SceneDesc manyLightTestScene(const ManyLightSceneOptions& o);

/// The motion-blur tests' scene: a floor, a box sliding along +X by 1.5 between t = 0 and t = 1
/// (LINEAR), a box spinning about +Y (a quarter turn), 60 static point lights, a static camera.
scene::SceneDesc movingScene();
/// movingScene() plus a point light flying over the floor and an emissive panel sliding above
/// it (both animated by translation).
scene::SceneDesc movingLightsScene();

/// A frozen scene with its camera and light points, ready to render (job::buildFrame's parts,
/// kept apart so that a test can change the camera or the light points before it renders).
struct Prepared {
    std::unique_ptr<scene::SceneDesc> desc;
    std::shared_ptr<const render::RenderScene> scene;
    render::Camera camera;
    light::LightPoints lights;
    gather::GatherOptions gather;
};
Prepared prepare(scene::SceneDesc desc, int width, int height, int spp, int areaSamples = 64,
                 uint64_t seed = 1);
/// Same with explicit light-point options (indirect light, ...); lo.seed is also the gather seed.
/// instantTimes, when not empty, are the shutter's time instants: the scene's animations pose
/// the meshes and the camera at each (motion blur), lights stay at desc's pose.
/// stepTimes, when not empty, are the times of the moving meshes' Embree steps (spread from the
/// first instant to the last); by default the instants are the steps.
/// env, when given, is the scene's environment (background and light points).
Prepared prepare(scene::SceneDesc desc, int width, int height, int spp,
                 const light::LightPointOptions& lo, const std::vector<float>& instantTimes = {},
                 const std::vector<float>& stepTimes = {},
                 std::unique_ptr<render::Environment> env = nullptr);

/// Options of an exhaustive cut: threshold 0 and no cap, so every cut refines down to single
/// pairs and must equal brute force.
integrator::MethodOptions exhaustiveOptions();

/// Renders the whole frame (or a window) with the named method ("brute", ...) through the
/// render job (job::renderFrame). treeSeed, when set, seeds the method's random choices
/// (light-tree and gather-tree representatives) instead of the gather seed, keeping the gather
/// and light points.
image::Image renderWith(const Prepared& p, const std::string& method,
                        const integrator::MethodOptions& opts = {}, PixelCounters* totals = nullptr,
                        image::Window window = {}, std::optional<uint64_t> treeSeed = std::nullopt,
                        const std::vector<std::string>& aovs = {});

/// Renders with exhaustiveOptions() and compares with `ref` at 1e-4 relative per channel (floor
/// 1e-7): an exhaustive cut must be within that at every pixel.
image::CompareResult compareExhaustive(const Prepared& p, const std::string& method,
                                       const image::Image& ref, PixelCounters* totals = nullptr);

/// K renders of `method` that differ only in the representatives' seed (firstSeed, +1, ...),
/// against `ref`: the mean of their RMS errors, and the RMS error of their mean (an unbiased
/// method's shrinks like 1/sqrt(K)).
struct SeedConvergence {
    double singleRmse = 0, meanRmse = 0;
};
SeedConvergence rmseOverSeeds(const Prepared& p, const std::string& method, const image::Image& ref,
                              int K, uint64_t firstSeed,
                              const integrator::MethodOptions& opts = {});

}  // namespace mdlc::test
