// The program plays animations: --time, --frame with --fps, --animation selection.

#include <gtest/gtest.h>

#include "image/image_io.h"
#include "support/gltf_fixtures.h"
#include "support/test_support.h"

using namespace mdlc;

namespace {
/// The quad scene with its quad sliding along +X by 2 units between t = 0 and t = 1.
std::string writeSlidingQuad(const test::TempDir& dir) {
    test::GltfBuilder b = test::quadScene();
    test::FixtureAnimation anim;
    anim.name = "slide";
    anim.samplers.push_back(test::vec3Keys({0.f, 1.f}, {vec3(0.f), vec3(2.f, 0.f, 0.f)}));
    anim.channels.push_back({0, 0, "translation"});
    b.addAnimation(anim);
    std::string path = dir.file("slide.gltf");
    b.writeGltf(path);
    return path;
}

double sumOf(const image::Image& img) {
    double s = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) s += img.at(x, y, 0);
    return s;
}
}  // namespace

TEST(CliAnimation, FrameTimeMovesTheAnimatedNode) {
    test::TempDir dir;
    std::string scene = writeSlidingQuad(dir);
    auto render = [&](std::vector<std::string> extra, const std::string& out) {
        std::vector<std::string> args{"render", scene,      "-o", dir.file(out), "--width",
                                      "32",     "--height", "32", "--quiet"};
        args.insert(args.end(), extra.begin(), extra.end());
        auto r = test::runMdlc(args);
        EXPECT_EQ(r.exitCode, 0) << r.err;
        return image::readImage(dir.file(out));
    };
    image::Image t0 = render({"--time", "0"}, "t0.exr");
    image::Image t1 = render({"--time", "1"}, "t1.exr");
    image::Image f24 = render({"--frame", "24", "--fps", "24"}, "f24.exr");
    image::Image named = render({"--time", "1", "--animation", "slide"}, "named.exr");
    // The quad slides out of the centre of the view: less of it is lit and seen at t = 1.
    EXPECT_GT(sumOf(t0), 1.2 * sumOf(t1));
    EXPECT_EQ(t1.pixels, f24.pixels);  // frame 24 at 24 fps is t = 1
    EXPECT_EQ(t1.pixels, named.pixels);
}

TEST(CliAnimation, BadAnimationOptionsAreErrors) {
    test::TempDir dir;
    std::string scene = writeSlidingQuad(dir);
    auto r = test::runMdlc({"render", scene, "-o", dir.file("x.exr"), "--animation", "walk"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("slide"), std::string::npos) << r.err;  // lists what exists
    r = test::runMdlc({"render", scene, "-o", dir.file("x.exr"), "--time", "1", "--frame", "2"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("--frame"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}
