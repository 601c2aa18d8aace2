#pragma once
// Writing a render job's result: the EXR (with the options and statistics in its header), the
// PNG preview through OpenColorIO, the statistics as JSON and the cut-size heatmap. Every file
// is written to a temporary file in its folder and renamed into place.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "image/image_io.h"
#include "job/render_job.h"

namespace mdlc::job {

struct OutputOptions {
    std::string exr;      ///< the image (required)
    std::string png;      ///< preview; empty = none
    std::string stats;    ///< statistics JSON; empty = none
    std::string heatmap;  ///< false-colour PNG of one AOV with a legend; empty = none
    std::string heatmapChannel = "cutsize";  ///< the AOV the heatmap draws (--heatmap-of)
    image::DisplayOptions display;           ///< the preview's display transform
};

/// Throws mdlc::Error "WHAT PATH: folder DIR does not exist" or "...: cannot write into folder
/// DIR: REASON" unless a file can be created in dir (tried with a probe file, then removed).
void checkWritableFolder(const std::filesystem::path& dir, const std::string& what,
                         const std::string& path);

/// Throws mdlc::Error naming the option when an output's folder does not exist or cannot be
/// written into (checkWritableFolder).
void checkOutputs(const OutputOptions& o);

/// The request's AOVs plus what the outputs need (the heatmap's channel).
std::vector<std::string> aovsFor(const OutputOptions& o, std::vector<std::string> requested);

/// Writes the outputs. requested: the AOVs the user asked for in the EXR (channels that were
/// rendered only for the heatmap are left out of it). The statistics JSON is result.stats with
/// the method's settings under "settings"; the EXR header carries it as mdlc:stats, with
/// `options` as mdlc:options. Returns the statistics JSON. A stop request (core/cancel.h) found
/// between two files removes the ones already written and throws Cancelled.
nlohmann::json writeOutputs(const RenderResult& result, const OutputOptions& o,
                            const std::vector<std::string>& requested,
                            const nlohmann::json& options);

}  // namespace mdlc::job
