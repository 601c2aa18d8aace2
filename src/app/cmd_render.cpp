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
#include "core/error.h"
#include "core/log.h"
#include "job/batch.h"
#include "job/frames.h"
#include "job/outputs.h"
#include "job/render_job.h"
#include "scene/gltf_loader.h"

namespace mdlc::app {

namespace {

using Clock = std::chrono::steady_clock;

/// What the command line sets: the job's options directly, plus what only the command line has
/// (the files, the lists and words it parses, the method options as given).
struct RenderArgs {
    job::RenderOptions job;
    std::string scene;
    job::OutputOptions out;
    int sceneIndex = -1;
    int threads = 0;
    std::vector<int> crop;
    std::string filter = "box";
    std::string aov;
    bool quiet = false;
    /// Method options as given, by name (validated against the chosen method's declarations).
    std::map<std::string, std::string> methodOptions;
    std::map<std::string, CLI::Option*> methodFlags;
    std::string frames;  ///< --frames: the batch renderer (job/batch.h)
    job::BatchOptions batch;
};

std::vector<std::string> splitList(const std::string& list) {
    std::vector<std::string> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

/// One flag per option name over every method's declarations. The help gives each method's
/// default (and its own help where the methods' differ).
void addMethodFlags(CLI::App& cmd, RenderArgs& a) {
    struct Decl {
        std::vector<std::pair<std::string, const integrator::OptionSpec*>> by;  // method, spec
    };
    std::vector<std::string> order;
    std::map<std::string, Decl> decls;
    for (const auto& m : methodTable().all())
        for (const auto& o : m.options) {
            if (!decls.count(o.name)) order.push_back(o.name);
            decls[o.name].by.push_back({m.name, &o});
        }
    for (const std::string& name : order) {
        const auto& by = decls[name].by;
        bool sameHelp = true, sameDefault = true;
        for (const auto& [m, s] : by) {
            sameHelp = sameHelp && s->help == by.front().second->help;
            sameDefault = sameDefault && s->defaultValue == by.front().second->defaultValue;
        }
        std::string help, methods;
        for (const auto& [m, s] : by) methods += (methods.empty() ? "" : ", ") + m;
        if (sameHelp && sameDefault) {
            help = by.front().second->help + " (default " +
                   integrator::OptionSpec::format(by.front().second->defaultValue) + "; " +
                   methods + ")";
        } else {
            for (const auto& [m, s] : by)
                help += (help.empty() ? "" : "; ") + m + ": " + s->help + " (default " +
                        integrator::OptionSpec::format(s->defaultValue) + ")";
        }
        const integrator::OptionSpec& spec = *by.front().second;
        std::string type = spec.kind == integrator::OptionSpec::Kind::Real      ? "FLOAT"
                           : spec.kind == integrator::OptionSpec::Kind::Integer ? "INT"
                                                                                : "WORD";
        a.methodFlags[name] =
            cmd.add_option("--" + name, a.methodOptions[name], help)->type_name(type);
    }
}

job::RenderOptions jobOptions(const RenderArgs& a) {
    job::RenderOptions o = a.job;
    o.render.gather.filter = gather::parseFilter(a.filter);
    if (!a.crop.empty()) {
        if (a.crop.size() != 4) throw Error("--crop takes X0 Y0 X1 Y1");
        o.render.window = image::Window{a.crop[0], a.crop[1], a.crop[2], a.crop[3]};
    }
    o.render.aovs = job::aovsFor(a.out, splitList(a.aov));
    o.render.progress = !a.quiet;
    // Method options: checked against the chosen method's declarations; the others do nothing
    // for it, and the user is told so.
    const integrator::MethodInfo& m = methodTable().get(o.render.method);
    for (const auto& [name, flag] : a.methodFlags) {
        if (flag->count() == 0) continue;
        const integrator::OptionSpec* spec = m.option(name);
        if (!spec) {
            log::warn("--" + name + " has no effect with --method " + o.render.method);
            continue;
        }
        o.render.options.set(name, spec->parse(a.methodOptions.at(name)));
    }
    return o;
}

/// --frames: the range through the batch renderer; the exit status is 1 if any frame failed.
int runBatch(RenderArgs& a, const job::RenderOptions& o) {
    job::BatchOptions& b = a.batch;
    b.frames = job::parseFrames(a.frames);
    b.out = a.out;
    b.requestedAovs = splitList(a.aov);
    b.extraOptions = {{"scene_index", a.sceneIndex}};
    job::checkBatch(o, b);
    scene::LoadOptions lopts;
    lopts.sceneIndex = a.sceneIndex;
    const scene::SceneDesc desc = scene::loadGltf(a.scene, lopts);
    return job::renderBatch(desc, o, b, methodTable()).failed > 0 ? 1 : 0;
}

int runRender(RenderArgs& a) {
    const auto tStart = Clock::now();
    log::setQuiet(a.quiet);
    std::unique_ptr<tbb::global_control> threads;
    if (a.threads < 0) throw Error("--threads must be >= 0");
    if (a.threads > 0)
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, static_cast<size_t>(a.threads));
    // Everything that can be checked is checked before the scene is loaded.
    const job::RenderOptions o = jobOptions(a);
    job::checkOptions(o, methodTable());
    if (!a.frames.empty()) return runBatch(a, o);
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
    render->add_option("--width", a.job.scene.camera.width,
                       "image width (default 512, or from the height and "
                       "the camera's aspect ratio)");
    render->add_option("--height", a.job.scene.camera.height,
                       "image height (default from the width and the "
                       "camera's aspect ratio, else 4:3)");
    render->add_option("--spp", a.job.render.gather.spp, "gather points (camera samples) per pixel")
        ->capture_default_str();
    render->add_option("--camera", a.job.scene.camera.select, "camera by name or index (default: the first)");
    render
        ->add_option("--aperture", a.job.scene.camera.lensRadius,
                     "thin-lens radius in scene units (0 = pinhole; depth of field)")
        ->capture_default_str();
    render->add_option("--focus-distance", a.job.scene.camera.focusDistance,
                       "distance of the plane in focus (default: to the scene's centre)");
    render->add_option("--time", a.job.frame.time, "frame time in seconds on the file's animation timeline");
    render->add_option("--frame", a.job.frame.frame, "frame number; the time is FRAME / FPS");
    render->add_option("--fps", a.job.frame.fps, "frames per second for --frame")->capture_default_str();
    render->add_option("--frames", a.frames,
                       "render a range in one process: 1-240, 1-240:2 or 1,5,10-20; -o, --png and "
                       "--stats are patterns ('####' or '%04d' for the frame number)");
    render->add_flag("--seed-lock", a.batch.seedLock,
                     "--frames: the same noise pattern for every frame (default: seed of (seed, F))");
    render->add_flag("--skip-existing", a.batch.skipExisting,
                     "--frames: resume; frames whose EXR is complete with the same options are kept");
    render->add_option("--manifest", a.batch.manifest,
                       "--frames: run manifest (default: the -o pattern's NAME.manifest.json)");
    render->add_flag("--fail-fast", a.batch.failFast, "--frames: stop at the first failed frame");
    render->add_option("--contact-sheet", a.batch.contactSheet,
                       "--frames: PNG grid of the range's previews, labelled with frame numbers");
    render
        ->add_option("--shutter", a.job.frame.shutter,
                     "motion blur: shutter open for this many frame intervals, centred on the "
                     "frame time (0 = none)")
        ->capture_default_str();
    render->add_option("--time-instants", a.job.frame.timeInstants,
                       "motion blur: instants the shutter is split into, 1 to 4096 (default 8)");
    render->add_option("--motion-steps", a.job.frame.motionSteps,
                       "motion blur: Embree time steps of moving meshes, 2 to 129, spread over "
                       "the instants (default: one per instant, at most 129)");
    render->add_option("--animation", a.job.frame.animation,
                       "play only this animation (name or index; default: all)");
    render->add_option("--scene-index", a.sceneIndex, "glTF scene index (default: the file's)");
    render
        ->add_option("--area-samples", a.job.scene.lights.areaSamples,
                     "light points sampled on emissive triangles, shared by power")
        ->capture_default_str();
    render->add_option("--env", a.job.scene.env.file,
                       "HDR environment, a lat-long image (EXR, HDR): background and light");
    render->add_option("--env-intensity", a.job.scene.env.intensity, "environment radiance scale")
        ->capture_default_str();
    render->add_option("--env-rotate", a.job.scene.env.rotateDegrees, "environment rotation about +Y, degrees")
        ->capture_default_str();
    render
        ->add_option("--env-samples", a.job.scene.lights.envSamples,
                     "directional light points sampled from the environment")
        ->capture_default_str();
    render
        ->add_option("--indirect", a.job.scene.lights.indirect,
                     "light paths traced from the emitters for indirect light, each leaving up to "
                     "--indirect-depth virtual point lights (0 = direct light only)")
        ->capture_default_str();
    render->add_option("--indirect-depth", a.job.scene.lights.indirectDepth, "bounces of indirect light")
        ->capture_default_str();
    render
        ->add_option("--indirect-clamp", a.job.scene.lights.indirectClamp,
                     "VPL distance clamp, fraction of the scene diagonal")
        ->capture_default_str();
    render->add_option("--seed", a.job.seed, "seed of every random choice")->capture_default_str();
    render->add_option("--threads", a.threads, "worker threads (0 = all cores)")
        ->capture_default_str();
    render->add_option("--crop", a.crop, "render only pixels X0..X1-1, Y0..Y1-1")
        ->expected(4)
        ->type_name("X0 Y0 X1 Y1");
    render->add_option("--filter", a.filter, "pixel filter: box or gaussian")
        ->capture_default_str();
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
    render->add_option("--exposure", a.out.display.exposure, "PNG preview exposure in stops")
        ->capture_default_str();
    render->add_option("--ocio-config", a.out.display.ocioConfig,
                       "OpenColorIO config for the PNG (default: $OCIO, else built-in sRGB)");
    render->add_option("--display", a.out.display.display,
                       "OCIO display for the PNG (default: the config's)");
    render->add_option("--view", a.out.display.view,
                       "OCIO view for the PNG (default: the display's)");
    addMethodFlags(*render, a);
    render->add_flag("-q,--quiet", a.quiet, "no progress or summary (warnings still show)");
    return {render, [args] { return runRender(*args); }};
}

}  // namespace mdlc::app
