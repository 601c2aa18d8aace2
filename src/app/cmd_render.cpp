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
#include "job/outputs.h"
#include "job/render_job.h"
#include "scene/gltf_loader.h"

namespace mdlc::app {

namespace {

using Clock = std::chrono::steady_clock;

int runRender(RenderArgs& a) {
    const auto tStart = Clock::now();
    log::setQuiet(a.quiet);
    const auto threads = threadLimit(a.threads);
    // Everything that can be checked is checked before the scene is loaded.
    const job::RenderOptions o = jobOptions(a);
    job::checkOptions(o, methodTable());
    job::checkOutputs(a.out);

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

Command addRenderCommand(CLI::App& parent) {
    auto args = std::make_shared<RenderArgs>();
    RenderArgs& a = *args;
    auto* render = parent.add_subcommand("render", "render a glTF 2.0 scene to an EXR image");
    render->add_option("scene", a.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    render->add_option("-o,--output", a.out.exr, "output EXR image (32-bit float, linear)")
        ->required();
    render->add_option("--png", a.out.png, "also write an 8-bit PNG preview through OpenColorIO");
    render->add_option("--stats", a.out.stats, "write run statistics as JSON");
    render->add_option("--method", a.job.render.method, "integrator (see `mdlc methods`)")
        ->capture_default_str();
    addRenderOptions(*render, a);
    {
        std::string names;
        for (const auto& aov : integrator::commonAovs())
            names += (names.empty() ? "" : ",") + aov.name;
        render->add_option("--aov", a.aov,
                           "extra EXR channels, comma-separated: " + names +
                               " (and the method's own, see `mdlc methods`)");
    }
    render->add_option("--heatmap", a.out.heatmap,
                       "write a false-colour PNG of the cut size per pixel, with a legend");
    return {render, [args] { return runRender(*args); }};
}

}  // namespace mdlc::app
