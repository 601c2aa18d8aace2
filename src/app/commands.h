#pragma once
// The subcommands of the mdlc program, one file each (cmd_*.cpp). Each adds its CLI11
// subcommand with its options and returns what runs it once the command line is parsed; the
// work itself is done by the libraries (the render job, image comparison, the sky model).

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace mdlc::app {

struct Command {
    CLI::App* app = nullptr;
    std::function<int()> run;  ///< called when the subcommand was given; returns the exit status
};

Command addRenderCommand(CLI::App& parent);
/// Checks `mdlc render ARGS` as the render command does before loading its scene (the option
/// values, the method's options and AOVs, the output folders, a frame range); throws
/// mdlc::Error naming the option. Renders nothing.
void checkRenderArgs(const std::vector<std::string>& args);
Command addCompareCommand(CLI::App& parent);
Command addMakeSkyCommand(CLI::App& parent);
Command addMethodsCommand(CLI::App& parent);
Command addReportCommand(CLI::App& parent);
Command addFarmCommand(CLI::App& parent);

}  // namespace mdlc::app
