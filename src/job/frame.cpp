#include "job/frame.h"

#include <algorithm>

#include "core/error.h"
#include "core/log.h"
#include "scene/animation.h"

namespace mdlc::job {

void FrameTime::check() const {
    if (time && frame) throw Error("--time and --frame exclude each other");
    if (!(fps > 0.f) || !std::isfinite(fps)) throw Error("--fps must be > 0");
    if (time && !std::isfinite(*time)) throw Error("--time must be finite");
    if (frame && !std::isfinite(*frame)) throw Error("--frame must be finite");
    if (!(shutter >= 0.f) || !std::isfinite(shutter)) throw Error("--shutter must be >= 0");
    if (timeInstants < 0 || timeInstants > kMaxTimeInstants)
        throw Error("--time-instants must be between 1 and " + std::to_string(kMaxTimeInstants) +
                    " (0: " + std::to_string(kDefaultTimeInstants) + ")");
    if (motionSteps < 0 || motionSteps == 1 || motionSteps > kMaxMotionSteps)
        throw Error("--motion-steps must be between 2 and " + std::to_string(kMaxMotionSteps) +
                    " (Embree's time step limit; 0: one per instant)");
}

float FrameTime::seconds() const {
    return time ? *time : (frame ? *frame / fps : 0.f);
}

FramePoses poseFrame(const scene::SceneDesc& desc, const FrameTime& t) {
    t.check();
    FramePoses p;
    p.time = t.seconds();
    if (!t.animation.empty()) p.animation = scene::findAnimation(desc, t.animation);
    // Animations play at the frame time: all of them, or the one `animation` picks.
    p.frame = desc.animations.empty() ? scene::flattenNodes(desc)
                                      : scene::flattenNodesAt(desc, p.time, p.animation);
    if (t.shutter > 0.f && desc.animations.empty())
        log::warn(desc.sourceFile + ": --shutter has no effect: the scene has no animations");
    if (t.shutter > 0.f && !desc.animations.empty()) {
        const int K = t.timeInstants > 0 ? t.timeInstants : FrameTime::kDefaultTimeInstants;
        const float open = t.shutter / t.fps;
        auto instantTime = [&](float k) {
            return p.time + open * ((k + 0.5f) / static_cast<float>(K) - 0.5f);
        };
        for (int k = 0; k < K; ++k)
            p.instants.push_back(scene::flattenNodesAt(desc, instantTime(float(k)), p.animation));
        const int M = t.motionSteps > 0 ? t.motionSteps : std::min(K, FrameTime::kMaxMotionSteps);
        if (K > 1 && M != K)
            for (int s = 0; s < M; ++s)
                p.steps.push_back(scene::flattenNodesAt(
                    desc, instantTime(float(K - 1) * float(s) / float(M - 1)), p.animation));
    }
    return p;
}

std::shared_ptr<const render::RenderScene> buildRenderScene(
    const scene::SceneDesc& desc, const FramePoses& poses, const SceneOptions& opts,
    std::unique_ptr<render::Environment> env, const render::RenderScene* previous) {
    // The previous frame's environment is shared (same options).
    if (!env && !previous && !opts.env.file.empty()) env = render::Environment::load(opts.env);
    return render::RenderScene::build(desc, std::move(env), poses.frame,
                                      poses.instants.empty() ? nullptr : &poses.instants,
                                      poses.steps.empty() ? nullptr : &poses.steps, previous);
}

render::Camera buildCamera(const scene::SceneDesc& desc, const FramePoses& poses,
                           const render::RenderScene& scene, const SceneOptions& opts) {
    render::Camera camera = render::resolveCamera(desc, poses.frame, scene.bounds(), opts.camera);
    if (!poses.instants.empty()) render::setCameraMotion(camera, poses.instants);
    return camera;
}

std::shared_ptr<const light::LightPoints> buildLightPoints(const render::RenderScene& scene,
                                                           const SceneOptions& opts) {
    return std::make_shared<const light::LightPoints>(light::makeLightPoints(scene, opts.lights));
}

Frame buildFrame(const scene::SceneDesc& desc, const FramePoses& poses, const SceneOptions& opts,
                 std::unique_ptr<render::Environment> env) {
    Frame f;
    f.scene = buildRenderScene(desc, poses, opts, std::move(env));
    f.camera = buildCamera(desc, poses, *f.scene, opts);
    f.lights = buildLightPoints(*f.scene, opts);
    return f;
}

bool buildLightTrees(Frame& frame, uint64_t seed) {
    if (frame.lightTrees && frame.lightTreesSeed == seed &&
        frame.lightTreesOf == frame.lights.get())
        return false;
    auto sets = std::make_shared<light::InstantLightSets>();
    light::LightTreeOptions o;
    o.seed = seed;
    sets->build(*frame.lights, o);
    frame.lightTrees = std::move(sets);
    frame.lightTreesSeed = seed;
    frame.lightTreesOf = frame.lights.get();
    return true;
}

}  // namespace mdlc::job
