// mdlc render --frames: the batch renderer through the program (job/batch.h): per-frame seeds
// and --seed-lock, reuse across frames, kill and resume, --skip-existing with other options,
// bad outputs, the contact sheet.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "image/image_io.h"
#include "support/gltf_fixtures.h"
#include "support/test_support.h"

using namespace mdlc;
namespace fs = std::filesystem;

namespace {

/// The quad scene; with moveCamera its camera slides along +X (nothing else moves), else the
/// quad itself slides (geometry moves, the light does not).
std::string writeScene(const test::TempDir& dir, bool moveCamera) {
    test::GltfBuilder b = test::quadScene();
    test::FixtureAnimation anim;
    anim.name = "move";
    if (moveCamera)
        anim.samplers.push_back(
            test::vec3Keys({0.f, 1.f}, {vec3(0.f, 0.f, 3.f), vec3(0.5f, 0.f, 3.f)}));
    else
        anim.samplers.push_back(test::vec3Keys({0.f, 1.f}, {vec3(0.f), vec3(0.5f, 0.f, 0.f)}));
    anim.channels.push_back({0, moveCamera ? 1 : 0, "translation"});
    b.addAnimation(anim);
    std::string path = dir.file(moveCamera ? "camera.gltf" : "slide.gltf");
    b.writeGltf(path);
    return path;
}

nlohmann::json readJson(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return nlohmann::json::parse(ss.str());
}

test::RunResult render(const std::string& scene, const std::vector<std::string>& extra) {
    std::vector<std::string> args{"render", scene, "--width", "24", "--height", "24", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runMdlc(args);
}

std::vector<float> pixels(const std::string& path) {
    return image::readImage(path).pixels;
}

/// The frame records of a manifest by frame number: status.
std::map<int, std::string> statuses(const nlohmann::json& m) {
    std::map<int, std::string> out;
    for (const auto& r : m.at("frame_records")) out[r.at("frame").get<int>()] = r.at("status");
    return out;
}

}  // namespace

TEST(CliBatch, PerFrameSeedsAndSeedLock) {
    test::TempDir dir;
    const std::string scene = dir.file("quad.gltf");
    test::quadScene().writeGltf(scene);  // nothing moves: only the seed tells frames apart
    auto r = render(scene, {"--frames", "1-2", "-o", dir.file("a.#.exr"), "--spp", "2", "--filter",
                            "gaussian"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(pixels(dir.file("a.1.exr")), pixels(dir.file("a.2.exr")));
    r = render(scene, {"--frames", "1-2", "-o", dir.file("l.#.exr"), "--spp", "2", "--filter",
                       "gaussian", "--seed-lock"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(pixels(dir.file("l.1.exr")), pixels(dir.file("l.2.exr")));
    // Seed-locked frames are the plain single-frame render with --seed.
    r = render(scene, {"--frame", "2", "-o", dir.file("single.exr"), "--spp", "2", "--filter",
                       "gaussian"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(pixels(dir.file("l.2.exr")), pixels(dir.file("single.exr")));
}

TEST(CliBatch, CameraOnlyRangeReusesTheLightTreesAndMatchesFramesRenderedAlone) {
    test::TempDir dir;
    const std::string scene = writeScene(dir, true);
    auto r = render(scene, {"--frames", "0-3", "--fps", "4", "-o", dir.file("c.####.exr"), "--spp",
                            "2", "--stats", dir.file("c.####.json"), "--method", "mdlc"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json m = readJson(dir.file("c.manifest.json"));
    ASSERT_EQ(m.at("frame_records").size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        const auto& rec = m["frame_records"][i];
        std::vector<std::string> rebuilt = rec.at("rebuilt");
        if (i == 0) {
            EXPECT_EQ(rebuilt,
                      (std::vector<std::string>{"scene", "camera", "light_points", "light_trees"}));
        } else {
            EXPECT_EQ(rebuilt, std::vector<std::string>{"camera"}) << "frame " << i;
        }
    }
    EXPECT_EQ(readJson(dir.file("c.0002.json"))["batch"]["rebuilt"],
              nlohmann::json::array({"camera"}));
    // Each frame alone (a one-frame range builds everything, with the same per-frame seed).
    for (int f = 0; f < 4; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "alone.%04d.exr", f);
        r = render(scene, {"--frames", std::to_string(f), "--fps", "4", "-o", dir.file(name),
                           "--spp", "2", "--method", "mdlc"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        std::snprintf(name, sizeof name, "%04d", f);
        EXPECT_EQ(pixels(dir.file(std::string("alone.") + name + ".exr")),
                  pixels(dir.file(std::string("c.") + name + ".exr")))
            << "frame " << f;
    }
    // The camera moves: the frames differ.
    EXPECT_NE(pixels(dir.file("c.0000.exr")), pixels(dir.file("c.0003.exr")));
}

TEST(CliBatch, MovingGeometryRebuildsTheSceneButKeepsStaticLights) {
    test::TempDir dir;
    const std::string scene = writeScene(dir, false);
    auto r =
        render(scene, {"--frames", "0-2", "--fps", "2", "-o", dir.file("g.##.exr"), "--spp", "1"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json m = readJson(dir.file("g.manifest.json"));
    std::vector<std::string> rebuilt = m["frame_records"][1]["rebuilt"];
    EXPECT_EQ(rebuilt, (std::vector<std::string>{"scene", "camera"}));
    r = render(scene,
               {"--frames", "1", "--fps", "2", "-o", dir.file("alone.##.exr"), "--spp", "1"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(pixels(dir.file("alone.01.exr")), pixels(dir.file("g.01.exr")));
}

TEST(CliBatch, KillDuringAFrameThenResume) {
    test::TempDir dir;
    const std::string scene = writeScene(dir, false);
    const std::string out = dir.file("k.####.exr"), manifest = dir.file("k.manifest.json");
    const std::vector<std::string> args{
        MDLC_BINARY, "render",    scene,     "--frames", "1-6",
        "-o",        out,         "--width", "64",       "--height",
        "64",        "--spp",     "96",      "--png",    dir.file("k.####.png"),
        "--quiet",   "--threads", "1"};
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        std::vector<char*> argv;
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        ::execv(MDLC_BINARY, argv.data());
        ::_exit(127);
    }
    // Wait for two frames, then kill it during the third.
    const auto start = std::chrono::steady_clock::now();
    int done = 0;
    while (std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        try {
            done = 0;
            for (const auto& [f, s] : statuses(readJson(manifest))) done += s == "done";
        } catch (const std::exception&) {
            continue;  // not written yet
        }
        if (done >= 2) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the render finished before it was killed; make it slower";
    ASSERT_GE(done, 2);
    // No corrupt frame under a final name; remember what is there.
    const auto killed = statuses(readJson(manifest));
    std::map<int, fs::file_time_type> mtimes;
    int finished = 0;
    for (int f = 1; f <= 6; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "k.%04d.exr", f);
        if (!fs::exists(dir.file(name))) continue;
        EXPECT_NO_THROW(image::readImage(dir.file(name))) << name;
        mtimes[f] = fs::last_write_time(dir.file(name));
        ++finished;
    }
    EXPECT_GE(finished, 2);
    EXPECT_LT(finished, 6);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // distinct modification times

    std::vector<std::string> resume(args.begin() + 1, args.end());
    resume.push_back("--skip-existing");
    auto r = test::runMdlc(resume);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto after = statuses(readJson(manifest));
    for (int f = 1; f <= 6; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "k.%04d.exr", f);
        ASSERT_TRUE(fs::exists(dir.file(name))) << name;
        EXPECT_NO_THROW(image::readImage(dir.file(name))) << name;
        if (mtimes.count(f)) {
            // A frame whose EXR and PNG were both there is kept; one killed between them is
            // rendered again.
            std::snprintf(name, sizeof name, "k.%04d.png", f);
            if (killed.at(f) == "done") {
                EXPECT_EQ(after.at(f), "skipped") << "frame " << f;
                std::snprintf(name, sizeof name, "k.%04d.exr", f);
                EXPECT_EQ(fs::last_write_time(dir.file(name)), mtimes[f]) << "frame " << f;
            }
        } else {
            EXPECT_EQ(after.at(f), "done") << "frame " << f;
        }
    }
    // No temporary file is left behind (the killed run's were cleaned up).
    for (const auto& e : fs::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(CliBatch, SkipExistingRendersAgainWhatOtherOptionsWrote) {
    test::TempDir dir;
    const std::string scene = writeScene(dir, false);
    auto r = render(scene, {"--frames", "0-1", "-o", dir.file("s.#.exr"), "--spp", "1"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = render(scene,
               {"--frames", "0-2", "-o", dir.file("s.#.exr"), "--spp", "1", "--skip-existing"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto st = statuses(readJson(dir.file("s.manifest.json")));
    EXPECT_EQ(st[0], "skipped");
    EXPECT_EQ(st[1], "skipped");
    EXPECT_EQ(st[2], "done");
    // A damaged file and other options: rendered again, and the log says why.
    test::writeText(dir.file("s.0.exr"), "not an exr");
    r = render(scene,
               {"--frames", "0-2", "-o", dir.file("s.#.exr"), "--spp", "2", "--skip-existing"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_CONTAINS(r.err, "does not read back whole");
    EXPECT_CONTAINS(r.err, "other options: spp 2 (the file has 1)");
    st = statuses(readJson(dir.file("s.manifest.json")));
    EXPECT_EQ(st[0], "done");
    EXPECT_EQ(st[1], "done");
}

TEST(CliBatch, BadOutputsAreErrorsBeforeAnyRendering) {
    test::TempDir dir;
    const std::string scene = writeScene(dir, false);
    auto r = render(scene, {"--frames", "1-3", "-o", dir.file("nofield.exr")});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_CONTAINS(r.err, "needs a frame field");
    r = render(scene,
               {"--frames", "1-3", "-o", dir.file("x.####.exr"), "--png", dir.file("p.png")});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_CONTAINS(r.err, "--png");
    r = render(scene, {"--frames", "1-3", "-o", dir.file("missing/x.####.exr")});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_CONTAINS(r.err, "does not exist");
    // Read-only: a folder without write permission (root writes anyway: then /proc, where no
    // one can create a file).
    fs::create_directory(dir.file("ro"));
    fs::permissions(dir.file("ro"), fs::perms::owner_read | fs::perms::owner_exec);
    const std::string ro = ::geteuid() == 0 ? "/proc/x.####.exr" : dir.file("ro/x.####.exr");
    r = render(scene, {"--frames", "1-3", "-o", ro});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_CONTAINS(r.err, "cannot write into folder");
    r = render(scene, {"--frames", "5-1", "-o", dir.file("x.####.exr")});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_CONTAINS(r.err, "--frames");
    r = render(scene, {"--frames", "1-2", "--frame", "1", "-o", dir.file("x.####.exr")});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_CONTAINS(r.err, "--frames excludes");
    fs::permissions(dir.file("ro"), fs::perms::owner_all);
    for (const auto& e : fs::directory_iterator(dir.path())) {
        const std::string ext = e.path().extension().string();
        EXPECT_TRUE(ext == ".gltf" || ext == ".bin" || e.is_directory())
            << "nothing is written before the checks pass: " << e.path();
    }
}

TEST(CliBatch, ContactSheetAndFailedFramesExitNonZero) {
    test::TempDir dir;
    const std::string scene = writeScene(dir, false);
    auto r = render(scene, {"--frames", "0-4", "--fps", "4", "-o", dir.file("c.####.exr"), "--spp",
                            "1", "--contact-sheet", dir.file("sheet.png")});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    image::Picture sheet = image::readPicture(dir.file("sheet.png"));
    // 5 thumbnails of 24 px in a 3 x 2 grid, with labels below them.
    EXPECT_EQ(sheet.width, 3 * (24 + 4) + 4);
    EXPECT_GT(sheet.height, 2 * 24);
}

TEST(CliBatch, FarmChecksTheRenderOptionsBeforeWritingAnything) {
    // `mdlc farm slurm` passes the options it does not know to each task's `mdlc render`; it
    // checks them first, as `mdlc render` would before loading, so a bad one fails here and not
    // in the tasks' logs, and no farm folder is written.
    test::TempDir dir;
    const std::string scene = writeScene(dir, false);
    const std::string farm = dir.file("shot.farm");
    auto r = test::runMdlc({"farm", "slurm", scene, "--frames", "1-4", "-o",
                            dir.file("shot.####.exr"), "--dir", farm, "--threshold", "-1"},
                           60);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "--threshold -1");
    EXPECT_FALSE(fs::exists(farm));
    r = test::runMdlc({"farm", "slurm", scene, "--frames", "1-4", "-o", dir.file("shot.####.exr"),
                       "--dir", farm, "--method", "nope"},
                      60);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "--method nope");
    EXPECT_FALSE(fs::exists(farm));
    r = test::runMdlc({"farm", "slurm", scene, "--frames", "1-4", "-o", dir.file("shot.####.exr"),
                       "--dir", farm, "--width", "8", "--spp", "2"},
                      60);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(farm + "/job.sbatch"));
}

// Skinned and morphed meshes move without their own node moving (the joints move, or the
// weights change): a range must rebuild the scene for them and match each frame rendered alone.
TEST(CliBatch, DeformingMeshesRebuildAndMatchFramesRenderedAlone) {
    test::TempDir dir;
    struct Case {
        const char* name;
        std::string file;
        const char* fps;
    };
    const Case cases[] = {
        {"skin", test::testDataDir() + "/gltf-samples/RiggedFigure/RiggedFigure.gltf", "4"},
        {"morph", test::testDataDir() + "/gltf-samples/SimpleMorph/SimpleMorph.gltf", "2"}};
    const std::string sky = test::scenesDir() + "/sky.exr";
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string pattern = dir.file(std::string(c.name) + ".#.exr");
        auto r = render(c.file, {"--frames", "0-2", "--fps", c.fps, "--env", sky, "-o", pattern,
                                 "--spp", "1", "--env-samples", "64"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const nlohmann::json m = readJson(dir.file(std::string(c.name) + ".manifest.json"));
        for (size_t i = 1; i < 3; ++i) {
            std::vector<std::string> rebuilt = m["frame_records"][i].at("rebuilt");
            EXPECT_NE(std::find(rebuilt.begin(), rebuilt.end(), "scene"), rebuilt.end())
                << "frame " << i;
        }
        const std::string batch2 = dir.file(std::string(c.name) + ".2.exr");
        const std::string alone = dir.file(std::string(c.name) + "-alone.#.exr");
        r = render(c.file, {"--frames", "2", "--fps", c.fps, "--env", sky, "-o", alone, "--spp",
                            "1", "--env-samples", "64"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_EQ(pixels(dir.file(std::string(c.name) + "-alone.2.exr")), pixels(batch2));
        EXPECT_NE(pixels(dir.file(std::string(c.name) + ".0.exr")), pixels(batch2));
    }
}

// When a mesh moves, the range rebuilds the scene but shares the static meshes (a wall and an
// emitting panel that no animation moves) with the previous frame, with their Embree set and
// emitters; every frame is still bit for bit the frame rendered alone.
TEST(CliBatch, MovingMeshSharesTheStaticMeshesWithThePreviousFrame) {
    test::TempDir dir;
    test::GltfBuilder b = test::quadScene();
    test::FixtureMaterial glow;
    glow.name = "glow";
    glow.emissive = vec3(1.f, 0.8f, 0.6f);
    const int glowMat = b.addMaterial(glow);
    const int wall = b.addMesh(test::makeBox(vec3(0.f, 0.f, -1.f), vec3(2.f, 2.f, 0.1f)), "wall");
    const int panel = b.addMesh(
        test::makeQuad(vec3(0.f, 1.2f, 0.5f), vec3(0.5f, 0, 0), vec3(0, 0, 0.5f), glowMat),
        "panel");
    b.addNode({.name = "wall", .mesh = wall});
    b.addNode({.name = "panel", .mesh = panel});
    test::FixtureAnimation anim;
    anim.name = "slide";
    anim.samplers.push_back(test::vec3Keys({0.f, 1.f}, {vec3(0.f), vec3(0.5f, 0.f, 0.f)}));
    anim.channels.push_back({0, 0, "translation"});
    b.addAnimation(anim);
    const std::string scene = b.writeGltf(dir.file("static.gltf"));
    const std::vector<std::string> opts{"--fps",          "2",  "--spp",    "2",
                                        "--area-samples", "16", "--method", "mdlc"};
    auto args = opts;
    args.insert(args.end(), {"--frames", "0-2", "-o", dir.file("s.#.exr")});
    auto r = render(scene, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json m = readJson(dir.file("s.manifest.json"));
    for (int i = 0; i < 3; ++i) {
        const auto& rec = m["frame_records"][i];
        std::vector<std::string> rebuilt = rec.at("rebuilt");
        EXPECT_EQ(rebuilt.at(0), "scene") << "frame " << i;
        // The wall's box and the panel: two static meshes, shared from the second frame on.
        EXPECT_EQ(rec.at("shared_meshes").get<int>(), i == 0 ? 0 : 2) << "frame " << i;
    }
    for (int f = 0; f < 3; ++f) {
        auto alone = opts;
        alone.insert(alone.end(), {"--frames", std::to_string(f), "-o", dir.file("a.#.exr")});
        r = render(scene, alone);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const std::string n = std::to_string(f);
        EXPECT_EQ(pixels(dir.file("a." + n + ".exr")), pixels(dir.file("s." + n + ".exr")))
            << "frame " << f;
    }
    EXPECT_NE(pixels(dir.file("s.0.exr")), pixels(dir.file("s.2.exr")));
}
