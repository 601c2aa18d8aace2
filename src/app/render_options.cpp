#include "app/render_options.h"

#include <sstream>

#include "app/integrators.h"
#include "core/error.h"
#include "core/log.h"

namespace mdlc::app {

namespace {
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

}  // namespace

std::vector<std::string> splitList(const std::string& list) {
    std::vector<std::string> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

void addRenderOptions(CLI::App& cmd, RenderArgs& a) {
    cmd.add_option("--width", a.job.scene.camera.width,
                   "image width (default 512, or from the height and "
                   "the camera's aspect ratio)");
    cmd.add_option("--height", a.job.scene.camera.height,
                   "image height (default from the width and the "
                   "camera's aspect ratio, else 4:3)");
    cmd.add_option("--spp", a.job.render.gather.spp, "gather points (camera samples) per pixel")
        ->capture_default_str();
    cmd.add_option("--camera", a.job.scene.camera.select,
                   "camera by name or index (default: the first)");
    cmd.add_option("--aperture", a.job.scene.camera.lensRadius,
                   "thin-lens radius in scene units (0 = pinhole; depth of field)")
        ->capture_default_str();
    cmd.add_option("--focus-distance", a.job.scene.camera.focusDistance,
                   "distance of the plane in focus (default: to the scene's centre)");
    cmd.add_option("--time", a.job.frame.time,
                   "frame time in seconds on the file's animation timeline");
    cmd.add_option("--frame", a.job.frame.frame, "frame number; the time is FRAME / FPS");
    cmd.add_option("--fps", a.job.frame.fps, "frames per second for --frame")
        ->capture_default_str();
    cmd.add_option("--shutter", a.job.frame.shutter,
                   "motion blur: shutter open for this many frame intervals, centred on the "
                   "frame time (0 = none)")
        ->capture_default_str();
    cmd.add_option("--time-instants", a.job.frame.timeInstants,
                   "motion blur: instants the shutter is split into, 1 to 4096 (default 8)");
    cmd.add_option("--motion-steps", a.job.frame.motionSteps,
                   "motion blur: Embree time steps of moving meshes, 2 to 129, spread over "
                   "the instants (default: one per instant, at most 129)");
    cmd.add_option("--animation", a.job.frame.animation,
                   "play only this animation (name or index; default: all)");
    cmd.add_option("--scene-index", a.sceneIndex, "glTF scene index (default: the file's)");
    cmd.add_option("--area-samples", a.job.scene.lights.areaSamples,
                   "light points sampled on emissive triangles, shared by power")
        ->capture_default_str();
    cmd.add_option("--env", a.job.scene.env.file,
                   "HDR environment, a lat-long image (EXR, HDR): background and light");
    cmd.add_option("--env-intensity", a.job.scene.env.intensity, "environment radiance scale")
        ->capture_default_str();
    cmd.add_option("--env-rotate", a.job.scene.env.rotateDegrees,
                   "environment rotation about +Y, degrees")
        ->capture_default_str();
    cmd.add_option("--env-samples", a.job.scene.lights.envSamples,
                   "directional light points sampled from the environment")
        ->capture_default_str();
    cmd.add_option("--indirect", a.job.scene.lights.indirect,
                   "light paths traced from the emitters for indirect light, each leaving up to "
                   "--indirect-depth virtual point lights (0 = direct light only)")
        ->capture_default_str();
    cmd.add_option("--indirect-depth", a.job.scene.lights.indirectDepth,
                   "bounces of indirect light")
        ->capture_default_str();
    cmd.add_option("--indirect-clamp", a.job.scene.lights.indirectClamp,
                   "VPL distance clamp, fraction of the scene diagonal")
        ->capture_default_str();
    cmd.add_option("--seed", a.job.seed, "seed of every random choice")->capture_default_str();
    cmd.add_option("--threads", a.threads, "worker threads (0 = all cores)")->capture_default_str();
    cmd.add_option("--crop", a.crop, "render only pixels X0..X1-1, Y0..Y1-1")
        ->expected(4)
        ->type_name("X0 Y0 X1 Y1");
    cmd.add_option("--filter", a.filter, "pixel filter: box or gaussian")->capture_default_str();
    cmd.add_option("--exposure", a.out.display.exposure, "PNG preview exposure in stops")
        ->capture_default_str();
    cmd.add_option("--ocio-config", a.out.display.ocioConfig,
                   "OpenColorIO config for the PNG (default: $OCIO, else built-in sRGB)");
    cmd.add_option("--display", a.out.display.display,
                   "OCIO display for the PNG (default: the config's)");
    cmd.add_option("--view", a.out.display.view, "OCIO view for the PNG (default: the display's)");
    addMethodFlags(cmd, a);
    cmd.add_flag("-q,--quiet", a.quiet, "no progress or summary (warnings still show)");
}

integrator::MethodOptions givenMethodOptions(const RenderArgs& a, const integrator::MethodInfo& m,
                                             std::vector<std::string>* undeclared) {
    integrator::MethodOptions out;
    for (const auto& [name, flag] : a.methodFlags) {
        if (flag->count() == 0) continue;
        const integrator::OptionSpec* spec = m.option(name);
        if (!spec) {
            if (undeclared) undeclared->push_back(name);
            continue;
        }
        out.set(name, spec->parse(a.methodOptions.at(name)));
    }
    return out;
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
    std::vector<std::string> undeclared;
    o.render.options = givenMethodOptions(a, methodTable().get(o.render.method), &undeclared);
    for (const std::string& name : undeclared)
        log::warn("--" + name + " has no effect with --method " + o.render.method);
    return o;
}

std::unique_ptr<tbb::global_control> threadLimit(int threads) {
    if (threads < 0) throw Error("--threads must be >= 0");
    if (threads == 0) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                 static_cast<size_t>(threads));
}

}  // namespace mdlc::app
