#pragma once
// The stages between a loaded scene description and a render, each a function of plain inputs:
//
//   SceneDesc + FrameTime ──poseFrame──▶ FramePoses (frame time, shutter instants, Embree steps)
//   SceneDesc + FramePoses ──buildFrame──▶ Frame: RenderScene, Camera, LightPoints
//   Frame ──buildLightTrees──▶ Frame::lightTrees (for the methods that need them)
//
// A Frame is the per-image data: a caller can keep it and render several methods from it (same
// light points, same gather points for the same gather options), or keep its parts for the next
// frame when they do not change. Nothing here mutates the SceneDesc, and the Frame keeps no
// reference into it, so the description can be dropped after the build.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "light/light_points.h"
#include "light/light_sets.h"
#include "render/camera.h"
#include "render/environment.h"
#include "render/render_scene.h"
#include "scene/scene_desc.h"

namespace mdlc::job {

/// When the frame is, and how long the shutter is open (motion blur).
struct FrameTime {
    std::optional<float> time;   ///< seconds on the file's animation timeline
    std::optional<float> frame;  ///< frame number; the time is frame / fps
    float fps = 24.f;
    std::string animation;  ///< play only this animation (name or index); empty = all
    float shutter = 0.f;    ///< open for this many frame intervals, centred on the frame time
    int timeInstants = 0;   ///< instants the shutter is split into (0 = kDefaultTimeInstants)
    int motionSteps = 0;    ///< Embree time steps of moving meshes (0 = one per instant)

    static constexpr int kDefaultTimeInstants = 8;
    static constexpr int kMaxTimeInstants = 4096;
    static constexpr int kMaxMotionSteps = 129;  ///< Embree 3's time step limit

    /// Throws mdlc::Error naming the option for values out of range or exclusive options.
    void check() const;
    /// The frame time T: time, or frame / fps, or 0.
    float seconds() const;
};

/// The scene's node poses for one frame.
struct FramePoses {
    float time = 0.f;                        ///< the frame time
    int animation = -1;                      ///< the animation played (-1: all)
    std::vector<scene::NodeInstance> frame;  ///< at the frame time (scene::flattenNodesAt)
    /// Motion blur: the poses at the shutter's instants (empty without motion blur) and, when
    /// they differ from the instants, at the moving meshes' Embree time steps.
    std::vector<std::vector<scene::NodeInstance>> instants, steps;
};

/// Poses the scene for `t`. Motion blur: the shutter is open for `shutter` frame intervals
/// centred on the frame time T, split into K instants t_k = T + (S / fps)((k + 1/2)/K − 1/2);
/// moving meshes get M Embree steps spread evenly from the first instant to the last (by
/// default the instants themselves, up to Embree's 129). Warns when there is a shutter but no
/// animation. Throws mdlc::Error for a bad FrameTime or an unknown animation.
FramePoses poseFrame(const scene::SceneDesc& desc, const FrameTime& t);

/// Everything that makes the frozen scene, its camera and its light points.
struct SceneOptions {
    render::CameraOptions camera;
    render::EnvironmentOptions env;  ///< env.file empty: no environment
    light::LightPointOptions lights;
};

/// The per-image data of one frame.
struct Frame {
    std::shared_ptr<const render::RenderScene> scene;
    render::Camera camera;
    std::shared_ptr<const light::LightPoints> lights;
    /// The light forests over *lights (buildLightTrees), or null.
    std::shared_ptr<const light::InstantLightSets> lightTrees;
    uint64_t lightTreesSeed = 0;
    const light::LightPoints* lightTreesOf = nullptr;  ///< the lights the trees were built over
};

/// Freezes the scene at the poses, resolves the camera and makes the light points. The
/// environment is `env` when given, else the one opts.env names (none when its file is empty).
/// Throws mdlc::Error for an unknown camera, an unreadable environment or nothing to render.
Frame buildFrame(const scene::SceneDesc& desc, const FramePoses& poses, const SceneOptions& opts,
                 std::unique_ptr<render::Environment> env = nullptr);

/// buildFrame's stages, for a caller that keeps some parts of a Frame (the batch renderer):
/// the render scene at the poses (environment as for buildFrame), the camera at the poses over
/// that scene, and the light points of a scene.
/// previous, when given, is the last frame's scene, built from the same description and
/// options: what did not move is shared with it (render::RenderScene::build).
std::shared_ptr<const render::RenderScene> buildRenderScene(
    const scene::SceneDesc& desc, const FramePoses& poses, const SceneOptions& opts,
    std::unique_ptr<render::Environment> env = nullptr,
    const render::RenderScene* previous = nullptr);
render::Camera buildCamera(const scene::SceneDesc& desc, const FramePoses& poses,
                           const render::RenderScene& scene, const SceneOptions& opts);
std::shared_ptr<const light::LightPoints> buildLightPoints(const render::RenderScene& scene,
                                                           const SceneOptions& opts);

/// The frame's light trees, built with `seed` (representatives) unless the frame already holds
/// trees over its current lights built with that seed. Returns true when it built them.
bool buildLightTrees(Frame& frame, uint64_t seed);

}  // namespace mdlc::job
