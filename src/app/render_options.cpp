#include "app/render_options.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>

#include "app/integrators.h"
#include "core/error.h"
#include "core/log.h"

namespace mdlc::app {

namespace {

std::string formatNumber(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}

/// text as a finite real, or nullopt. Beyond float's range counts as infinite: most options are
/// floats, and CLI11 would store such a value as an infinity.
std::optional<double> parseReal(const std::string& text) {
    if (text.empty()) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v) ||
        std::fabs(v) > std::numeric_limits<float>::max())
        return std::nullopt;
    return v;
}

/// `domain` is the message's ("a finite number >= 0"), `shortDomain` the help's (">= 0").
CLI::Validator realCheck(std::function<bool(double)> ok, const std::string& domain,
                         const std::string& shortDomain) {
    return CLI::Validator(
        [ok, domain](std::string& text) -> std::string {
            const std::optional<double> v = parseReal(text);
            if (v && ok(*v)) return "";
            return text + ": expected " + domain;
        },
        shortDomain);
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

}  // namespace

CLI::Validator realIn(double lo, double hi) {
    const std::string range = "[" + formatNumber(lo) + ", " + formatNumber(hi) + "]";
    return realCheck([lo, hi](double v) { return v >= lo && v <= hi; },
                     "a finite number in " + range, range);
}

CLI::Validator realAtLeast(double lo) {
    return realCheck([lo](double v) { return v >= lo; }, "a finite number >= " + formatNumber(lo),
                     ">= " + formatNumber(lo));
}

CLI::Validator realAbove(double lo) {
    return realCheck([lo](double v) { return v > lo; }, "a finite number > " + formatNumber(lo),
                     "> " + formatNumber(lo));
}

CLI::Validator finiteReal() {
    return realCheck([](double) { return true; }, "a finite number", "finite");
}

CLI::Validator integerIn(long long lo, long long hi) {
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    const std::string domain = "an integer in " + range;
    return CLI::Validator(
        [lo, hi, domain](std::string& text) -> std::string {
            char* end = nullptr;
            errno = 0;
            const long long v = std::strtoll(text.c_str(), &end, 10);
            if (!text.empty() && end == text.c_str() + text.size() && errno != ERANGE && v >= lo &&
                v <= hi)
                return "";
            return text + ": expected " + domain;
        },
        range);
}

CLI::Validator unsignedInteger() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            const bool digits = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
                return c >= '0' && c <= '9';
            });
            errno = 0;
            if (digits) std::strtoull(text.c_str(), nullptr, 10);
            if (digits && errno != ERANGE) return "";
            return text + ": expected an integer in [0, 18446744073709551615]";
        },
        "");  // UINT says it
}

CLI::Validator fileExtension(const std::string& ext, const std::string& what) {
    return CLI::Validator(
        [ext, what](std::string& path) -> std::string {
            std::string tail =
                path.size() >= ext.size() ? path.substr(path.size() - ext.size()) : std::string();
            std::transform(tail.begin(), tail.end(), tail.begin(),
                           [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
            if (tail == ext) return "";
            return path + ": the name must end in " + ext + " (" + what + " is written there)";
        },
        "*" + ext);
}

bool RenderArgs::given(const std::string& option) const {
    if (!cmd) return false;
    const CLI::Option* o = cmd->get_option_no_throw(option);
    return o && o->count() > 0;
}

std::vector<std::string> splitList(const std::string& list) {
    std::vector<std::string> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

void addRenderOptions(CLI::App& cmd, RenderArgs& a) {
    using job::FrameTime;
    a.cmd = &cmd;
    // Lengths in scene units beyond this turn the thin lens's ray origins into infinities
    // (Embree asserts on such rays).
    constexpr double kMaxLength = 1e9;
    const CLI::Validator side = integerIn(0, kMaxImageSide);
    const CLI::Validator count = integerIn(0, std::numeric_limits<int>::max());
    cmd.add_option("--width", a.job.scene.camera.width,
                   "image width (default 512, or from the height and "
                   "the camera's aspect ratio)")
        ->check(side);
    cmd.add_option("--height", a.job.scene.camera.height,
                   "image height (default from the width and the "
                   "camera's aspect ratio, else 4:3)")
        ->check(side);
    cmd.add_option("--spp", a.job.render.gather.spp, "gather points (camera samples) per pixel")
        ->capture_default_str()
        ->check(integerIn(1, std::numeric_limits<int>::max()));
    cmd.add_option("--camera", a.job.scene.camera.select,
                   "camera by name or index (default: the first)");
    cmd.add_option("--aperture", a.job.scene.camera.lensRadius,
                   "thin-lens radius in scene units (0 = pinhole; depth of field)")
        ->capture_default_str()
        ->check(realIn(0, kMaxLength));
    cmd.add_option("--focus-distance", a.job.scene.camera.focusDistance,
                   "distance of the plane in focus (default: to the scene's centre)")
        ->check(realIn(1e-6, kMaxLength));
    // --time and --frame exclude each other: FrameTime::check says so before loading.
    cmd.add_option("--time", a.job.frame.time,
                   "frame time in seconds on the file's animation timeline (excludes --frame)")
        ->check(finiteReal());
    cmd.add_option("--frame", a.job.frame.frame, "frame number; the time is FRAME / FPS")
        ->check(finiteReal());
    cmd.add_option("--fps", a.job.frame.fps, "frames per second for --frame")
        ->capture_default_str()
        ->check(realAbove(0));
    cmd.add_option("--shutter", a.job.frame.shutter,
                   "motion blur: shutter open for this many frame intervals, centred on the "
                   "frame time (0 = none)")
        ->capture_default_str()
        ->check(realAtLeast(0));
    cmd.add_option("--time-instants", a.job.frame.timeInstants,
                   "motion blur: instants the shutter is split into (default " +
                       std::to_string(FrameTime::kDefaultTimeInstants) + ")")
        ->check(integerIn(1, FrameTime::kMaxTimeInstants));
    cmd.add_option("--motion-steps", a.job.frame.motionSteps,
                   "motion blur: Embree time steps of moving meshes, spread over the instants "
                   "(default: one per instant, at most " +
                       std::to_string(FrameTime::kMaxMotionSteps) + ")")
        ->check(integerIn(2, FrameTime::kMaxMotionSteps));
    cmd.add_option("--animation", a.job.frame.animation,
                   "play only this animation (name or index; default: all)");
    cmd.add_option("--scene-index", a.sceneIndex, "glTF scene index (default: the file's)")
        ->check(count);
    cmd.add_option("--area-samples", a.job.scene.lights.areaSamples,
                   "light points sampled on emissive triangles, shared by power")
        ->capture_default_str()
        ->check(count);
    cmd.add_option("--env", a.job.scene.env.file,
                   "HDR environment, a lat-long image (EXR, HDR): background and light");
    cmd.add_option("--env-intensity", a.job.scene.env.intensity, "environment radiance scale")
        ->capture_default_str()
        ->check(realAtLeast(0));
    cmd.add_option("--env-rotate", a.job.scene.env.rotateDegrees,
                   "environment rotation about +Y, degrees")
        ->capture_default_str()
        ->check(finiteReal());
    cmd.add_option("--env-samples", a.job.scene.lights.envSamples,
                   "directional light points sampled from the environment")
        ->capture_default_str()
        ->check(count);
    cmd.add_option("--indirect", a.job.scene.lights.indirect,
                   "light paths traced from the emitters for indirect light, each leaving up to "
                   "--indirect-depth virtual point lights (0 = direct light only)")
        ->capture_default_str()
        ->check(count);
    cmd.add_option("--indirect-depth", a.job.scene.lights.indirectDepth,
                   "bounces of indirect light")
        ->capture_default_str()
        ->check(integerIn(1, std::numeric_limits<int>::max()));
    cmd.add_option("--indirect-clamp", a.job.scene.lights.indirectClamp,
                   "VPL distance clamp, fraction of the scene diagonal")
        ->capture_default_str()
        ->check(realAtLeast(0));
    cmd.add_option("--seed", a.job.seed, "seed of every random choice")
        ->capture_default_str()
        ->check(unsignedInteger());
    cmd.add_option("--threads", a.threads, "worker threads (0 = all cores)")
        ->capture_default_str()
        ->check(integerIn(0, 4096));
    cmd.add_option("--crop", a.crop, "render only pixels X0..X1-1, Y0..Y1-1")
        ->expected(4)
        ->type_name("X0 Y0 X1 Y1")
        ->check(integerIn(0, kMaxImageSide));
    cmd.add_option("--filter", a.filter, "pixel filter")
        ->capture_default_str()
        ->check(CLI::IsMember({"box", "gaussian"}));
    cmd.add_option("--exposure", a.out.display.exposure, "PNG preview exposure in stops")
        ->capture_default_str()
        ->check(realIn(-64, 64));
    cmd.add_option("--ocio-config", a.out.display.ocioConfig,
                   "OpenColorIO config for the PNG (default: $OCIO, else built-in sRGB)");
    cmd.add_option("--display", a.out.display.display,
                   "OCIO display for the PNG (default: the config's)");
    cmd.add_option("--view", a.out.display.view, "OCIO view for the PNG (default: the display's)");
    addMethodFlags(cmd, a);
    cmd.add_flag("-q,--quiet", a.quiet, "no progress or summary (warnings still show)");
}

void checkRenderArgsShared(const RenderArgs& a) {
    // Input files: there before anything is loaded (read errors are the readers', with the
    // file's name). Exit status 1 like every input file's error, not CLI11's 2.
    for (const auto& [option, path] :
         {std::pair<const char*, const std::string&>{"--env", a.job.scene.env.file},
          {"--ocio-config", a.out.display.ocioConfig}})
        if (!path.empty() && !std::filesystem::is_regular_file(path))
            throw Error(std::string(option) + " " + path + ": no such file");
    if (!a.crop.empty()) {
        if (a.crop.size() != 4) throw Error("--crop takes X0 Y0 X1 Y1");
        const int x0 = a.crop[0], y0 = a.crop[1], x1 = a.crop[2], y1 = a.crop[3];
        if (x0 >= x1 || y0 >= y1)
            throw Error("--crop " + std::to_string(x0) + " " + std::to_string(y0) + " " +
                        std::to_string(x1) + " " + std::to_string(y1) +
                        ": must satisfy X0 < X1 and Y0 < Y1");
        // Inside the image when its size is given; otherwise the camera's aspect decides and
        // the job checks it once the camera is known.
        const render::CameraOptions& c = a.job.scene.camera;
        if (c.width > 0 && c.height > 0 && (x1 > c.width || y1 > c.height))
            throw Error("--crop " + std::to_string(x0) + " " + std::to_string(y0) + " " +
                        std::to_string(x1) + " " + std::to_string(y1) +
                        ": must satisfy X1 <= " + std::to_string(c.width) +
                        " and Y1 <= " + std::to_string(c.height) + " (--width x --height)");
    }
}

void checkDisplay(const image::DisplayOptions& display) {
    try {
        image::resolveDisplay(display);
    } catch (const Error& e) {
        throw Error(std::string("the previews' display transform (--ocio-config, --display, "
                                "--view, $OCIO): ") +
                    e.what());
    }
}

void warnIneffective(const RenderArgs& a, bool batch) {
    auto warnUnless = [&](bool effective, std::initializer_list<const char*> options,
                          const std::string& why) {
        if (effective) return;
        for (const char* o : options)
            if (a.given(o)) log::warn(std::string(o) + " has no effect " + why);
    };
    warnUnless(!a.job.scene.env.file.empty(), {"--env-intensity", "--env-rotate", "--env-samples"},
               "without --env");
    warnUnless(a.job.scene.lights.indirect > 0, {"--indirect-depth", "--indirect-clamp"},
               "without --indirect");
    warnUnless(a.job.frame.shutter > 0.f, {"--time-instants", "--motion-steps"},
               "without --shutter");
    warnUnless(a.job.scene.camera.lensRadius > 0.f, {"--focus-distance"},
               "without --aperture (a pinhole camera is in focus everywhere)");
    warnUnless(batch || a.given("--frame") || a.job.frame.shutter > 0.f, {"--fps"},
               "without --frame, --frames or --shutter");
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
    checkRenderArgsShared(a);
    if (!a.crop.empty()) {
        o.render.window = image::Window{a.crop[0], a.crop[1], a.crop[2], a.crop[3]};
    }
    if (!a.out.heatmap.empty()) {
        // The heatmap's channel is added to the AOVs it needs; name its own option when the
        // method has no such output (not --aov, which the user may not have given).
        const auto all = methodTable().get(o.render.method).allAovs();
        if (std::none_of(all.begin(), all.end(),
                         [&](const auto& s) { return s.name == a.out.heatmapChannel; })) {
            std::string list;
            for (const auto& s : all) list += (list.empty() ? "" : ", ") + s.name;
            throw Error("--heatmap-of: method " + o.render.method + " has no output '" +
                        a.out.heatmapChannel + "' (expected " + list + ")");
        }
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
