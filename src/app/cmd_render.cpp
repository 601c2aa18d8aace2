// mdlc render: parses the options into the render job's option structs, runs the job, writes the
// outputs and prints the summary. The method options (--threshold, ...) are not listed here:
// they come from the methods' declarations (integrator/method.h).

#include <chrono>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include <tbb/global_control.h>

#include "app/commands.h"
#include "app/integrators.h"
#include "app/render_options.h"
#include "core/error.h"
#include "core/log.h"
#include "image/image_io.h"
#include "job/batch.h"
#include "job/frames.h"
#include "job/outputs.h"
#include "job/render_job.h"
#include "scene/gltf_loader.h"

namespace mdlc::app {

namespace {

using Clock = std::chrono::steady_clock;

/// `mdlc render`'s own options besides the shared ones: a frame range for the batch renderer.
struct RenderCommandArgs : RenderArgs {
    std::string frames;  ///< --frames: the batch renderer (job/batch.h)
    job::BatchOptions batch;
    bool checkOnly = false;  ///< check the options and stop before loading (checkRenderArgs)
};

/// The batch options of a --frames run, checked (job::checkBatch).
void prepareBatch(RenderCommandArgs& a, const job::RenderOptions& o) {
    job::BatchOptions& b = a.batch;
    b.frames = job::parseFrames(a.frames);
    b.out = a.out;
    b.requestedAovs = splitList(a.aov);
    b.extraOptions = {{"scene_index", a.sceneIndex}};
    job::checkBatch(o, b);
}

/// --frames: the range through the batch renderer; the exit status is 1 if any frame failed.
int runBatch(RenderCommandArgs& a, const job::RenderOptions& o) {
    scene::LoadOptions lopts;
    lopts.sceneIndex = a.sceneIndex;
    const scene::SceneDesc desc = scene::loadGltf(a.scene, lopts);
    return job::renderBatch(desc, o, a.batch, methodTable()).failed > 0 ? 1 : 0;
}

/// Warnings for the options given that do nothing with the others (render's own; the shared
/// ones are warnIneffective's).
void warnIneffectiveRender(const RenderCommandArgs& a) {
    const bool batch = !a.frames.empty();
    warnIneffective(a, batch);
    if (!batch)
        for (const char* o :
             {"--seed-lock", "--skip-existing", "--manifest", "--fail-fast", "--contact-sheet"})
            if (a.given(o)) log::warn(std::string(o) + " has no effect without --frames");
    if (a.out.png.empty() && (!batch || a.batch.contactSheet.empty()))
        for (const char* o : {"--exposure", "--ocio-config", "--display", "--view"})
            if (a.given(o))
                log::warn(std::string(o) + " has no effect without --png" +
                          (batch ? " or --contact-sheet" : ""));
}

int runRender(RenderCommandArgs& a) {
    const auto tStart = Clock::now();
    log::setQuiet(a.quiet);
    const auto threads = threadLimit(a.threads);
    // Everything that can be checked is checked before the scene is loaded: the options'
    // values (at parse time), the method and its options, the AOVs, the memory the request
    // needs, the output folders and the frame range.
    const job::RenderOptions o = jobOptions(a);
    job::checkOptions(o, methodTable());
    if (!a.frames.empty())
        prepareBatch(a, o);
    else
        job::checkOutputs(a.out);
    if (!a.out.png.empty() || !a.batch.contactSheet.empty()) checkDisplay(a.out.display);
    if (!a.out.png.empty() || !a.batch.contactSheet.empty() || !a.out.heatmap.empty())
        image::requirePngSupport();
    warnIneffectiveRender(a);
    if (a.checkOnly) return 0;
    if (!a.frames.empty()) return runBatch(a, o);

    auto t0 = Clock::now();
    scene::LoadOptions lopts;
    lopts.sceneIndex = a.sceneIndex;
    const scene::SceneDesc desc = scene::loadGltf(a.scene, lopts);
    const double timeLoad = std::chrono::duration<double>(Clock::now() - t0).count();

    job::RenderResult r = job::render(desc, o, methodTable());
    r.stats.scene = a.scene;
    r.stats.timeLoad = timeLoad;
    r.stats.timeTotal = std::chrono::duration<double>(Clock::now() - tStart).count();

    nlohmann::json options = job::optionsJson(o, methodTable());
    options["scene_index"] = a.sceneIndex;
    job::writeOutputs(r, a.out, splitList(a.aov), options);
    log::info(r.stats.summary());
    for (const std::string& line : r.summaryLines) log::info(line);
    log::info("wrote " + a.out.exr + (a.out.png.empty() ? "" : ", " + a.out.png) +
              (a.out.stats.empty() ? "" : ", " + a.out.stats));
    return 0;
}

}  // namespace

namespace {
Command addRenderCommand(CLI::App& parent, std::shared_ptr<RenderCommandArgs> args);
}

Command addRenderCommand(CLI::App& parent) {
    return addRenderCommand(parent, std::make_shared<RenderCommandArgs>());
}

void checkRenderArgs(const std::vector<std::string>& args) {
    CLI::App app{"mdlc", "mdlc"};
    auto a = std::make_shared<RenderCommandArgs>();
    a->checkOnly = true;
    const Command c = addRenderCommand(app, a);
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    reversed.push_back("render");  // CLI11 parses a reversed vector
    try {
        app.parse(reversed);
    } catch (const CLI::ParseError& e) {
        throw Error(std::string("render options: ") + e.what());
    }
    c.run();
}

namespace {
Command addRenderCommand(CLI::App& parent, std::shared_ptr<RenderCommandArgs> args) {
    RenderCommandArgs& a = *args;
    auto* render = parent.add_subcommand("render", "render a glTF 2.0 scene to an EXR image");
    render->add_option("scene", a.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    render->add_option("-o,--output", a.out.exr, "output EXR image (32-bit float, linear)")
        ->required()
        ->check(fileExtension(".exr", "an OpenEXR image"));
    render->add_option("--png", a.out.png, "also write an 8-bit PNG preview through OpenColorIO")
        ->check(fileExtension(".png", "a PNG preview"));
    render->add_option("--stats", a.out.stats, "write run statistics as JSON")
        ->check(fileExtension(".json", "JSON"));
    // Checked against the method table before the scene is loaded (jobOptions), with the
    // table's message: "--method NAME: unknown method (available: ...)".
    render
        ->add_option("--method", a.job.render.method,
                     "integrator: " + methodTable().names() + " (see `mdlc methods`)")
        ->capture_default_str();
    addRenderOptions(*render, a);
    render->add_option("--frames", a.frames,
                       "render a range in one process: 1-240, 1-240:2 or 1,5,10-20; -o, --png and "
                       "--stats are patterns ('####' or '%04d' for the frame number)");
    render->add_flag(
        "--seed-lock", a.batch.seedLock,
        "--frames: the same noise pattern for every frame (default: seed of (seed, F))");
    render->add_flag(
        "--skip-existing", a.batch.skipExisting,
        "--frames: resume; frames whose EXR is complete with the same options are kept");
    render
        ->add_option("--manifest", a.batch.manifest,
                     "--frames: run manifest (default: the -o pattern's NAME.manifest.json)")
        ->check(fileExtension(".json", "the JSON manifest"));
    render->add_flag("--fail-fast", a.batch.failFast, "--frames: stop at the first failed frame");
    render
        ->add_option("--contact-sheet", a.batch.contactSheet,
                     "--frames: PNG grid of the range's previews, labelled with frame numbers")
        ->check(fileExtension(".png", "a PNG contact sheet"));
    {
        std::string names;
        for (const auto& aov : integrator::commonAovs())
            names += (names.empty() ? "" : ",") + aov.name;
        render->add_option("--aov", a.aov,
                           "extra EXR channels, comma-separated: " + names +
                               " (and the method's own, see `mdlc methods`)");
    }
    render
        ->add_option("--heatmap", a.out.heatmap,
                     "write a false-colour PNG of the cut size per pixel (or of --heatmap-of), "
                     "with a legend")
        ->check(fileExtension(".png", "a PNG heatmap"));
    render
        ->add_option("--heatmap-of", a.out.heatmapChannel,
                     "the AOV --heatmap draws: cutsize, rays, pairs, or a method's own (e.g. "
                     "bound_rel or stddev_rel for lightcuts and mdlc)")
        ->capture_default_str();
    return {render, [args] { return runRender(*args); }};
}

}  // namespace

}  // namespace mdlc::app
