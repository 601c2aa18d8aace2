#include "job/render_job.h"

#include <tbb/global_control.h>

#include <chrono>

#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "integrator/integrator.h"
#include "job/resources.h"

namespace mdlc::job {

namespace {

using Clock = std::chrono::steady_clock;

/// The AOV specs named by `names`, from the method's list; throws naming the unknown one.
std::vector<integrator::AovSpec> resolveAovs(const integrator::MethodInfo& m,
                                             const std::vector<std::string>& names) {
    const std::vector<integrator::AovSpec> all = m.allAovs();
    std::vector<integrator::AovSpec> out;
    for (const std::string& n : names) {
        auto it = std::find_if(all.begin(), all.end(), [&](const auto& a) { return a.name == n; });
        if (it == all.end()) {
            std::string list;
            for (const auto& a : all) list += (list.empty() ? "" : ", ") + a.name;
            throw Error("--aov: unknown output '" + n + "' for method " + m.name + " (expected " +
                        list + ")");
        }
        out.push_back(*it);
    }
    return out;
}

/// An upper bound of the frame's light points from the scene and its poses, before they are
/// made: the options' budgets plus the punctual lights, with a moving light counted once per
/// shutter instant (area samples when any emitter moves, VPLs when any mesh moves).
int64_t lightPointBound(const scene::SceneDesc& desc, const FramePoses& poses,
                        const light::LightPointOptions& l, bool env) {
    // A node moves when its pose differs between the shutter's first and last instants.
    std::vector<bool> moves(desc.nodes.size(), false);
    if (poses.instants.size() > 1) {
        std::vector<const mat4*> first(desc.nodes.size(), nullptr);
        for (const auto& a : poses.instants.front())
            if (a.node >= 0 && static_cast<size_t>(a.node) < first.size())
                first[static_cast<size_t>(a.node)] = &a.world;
        for (const auto& b : poses.instants.back())
            if (b.node >= 0 && static_cast<size_t>(b.node) < first.size()) {
                const mat4* a = first[static_cast<size_t>(b.node)];
                moves[static_cast<size_t>(b.node)] = !a || *a != b.world;
            }
    }
    const int64_t k = std::max<int64_t>(1, static_cast<int64_t>(poses.instants.size()));
    bool emitterMoves = false, meshMoves = false;
    int64_t punctual = 0;
    for (const auto& n : poses.frame) {
        if (n.node < 0 || static_cast<size_t>(n.node) >= desc.nodes.size()) continue;
        const scene::NodeDesc& node = desc.nodes[static_cast<size_t>(n.node)];
        const bool moving = moves[static_cast<size_t>(n.node)];
        if (node.light >= 0) punctual += moving ? k : 1;
        if (node.mesh < 0 || static_cast<size_t>(node.mesh) >= desc.meshes.size()) continue;
        meshMoves = meshMoves || moving;
        for (const auto& prim : desc.meshes[static_cast<size_t>(node.mesh)].primitives)
            if (prim.material >= 0 && static_cast<size_t>(prim.material) < desc.materials.size() &&
                !desc.materials[static_cast<size_t>(prim.material)].emissive.isBlack())
                emitterMoves = emitterMoves || moving;
    }
    return punctual + static_cast<int64_t>(l.areaSamples) * (emitterMoves ? k : 1) +
           (env ? static_cast<int64_t>(l.envSamples) : 0) +
           static_cast<int64_t>(l.indirect) * l.indirectDepth * (meshMoves ? k : 1);
}

RenderRequest requestOf(const RenderOptions& o) {
    RenderRequest r = o.render;
    r.gather.seed = o.frameSeed.value_or(o.seed);
    r.seed = o.frameSeed.value_or(o.seed);
    if (o.frameSeed) r.lightTreeSeed = o.seed;
    return r;
}

}  // namespace

void checkOptions(const RenderOptions& o, const integrator::MethodTable& methods) {
    const integrator::MethodInfo& m = methods.get(o.render.method);
    m.resolve(o.render.options);
    resolveAovs(m, o.render.aovs);
    o.frame.check();
    if (o.render.gather.spp < 1) throw Error("--spp must be at least 1");
    const render::CameraOptions& c = o.scene.camera;
    if (c.width < 0) throw Error("--width must be >= 1 (0: from the height)");
    if (c.height < 0) throw Error("--height must be >= 1 (0: from the width)");
    if (!(c.lensRadius >= 0.f)) throw Error("--aperture must be >= 0");
    if (!(c.focusDistance >= 0.f)) throw Error("--focus-distance must be >= 0");
    const light::LightPointOptions& l = o.scene.lights;
    if (l.areaSamples < 0) throw Error("--area-samples must be >= 0");
    if (l.envSamples < 0) throw Error("--env-samples must be >= 0");
    if (l.indirect < 0) throw Error("--indirect must be >= 0");
    if (l.indirectDepth < 1) throw Error("--indirect-depth must be >= 1");
    if (!(l.indirectClamp >= 0.f)) throw Error("--indirect-clamp must be >= 0");
    checkMemory(o, methods, 0);
}

RenderResult renderFrame(Frame& frame, const RenderRequest& request,
                         const integrator::MethodTable& methods) {
    const integrator::MethodInfo& m = methods.get(request.method);
    std::unique_ptr<integrator::Integrator> integ = m.create(request.options);
    integrator::RenderTarget target;
    target.aovs = resolveAovs(m, request.aovs);
    target.progress = request.progress;
    const render::Camera& camera = frame.camera;
    target.window = request.window.value_or(image::Window{0, 0, camera.width, camera.height});
    const image::Window& w = target.window;
    if (w.x0 < 0 || w.y0 < 0 || w.x1 > camera.width || w.y1 > camera.height || w.x0 >= w.x1 ||
        w.y0 >= w.y1)
        throw Error("--crop " + std::to_string(w.x0) + " " + std::to_string(w.y0) + " " +
                    std::to_string(w.x1) + " " + std::to_string(w.y1) +
                    ": must satisfy 0 <= X0 < X1 <= " + std::to_string(camera.width) +
                    " and 0 <= Y0 < Y1 <= " + std::to_string(camera.height));

    // Again with the frame's own image size and light points, before the trees and the image.
    {
        RenderOptions ro;
        ro.render = request;
        FrameSize size;
        size.width = camera.width;
        size.height = camera.height;
        size.lightPoints = static_cast<int64_t>(frame.lights->size());
        checkMemory(ro, methods, 0, size);
    }
    throwIfCancelled();

    RenderResult out;
    RenderStats& stats = out.stats;
    auto t0 = Clock::now();
    if (m.needs.lightTrees) buildLightTrees(frame, request.lightTreeSeed.value_or(request.seed));
    stats.timeBuild = secondsSince(t0);

    stats.method = m.name;
    stats.seed = request.seed;
    stats.spp = request.gather.spp;
    stats.width = camera.width;
    stats.height = camera.height;
    stats.cropX0 = w.x0;
    stats.cropY0 = w.y0;
    stats.cropX1 = w.x1;
    stats.cropY1 = w.y1;
    stats.lightPoints = frame.lights->size();
    stats.pixels = static_cast<uint64_t>(w.width()) * w.height();
    stats.threads = static_cast<int>(
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    for (const auto& c : m.counters) stats.methodCounterNames.push_back(c.name);

    integrator::RenderContext ctx{
        *frame.scene,   camera,       *frame.lights,
        request.gather, request.seed, m.needs.lightTrees ? frame.lightTrees.get() : nullptr};
    t0 = Clock::now();
    out.image = integ->render(ctx, target, &stats.totals);
    stats.timeRender = secondsSince(t0);
    out.settings = integ->settings();
    out.summaryLines = integ->summaryLines();
    return out;
}

RenderRequest requestFor(const RenderOptions& o) {
    return requestOf(o);
}

RenderResult render(const scene::SceneDesc& desc, const RenderOptions& o,
                    const integrator::MethodTable& methods) {
    checkOptions(o, methods);
    const auto t0 = Clock::now();
    const FramePoses poses = poseFrame(desc, o.frame);
    throwIfCancelled();
    {
        // The scene's part of the estimate, before the light points are made.
        FrameSize size;
        size.lightPoints = lightPointBound(desc, poses, o.scene.lights, !o.scene.env.file.empty());
        checkMemory(o, methods, 0, size);
    }
    SceneOptions so = o.scene;
    so.lights.seed = o.seed;
    Frame frame = buildFrame(desc, poses, so);
    throwIfCancelled();
    const double tFrame = secondsSince(t0);
    if (frame.lights->size() == 0)
        log::warn(desc.sourceFile +
                  ": the scene has no lights and no emitters; only emission is seen");
    const light::LightPoints& lights = *frame.lights;
    log::info(desc.sourceFile + ": " + std::to_string(frame.scene->meshCount()) + " meshes, " +
              std::to_string(lights.omni.size()) + " omni + " +
              std::to_string(lights.oriented.size()) + " oriented + " +
              std::to_string(lights.directional.size()) + " directional light points; " +
              std::to_string(frame.camera.width) + "x" + std::to_string(frame.camera.height) +
              ", " + std::to_string(o.render.gather.spp) + " spp, method " + o.render.method);
    RenderResult r = renderFrame(frame, requestOf(o), methods);
    r.stats.timeBuild += tFrame;
    r.stats.timeDeform = frame.scene->deformSeconds();
    r.stats.deformedMeshes = frame.scene->deformedMeshes();
    r.stats.deformations = frame.scene->deformations();
    r.stats.scene = desc.sourceFile;
    return r;
}

nlohmann::json optionsJson(const RenderOptions& o, const integrator::MethodTable& methods) {
    const render::CameraOptions& c = o.scene.camera;
    const light::LightPointOptions& l = o.scene.lights;
    const RenderRequest& r = o.render;
    nlohmann::json j;
    j["method"] = r.method;
    j["width"] = c.width;
    j["height"] = c.height;
    j["spp"] = r.gather.spp;
    j["camera"] = c.select;
    j["aperture"] = c.lensRadius;
    if (o.frame.time) j["time"] = *o.frame.time;
    if (o.frame.frame) j["frame"] = *o.frame.frame;
    j["fps"] = o.frame.fps;
    j["animation"] = o.frame.animation;
    j["shutter"] = o.frame.shutter;
    j["time_instants"] = o.frame.timeInstants;
    j["motion_steps"] = o.frame.motionSteps;
    j["focus_distance"] = c.focusDistance;
    j["area_samples"] = l.areaSamples;
    j["env"] = o.scene.env.file;
    j["env_intensity"] = o.scene.env.intensity;
    j["env_rotate"] = o.scene.env.rotateDegrees;
    j["env_samples"] = l.envSamples;
    j["indirect"] = l.indirect;
    j["indirect_depth"] = l.indirectDepth;
    j["indirect_clamp"] = l.indirectClamp;
    j["seed"] = o.seed;
    if (o.frameSeed) j["frame_seed"] = *o.frameSeed;
    j["filter"] = gather::filterName(r.gather.filter);
    j["crop"] = nlohmann::json::array();
    if (r.window) j["crop"] = {r.window->x0, r.window->y0, r.window->x1, r.window->y1};
    j["aov"] = r.aovs;
    const integrator::MethodInfo& m = methods.get(r.method);
    const integrator::MethodOptions resolved = m.resolve(r.options);
    for (const auto& [name, value] : resolved.values()) {
        std::string key = name;
        std::replace(key.begin(), key.end(), '-', '_');
        std::visit([&](const auto& v) { j[key] = v; }, value);
    }
    return j;
}

}  // namespace mdlc::job
