#pragma once
// A render job: a loaded scene and its options in, the image, its AOVs and its statistics out.
// It covers everything between a loaded glTF file and a written EXR (the frame time and shutter
// instants, the animated poses, the render scene, the light points, the light trees, the
// method and the run). The command line, the tests, the benchmarks and the batch renderer all
// go through it; the stages it runs (job/frame.h) can also be called one by one, to keep a
// Frame and render several methods from it.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/stats.h"
#include "gather/pixel_gather.h"
#include "image/image.h"
#include "integrator/method.h"
#include "job/frame.h"
#include "scene/scene_desc.h"

namespace mdlc::job {

/// What to render from a Frame.
struct RenderRequest {
    std::string method = "mdlc";
    integrator::MethodOptions options;  ///< the method's options that are set; the rest default
    gather::GatherOptions gather;       ///< camera samples per pixel, filter, seed
    uint64_t seed = 0;                  ///< the method's random choices and the light trees
    /// The light trees' seed when it differs from `seed` (the batch renderer's per-frame seeds
    /// change the method's choices, not the trees); unset: seed.
    std::optional<uint64_t> lightTreeSeed;
    std::optional<image::Window> window;  ///< pixels to render (--crop); unset: the whole frame
    std::vector<std::string> aovs;        ///< extra channels by name (MethodInfo::allAovs)
    bool progress = true;
};

/// The whole job's options.
struct RenderOptions {
    FrameTime frame;
    SceneOptions scene;    ///< scene.lights.seed is replaced by `seed`
    RenderRequest render;  ///< render.gather.seed and render.seed are replaced by `seed`
    uint64_t seed = 0;     ///< every random choice: light points, gather points, the method's
    /// The batch renderer's per-frame seed (job/batch.h): when set, the pixel samples and the
    /// method's choices use it instead of `seed`; the light points and light trees keep `seed`.
    std::optional<uint64_t> frameSeed;
};

struct RenderResult {
    image::Image image;       ///< R, G, B and the requested AOVs; display window = the full frame
    RenderStats stats;        ///< times (build, render), counters, sizes; timeLoad is the caller's
    nlohmann::json settings;  ///< the method's settings
    std::vector<std::string> summaryLines;  ///< the method's lines for the summary
};

/// Checks what can be checked before the scene is loaded: the method exists, its options are
/// in their domains, the AOVs are the method's, the frame time and sample counts are in range.
/// Throws mdlc::Error naming the option.
void checkOptions(const RenderOptions& o, const integrator::MethodTable& methods);

/// Renders a request from a frame: builds the frame's light trees when the method needs them
/// and they are missing (timed as build, stats.timeBuild), then runs the method's whole-image
/// render (timed as render). Throws mdlc::Error for an unknown method, option or AOV, or a
/// window outside the frame.
RenderResult renderFrame(Frame& frame, const RenderRequest& request,
                         const integrator::MethodTable& methods);

/// The request render() makes from the options: o.render with the seeds filled in.
RenderRequest requestFor(const RenderOptions& o);

/// The whole job: poseFrame, buildFrame, renderFrame. stats.timeBuild covers posing, the
/// render scene, the camera, the light points and the light trees.
RenderResult render(const scene::SceneDesc& desc, const RenderOptions& o,
                    const integrator::MethodTable& methods);

/// The options as recorded in the output's metadata (mdlc:options): the frame, scene and
/// request options and the method's resolved options (dashes as underscores).
nlohmann::json optionsJson(const RenderOptions& o, const integrator::MethodTable& methods);

}  // namespace mdlc::job
