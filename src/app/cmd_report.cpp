// mdlc report: renders several methods from one frame, compares them with a reference and
// writes the images, report.json and a self-contained report.html (job/report.h). Takes the
// same render options as `mdlc render` (app/render_options.h).

#include <chrono>
#include <set>

#include "app/commands.h"
#include "app/integrators.h"
#include "app/render_options.h"
#include "core/error.h"
#include "core/log.h"
#include "image/image_io.h"
#include "job/frames.h"
#include "job/report.h"
#include "job/report_frames.h"
#include "job/resources.h"
#include "scene/gltf_loader.h"

namespace mdlc::app {

namespace {

struct ReportArgs {
    RenderArgs render;
    std::string methods;
    std::string frames;  ///< --frames: a report per frame and a summary over the range
    job::ReportOptions report;
};

job::ReportOptions reportOptions(const ReportArgs& a) {
    job::ReportOptions o = a.report;
    o.job = jobOptions(a.render);  // the shared options; the method and its options are per method
    o.job.render.options = {};
    o.job.render.aovs = {};
    o.display = a.render.out.display;
    o.methods = splitList(a.methods);
    if (o.methods.empty())
        for (const auto& m : methodTable().all())
            if (m.name != o.reference) o.methods.push_back(m.name);
    // Each method takes the given options it declares; one no method declares is warned about.
    std::set<std::string> used, unused;
    for (const std::string& name : o.methods) {
        const integrator::MethodInfo* m = methodTable().find(name);
        if (!m) continue;  // job::checkReport names it
        std::vector<std::string> undeclared;
        o.methodOptions[name] = givenMethodOptions(a.render, *m, &undeclared);
        for (const auto& [opt, v] : o.methodOptions[name].values()) used.insert(opt);
        unused.insert(undeclared.begin(), undeclared.end());
    }
    for (const std::string& opt : unused)
        if (!used.count(opt)) log::warn("--" + opt + " has no effect with any of the methods");
    // The threshold the share of pixels over it is counted at: the render's --threshold.
    auto it = a.render.methodFlags.find("threshold");
    if (it != a.render.methodFlags.end() && it->second->count() > 0) {
        try {
            o.threshold = std::stod(a.render.methodOptions.at("threshold"));
        } catch (const std::exception&) {
            throw Error("--threshold " + a.render.methodOptions.at("threshold") + ": not a number");
        }
    }
    return o;
}

int runReport(ReportArgs& a) {
    using Clock = std::chrono::steady_clock;
    log::setQuiet(a.render.quiet);
    const auto threads = threadLimit(a.render.threads);
    // Everything that can be checked (the methods, their options, the reference, the output
    // folder) is checked before the scene is loaded.
    const job::ReportOptions o = reportOptions(a);
    job::checkReport(o, methodTable());
    if (!a.frames.empty()) job::parseFrames(a.frames);  // a bad range fails before loading
    // The memory of the largest method's request (each is rendered, kept and compared).
    for (const std::string& name : o.methods) {
        job::RenderOptions ro = o.job;
        ro.render.method = name;
        job::checkMemory(ro, methodTable(), 0);
    }
    checkDisplay(o.display);  // every report writes previews
    image::requirePngSupport();
    warnIneffective(a.render, !a.frames.empty());
    const auto t0 = Clock::now();
    scene::LoadOptions lopts;
    lopts.sceneIndex = a.render.sceneIndex;
    const scene::SceneDesc desc = scene::loadGltf(a.render.scene, lopts);
    log::info("report: loaded " + a.render.scene + " in " +
              std::to_string(std::chrono::duration<double>(Clock::now() - t0).count()) + " s");
    if (!a.frames.empty()) {
        job::runFramesReport(desc, o, job::parseFrames(a.frames), methodTable());
        return 0;
    }
    const job::Report r = job::runReport(desc, o, methodTable());
    for (const job::ReportEntry& e : r.methods) {
        char line[256];
        std::snprintf(line, sizeof line,
                      "%-10s %8.3f s  %6.1fx  %8.1f rays/px  relMSE %.3g  p99 %.3g  over %.2f%%",
                      e.method.c_str(), e.metrics.timeRender, e.metrics.speedup,
                      e.metrics.raysPerPixel, e.metrics.relMse, e.metrics.relErrorP99,
                      100.0 * e.metrics.fractionOver);
        log::info(line);
    }
    return 0;
}

}  // namespace

Command addReportCommand(CLI::App& parent) {
    auto args = std::make_shared<ReportArgs>();
    ReportArgs& a = *args;
    auto* cmd = parent.add_subcommand(
        "report",
        "render several methods from one frame and compare them with a reference: "
        "images, heatmaps, report.json and a self-contained report.html");
    cmd->add_option("scene", a.render.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    cmd->add_option("-o,--output", a.report.outDir, "output folder (made if missing)")->required();
    cmd->add_option("--methods", a.methods,
                    "methods to compare, comma-separated (default: every method but the "
                    "reference; see `mdlc methods`)");
    cmd->add_option("--reference", a.report.reference,
                    "the reference: a method rendered from the same frame, or an EXR file")
        ->capture_default_str();
    cmd->add_option("--error-map-max", a.report.errorMapMax,
                    "relative error drawn white in the error heatmaps")
        ->capture_default_str()
        ->check(realAbove(0));
    cmd->add_option("--floor", a.report.floor, "absolute error always accepted (near-black pixels)")
        ->capture_default_str()
        ->check(realAtLeast(0));
    cmd->add_option("--frames", a.frames,
                    "a report per frame of a range (1-24, 1-24:2, 1,5,10-20; the time is F / "
                    "--fps), each in DIR/frame_NNNN/, and a summary page over the range: a row "
                    "per frame and method, and per method the mean and the worst frame");
    addRenderOptions(*cmd, a.render);
    return {cmd, [args] { return runReport(*args); }};
}

}  // namespace mdlc::app
