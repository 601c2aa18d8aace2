#pragma once
// `mdlc report --frames`: the comparison report of every frame of a range, each in a folder of
// its own (frame_NNNN/, a whole report as job/report.h writes it), and a summary over the
// range in the output folder: report.json and report.html with one row per frame and method,
// and per method a row with the mean over the frames and the worst frame (by relMSE).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "job/report.h"

namespace mdlc::job {

struct FramesReport {
    std::vector<int> frames;
    std::vector<Report> reports;  ///< one per frame, in order
    /// The range's summary: per frame and method the metrics, and per method the mean and the
    /// worst frame.
    nlohmann::json toJson() const;
};

/// The folder of frame f's report inside outDir: "frame_0012" (four digits at least).
std::string frameFolder(int f);

/// Runs the report of each frame (the frame time f / fps, all else as o), into
/// o.outDir/frameFolder(f), then writes o.outDir/report.json and report.html (the summary,
/// linking to each frame's page). Checks everything checkReport checks before any render.
FramesReport runFramesReport(const scene::SceneDesc& desc, const ReportOptions& o,
                             const std::vector<int>& frames,
                             const integrator::MethodTable& methods);

/// The summary page (self-contained; each frame's row links to its own report.html).
std::string framesReportHtml(const FramesReport& r);

}  // namespace mdlc::job
