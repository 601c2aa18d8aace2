// Every option of the program is checked when the command line is parsed, before anything is
// loaded: a bad value gets one error line that names the option, a non-zero exit status (not a
// signal) and no output file. The table feeds one bad value (or one bad combination) per row.
//
// Render and report rows name a scene that does not exist: had the scene been loaded first, the
// error would name the scene, not the option, so each row also shows that the check comes
// before loading.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "support/test_support.h"

using namespace mdlc::test;
namespace fs = std::filesystem;

namespace {

struct Row {
    std::vector<std::string> args;  ///< after the command's fixed arguments
    std::string needle;             ///< the option the error line must name
};

/// The lines of stderr that are errors.
std::vector<std::string> errorLines(const std::string& err) {
    std::vector<std::string> out;
    std::istringstream in(err);
    std::string line;
    while (std::getline(in, line))
        if (line.find("error") != std::string::npos) out.push_back(line);
    return out;
}

/// Runs each row as `mdlc PREFIX... ROW...` in a fresh output folder and checks the contract.
/// Returns the number of rows run.
int runTable(const std::vector<std::string>& prefix, const std::vector<Row>& rows,
             const TempDir& out) {
    int n = 0;
    for (const Row& row : rows) {
        std::vector<std::string> args = prefix;
        args.insert(args.end(), row.args.begin(), row.args.end());
        std::string shown;
        for (const auto& a : args) shown += a + " ";
        SCOPED_TRACE(shown);
        const RunResult r = runMdlc(args, 60);
        EXPECT_GE(r.exitCode, 1) << r.err;
        EXPECT_LT(r.exitCode, 128) << "killed by a signal: " << r.err;
        const std::vector<std::string> errors = errorLines(r.err);
        EXPECT_EQ(errors.size(), 1u) << r.err;
        if (!errors.empty()) {
            EXPECT_EQ(errors[0].rfind("mdlc: error: ", 0), 0u) << errors[0];
            EXPECT_CONTAINS(errors[0], row.needle);
        }
        // Nothing was written: the output folder holds only what the test put there.
        for (const auto& e : fs::directory_iterator(out.path()))
            EXPECT_EQ(e.path().filename().string().rfind("input", 0), 0u)
                << "left behind: " << e.path();
        ++n;
    }
    return n;
}

/// Options shared by render and report (render_options.cpp), bad values only.
std::vector<Row> sharedRows(const std::string& dir) {
    return {
        {{"--width", "-5"}, "--width"},
        {{"--width", "12abc"}, "--width"},
        {{"--width", "100000"}, "--width"},
        {{"--height", "-1"}, "--height"},
        {{"--spp", "0"}, "--spp"},
        {{"--spp", "1.5"}, "--spp"},
        {{"--aperture", "-1"}, "--aperture"},
        {{"--aperture", "inf"}, "--aperture"},
        {{"--aperture", "1e39"}, "--aperture"},
        {{"--focus-distance", "nan"}, "--focus-distance"},
        {{"--focus-distance", "0"}, "--focus-distance"},
        {{"--time", "nan"}, "--time"},
        {{"--frame", "inf"}, "--frame"},
        {{"--time", "1", "--frame", "2"}, "--time"},
        {{"--fps", "0"}, "--fps"},
        {{"--fps", "-24"}, "--fps"},
        {{"--shutter", "-0.5"}, "--shutter"},
        {{"--shutter", "nan"}, "--shutter"},
        {{"--time-instants", "0"}, "--time-instants"},
        {{"--time-instants", "5000"}, "--time-instants"},
        {{"--motion-steps", "0"}, "--motion-steps"},
        {{"--motion-steps", "1"}, "--motion-steps"},
        {{"--motion-steps", "130"}, "--motion-steps"},
        {{"--scene-index", "-1"}, "--scene-index"},
        {{"--area-samples", "-1"}, "--area-samples"},
        {{"--env", dir + "/none.exr"}, "--env"},
        {{"--env-intensity", "-1"}, "--env-intensity"},
        {{"--env-rotate", "nan"}, "--env-rotate"},
        {{"--env-samples", "-3"}, "--env-samples"},
        {{"--indirect", "-1"}, "--indirect"},
        {{"--indirect-depth", "0"}, "--indirect-depth"},
        {{"--indirect-clamp", "-0.1"}, "--indirect-clamp"},
        {{"--seed", "-1"}, "--seed"},
        {{"--seed", "18446744073709551616"}, "--seed"},
        {{"--threads", "-2"}, "--threads"},
        {{"--crop", "10", "10", "5", "5"}, "--crop"},
        {{"--crop", "0", "0", "100", "100", "--width", "64", "--height", "64"}, "--crop"},
        {{"--crop", "-1", "0", "4", "4"}, "--crop"},
        {{"--filter", "lanczos"}, "--filter"},
        {{"--exposure", "nan"}, "--exposure"},
        {{"--ocio-config", dir + "/none.ocio"}, "--ocio-config"},
        {{"--threshold", "-1"}, "--threshold"},
        {{"--threshold", "nan"}, "--threshold"},
        {{"--threshold", "inf"}, "--threshold"},
        {{"--max-cut", "-1"}, "--max-cut"},
        {{"--max-cut", "1.5"}, "--max-cut"},
        {{"--stop-rule", "sometimes"}, "--stop-rule"},
        {{"--black-level", "-0.1"}, "--black-level"},
        {{"--black-level", "nan"}, "--black-level"},
        {{"--black-level", "2"}, "--black-level"},
        {{"--moving-lights", "sometimes"}, "--moving-lights"},
        {{"--fresh-estimates", "yes"}, "--fresh-estimates"},
        // Requests no machine holds (the resource check, before loading).
        {{"--indirect", "2000000000", "--indirect-depth", "2000000000"}, "not enough memory"},
        {{"--spp", "2000000000", "--threads", "4096"}, "not enough memory"},
    };
}

/// Prints the rows a test ran (the table's size is reported: docs/reliability.md).
void printRows(const char* test, int rows) {
    std::printf("[ cli_options ] %s: %d bad-option rows\n", test, rows);
}

class CliOptions : public ::testing::Test {
  protected:
    TempDir out;
    std::string missingScene() const { return out.file("input-none.gltf"); }
    void TearDown() override {
        if (rows_ > 0)
            printRows(::testing::UnitTest::GetInstance()->current_test_info()->name(), rows_);
    }
    int rows_ = 0;
};

}  // namespace

TEST_F(CliOptions, RenderRefusesEachBadValue) {
    const std::string exr = out.file("out.exr");
    std::vector<Row> rows = sharedRows(out.path().string());
    const std::vector<Row> own = {
        {{"--method", "nope"}, "--method"},
        {{"--aov", "nope"}, "--aov"},
        {{"--png", out.file("p.exr")}, "--png"},
        {{"--stats", out.file("s.txt")}, "--stats"},
        {{"--heatmap", out.file("h.jpg")}, "--heatmap"},
        {{"--method", "brute", "--heatmap", out.file("h.png"), "--heatmap-of", "bound"},
         "--heatmap-of"},
        {{"--frames", "5-1"}, "--frames"},
        {{"--frames", "1-3"}, "-o"},  // a range needs a frame field in -o
        {{"--frames", "1-2", "--time", "1"}, "--frames"},
        {{"--frames", "1", "--manifest", out.file("m.txt")}, "--manifest"},
        {{"--frames", "1", "--contact-sheet", out.file("c.jpg")}, "--contact-sheet"},
        {{"--png", out.file("none/p.png")}, "--png"},
        {{"--png", out.file("p.png"), "--display", "NoSuchDisplay"}, "--display"},
        {{"--png", out.file("p.png"), "--view", "NoSuchView"}, "--view"},
    };
    rows.insert(rows.end(), own.begin(), own.end());
    rows_ += runTable({"render", missingScene(), "-o", exr, "--quiet"}, rows, out);
    // The image's own name and folder.
    rows_ += runTable({"render", missingScene(), "--quiet"},
                      {{{"-o", out.file("out.png")}, "--output"},
                       {{"-o", out.file("out")}, "--output"},
                       {{"-o", out.file("none/out.exr")}, "-o"}},
                      out);
}

TEST_F(CliOptions, ReportRefusesEachBadValue) {
    // The shared options are bound by the same code as render's (addRenderOptions): a sample of
    // them shows they are checked here too, then report's own.
    std::vector<Row> rows;
    const std::vector<Row> shared = sharedRows(out.path().string());
    for (size_t i = 0; i < shared.size(); i += 6) rows.push_back(shared[i]);
    const std::vector<Row> own = {
        {{"--error-map-max", "0"}, "--error-map-max"},
        {{"--floor", "-1"}, "--floor"},
        {{"--methods", "brute,nope"}, "--methods"},
        {{"--reference", "nope"}, "--reference"},
    };
    rows.insert(rows.end(), own.begin(), own.end());
    rows_ += runTable({"report", missingScene(), "-o", out.file("report"), "--quiet"}, rows, out);
}

TEST_F(CliOptions, CompareMakeSkyAndFarmRefuseEachBadValue) {
    const std::string a = out.file("input-a.exr"), b = out.file("input-b.exr");
    writeText(a, "x");  // parsing refuses before either is read
    writeText(b, "x");
    rows_ += runTable({"compare", a, b},
                      {
                          {{"--tolerance", "-1"}, "--tolerance"},
                          {{"--floor", "nan"}, "--floor"},
                          {{"--error-map-max", "0"}, "--error-map-max"},
                          {{"--error-map", out.file("e.exr")}, "--error-map"},
                          {{"--json", out.file("j.txt")}, "--json"},
                      },
                      out);
    rows_ += runTable({"compare", a}, {{{out.file("input-none.exr")}, "reference"}}, out);
    rows_ += runTable({"make-sky"},
                      {
                          {{out.file("sky.png")}, "output"},
                          {{out.file("sky.exr"), "--width", "0"}, "--width"},
                          {{out.file("sky.exr"), "--height", "-4"}, "--height"},
                          {{out.file("sky.exr"), "--sun-elevation", "100"}, "--sun-elevation"},
                          {{out.file("sky.exr"), "--sun-size", "nan"}, "--sun-size"},
                          {{out.file("sky.exr"), "--sun-intensity", "-1"}, "--sun-intensity"},
                          {{out.file("sky.exr"), "--sun-color", "1", "-1", "1"}, "--sun-color"},
                          {{out.file("sky.exr"), "--glow", "inf"}, "--glow"},
                      },
                      out);
    const std::string farm = out.file("input-farm");
    fs::create_directories(farm);
    rows_ +=
        runTable({"farm", "slurm", missingScene(), "--frames", "1-4", "--dir", farm},
                 {
                     {{"-o", out.file("f.####.png")}, "--output"},
                     {{"-o", out.file("f.####.exr"), "--chunk", "0"}, "--chunk"},
                     {{"-o", out.file("f.####.exr"), "--cpus-per-task", "-1"}, "--cpus-per-task"},
                     {{"-o", out.file("f.####.exr"), "--threshold", "nan"}, "--threshold"},
                 },
                 out);
    EXPECT_TRUE(fs::is_empty(farm)) << "the farm wrote into its folder";
}

TEST_F(CliOptions, MemoryRefusalSaysHowMuch) {
    // The figure the request needs and the figure available, in the one error line.
    ::setenv("MDLC_MEMORY_LIMIT", "1G", 1);
    const RunResult r = runMdlc({"render", missingScene(), "-o", out.file("out.exr"), "--quiet",
                                 "--width", "8192", "--height", "8192", "--aov", "cutsize,rays"},
                                60);
    ::unsetenv("MDLC_MEMORY_LIMIT");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "not enough memory for this render: it needs ");
    EXPECT_CONTAINS(r.err, "MDLC_MEMORY_LIMIT is 1.0 GiB");
    EXPECT_CONTAINS(r.err, "--width");
    EXPECT_TRUE(fs::is_empty(out.path()));
}

TEST_F(CliOptions, HelpStatesTheDefaultsTheCodeUses) {
    const RunResult r = runMdlc({"render", "--help"}, 60);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // The motion-blur counts: 0 is refused, the default is stated once and is the code's.
    EXPECT_CONTAINS(r.out, "instants the shutter is split into (default 8)");
    EXPECT_CONTAINS(r.out, "(default: one per instant, at most 129)");
    EXPECT_EQ(r.out.find("--time-instants INT=0"), std::string::npos);
    // The defaults shown (=VALUE) are captured from the option structs' initial values, after
    // the accepted range.
    EXPECT_CONTAINS(r.out, "--spp INT:[1, 2147483647]=1 ");
    EXPECT_CONTAINS(r.out, "--area-samples INT:[0, 2147483647]=256\n");
    EXPECT_CONTAINS(r.out, "--env-samples INT:[0, 2147483647]=1024\n");
    EXPECT_CONTAINS(r.out, "--fps FLOAT:> 0=24 ");
    EXPECT_CONTAINS(r.out, "--method TEXT=mdlc ");
    EXPECT_CONTAINS(r.out, "--time-instants INT:[1, 4096]\n");
}

TEST_F(CliOptions, OptionsThatDoNothingAreWarnedAbout) {
    const std::string scene = scenesDir() + "/cornell_area.gltf";
    const std::string exr = out.file("out.exr");
    const RunResult r = runMdlc({"render",     scene,
                                 "-o",         exr,
                                 "--quiet",    "--width",
                                 "8",          "--height",
                                 "8",          "--area-samples",
                                 "4",          "--method",
                                 "brute",      "--threshold",
                                 "0.1",        "--env-samples",
                                 "8",          "--indirect-depth",
                                 "2",          "--time-instants",
                                 "4",          "--focus-distance",
                                 "2",          "--seed-lock",
                                 "--exposure", "1"},
                                120);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_CONTAINS(r.err, "--threshold has no effect with --method brute");
    EXPECT_CONTAINS(r.err, "--env-samples has no effect without --env");
    EXPECT_CONTAINS(r.err, "--indirect-depth has no effect without --indirect");
    EXPECT_CONTAINS(r.err, "--time-instants has no effect without --shutter");
    EXPECT_CONTAINS(r.err, "--focus-distance has no effect without --aperture");
    EXPECT_CONTAINS(r.err, "--seed-lock has no effect without --frames");
    EXPECT_CONTAINS(r.err, "--exposure has no effect without --png");
    EXPECT_TRUE(fs::exists(exr));
}
