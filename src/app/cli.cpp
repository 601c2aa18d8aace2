// The mdlc command line: one subcommand per file (cmd_*.cpp), each a thin shell over the
// libraries. All errors reach the user as one "mdlc: error: ..." line and a non-zero exit status.

#include <CLI/CLI.hpp>

#include <iostream>

#include "app/commands.h"
#include "core/cancel.h"
#include "core/log.h"
#include "core/version.h"

int runCli(int argc, char** argv) {
    using namespace mdlc;
    CLI::App app{"mdlc: a many-lights renderer (multidimensional lightcuts)", "mdlc"};
    app.set_version_flag("--version", std::string("mdlc ") + kVersion + " (" + kGitCommit + ")");
    app.require_subcommand(1);
    const std::vector<app::Command> commands = {
        app::addRenderCommand(app),  app::addMethodsCommand(app), app::addCompareCommand(app),
        app::addMakeSkyCommand(app), app::addReportCommand(app),  app::addFarmCommand(app)};
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "mdlc: error: " << e.what() << "\n"
                  << "Run with --help for more information.\n";
        return 2;
    }
    // SIGINT and SIGTERM stop the run (core/cancel.h): the command unwinds with Cancelled, its
    // temporary files removed, and exits with 128 + the signal.
    installCancelHandlers();
    try {
        for (const app::Command& c : commands)
            if (c.app->parsed()) return c.run();
    } catch (const Cancelled& c) {
        log::error(c.message() + "; nothing more was written");
        return c.exitStatus();
    } catch (const std::exception& e) {
        log::error(e.what());
        return 1;
    }
    return 2;
}
