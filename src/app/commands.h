#pragma once
// The subcommands of the mdlc program, one file each (cmd_*.cpp). Each adds its CLI11
// subcommand with its options and returns what runs it once the command line is parsed; the
// work itself is done by the libraries (the render job, image comparison, the sky model).

#include <CLI/CLI.hpp>

#include <functional>

namespace mdlc::app {

struct Command {
    CLI::App* app = nullptr;
    std::function<int()> run;  ///< called when the subcommand was given; returns the exit status
};

Command addRenderCommand(CLI::App& parent);
Command addCompareCommand(CLI::App& parent);
Command addMakeSkyCommand(CLI::App& parent);
Command addMethodsCommand(CLI::App& parent);
Command addReportCommand(CLI::App& parent);
Command addFarmCommand(CLI::App& parent);

}  // namespace mdlc::app
