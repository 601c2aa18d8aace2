// mdlc farm: renders a frame range on a Slurm cluster as a job array (one task per chunk of
// frames, each `mdlc render --frames CHUNK --skip-existing` with a manifest of its own), and
// merges the tasks' manifests (`mdlc farm status`). Slurm schedules; mdlc only writes the
// sbatch script, submits it and reads the manifests back. docs/farm.md.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "app/commands.h"
#include "app/render_options.h"
#include "core/error.h"
#include "core/log.h"
#include "image/image_io.h"
#include "job/frames.h"
#include "job/manifest.h"

namespace mdlc::app {

namespace {

namespace fs = std::filesystem;

struct SlurmArgs {
    std::string scene, frames, output, dir, partition, time, jobName;
    int chunk = 10, cpusPerTask = 0, maxParallel = 0;
    bool submit = false, wait = false;
    std::vector<std::string> renderArgs;  ///< everything else: passed to `mdlc render`
};

std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string absolute(const std::string& p) {
    return fs::absolute(fs::path(p)).lexically_normal().string();
}

/// The farm folder by default: next to the outputs, named after the shot ("out/shot.farm").
std::string defaultFarmDir(const std::string& exrPattern) {
    std::string m = job::defaultManifestPath(exrPattern);  // out/shot.manifest.json
    const std::string suffix = ".manifest.json";
    return m.substr(0, m.size() - suffix.size()) + ".farm";
}

std::string readText(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error("cannot read " + path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Runs a command through the shell; returns its exit status and its standard output.
int runCommand(const std::string& cmd, std::string* out) {
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) throw Error("cannot run " + cmd);
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
    const int status = ::pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status)
                             : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

/// Merges the farm's task manifests, writes DIR/merged.manifest.json and prints the summary.
/// Returns 0 when every frame is complete.
int farmStatus(const std::string& dir) {
    const std::string farmFile = (fs::path(dir) / "farm.json").string();
    nlohmann::json farm;
    try {
        farm = nlohmann::json::parse(readText(farmFile));
    } catch (const nlohmann::json::exception& e) {
        throw Error(farmFile + " is malformed: " + e.what());
    }
    const std::vector<int> expected = job::parseFrames(farm.at("frames").get<std::string>());
    const std::string pattern = farm.at("output").get<std::string>();
    std::vector<job::Manifest> runs;
    const fs::path mdir = fs::path(dir) / "manifests";
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(mdir, ec))
        if (e.path().extension() == ".json" && e.path().filename().string()[0] != '.')
            files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
        try {
            runs.push_back(job::Manifest::read(f.string()));
        } catch (const std::exception& e) {
            log::warn(std::string("skipping ") + e.what());
        }
    }
    job::Manifest merged = job::mergeManifests(runs, expected, pattern);
    const std::string out = (fs::path(dir) / "merged.manifest.json").string();
    merged.write(out);
    int done = 0, failed = 0, missing = 0;
    std::vector<int> missingFrames;
    for (const auto& r : merged.records) {
        if (r.complete())
            ++done;
        else if (r.status == "failed")
            ++failed;
        else {
            ++missing;
            missingFrames.push_back(r.frame);
        }
    }
    const job::Manifest::Summary s = merged.summary();
    std::cout << expected.size() << " frames: " << done << " done, " << failed << " failed, "
              << missing << " missing (" << runs.size() << " task manifests; " << s.rays
              << " rays, " << s.seconds << " s of rendering)\n";
    for (const auto& r : merged.records)
        if (r.status == "failed")
            std::cout << "  failed frame " << r.frame << ": " << r.message << "\n";
    if (!missingFrames.empty())
        std::cout << "  missing frames: " << job::formatFrames(missingFrames) << "\n";
    std::cout << "merged manifest: " << out << "\n";
    return failed + missing == 0 ? 0 : 1;
}

int farmSlurm(SlurmArgs& a) {
    if (a.chunk < 1) throw Error("--chunk must be at least 1");
    if (a.cpusPerTask < 0) throw Error("--cpus-per-task must be >= 0");
    if (a.maxParallel < 0) throw Error("--max-parallel must be >= 0");
    const std::vector<int> frames = job::parseFrames(a.frames);
    if (frames.size() > 1 && !job::hasFrameField(a.output))
        throw Error("-o " + a.output + ": a range of " + std::to_string(frames.size()) +
                    " frames needs a frame field in the name ('####' or '%04d')");
    for (const std::string& r : a.renderArgs)
        if (r == "--frames" || r == "--manifest" || r == "--threads" || r == "--frame" ||
            r == "--time")
            throw Error("mdlc farm slurm: " + r + " is set by the farm for each task");
    const std::string scene = absolute(a.scene), output = absolute(a.output);
    // The tasks' render options are checked here, before anything is written or submitted.
    {
        std::vector<std::string> check = {scene, "-o", output, "--frames", a.frames};
        check.insert(check.end(), a.renderArgs.begin(), a.renderArgs.end());
        checkRenderArgs(check);
    }
    const std::string dir = absolute(a.dir.empty() ? defaultFarmDir(a.output) : a.dir);
    if (!fs::is_directory(fs::path(output).parent_path()))
        throw Error("-o " + a.output + ": folder " + fs::path(output).parent_path().string() +
                    " does not exist");
    fs::create_directories(fs::path(dir) / "manifests");
    fs::create_directories(fs::path(dir) / "logs");
    const auto chunks = job::chunkFrames(frames, a.chunk);
    const std::string mdlc = fs::canonical("/proc/self/exe").string();

    std::ostringstream sh;
    sh << "#!/bin/bash\n"
       << "# Written by mdlc farm slurm: one array task per chunk of " << a.chunk << " frames of "
       << scene << ".\n"
       << "#SBATCH --job-name=" << (a.jobName.empty() ? "mdlc" : a.jobName) << "\n"
       << "#SBATCH --array=0-" << chunks.size() - 1
       << (a.maxParallel > 0 ? "%" + std::to_string(a.maxParallel) : "") << "\n"
       << "#SBATCH --output=" << dir << "/logs/task-%A_%a.out\n"
       << "#SBATCH --requeue\n";
    if (a.cpusPerTask > 0) sh << "#SBATCH --cpus-per-task=" << a.cpusPerTask << "\n";
    if (!a.partition.empty()) sh << "#SBATCH --partition=" << a.partition << "\n";
    if (!a.time.empty()) sh << "#SBATCH --time=" << a.time << "\n";
    sh << "set -euo pipefail\n"
       << "CHUNKS=(";
    for (const auto& c : chunks) sh << " " << shellQuote(job::formatFrames(c));
    sh << " )\n"
       << "FRAMES=${CHUNKS[$SLURM_ARRAY_TASK_ID]}\n"
       << "exec " << shellQuote(mdlc) << " render " << shellQuote(scene) << " --frames \"$FRAMES\""
       << " -o " << shellQuote(output) << " --skip-existing --threads \"${SLURM_CPUS_PER_TASK:-0}\""
       << " --manifest " << shellQuote(dir + "/manifests") << "/task-$SLURM_ARRAY_TASK_ID.json";
    for (const std::string& r : a.renderArgs) sh << " " << shellQuote(r);
    sh << "\n";
    const std::string script = dir + "/job.sbatch";
    image::writeFileAtomic(script, sh.str());
    fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
    nlohmann::json farm = {{"scene", scene},
                           {"output", output},
                           {"frames", job::formatFrames(frames)},
                           {"chunk", a.chunk},
                           {"tasks", chunks.size()},
                           {"script", script},
                           {"render_args", a.renderArgs}};
    const std::string farmFile = dir + "/farm.json";
    if (fs::exists(farmFile)) {  // keep the jobs of earlier submissions
        try {
            auto old = nlohmann::json::parse(readText(farmFile));
            if (old.contains("jobs")) farm["jobs"] = old["jobs"];
        } catch (const std::exception&) {
        }
    }
    if (!farm.contains("jobs")) farm["jobs"] = nlohmann::json::array();
    image::writeFileAtomic(farmFile, farm.dump(2) + "\n");
    std::cout << "wrote " << script << ": " << chunks.size() << " array tasks for " << frames.size()
              << " frames\n";
    if (!a.submit && !a.wait) {
        std::cout << "submit it with: sbatch " << script << "\n";
        return 0;
    }
    std::string out;
    const std::string cmd =
        "sbatch --parsable" + std::string(a.wait ? " --wait" : "") + " " + shellQuote(script);
    const int rc = runCommand(cmd, &out);
    std::string jobId = out.substr(0, out.find_first_of(";\n"));
    if (!jobId.empty()) {
        farm["jobs"].push_back(jobId);
        image::writeFileAtomic(farmFile, farm.dump(2) + "\n");
        std::cout << "submitted job array " << jobId << "\n";
    }
    if (!a.wait) {
        if (rc != 0) throw Error("sbatch failed (exit status " + std::to_string(rc) + ")");
        return 0;
    }
    if (jobId.empty()) throw Error("sbatch failed (exit status " + std::to_string(rc) + ")");
    std::cout << "job array " << jobId << " finished (highest task exit status " << rc << ")\n";
    const int st = farmStatus(dir);
    return rc != 0 ? 1 : st;
}

}  // namespace

Command addFarmCommand(CLI::App& parent) {
    auto args = std::make_shared<SlurmArgs>();
    auto statusDir = std::make_shared<std::string>();
    auto* farm =
        parent.add_subcommand("farm", "render a frame range on a cluster (Slurm job arrays)");
    farm->require_subcommand(1);
    auto* slurm = farm->add_subcommand(
        "slurm",
        "write (and submit) an sbatch job array, one task per chunk of frames; options "
        "it does not know are passed to `mdlc render`");
    SlurmArgs& a = *args;
    slurm->allow_extras();
    slurm->add_option("scene", a.scene, "glTF 2.0 scene")->required();
    slurm->add_option("--frames", a.frames, "the range: 1-240, 1-240:2, 1,5,10-20")->required();
    slurm->add_option("-o,--output", a.output, "EXR pattern ('####' or '%04d')")
        ->required()
        ->check(fileExtension(".exr", "an OpenEXR image"));
    slurm->add_option("--chunk", a.chunk, "frames per array task")
        ->capture_default_str()
        ->check(integerIn(1, std::numeric_limits<int>::max()));
    slurm->add_option("--dir", a.dir,
                      "farm folder: script, task manifests, logs (default: next to the outputs, "
                      "NAME.farm)");
    slurm->add_option("--partition", a.partition, "Slurm partition (default: the cluster's)");
    slurm->add_option("--time", a.time, "time limit of each task (sbatch --time)");
    slurm
        ->add_option("--cpus-per-task", a.cpusPerTask,
                     "CPUs per task, the render's threads (0: the cluster's default)")
        ->check(integerIn(0, 4096));
    slurm->add_option("--max-parallel", a.maxParallel, "tasks running at once (0: no limit)")
        ->check(integerIn(0, std::numeric_limits<int>::max()));
    slurm->add_option("--job-name", a.jobName, "Slurm job name (default mdlc)");
    slurm->add_flag("--submit", a.submit, "submit the array with sbatch");
    slurm->add_flag("--wait", a.wait, "submit, wait for the array, then print the merged status");
    auto* status = farm->add_subcommand("status",
                                        "merge a farm's task manifests: frames done, "
                                        "failed and missing");
    status->add_option("dir", *statusDir, "the farm folder (NAME.farm)")->required();
    // Either slurm or status parsed (the farm requires one subcommand): not slurm is status.
    return {farm, [args, statusDir, slurm] {
                if (slurm->parsed()) {
                    args->renderArgs = slurm->remaining();
                    return farmSlurm(*args);
                }
                return farmStatus(*statusDir);
            }};
}

}  // namespace mdlc::app
