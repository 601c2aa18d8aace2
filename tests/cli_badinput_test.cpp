// Program-level contract for bad scenes: `mdlc render BAD.gltf -o OUT.exr --quiet` prints
// "mdlc: error: FILE: JSON.PATH: message" on stderr, exits with status 1 (not a crash, not a
// hang) and leaves no output image. Uses the loader's bad-input catalogue (gltf_fixtures.h).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "support/gltf_fixtures.h"
#include "support/test_support.h"

using namespace mdlc::test;

namespace {

/// The program refused the command cleanly: an exit status of 1..127 (not a signal), a message
/// containing every needle, and no output file.
void expectRefused(const RunResult& r, const std::string& out,
                   std::initializer_list<const char*> needles) {
    EXPECT_GE(r.exitCode, 1) << "exit " << r.exitCode;
    EXPECT_LT(r.exitCode, 128) << "killed by a signal";
    for (const char* n : needles) EXPECT_CONTAINS(r.err, n);
    EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace

TEST(CliBadInput, EveryBadSceneFailsWithItsJsonPath) {
    TempDir tmp;
    const auto fixtures = writeBadFixtures(tmp.file("bad"));
    ASSERT_FALSE(fixtures.empty());
    for (const auto& f : fixtures) {
        SCOPED_TRACE(f.name);
        const std::string out = tmp.file(f.name + ".exr");
        RunResult r = runMdlc({"render", f.file, "-o", out, "--quiet"}, 60);
        EXPECT_EQ(r.exitCode, 1) << r.err;
        EXPECT_CONTAINS(r.err, "mdlc: error: " + f.file + ": ");
        EXPECT_CONTAINS(r.err, f.expect);
        EXPECT_FALSE(std::filesystem::exists(out));
    }
}

TEST(CliBadInput, MissingSceneFile) {
    TempDir tmp;
    const std::string out = tmp.file("out.exr");
    RunResult r = runMdlc({"render", tmp.file("none.gltf"), "-o", out, "--quiet"}, 60);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "mdlc: error: ");
    EXPECT_CONTAINS(r.err, tmp.file("none.gltf"));
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CliBadInput, UnknownOptionIsRejected) {
    TempDir tmp;
    const std::string scene = quadScene().writeGltf(tmp.file("x.gltf"));
    // As the issue states it: non-zero exit and a message (which problem is reported first,
    // the unknown option or the missing -o, is the command line's choice).
    RunResult r = runMdlc({"render", scene, "--no-such-option"}, 60);
    EXPECT_GE(r.exitCode, 1) << "exit " << r.exitCode;
    EXPECT_LT(r.exitCode, 128) << "killed by a signal";
    EXPECT_CONTAINS(r.err, "mdlc: error: ");
    // With everything else valid, the message must name the unknown option.
    const std::string out = tmp.file("out.exr");
    r = runMdlc({"render", scene, "-o", out, "--quiet", "--no-such-option"}, 60);
    expectRefused(r, out, {"no-such-option"});
}

TEST(CliBadInput, NegativeMaxCutIsRejected) {
    // --max-cut 0 means no cap; a negative cap is an error that names the option (the methods'
    // own defaults apply only when the option is not given).
    TempDir tmp;
    const std::string scene = quadScene().writeGltf(tmp.file("x.gltf"));
    const std::string out = tmp.file("out.exr");
    RunResult r = runMdlc({"render", scene, "-o", out, "--quiet", "--max-cut", "-1"}, 60);
    expectRefused(r, out, {"--max-cut"});
    r = runMdlc(
        {"render", scene, "-o", out, "--quiet", "--max-cut", "0", "--width", "4", "--height", "4"},
        60);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(out));
}

TEST(CliBadInput, UnknownStopRuleIsRejected) {
    TempDir tmp;
    const std::string scene = quadScene().writeGltf(tmp.file("x.gltf"));
    const std::string out = tmp.file("out.exr");
    expectRefused(runMdlc({"render", scene, "-o", out, "--quiet", "--stop-rule", "median"}, 60),
                  out, {"--stop-rule", "median"});
}

TEST(CliSummary, NamesTheCutSettings) {
    // The end-of-render summary says how the cut stopped: threshold, rule and the per-cluster
    // threshold it implies (a quarter of τ for lightcuts, an eighth for mdlc at several gather
    // points), and the cap.
    TempDir tmp;
    const std::string scene = quadScene().writeGltf(tmp.file("x.gltf"));
    const std::string out = tmp.file("out.exr");
    const std::vector<std::string> base = {"render",  scene, "-o",       out,
                                           "--width", "4",   "--height", "4"};
    auto with = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = base;
        args.insert(args.end(), extra.begin(), extra.end());
        return runMdlc(args, 60);
    };
    RunResult r = with({"--method", "lightcuts"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_CONTAINS(r.err,
                    "cut: threshold 0.02, rule variance (each cluster within 0.005 of the "
                    "total), max 1000");
    r = with({"--method", "mdlc", "--threshold", "0.04", "--max-cut", "0", "--stop-rule", "pixel"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_CONTAINS(r.err,
                    "cut: threshold 0.04, rule pixel (each cluster within 0.005 of the "
                    "total; 0.01 in pixels of one gather point), no cap");
    r = with({"--method", "lightcuts", "--stop-rule", "max"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_CONTAINS(r.err, "rule max (each cluster within 0.02 of the total)");
    r = with({"--method", "brute"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err.find("cut: threshold"), std::string::npos);
}

TEST(CliMethodOptions, CheckedFromTheMethodsDeclarationsBeforeLoading) {
    // The method options come from the methods' declarations (integrator/method.h): a value
    // outside the declared domain is refused with the option and the domain named, before the
    // scene is read (the scene here does not exist, and the message is about the option); an
    // option the chosen method does not declare is a warning, not silence.
    TempDir tmp;
    const std::string out = tmp.file("out.exr");
    for (std::vector<std::string> bad : {std::vector<std::string>{"--threshold", "-1"},
                                         {"--threshold", "nan"},
                                         {"--threshold", "0.1x"},
                                         {"--max-cut", "1.5"},
                                         {"--stop-rule", "median"}}) {
        std::vector<std::string> args = {"render", tmp.file("none.gltf"), "-o", out, "--quiet"};
        args.insert(args.end(), bad.begin(), bad.end());
        RunResult r = runMdlc(args, 60);
        SCOPED_TRACE(bad[0] + " " + bad[1]);
        expectRefused(r, out, {bad[0].c_str(), "expected"});
        EXPECT_EQ(r.err.find("none.gltf"), std::string::npos) << r.err;
    }
    const std::string scene = quadScene().writeGltf(tmp.file("x.gltf"));
    RunResult r = runMdlc({"render", scene, "-o", out, "--quiet", "--width", "4", "--height", "4",
                           "--method", "brute", "--threshold", "0.1"},
                          60);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_CONTAINS(r.err, "--threshold has no effect with --method brute");
    // Help and `mdlc methods` come from the same declarations.
    r = runMdlc({"render", "--help"}, 60);
    EXPECT_CONTAINS(r.out, "--max-cut");
    EXPECT_CONTAINS(r.out, "lightcuts: largest cut, per gather point; 0 = none (default 1000)");
    r = runMdlc({"methods"}, 60);
    EXPECT_CONTAINS(r.out, "--stop-rule (one of pixel, max, rss, variance, default variance)");
    r = runMdlc({"--version"}, 60);
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_CONTAINS(r.out, "mdlc 0.");
}

namespace {
/// Sets an environment variable for the scope (the mdlc processes the test runs inherit it).
struct ScopedEnv {
    std::string name;
    ScopedEnv(const char* n, const char* value) : name(n) { ::setenv(n, value, 1); }
    ~ScopedEnv() { ::unsetenv(name.c_str()); }
};
}  // namespace

// OpenImageIO is loaded only for what needs it (src/image/oiio_module.h): a render that writes
// only EXR never maps it (0.4 s and 120 MB of start-up saved), one that writes a PNG does.
// LD_DEBUG=files makes the dynamic loader name every object it loads on stderr.
TEST(CliStartup, OpenImageIOIsLoadedOnlyForThePngItWrites) {
    TempDir tmp;
    const std::vector<std::string> base = {"render",         scenesDir() + "/default.gltf",
                                           "--width",        "8",
                                           "--height",       "6",
                                           "--quiet",        "-o",
                                           tmp.file("a.exr")};
    RunResult exrOnly, withPng;
    {
        ScopedEnv debug("LD_DEBUG", "files");
        exrOnly = runMdlc(base, 60);
        std::vector<std::string> png = base;
        png.insert(png.end(), {"--png", tmp.file("a.png")});
        withPng = runMdlc(png, 60);
    }
    ASSERT_EQ(exrOnly.exitCode, 0) << exrOnly.err;
    ASSERT_EQ(withPng.exitCode, 0) << withPng.err;
    EXPECT_CONTAINS(exrOnly.err, "libOpenEXR");  // the loader's trace is there
    EXPECT_EQ(exrOnly.err.find("libOpenImageIO"), std::string::npos);
    EXPECT_EQ(exrOnly.err.find("mdlc_oiio.so"), std::string::npos);
    EXPECT_CONTAINS(withPng.err, "mdlc_oiio.so");
    EXPECT_CONTAINS(withPng.err, "libOpenImageIO");
    EXPECT_TRUE(std::filesystem::exists(tmp.file("a.png")));
}

// Without the module, what needs it is refused before the render, naming where it was looked
// for, and nothing is written; what does not need it still works.
TEST(CliBadInput, PngWithoutOpenImageIOsModuleIsRefusedBeforeRendering) {
    TempDir tmp;
    ScopedEnv missing("MDLC_OIIO_MODULE", "/nonexistent/mdlc_oiio.so");
    const std::vector<std::string> base = {"render",         scenesDir() + "/default.gltf",
                                           "--width",        "8",
                                           "--height",       "6",
                                           "--quiet",        "-o",
                                           tmp.file("a.exr")};
    std::vector<std::string> png = base;
    png.insert(png.end(), {"--png", tmp.file("a.png")});
    const RunResult r = runMdlc(png, 60);
    expectRefused(r, tmp.file("a.exr"),
                  {"mdlc: error: ", "/nonexistent/mdlc_oiio.so", "MDLC_OIIO_MODULE"});
    EXPECT_FALSE(std::filesystem::exists(tmp.file("a.png")));
    const RunResult exr = runMdlc(base, 60);
    EXPECT_EQ(exr.exitCode, 0) << exr.err;
    EXPECT_TRUE(std::filesystem::exists(tmp.file("a.exr")));
}
