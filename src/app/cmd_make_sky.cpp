// mdlc make-sky: an analytic lat-long sky (render/sky.h) written as an EXR.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "app/commands.h"
#include "app/render_options.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "core/memory.h"
#include "image/image_io.h"
#include "render/sky.h"

#include <nlohmann/json.hpp>

namespace mdlc::app {

namespace {

struct SkyArgs {
    std::string output;
    int width = 512, height = 256;
    render::SkyOptions sky;
    std::vector<float> sunColor, zenith, horizon, ground;  // R G B when given
};

int runMakeSky(const SkyArgs& a) {
    installCancelHandlers(CancelMode::Immediate);  // nothing polls; see cmd_compare.cpp
    // The map and its copy for the writer, RGB floats.
    const double bytes = 2.0 * 3.0 * 4.0 * a.width * static_cast<double>(a.height);
    std::string source;
    const double usable = static_cast<double>(usableMemoryBytes(&source));
    if (usable > 0 && bytes > usable)
        throw Error("--width " + std::to_string(a.width) + " --height " + std::to_string(a.height) +
                    ": the map needs " + formatBytes(bytes) + ", " + source + " " +
                    formatBytes(usable));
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

Command addMakeSkyCommand(CLI::App& app) {
    auto args = std::make_shared<SkyArgs>();
    SkyArgs& sa = *args;
    auto* makeSky = app.add_subcommand(
        "make-sky", "write an analytic lat-long sky (gradient, ground, sun disk) as an EXR");
    makeSky->add_option("output", sa.output, "output EXR (environment map for --env)")
        ->required()
        ->check(fileExtension(".exr", "an OpenEXR image"));
    makeSky->add_option("--width", sa.width, "map width")
        ->capture_default_str()
        ->check(integerIn(1, kMaxImageSide));
    makeSky->add_option("--height", sa.height, "map height")
        ->capture_default_str()
        ->check(integerIn(1, kMaxImageSide));
    makeSky->add_option("--sun-elevation", sa.sky.sunElevation, "degrees above the horizon")
        ->capture_default_str()
        ->check(realIn(-90, 90));
    makeSky->add_option("--sun-azimuth", sa.sky.sunAzimuth, "degrees from +Z toward +X")
        ->capture_default_str()
        ->check(finiteReal());
    makeSky->add_option("--sun-size", sa.sky.sunSize, "sun angular diameter, degrees")
        ->capture_default_str()
        ->check(realIn(0, 180));
    makeSky
        ->add_option("--sun-intensity", sa.sky.sunIntensity,
                     "sun irradiance at normal incidence (x sun colour; 0 = no sun)")
        ->capture_default_str()
        ->check(realAtLeast(0));
    makeSky->add_option("--sun-color", sa.sunColor, "sun colour (R G B)")
        ->expected(3)
        ->type_name("FLOAT")
        ->check(realAtLeast(0));
    makeSky->add_option("--zenith", sa.zenith, "sky radiance straight up (R G B)")
        ->expected(3)
        ->type_name("FLOAT")
        ->check(realAtLeast(0));
    makeSky->add_option("--horizon", sa.horizon, "sky radiance at the horizon (R G B)")
        ->expected(3)
        ->type_name("FLOAT")
        ->check(realAtLeast(0));
    makeSky->add_option("--ground", sa.ground, "radiance below the horizon (R G B)")
        ->expected(3)
        ->type_name("FLOAT")
        ->check(realAtLeast(0));
    makeSky->add_option("--glow", sa.sky.glow, "circumsolar glow radiance (x sun colour)")
        ->capture_default_str()
        ->check(realAtLeast(0));
    makeSky->add_option("--sky-intensity", sa.sky.skyIntensity, "scale of zenith, horizon, ground")
        ->capture_default_str()
        ->check(realAtLeast(0));

    return {makeSky, [args] { return runMakeSky(*args); }};
}

}  // namespace mdlc::app
