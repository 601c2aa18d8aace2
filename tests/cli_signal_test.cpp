// Interrupted runs (core/cancel.h): SIGINT or SIGTERM during a render stops it within about a
// second with exit status 130 or 143, removes its temporary files and leaves no output; a second
// SIGINT exits at once. A batch (--frames) keeps the frames it finished and a manifest that says
// so. Each test starts a real render that would take many seconds, waits until it is rendering,
// sends the signal(s) and times the exit.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/cancel.h"
#include "support/test_support.h"

using namespace mdlc::test;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// The exit must come within this of the signal. The run itself stops within a pixel row (a few
// ms here); the rest is slack for a loaded 2-core machine. The program's own backstop exits 1 s
// after the first signal, so a run that only stopped through it would still pass this: the
// tests also check the message of the cooperative stop.
constexpr double kMaxExitSeconds = 1.5;

/// A running mdlc with its stderr read on demand.
class Running {
  public:
    explicit Running(const std::vector<std::string>& args) {
        int errPipe[2];
        if (pipe(errPipe) != 0) throw std::runtime_error("pipe failed");
        pid_ = spawnMdlc(args, -1, errPipe[1]);
        close(errPipe[1]);
        err_ = errPipe[0];
    }
    ~Running() {
        if (pid_ > 0 && !reaped_) {
            kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
        if (err_ >= 0) close(err_);
    }

    /// Reads stderr until it contains `text` or `seconds` pass; true if it did.
    bool waitFor(const std::string& text, double seconds) {
        const auto end = Clock::now() + std::chrono::duration<double>(seconds);
        while (stderr_.find(text) == std::string::npos) {
            const auto left =
                std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count();
            if (left <= 0 || !readSome(static_cast<int>(left))) return false;
        }
        return true;
    }

    void signal(int sig) { kill(pid_, sig); }

    /// Waits for the exit (at most `seconds`); returns the exit status (128 + N if killed by
    /// signal N, -2 on timeout, after which it is killed).
    int wait(double seconds) {
        const auto end = Clock::now() + std::chrono::duration<double>(seconds);
        int status = 0;
        while (true) {
            const pid_t r = waitpid(pid_, &status, WNOHANG);
            if (r == pid_) break;
            if (Clock::now() > end) {
                kill(pid_, SIGKILL);
                waitpid(pid_, &status, 0);
                reaped_ = true;
                return -2;
            }
            readSome(5);
        }
        reaped_ = true;
        while (readSome(50)) {
        }
        if (WIFEXITED(status)) return WEXITSTATUS(status);
        if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
        return -1;
    }

    const std::string& err() const { return stderr_; }

  private:
    bool readSome(int timeoutMs) {
        pollfd fd{err_, POLLIN, 0};
        if (poll(&fd, 1, timeoutMs) <= 0) return false;
        char buf[4096];
        const ssize_t n = read(err_, buf, sizeof buf);
        if (n <= 0) return false;
        stderr_.append(buf, static_cast<size_t>(n));
        return true;
    }

    pid_t pid_ = -1;
    int err_ = -1;
    bool reaped_ = false;
    std::string stderr_;
};

/// A brute-force render of the Cornell box with 4096 area light points: several seconds at
/// 128 x 128 on one core (tens of seconds on a loaded machine), far more than a test waits.
std::vector<std::string> slowRender(const TempDir& out, const std::string& method = "brute") {
    return {"render",
            scenesDir() + "/cornell_area.gltf",
            "-o",
            out.file("out.exr"),
            "--png",
            out.file("out.png"),
            "--stats",
            out.file("out.json"),
            "--width",
            "128",
            "--height",
            "128",
            "--spp",
            "2",
            "--area-samples",
            "4096",
            "--method",
            method};
}

/// Signals `sigs` (a few ms apart) once the render has started and returns the seconds from the
/// first signal to the exit; *status receives the exit status.
double interrupt(Running& p, std::initializer_list<int> sigs, int* status) {
    EXPECT_TRUE(p.waitFor("light points;", 60)) << p.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // well inside the render
    const auto t0 = Clock::now();
    for (int s : sigs) {
        p.signal(s);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    *status = p.wait(30);
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Names in `dir` (temporary files start with a dot).
std::vector<std::string> filesIn(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    return out;
}

void expectEmpty(const fs::path& dir) {
    const auto files = filesIn(dir);
    std::string list;
    for (const auto& f : files) list += f + " ";
    EXPECT_TRUE(files.empty()) << "left behind: " << list;
}

}  // namespace

TEST(CliSignal, SigintStopsARenderAndLeavesNothing) {
    TempDir out;
    Running p(slowRender(out));
    int status = 0;
    const double dt = interrupt(p, {SIGINT}, &status);
    std::printf("[ cli_signal ] SIGINT: exit %d after %.3f s\n", status, dt);
    EXPECT_EQ(status, 130) << p.err();
    EXPECT_LT(dt, kMaxExitSeconds);
    EXPECT_CONTAINS(p.err(), "mdlc: error: interrupted (SIGINT)");
    EXPECT_EQ(p.err().find("exiting now"), std::string::npos) << "stopped by the backstop";
    expectEmpty(out.path());
}

TEST(CliSignal, SigtermStopsARenderAndLeavesNothing) {
    TempDir out;
    Running p(slowRender(out, "mdlc"));
    int status = 0;
    const double dt = interrupt(p, {SIGTERM}, &status);
    std::printf("[ cli_signal ] SIGTERM: exit %d after %.3f s\n", status, dt);
    EXPECT_EQ(status, 143) << p.err();
    EXPECT_LT(dt, kMaxExitSeconds);
    EXPECT_CONTAINS(p.err(), "mdlc: error: interrupted (SIGTERM)");
    expectEmpty(out.path());
}

TEST(CliSignal, SecondSigintExitsAtOnce) {
    TempDir out;
    Running p(slowRender(out, "recon"));
    ASSERT_TRUE(p.waitFor("light points;", 60)) << p.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto t0 = Clock::now();
    p.signal(SIGINT);
    // The second once the first was handled (two pending SIGINTs would merge into one), while
    // the run is still stopping (tens of ms).
    ASSERT_TRUE(p.waitFor("SIGINT: stopping", 5)) << p.err();
    p.signal(SIGINT);
    const int status = p.wait(30);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("[ cli_signal ] SIGINT x2: exit %d after %.3f s\n", status, dt);
    EXPECT_EQ(status, 130) << p.err();
    EXPECT_LT(dt, kMaxExitSeconds);
    EXPECT_CONTAINS(p.err(), "mdlc: second signal; exiting now");
    expectEmpty(out.path());
}

TEST(CliSignal, SigintStopsAReport) {
    // During the reference's render: the report folder gets nothing (no image, no report.json,
    // no temporary file).
    TempDir out;
    const std::string dir = out.file("report");
    Running p({"report", scenesDir() + "/cornell_area.gltf", "-o", dir, "--methods", "mdlc",
               "--width", "128", "--height", "128", "--spp", "2", "--area-samples", "4096"});
    ASSERT_TRUE(p.waitFor("rendering the reference", 60)) << p.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto t0 = Clock::now();
    p.signal(SIGINT);
    const int status = p.wait(30);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("[ cli_signal ] report SIGINT: exit %d after %.3f s\n", status, dt);
    EXPECT_EQ(status, 130) << p.err();
    EXPECT_LT(dt, kMaxExitSeconds);
    EXPECT_CONTAINS(p.err(), "mdlc: error: interrupted (SIGINT)");
    if (fs::exists(dir)) expectEmpty(dir);
}

TEST(CliSignal, SigintDuringALaterMethodLeavesNoPartialReport) {
    // After one method's images are written: the report folder still gets nothing, because a
    // report's files reach the folder only once all of them are written (job/report.cpp).
    TempDir out;
    const std::string ref = out.file("ref.exr");
    const RunResult r = runMdlc({"render", scenesDir() + "/cornell_area.gltf", "-o", ref, "--width",
                                 "64", "--height", "64", "--spp", "1", "--area-samples", "16"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string dir = out.file("report");
    // The quick method first (mdlc, a fraction of a second), then brute force, whose render
    // here takes seconds on 2 cores (67M pairs; 0.2 s of mdlc at 32×32 and 4 spp was once too
    // short for the signal to land in it): a signal in it still comes before the files are
    // moved into place. (Lightcuts at 16 spp first took 52 s of this test under ASan.)
    Running p({"report", scenesDir() + "/cornell_area.gltf", "-o", dir, "--reference", ref,
               "--methods", "mdlc,brute", "--width", "64", "--height", "64", "--spp", "4",
               "--area-samples", "4096"});
    ASSERT_TRUE(p.waitFor("rendering brute", 120)) << p.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    p.signal(SIGINT);
    const int status = p.wait(30);
    EXPECT_EQ(status, 130) << p.err();
    EXPECT_CONTAINS(p.err(), "report: mdlc:");  // its images were written (staged)
    ASSERT_TRUE(fs::exists(dir));
    expectEmpty(dir);
}

TEST(CliSignal, BatchKeepsFinishedFramesAndAConsistentManifest) {
    TempDir out;
    // Three frames of about a second each (more on a loaded machine); the signal comes once the
    // first is written and the second has started.
    std::vector<std::string> args = {"render",
                                     scenesDir() + "/cornell_area.gltf",
                                     "-o",
                                     out.file("f.####.exr"),
                                     "--frames",
                                     "1-3",
                                     "--width",
                                     "48",
                                     "--height",
                                     "48",
                                     "--spp",
                                     "2",
                                     "--area-samples",
                                     "4096",
                                     "--method",
                                     "brute"};
    Running p(args);
    ASSERT_TRUE(p.waitFor("frame 1 (1/3) done", 120)) << p.err();
    ASSERT_TRUE(p.waitFor("[frame 2", 30)) << p.err();
    const auto t0 = Clock::now();
    p.signal(SIGINT);
    const int status = p.wait(30);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("[ cli_signal ] --frames SIGINT: exit %d after %.3f s\n", status, dt);
    EXPECT_EQ(status, 130) << p.err();
    EXPECT_LT(dt, kMaxExitSeconds);
    // The finished frame stays; the interrupted one has no output; no temporary file is left.
    EXPECT_TRUE(fs::exists(out.file("f.0001.exr")));
    EXPECT_FALSE(fs::exists(out.file("f.0002.exr")));
    EXPECT_FALSE(fs::exists(out.file("f.0003.exr")));
    for (const auto& f : filesIn(out.path())) EXPECT_NE(f[0], '.') << "temporary file " << f;
    std::ifstream in(out.file("f.manifest.json"));
    ASSERT_TRUE(in.good());
    const nlohmann::json man = nlohmann::json::parse(in);
    const auto& recs = man.at("frame_records");
    ASSERT_EQ(recs.size(), 3u) << man.dump(2);
    EXPECT_EQ(recs[0].at("status"), "done");
    EXPECT_EQ(recs[1].at("status"), "pending");  // interrupted: a resumed run renders it
    EXPECT_EQ(recs[2].at("status"), "pending");
    EXPECT_EQ(man.at("summary").at("done"), 1);
    EXPECT_EQ(man.at("summary").at("failed"), 0);
}

namespace {

/// Forks a child that installs the handlers, creates and registers a temporary file, then runs
/// `act`; returns the child's exit status and the seconds it took.
int inChild(const std::string& tmpFile, const std::function<void()>& act, double* seconds) {
    const auto t0 = Clock::now();
    const pid_t pid = fork();
    if (pid == 0) {
        mdlc::installCancelHandlers();
        std::ofstream(tmpFile) << "partial";
        mdlc::registerTempFile(tmpFile);
        act();
        _exit(0);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    *seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

TEST(CliSignal, ForcedExitRemovesTheLiveTemporaryFiles) {
    // The second signal exits from the handler itself: the registered temporary file is gone.
    TempDir out;
    const std::string tmp = out.file(".out.exr.1.0.tmp.exr");
    double s = 0;
    const int status = inChild(
        tmp,
        [] {
            raise(SIGINT);
            raise(SIGINT);
        },
        &s);
    EXPECT_EQ(status, 130);
    EXPECT_FALSE(fs::exists(tmp));
}

TEST(CliSignal, BackstopExitsOneSecondAfterASignalNobodyPolls) {
    // A stage that never polls (here: sleeping) is cut off kCancelGraceSeconds after SIGTERM.
    TempDir out;
    const std::string tmp = out.file(".out.png.1.0.tmp.png");
    double s = 0;
    const int status = inChild(
        tmp,
        [] {
            raise(SIGTERM);
            std::this_thread::sleep_for(std::chrono::seconds(10));
        },
        &s);
    std::printf("[ cli_signal ] backstop: exit %d after %.3f s\n", status, s);
    EXPECT_EQ(status, 143);
    EXPECT_GE(s, mdlc::kCancelGraceSeconds - 0.05);
    EXPECT_LT(s, mdlc::kCancelGraceSeconds + kMaxExitSeconds);
    EXPECT_FALSE(fs::exists(tmp));
}
