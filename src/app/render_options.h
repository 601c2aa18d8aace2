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
    CLI::App* cmd = nullptr;  ///< the subcommand the options were added to (given())

    /// True when the named option ("--env") was given on the command line.
    bool given(const std::string& option) const;
};

// Parse-time validators (CLI11 checks, run while the command line is parsed, before anything is
// loaded). A failed check is a CLI::ValidationError, "--NAME: VALUE: expected ...", exit 2.
/// A finite real in [lo, hi] (NaN and infinities are refused whatever the bounds).
CLI::Validator realIn(double lo, double hi);
/// A finite real >= lo.
CLI::Validator realAtLeast(double lo);
/// A finite real > lo.
CLI::Validator realAbove(double lo);
/// Any finite real.
CLI::Validator finiteReal();
/// An integer (decimal digits, optional sign) in [lo, hi].
CLI::Validator integerIn(long long lo, long long hi);
/// Decimal digits only: an unsigned integer (CLI11 would wrap "-1" round to 2^64 - 1).
CLI::Validator unsignedInteger();
/// A file name ending in `ext` (".exr"; case-insensitive): what the option writes, named in the
/// message ("an OpenEXR image").
CLI::Validator fileExtension(const std::string& ext, const std::string& what);

/// The widest image side the command line accepts; larger sizes overflow the tile driver's
/// tile count long before memory is the limit.
inline constexpr int kMaxImageSide = 1 << 16;

/// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> splitList(const std::string& list);

/// Binds the shared options to `a` (not the scene argument, the outputs, --method or --aov),
/// each with its parse-time check.
void addRenderOptions(CLI::App& cmd, RenderArgs& a);

/// The checks between options that CLI11 cannot express, run once the command line is parsed
/// and before anything is loaded: the input files (--env, --ocio-config) exist, --crop's
/// corners are in order (and inside --width x --height when both are given). Throws
/// mdlc::Error naming the option.
void checkRenderArgsShared(const RenderArgs& a);

/// Resolves the previews' OCIO config, display and view before anything is rendered (an unknown
/// display found after an hour's render loses the hour). Throws mdlc::Error naming the options.
void checkDisplay(const image::DisplayOptions& display);

/// Warns about each given shared option that does nothing with the others given: environment
/// options without --env, indirect-light options without --indirect, motion-blur options without
/// --shutter, --focus-distance without --aperture, --fps without --frame, --frames or --shutter.
/// `batch`: --frames is given (--fps then has an effect).
void warnIneffective(const RenderArgs& a, bool batch);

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
