// mdlc compare: error statistics of an image against a reference, an error map and the
// speed-up when both carry mdlc statistics.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "app/commands.h"
#include "app/render_options.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "image/annotate.h"
#include "image/compare.h"
#include "image/image_io.h"
#include "integrator/cut_rule.h"

#include <nlohmann/json.hpp>

namespace mdlc::app {

namespace {

struct CompareArgs {
    std::string test, reference, errorMap, json, stddev;
    double tolerance = 0.02, floor = 1e-3, lit = 0.0;
    float mapMax = 0.1f;
};

int runCompare(const CompareArgs& a) {
    // Nothing here polls a stop flag and nothing needs finishing: a signal removes the
    // temporary files and exits at once (core/cancel.h).
    installCancelHandlers(CancelMode::Immediate);
    if (!a.errorMap.empty()) image::requirePngSupport();
    image::Metadata mt, mr;
    image::Image test = image::readImage(a.test, &mt);
    image::Image ref = image::readImage(a.reference, &mr);
    image::CompareOptions o;
    o.relTolerance = a.tolerance;
    o.absFloor = a.floor;
    o.litFraction = a.lit;
    o.stddevChannel = a.stddev;
    o.stddevZ = integrator::kVarianceZ;  // the variance rule's z, so the two agree
    image::CompareResult r = image::compareImages(test, ref, o);
    nlohmann::json j = r.toJson();
    j["test"] = a.test;
    j["reference"] = a.reference;
    j["tolerance"] = a.tolerance;
    j["floor"] = a.floor;
    j["lit_fraction"] = a.lit;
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
    if (a.lit > 0) {
        std::snprintf(line, sizeof line,
                      "(the lit pixels only: reference luminance at least %.3g, %g x its mean)",
                      r.litLuminance, a.lit);
        std::cout << line << "\n";
    }
    if (r.hasStddev) {
        std::snprintf(line, sizeof line,
                      "%.2f%% of pixels within %.4g x their %s of the reference's luminance; "
                      "median |error| / %s %.3g (0.674 for normal errors of that deviation)",
                      100.0 * r.fractionWithinStddev(), o.stddevZ, a.stddev.c_str(),
                      a.stddev.c_str(), r.medianErrorOverStddev);
        std::cout << line << "\n";
        j["stddev_channel"] = a.stddev;
        j["stddev_z"] = o.stddevZ;
    }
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

}  // namespace

Command addCompareCommand(CLI::App& app) {
    auto args = std::make_shared<CompareArgs>();
    CompareArgs& ca = *args;
    auto* compare = app.add_subcommand(
        "compare", "compare an image with a reference: error statistics, error map, speed-up");
    compare->add_option("test", ca.test, "the image to check (EXR)")
        ->required()
        ->check(CLI::ExistingFile);
    compare->add_option("reference", ca.reference, "the reference (EXR), e.g. --method brute")
        ->required()
        ->check(CLI::ExistingFile);
    compare->add_option("--tolerance", ca.tolerance, "relative tolerance per channel")
        ->capture_default_str()
        ->check(realAtLeast(0));
    compare->add_option("--floor", ca.floor, "absolute error always accepted (near-black pixels)")
        ->capture_default_str()
        ->check(realAtLeast(0));
    compare
        ->add_option("--lit", ca.lit,
                     "count only the pixels whose reference luminance is at least this "
                     "fraction of the reference's mean (e.g. 0.5: the lit pixels of a scene "
                     "whose shadows are black); 0 = every pixel")
        ->capture_default_str()
        ->check(realAtLeast(0));
    compare->add_option("--error-map", ca.errorMap, "write a false-colour relative-error PNG")
        ->check(fileExtension(".png", "a PNG error map"));
    compare->add_option("--error-map-max", ca.mapMax, "relative error shown as white")
        ->capture_default_str()
        ->check(realAbove(0));
    compare->add_option("--stddev", ca.stddev,
                        "the test image's channel of each pixel's estimated standard deviation "
                        "(e.g. stddev, from --aov stddev): how often the luminance error is "
                        "within 2.576 x it");
    compare->add_option("--json", ca.json, "write the statistics as JSON")
        ->check(fileExtension(".json", "JSON"));

    return {compare, [args] { return runCompare(*args); }};
}

}  // namespace mdlc::app
