#pragma once
// The render options `mdlc render` and `mdlc report` share, bound straight to the render job's
// option structs: the frame time, camera, light points, sampling, seed, threads, crop, filter,
// the previews' display transform, the methods' declared options (one flag per option name
// over every method) and --quiet.

#include <CLI/CLI.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "job/outputs.h"
#include "job/render_job.h"

namespace mdlc::app {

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
};

/// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> splitList(const std::string& list);

/// Binds the shared options to `a` (not the scene argument, the outputs, --method or --aov).
void addRenderOptions(CLI::App& cmd, RenderArgs& a);

/// The method options given on the command line that `m` declares, parsed and checked; the
/// names of those given that it does not declare go to `undeclared`.
integrator::MethodOptions givenMethodOptions(const RenderArgs& a, const integrator::MethodInfo& m,
                                             std::vector<std::string>* undeclared);

/// The job's options for a.job.render.method: the filter, crop, AOVs, progress and the method
/// options it declares (a warning for each given option it does not).
job::RenderOptions jobOptions(const RenderArgs& a);

/// Limits TBB to `threads` workers while the result lives (0: all cores); throws for < 0.
std::unique_ptr<tbb::global_control> threadLimit(int threads);

}  // namespace mdlc::app
