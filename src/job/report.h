#pragma once
// The comparison report (`mdlc report`): several methods render the same frame (one Frame, so
// the same light points and, for the same gather options, the same gather points) and are
// compared with a reference, a method rendered from that frame too (brute force by default) or
// an EXR. It writes, into one folder, each method's EXR and preview, a relative-error heatmap
// of each method against the reference, cut-size and shadow-ray heatmaps, the anchor mask of
// every method that declares an AOV named "anchor", report.json and a self-contained
// report.html (job/report_html.h). The metrics are image::compareImages's (docs/report.md).

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "image/compare.h"
#include "image/image.h"
#include "image/image_io.h"
#include "integrator/method.h"
#include "job/render_job.h"
#include "scene/scene_desc.h"

namespace mdlc::job {

struct ReportOptions {
    /// The options every method shares: frame time, scene, gather options, window, seed.
    /// job.render.method, job.render.options and job.render.aovs are not read.
    RenderOptions job;
    std::vector<std::string> methods;  ///< the methods compared, in order (--methods)
    /// Each method's options (those it declares); a method not listed takes its defaults.
    std::map<std::string, integrator::MethodOptions> methodOptions;
    std::string reference = "brute";  ///< a method of the table, or an EXR file (--reference)
    std::string outDir;               ///< the folder everything is written to (-o)
    image::DisplayOptions display;    ///< the previews' display transform
    double threshold = 0.02;          ///< the share of pixels over this relative error is counted
    double floor = 1e-3;              ///< compare.h's absolute floor
    double relMseEpsilon = 1e-2;      ///< relMSE's ε
    float errorMapMax = 0.1f;         ///< the relative error drawn white in the error heatmaps
};

/// The numbers of one method against the reference.
struct MethodMetrics {
    double timeRender = 0, timeBuild = 0;
    double speedup = std::numeric_limits<double>::quiet_NaN();  ///< NaN: reference time unknown
    double raysPerPixel = 0, pairsPerPixel = 0;
    double rmse = 0, relMse = 0, meanRelError = 0, relErrorP99 = 0;
    double fractionOver = 0;  ///< share of pixels over ReportOptions::threshold
    nlohmann::json toJson() const;
};

/// referenceSeconds / seconds; NaN unless both are positive and finite.
double speedUp(double referenceSeconds, double seconds);

/// The comparison options of a report: tolerance = threshold, its floor and relMSE's ε.
image::CompareOptions compareOptionsOf(const ReportOptions& o);

/// A method's metrics: its image against the reference (compareImages with compareOptionsOf),
/// its counters per rendered pixel, its render time and the speed-up over referenceSeconds.
MethodMetrics methodMetrics(const image::Image& test, const RenderStats& stats,
                            const image::Image& reference, double referenceSeconds,
                            const ReportOptions& o);

/// One row of the report: a method (or the reference) and the files written for it, by kind
/// ("exr", "image", "error", "cutsize", "rays", "anchor"), as names inside the output folder.
struct ReportEntry {
    std::string method;
    RenderStats stats;
    nlohmann::json settings;
    MethodMetrics metrics;
    std::map<std::string, std::string> files;
    double anchorFraction = -1;  ///< share of pixels that are anchors; < 0: no "anchor" AOV
};

struct Report {
    std::string scene;
    int width = 0, height = 0;
    image::Window window;  ///< the pixels rendered
    int spp = 0;
    uint64_t lightPoints = 0;
    ReportOptions options;
    ReportEntry reference;            ///< method empty when the reference is a file
    std::string referenceFile;        ///< the EXR given as reference, else empty
    bool referenceTimeKnown = false;  ///< a rendered reference, or a file with mdlc:stats
    std::vector<ReportEntry> methods;
    float cutSizeMax = 0, raysMax = 0;  ///< the heatmaps' white, shared by the methods
    nlohmann::json toJson() const;
};

/// Everything that can be checked before the scene is loaded: the methods exist (an unknown
/// one names --methods), none twice, each one's options; the reference is a method or an
/// existing file; the output folder exists or can be made, and a file can be written in it.
/// Throws mdlc::Error naming the option.
void checkReport(const ReportOptions& o, const integrator::MethodTable& methods);

/// Throws mdlc::Error naming --reference and the file unless the reference's display window
/// is the frame (width × height) and its data window is the rendered window.
void checkReferenceImage(const image::Image& reference, const std::string& file, int width,
                         int height, const image::Window& window);

/// Runs the report: checkReport, reads a reference file, builds the frame once, checks the
/// reference's size, renders the reference (when a method) and each method from that frame,
/// and writes every file into o.outDir (report.json and report.html last).
Report runReport(const scene::SceneDesc& desc, const ReportOptions& o,
                 const integrator::MethodTable& methods);

}  // namespace mdlc::job
