// The mdlc command line. Parses options into plain option structs, then runs the one-way
// pipeline: glTF file -> SceneDesc -> RenderScene (+ light points) -> integrator -> image ->
// writers. All errors reach the user as one "mdlc: error: ..." line and a non-zero exit status.

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>

#include "app/integrators.h"
#include "core/error.h"
#include "core/log.h"
#include "core/stats.h"
#include "image/annotate.h"
#include "image/compare.h"
#include "image/image_io.h"
#include "integrator/integrator.h"
#include "integrator/render_driver.h"
#include "light/light_points.h"
#include "render/camera.h"
#include "render/environment.h"
#include "render/render_scene.h"
#include "render/sky.h"
#include "scene/animation.h"
#include "scene/gltf_loader.h"

namespace {

using namespace mdlc;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

struct RenderArgs {
    std::string scene;
    std::string output;
    std::string png;
    std::string stats;
    std::string method = "mdlc";
    int width = 0, height = 0;
    int spp = 1;
    std::string camera;
    float aperture = 0.f, focusDistance = 0.f;
    std::optional<float> time;
    std::optional<float> frame;
    float fps = 24.f;
    std::string animation;
    float shutter = 0.f;
    int timeInstants = 0;
    int motionSteps = 0;
    int sceneIndex = -1;
    int areaSamples = 256;
    std::string env;
    float envIntensity = 1.f, envRotate = 0.f;
    int envSamples = 1024;
    int indirect = 0, indirectDepth = 1;
    float indirectClamp = 0.05f;
    uint64_t seed = 0;
    int threads = 0;
    std::vector<int> crop;
    std::string filter = "box";
    std::string aov;
    std::string heatmap;
    std::string stopRule = "pixel";
    bool quiet = false;
    float exposure = 0.f;
    std::string ocioConfig, display, view;
    integrator::IntegratorOptions algo;
};

void checkWritableTarget(const std::string& path, const char* what) {
    if (path.empty()) return;
    auto dir = std::filesystem::path(path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw Error(std::string(what) + " " + path + ": directory " + dir.string() +
                    " does not exist");
}

/// One summary line for the cut methods' stopping settings (integrator::cutSettings), e.g.
/// "  cut: threshold 0.02, rule pixel (each cluster within 0.005 of the total), max 1000";
/// empty for methods without a cut.
std::string cutSummary(const nlohmann::json& settings) {
    if (!settings.is_object() || !settings.contains("threshold")) return "";
    char buf[256];
    const std::string rule = settings.value("stop_rule", "");
    std::string line;
    std::snprintf(buf, sizeof buf, "  cut: threshold %g, rule %s", settings.value("threshold", 0.0),
                  rule.c_str());
    line = buf;
    if (settings.contains("cluster_threshold")) {
        std::snprintf(buf, sizeof buf, " (each cluster within %g of the total",
                      settings.value("cluster_threshold", 0.0));
        line += buf;
        if (settings.contains("cluster_threshold_one_gather_point")) {
            std::snprintf(buf, sizeof buf, "; %g in pixels of one gather point",
                          settings.value("cluster_threshold_one_gather_point", 0.0));
            line += buf;
        }
        line += ")";
    }
    const int maxCut = settings.value("max_cut", 0);
    line += maxCut > 0 ? ", max " + std::to_string(maxCut) : ", no cap";
    return line;
}

nlohmann::json optionsJson(const RenderArgs& a) {
    nlohmann::json j;
    j["method"] = a.method;
    j["width"] = a.width;
    j["height"] = a.height;
    j["spp"] = a.spp;
    j["camera"] = a.camera;
    j["aperture"] = a.aperture;
    if (a.time) j["time"] = *a.time;
    if (a.frame) j["frame"] = *a.frame;
    j["fps"] = a.fps;
    j["animation"] = a.animation;
    j["shutter"] = a.shutter;
    j["time_instants"] = a.timeInstants;
    j["motion_steps"] = a.motionSteps;
    j["focus_distance"] = a.focusDistance;
    j["scene_index"] = a.sceneIndex;
    j["area_samples"] = a.areaSamples;
    j["env"] = a.env;
    j["env_intensity"] = a.envIntensity;
    j["env_rotate"] = a.envRotate;
    j["env_samples"] = a.envSamples;
    j["indirect"] = a.indirect;
    j["indirect_depth"] = a.indirectDepth;
    j["indirect_clamp"] = a.indirectClamp;
    j["seed"] = a.seed;
    j["filter"] = a.filter;
    j["crop"] = a.crop;
    j["threshold"] = a.algo.threshold;
    if (a.algo.maxCut >= 0) j["max_cut"] = a.algo.maxCut;  // else the method's (its settings)
    j["stop_rule"] = a.stopRule;
    return j;
}

/// Copy of img without the named channel.
image::Image withoutChannel(const image::Image& img, const std::string& name) {
    const int drop = img.channelIndex(name);
    std::vector<std::string> channels;
    for (int c = 0; c < img.numChannels(); ++c)
        if (c != drop) channels.push_back(img.channels[c]);
    image::Image out = image::Image::make(img.displayWindow, img.dataWindow, channels);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0, o = 0; c < img.numChannels(); ++c)
                if (c != drop) out.at(x, y, o++) = img.at(x, y, c);
    return out;
}

/// False-colour map of one channel with a legend from 0 to its maximum.
void writeHeatmap(const std::string& path, const image::Image& img, const std::string& channel) {
    const int c = img.channelIndex(channel);
    std::vector<float> values(static_cast<size_t>(img.width()) * img.height());
    float vmax = 0.f;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            float v = img.at(x, y, c);
            values[static_cast<size_t>(y) * img.width() + x] = v;
            vmax = std::max(vmax, v);
        }
    int h = 0;
    char label[32];
    std::snprintf(label, sizeof label, "%.0f", vmax);
    auto rgb = image::heatmapWithLegend(values, img.width(), img.height(), std::max(vmax, 1.f),
                                        label, "", &h);
    image::writePngDisplay(path, img.width(), h, rgb);
    log::info("heatmap of " + channel + ": 0 (black) to " + label + " (white): " + path);
}

int runRender(const RenderArgs& a) {
    const auto tStart = Clock::now();
    log::setQuiet(a.quiet);

    // Choose the integrator first: a misspelt method fails before any work.
    const auto table = app::integratorTable();
    const integrator::IntegratorEntry* entry = nullptr;
    for (const auto& e : table)
        if (e.name == a.method) entry = &e;
    if (!entry) {
        std::string names;
        for (const auto& e : table) names += (names.empty() ? "" : ", ") + e.name;
        throw Error("--method " + a.method + ": unknown method (available: " + names + ")");
    }
    if (a.spp < 1) throw Error("--spp must be at least 1");
    integrator::IntegratorOptions algo = a.algo;
    algo.stopRule = integrator::parseStopRule(a.stopRule);
    if (!(a.aperture >= 0.f)) throw Error("--aperture must be >= 0");
    if (!(a.focusDistance >= 0.f)) throw Error("--focus-distance must be >= 0");
    if (a.areaSamples < 0) throw Error("--area-samples must be >= 0");
    if (a.envSamples < 0) throw Error("--env-samples must be >= 0");
    if (a.indirect < 0) throw Error("--indirect must be >= 0");
    if (a.indirectDepth < 1) throw Error("--indirect-depth must be >= 1");
    if (!(a.indirectClamp >= 0.f)) throw Error("--indirect-clamp must be >= 0");
    if (!a.crop.empty() && a.crop.size() != 4) throw Error("--crop takes X0 Y0 X1 Y1");
    gather::GatherOptions gopts;
    gopts.spp = a.spp;
    gopts.filter = gather::parseFilter(a.filter);
    gopts.seed = a.seed;
    integrator::DriverOptions dopts;
    dopts.aovs = integrator::parseAovs(a.aov);
    // The heatmap needs the cut sizes; render them as a channel and drop it afterwards if the
    // user did not ask for it in the EXR.
    bool addedCutChannel = false;
    if (!a.heatmap.empty() && std::find(dopts.aovs.begin(), dopts.aovs.end(),
                                        integrator::Aov::CutSize) == dopts.aovs.end()) {
        dopts.aovs.push_back(integrator::Aov::CutSize);
        addedCutChannel = true;
    }
    checkWritableTarget(a.heatmap, "--heatmap");
    dopts.progress = !a.quiet;
    checkWritableTarget(a.output, "-o");
    checkWritableTarget(a.png, "--png");
    checkWritableTarget(a.stats, "--stats");

    RenderStats stats;
    stats.scene = a.scene;
    stats.method = a.method;
    stats.seed = a.seed;
    stats.spp = a.spp;

    // Load.
    auto t0 = Clock::now();
    scene::LoadOptions lopts;
    lopts.sceneIndex = a.sceneIndex;
    scene::SceneDesc desc = scene::loadGltf(a.scene, lopts);
    // Frame time: --time T, or --frame F at --fps R (T = F / R). Animations play at that time:
    // all of them, or the one --animation picks.
    if (a.time && a.frame) throw Error("--time and --frame exclude each other");
    if (!(a.fps > 0.f)) throw Error("--fps must be > 0");
    if (!(a.shutter >= 0.f)) throw Error("--shutter must be >= 0");
    if (a.timeInstants < 0 || a.timeInstants > 4096)
        throw Error("--time-instants must be between 1 and 4096");
    // Embree 3 allows at most 129 time steps per geometry.
    if (a.motionSteps < 0 || a.motionSteps == 1 || a.motionSteps > 129)
        throw Error("--motion-steps must be between 2 and 129 (Embree's time step limit)");
    const float frameTime = a.time ? *a.time : (a.frame ? *a.frame / a.fps : 0.f);
    int animationIndex = -1;
    if (!a.animation.empty()) animationIndex = scene::findAnimation(desc, a.animation);
    if (!desc.animations.empty()) scene::applyAnimations(desc, frameTime, animationIndex);
    stats.timeLoad = secondsSince(t0);

    // Build: freeze the scene, resolve the camera, make light points, prepare the integrator.
    t0 = Clock::now();
    std::unique_ptr<render::Environment> env;
    if (!a.env.empty()) {
        render::EnvironmentOptions eo;
        eo.file = a.env;
        eo.intensity = a.envIntensity;
        eo.rotateDegrees = a.envRotate;
        env = render::Environment::load(eo);
    }
    // Motion blur: the shutter is open for `shutter` frame intervals centred on the frame time,
    // split into K instants t_k = T + (S / fps)((k + 1/2)/K − 1/2); the scene is posed at each.
    std::vector<std::vector<scene::NodeInstance>> instantPoses, stepPoses;
    if (a.shutter > 0.f && desc.animations.empty())
        log::warn(a.scene + ": --shutter has no effect: the scene has no animations");
    if (a.shutter > 0.f && !desc.animations.empty()) {
        const int K = a.timeInstants > 0 ? a.timeInstants : 8;
        const float open = a.shutter / a.fps;
        auto instantTime = [&](float k) {
            return frameTime + open * ((k + 0.5f) / static_cast<float>(K) - 0.5f);
        };
        for (int k = 0; k < K; ++k)
            instantPoses.push_back(
                scene::flattenNodesAt(desc, instantTime(float(k)), animationIndex));
        // Embree time steps of moving meshes: M poses spread evenly from the first instant to
        // the last (by default the instants themselves, up to Embree's 129).
        const int M = a.motionSteps > 0 ? a.motionSteps : std::min(K, 129);
        if (K > 1 && M != K)
            for (int s = 0; s < M; ++s)
                stepPoses.push_back(scene::flattenNodesAt(
                    desc, instantTime(float(K - 1) * float(s) / float(M - 1)), animationIndex));
    }
    auto rs = render::RenderScene::build(desc, std::move(env),
                                         instantPoses.empty() ? nullptr : &instantPoses,
                                         stepPoses.empty() ? nullptr : &stepPoses);
    render::CameraOptions copts;
    copts.select = a.camera;
    copts.width = a.width;
    copts.height = a.height;
    copts.lensRadius = a.aperture;
    copts.focusDistance = a.focusDistance;
    render::Camera camera = render::resolveCamera(desc, rs->bounds(), copts);
    if (!instantPoses.empty()) render::setCameraMotion(camera, instantPoses);
    image::Window window{0, 0, camera.width, camera.height};
    if (!a.crop.empty()) {
        window = {a.crop[0], a.crop[1], a.crop[2], a.crop[3]};
        if (window.x0 < 0 || window.y0 < 0 || window.x1 > camera.width ||
            window.y1 > camera.height || window.x0 >= window.x1 || window.y0 >= window.y1)
            throw Error("--crop " + std::to_string(window.x0) + " " + std::to_string(window.y0) +
                        " " + std::to_string(window.x1) + " " + std::to_string(window.y1) +
                        ": must satisfy 0 <= X0 < X1 <= " + std::to_string(camera.width) +
                        " and 0 <= Y0 < Y1 <= " + std::to_string(camera.height));
    }
    dopts.window = window;
    light::LightPointOptions lpo;
    lpo.areaSamples = a.areaSamples;
    lpo.envSamples = a.envSamples;
    lpo.indirect = a.indirect;
    lpo.indirectDepth = a.indirectDepth;
    lpo.indirectClamp = a.indirectClamp;
    lpo.seed = a.seed;
    const light::LightPoints lights = light::makeLightPoints(*rs, lpo);
    if (lights.size() == 0)
        log::warn(a.scene + ": the scene has no lights and no emitters; only emission is seen");
    auto integ = entry->make(algo);
    integrator::RenderContext ctx{*rs, camera, lights, gopts, a.seed};
    integ->prepare(ctx);
    stats.timeBuild = secondsSince(t0);
    stats.width = camera.width;
    stats.height = camera.height;
    stats.cropX0 = window.x0;
    stats.cropY0 = window.y0;
    stats.cropX1 = window.x1;
    stats.cropY1 = window.y1;
    stats.lightPoints = lights.size();
    stats.pixels = static_cast<uint64_t>(window.width()) * window.height();
    stats.threads = static_cast<int>(
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    log::info(a.scene + ": " + std::to_string(rs->meshes().size()) + " meshes, " +
              std::to_string(lights.omni.size()) + " omni + " +
              std::to_string(lights.oriented.size()) + " oriented + " +
              std::to_string(lights.directional.size()) + " directional light points; " +
              std::to_string(camera.width) + "x" + std::to_string(camera.height) + ", " +
              std::to_string(a.spp) + " spp, method " + a.method);

    // Render.
    t0 = Clock::now();
    image::Image img = integrator::renderImage(ctx, *integ, dopts, &stats.totals);
    stats.timeRender = secondsSince(t0);
    stats.timeTotal = secondsSince(tStart);

    if (!a.heatmap.empty()) {
        writeHeatmap(a.heatmap, img, "cutsize");
        if (addedCutChannel) img = withoutChannel(img, "cutsize");
    }

    // Write. The EXR carries the options and statistics; every file is written atomically.
    nlohmann::json statsJson = stats.toJson();
    statsJson["settings"] = integ->settings();
    image::Metadata meta;
    meta["mdlc:scene"] = a.scene;
    meta["mdlc:method"] = a.method;
    meta["mdlc:options"] = optionsJson(a).dump();
    meta["mdlc:stats"] = statsJson.dump();
    meta["Software"] = "mdlc";
    image::writeExr(a.output, img, meta);
    if (!a.png.empty()) {
        image::DisplayOptions d;
        d.ocioConfig = a.ocioConfig;
        d.display = a.display;
        d.view = a.view;
        d.exposure = a.exposure;
        image::writePngPreview(a.png, img, d);
    }
    if (!a.stats.empty()) image::writeFileAtomic(a.stats, statsJson.dump(2) + "\n");
    log::info(stats.summary());
    if (const std::string cut = cutSummary(statsJson["settings"]); !cut.empty()) log::info(cut);
    log::info("wrote " + a.output + (a.png.empty() ? "" : ", " + a.png) +
              (a.stats.empty() ? "" : ", " + a.stats));
    return 0;
}

struct CompareArgs {
    std::string test, reference, errorMap, json;
    double tolerance = 0.02, floor = 1e-3;
    float mapMax = 0.1f;
};

int runCompare(const CompareArgs& a) {
    image::Metadata mt, mr;
    image::Image test = image::readImage(a.test, &mt);
    image::Image ref = image::readImage(a.reference, &mr);
    image::CompareOptions o;
    o.relTolerance = a.tolerance;
    o.absFloor = a.floor;
    image::CompareResult r = image::compareImages(test, ref, o);
    nlohmann::json j = r.toJson();
    j["test"] = a.test;
    j["reference"] = a.reference;
    j["tolerance"] = a.tolerance;
    j["floor"] = a.floor;
    // Speed ratio when both images carry mdlc statistics.
    try {
        auto st = nlohmann::json::parse(mt.at("mdlc:stats"));
        auto sr = nlohmann::json::parse(mr.at("mdlc:stats"));
        double tt = st.at("time_render_s"), trf = sr.at("time_render_s");
        j["time_render_s"] = {{"test", tt}, {"reference", trf}};
        if (tt > 0) j["speedup"] = trf / tt;
        j["shadow_rays"] = {{"test", st.at("shadow_rays")}, {"reference", sr.at("shadow_rays")}};
    } catch (const std::exception&) {
    }
    char line[512];
    std::snprintf(line, sizeof line,
                  "%d pixels: %.2f%% within %.3g (floor %.3g); max rel error %.4g, mean %.4g, "
                  "rmse %.4g; 50%% of pixels within %.4g, 99%% within %.4g",
                  r.pixels, 100.0 * r.fractionWithin(), a.tolerance, a.floor, r.maxRelError,
                  r.meanRelError, r.rmse, r.relErrorP50, r.relErrorP99);
    std::cout << line << "\n";
    if (j.contains("speedup")) {
        std::snprintf(line, sizeof line, "render time %.3fs vs %.3fs reference: %.1fx",
                      j["time_render_s"]["test"].get<double>(),
                      j["time_render_s"]["reference"].get<double>(), j["speedup"].get<double>());
        std::cout << line << "\n";
    }
    if (!a.errorMap.empty()) {
        const int w = std::min(test.dataWindow.x1, ref.dataWindow.x1) -
                      std::max(test.dataWindow.x0, ref.dataWindow.x0);
        const int h = std::min(test.dataWindow.y1, ref.dataWindow.y1) -
                      std::max(test.dataWindow.y0, ref.dataWindow.y0);
        int outH = 0;
        char label[32];
        std::snprintf(label, sizeof label, "%g", a.mapMax);
        auto rgb = image::heatmapWithLegend(r.relErrorMap, w, h, a.mapMax, label, "", &outH);
        image::writePngDisplay(a.errorMap, w, outH, rgb);
        std::cout << "error map (relative error, 0 to " << a.mapMax << " left to right in the "
                  << "legend): " << a.errorMap << "\n";
    }
    if (!a.json.empty()) image::writeFileAtomic(a.json, j.dump(2) + "\n");
    return 0;
}

// ---- make-sky: an analytic lat-long sky (render/sky.h) written as an EXR -----------------------

struct SkyArgs {
    std::string output;
    int width = 512, height = 256;
    render::SkyOptions sky;
    std::vector<float> sunColor, zenith, horizon, ground;  // R G B when given
};

int runMakeSky(const SkyArgs& a) {
    render::SkyOptions o = a.sky;
    auto colour = [](const std::vector<float>& v, Rgb& c) {
        if (v.size() == 3) c = Rgb(v[0], v[1], v[2]);
    };
    colour(a.sunColor, o.sunColor);
    colour(a.zenith, o.zenith);
    colour(a.horizon, o.horizon);
    colour(a.ground, o.ground);
    const image::Window win{0, 0, a.width, a.height};
    std::vector<float> rgb = render::makeSky(o, a.width, a.height);
    image::Image img = image::Image::make(win, win, {"R", "G", "B"});
    img.pixels = std::move(rgb);
    auto num = [](float v) {  // 6 significant digits: 0.3, not 0.30000001192092896
        char b[32];
        std::snprintf(b, sizeof b, "%.6g", static_cast<double>(v));
        return nlohmann::json::parse(b);
    };
    auto arr = [&](const Rgb& c) { return nlohmann::json::array({num(c.r), num(c.g), num(c.b)}); };
    nlohmann::json j = {{"sun_elevation", num(o.sunElevation)},
                        {"sun_azimuth", num(o.sunAzimuth)},
                        {"sun_size", num(o.sunSize)},
                        {"sun_intensity", num(o.sunIntensity)},
                        {"sun_color", arr(o.sunColor)},
                        {"zenith", arr(o.zenith)},
                        {"horizon", arr(o.horizon)},
                        {"ground", arr(o.ground)},
                        {"glow", num(o.glow)},
                        {"sky_intensity", num(o.skyIntensity)}};
    image::Metadata meta;
    meta["mdlc:sky"] = j.dump();
    meta["Software"] = "mdlc make-sky";
    image::writeExr(a.output, img, meta);
    log::info("wrote " + a.output + " (" + std::to_string(a.width) + "x" +
              std::to_string(a.height) + " lat-long sky)");
    return 0;
}

}  // namespace

int runCli(int argc, char** argv) {
    CLI::App app{"mdlc: a many-lights renderer (multidimensional lightcuts)", "mdlc"};
    app.require_subcommand(1);
    RenderArgs a;
    auto* render = app.add_subcommand("render", "render a glTF 2.0 scene to an EXR image");
    render->add_option("scene", a.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    render->add_option("-o,--output", a.output, "output EXR image (32-bit float, linear)")
        ->required();
    render->add_option("--png", a.png, "also write an 8-bit PNG preview through OpenColorIO");
    render->add_option("--stats", a.stats, "write run statistics as JSON");
    render->add_option("--method", a.method, "integrator (see `mdlc methods`)")
        ->capture_default_str();
    render->add_option("--width", a.width,
                       "image width (default 512, or from the height and "
                       "the camera's aspect ratio)");
    render->add_option("--height", a.height,
                       "image height (default from the width and the "
                       "camera's aspect ratio, else 4:3)");
    render->add_option("--spp", a.spp, "gather points (camera samples) per pixel")
        ->capture_default_str();
    render->add_option("--camera", a.camera, "camera by name or index (default: the first)");
    render
        ->add_option("--aperture", a.aperture,
                     "thin-lens radius in scene units (0 = pinhole; depth of field)")
        ->capture_default_str();
    render->add_option("--focus-distance", a.focusDistance,
                       "distance of the plane in focus (default: to the scene's centre)");
    render->add_option("--time", a.time, "frame time in seconds on the file's animation timeline");
    render->add_option("--frame", a.frame, "frame number; the time is FRAME / FPS");
    render->add_option("--fps", a.fps, "frames per second for --frame")->capture_default_str();
    render
        ->add_option("--shutter", a.shutter,
                     "motion blur: shutter open for this many frame intervals, centred on the "
                     "frame time (0 = none)")
        ->capture_default_str();
    render
        ->add_option("--time-instants", a.timeInstants,
                     "motion blur: instants the shutter is split into (default 8)")
        ->capture_default_str();
    render
        ->add_option("--motion-steps", a.motionSteps,
                     "motion blur: Embree time steps of moving meshes, spread over the "
                     "instants (default: one per instant, at most 129)")
        ->capture_default_str();
    render->add_option("--animation", a.animation,
                       "play only this animation (name or index; default: all)");
    render->add_option("--scene-index", a.sceneIndex, "glTF scene index (default: the file's)");
    render
        ->add_option("--area-samples", a.areaSamples,
                     "light points sampled on emissive triangles, shared by power")
        ->capture_default_str();
    render->add_option("--env", a.env,
                       "HDR environment, a lat-long image (EXR, HDR): background and light");
    render->add_option("--env-intensity", a.envIntensity, "environment radiance scale")
        ->capture_default_str();
    render->add_option("--env-rotate", a.envRotate, "environment rotation about +Y, degrees")
        ->capture_default_str();
    render
        ->add_option("--env-samples", a.envSamples,
                     "directional light points sampled from the environment")
        ->capture_default_str();
    render
        ->add_option("--indirect", a.indirect,
                     "light paths traced from the emitters for indirect light, each leaving up to "
                     "--indirect-depth virtual point lights (0 = direct light only)")
        ->capture_default_str();
    render->add_option("--indirect-depth", a.indirectDepth, "bounces of indirect light")
        ->capture_default_str();
    render
        ->add_option("--indirect-clamp", a.indirectClamp,
                     "VPL distance clamp, fraction of the scene diagonal")
        ->capture_default_str();
    render->add_option("--seed", a.seed, "seed of every random choice")->capture_default_str();
    render->add_option("--threads", a.threads, "worker threads (0 = all cores)")
        ->capture_default_str();
    render->add_option("--crop", a.crop, "render only pixels X0..X1-1, Y0..Y1-1")
        ->expected(4)
        ->type_name("X0 Y0 X1 Y1");
    render->add_option("--filter", a.filter, "pixel filter: box or gaussian")
        ->capture_default_str();
    render->add_option("--aov", a.aov, "extra EXR channels, comma-separated: cutsize,rays,pairs");
    render->add_option("--heatmap", a.heatmap,
                       "write a false-colour PNG of the cut size per pixel, with a legend");
    render->add_option("--exposure", a.exposure, "PNG preview exposure in stops")
        ->capture_default_str();
    render->add_option("--ocio-config", a.ocioConfig,
                       "OpenColorIO config for the PNG (default: $OCIO, else built-in sRGB)");
    render->add_option("--display", a.display, "OCIO display for the PNG (default: the config's)");
    render->add_option("--view", a.view, "OCIO view for the PNG (default: the display's)");
    render
        ->add_option("--threshold", a.algo.threshold,
                     "relative error target of a pixel for the cut methods (see --stop-rule)")
        ->capture_default_str();
    render
        ->add_option("--max-cut", a.algo.maxCut,
                     "largest cut: per gather point for lightcuts (default 1000), per pixel for "
                     "mdlc (default 10000); 0 = none")
        ->check(CLI::Range(0, std::numeric_limits<int>::max()));
    render
        ->add_option("--stop-rule", a.stopRule,
                     "pixel: stop when every cluster bound <= a fraction of threshold x "
                     "estimate (1/4 for lightcuts, 1/8 for mdlc at several samples), so that "
                     "pixels are within the "
                     "threshold; max: <= threshold x estimate (the paper's Weber test); rss: "
                     "when the root-sum-square of the bounds is <= threshold x estimate")
        ->capture_default_str();
    render->add_flag("-q,--quiet", a.quiet, "no progress or summary (warnings still show)");

    auto* methods = app.add_subcommand("methods", "list the available integrators");

    CompareArgs ca;
    auto* compare = app.add_subcommand(
        "compare", "compare an image with a reference: error statistics, error map, speed-up");
    compare->add_option("test", ca.test, "the image to check (EXR)")->required();
    compare->add_option("reference", ca.reference, "the reference (EXR), e.g. --method brute")
        ->required();
    compare->add_option("--tolerance", ca.tolerance, "relative tolerance per channel")
        ->capture_default_str();
    compare->add_option("--floor", ca.floor, "absolute error always accepted (near-black pixels)")
        ->capture_default_str();
    compare->add_option("--error-map", ca.errorMap, "write a false-colour relative-error PNG");
    compare->add_option("--error-map-max", ca.mapMax, "relative error shown as white")
        ->capture_default_str();
    compare->add_option("--json", ca.json, "write the statistics as JSON");

    SkyArgs sa;
    auto* makeSky = app.add_subcommand(
        "make-sky", "write an analytic lat-long sky (gradient, ground, sun disk) as an EXR");
    makeSky->add_option("output", sa.output, "output EXR (environment map for --env)")->required();
    makeSky->add_option("--width", sa.width, "map width")->capture_default_str();
    makeSky->add_option("--height", sa.height, "map height")->capture_default_str();
    makeSky->add_option("--sun-elevation", sa.sky.sunElevation, "degrees above the horizon")
        ->capture_default_str();
    makeSky->add_option("--sun-azimuth", sa.sky.sunAzimuth, "degrees from +Z toward +X")
        ->capture_default_str();
    makeSky->add_option("--sun-size", sa.sky.sunSize, "sun angular diameter, degrees")
        ->capture_default_str();
    makeSky
        ->add_option("--sun-intensity", sa.sky.sunIntensity,
                     "sun irradiance at normal incidence (x sun colour; 0 = no sun)")
        ->capture_default_str();
    makeSky->add_option("--sun-color", sa.sunColor, "sun colour (R G B)")
        ->expected(3)
        ->type_name("FLOAT");
    makeSky->add_option("--zenith", sa.zenith, "sky radiance straight up (R G B)")
        ->expected(3)
        ->type_name("FLOAT");
    makeSky->add_option("--horizon", sa.horizon, "sky radiance at the horizon (R G B)")
        ->expected(3)
        ->type_name("FLOAT");
    makeSky->add_option("--ground", sa.ground, "radiance below the horizon (R G B)")
        ->expected(3)
        ->type_name("FLOAT");
    makeSky->add_option("--glow", sa.sky.glow, "circumsolar glow radiance (x sun colour)")
        ->capture_default_str();
    makeSky->add_option("--sky-intensity", sa.sky.skyIntensity, "scale of zenith, horizon, ground")
        ->capture_default_str();

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "mdlc: error: " << e.what() << "\n"
                  << "Run with --help for more information.\n";
        return 2;
    }

    if (methods->parsed()) {
        for (const auto& e : mdlc::app::integratorTable())
            std::cout << e.name << "\t" << e.description << "\n";
        return 0;
    }
    try {
        if (compare->parsed()) return runCompare(ca);
        if (makeSky->parsed()) return runMakeSky(sa);
        std::unique_ptr<tbb::global_control> threads;
        if (a.threads < 0) throw Error("--threads must be >= 0");
        if (a.threads > 0)
            threads = std::make_unique<tbb::global_control>(
                tbb::global_control::max_allowed_parallelism, static_cast<size_t>(a.threads));
        return runRender(a);
    } catch (const std::exception& e) {
        log::error(e.what());
        return 1;
    }
}
