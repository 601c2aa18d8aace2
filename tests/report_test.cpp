// The comparison report (job/report.h, job/report_html.h, `mdlc report`):
//  - each number on images whose errors are known: RMSE, relMSE, mean relative error, p99,
//    the share over the threshold, the speed-up and the counts per pixel;
//  - base64 against RFC 4648's test vectors;
//  - the page holds every method, every image and every column; a method that declares an
//    "anchor" AOV (here a test method in a table of its own) gets its anchor mask;
//  - bad options get a plain error naming the option, before anything renders: an unknown
//    method in --methods, a reference of another size or data window, an output folder that
//    cannot be written.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/integrators.h"
#include "core/error.h"
#include "image/compare.h"
#include "image/image_io.h"
#include "integrator/integrator.h"
#include "job/report.h"
#include "job/report_html.h"
#include "support/desc_builder.h"
#include "support/gltf_fixtures.h"
#include "support/test_support.h"

using namespace mdlc;

namespace {

image::Image flat(int w, int h, float v) {
    const image::Window win{0, 0, w, h};
    image::Image img = image::Image::make(win, win, {"R", "G", "B"});
    std::fill(img.pixels.begin(), img.pixels.end(), v);
    return img;
}

std::string readFile(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

size_t count(const std::string& text, const std::string& part) {
    size_t n = 0;
    for (size_t p = text.find(part); p != std::string::npos; p = text.find(part, p + 1)) ++n;
    return n;
}

/// A method that exists only in this test: a flat grey image, and an "anchor" AOV that marks
/// every fourth pixel of every fourth row (what reconstruction cuts declare).
integrator::MethodInfo anchoredMethod() {
    struct Worker final : integrator::PixelWorker {
        integrator::PixelResult renderPixel(int px, int py) override {
            integrator::PixelResult r;
            r.color = Rgb(0.25f);
            r.counters.shadowRays = 2;
            r.counters.pairsEvaluated = 3;
            r.counters.cutSize = 3;
            r.values[0] = (px % 4 == 0 && py % 4 == 0) ? 1.f : 2.f;  // 2+: a block level
            return r;
        }
    };
    struct Anchored final : integrator::Integrator {
        std::unique_ptr<integrator::PixelWorker> makeWorker(
            const integrator::RenderContext&) const override {
            return std::make_unique<Worker>();
        }
    };
    integrator::MethodInfo m;
    m.name = "anchored";
    m.description = "test method with anchors";
    m.aovs = {{"anchor", "1 at anchor pixels",
               [](const integrator::PixelResult& r) { return r.values[0]; }}};
    m.make = [](const integrator::MethodOptions&) { return std::make_unique<Anchored>(); };
    return m;
}

job::ReportOptions smallReport(const std::string& dir) {
    job::ReportOptions o;
    o.job.scene.camera.width = 16;
    o.job.scene.camera.height = 12;
    o.job.scene.lights.areaSamples = 8;
    o.job.render.gather.spp = 2;
    o.job.render.progress = false;
    o.job.seed = 3;
    o.outDir = dir;
    return o;
}

scene::SceneDesc smallScene() {
    scene::SceneDesc desc = test::manyLightTestScene({40, 0.3f, true, false});
    desc.sourceFile = "in-memory.gltf";
    return desc;
}

}  // namespace

TEST(ReportMetrics, KnownErrorsGiveKnownNumbers) {
    // 10×10 pixels of reference 1; the first 10 pixels are 1.1 in every channel (relative
    // error 0.1), the rest exact.
    image::Image ref = flat(10, 10, 1.f), test = flat(10, 10, 1.f);
    for (int i = 0; i < 10; ++i)
        for (int c = 0; c < 3; ++c) test.at(i, 0, c) = 1.1f;
    image::CompareOptions o;
    o.relTolerance = 0.02;
    o.absFloor = 1e-3;
    o.relMseEpsilon = 1e-2;
    const image::CompareResult r = image::compareImages(test, ref, o);
    const double e = 1.1f - 1.f;  // the error as float arithmetic makes it
    EXPECT_NEAR(r.rmse, std::sqrt(0.1 * e * e), 1e-9);
    EXPECT_NEAR(r.relMse, 0.1 * e * e / (1.0 + 1e-2), 1e-12);
    EXPECT_NEAR(r.meanRelError, 0.1 * e, 1e-9);
    EXPECT_NEAR(r.relErrorP99, e, 1e-9);  // pixel 98 of the sorted 100 is one of the ten
    EXPECT_EQ(r.relErrorP50, 0.0);
    EXPECT_NEAR(r.fractionOver(), 0.1, 1e-12);
    EXPECT_NEAR(r.toJson().at("rel_mse").get<double>(), r.relMse, 1e-15);
    // A tolerance above the error: no pixel over it.
    o.relTolerance = 0.2;
    EXPECT_EQ(image::compareImages(test, ref, o).fractionOver(), 0.0);
}

TEST(ReportMetrics, RelMseEpsilonAndTheFloorOnBlackPixels) {
    // Pixel 0: reference 0, test 0.1 (every channel); pixel 1 exact at 1.
    image::Image ref = flat(2, 1, 1.f), test = flat(2, 1, 1.f);
    for (int c = 0; c < 3; ++c) {
        ref.at(0, 0, c) = 0.f;
        test.at(0, 0, c) = 0.1f;
    }
    image::CompareOptions o;  // 0.02, floor 1e-3, ε 1e-2
    const image::CompareResult r = image::compareImages(test, ref, o);
    const double e = 0.1f;
    EXPECT_NEAR(r.relMse, 0.5 * e * e / 1e-2, 1e-9);  // (0.1² / (0 + ε)) over half the values
    EXPECT_NEAR(r.rmse, std::sqrt(0.5 * e * e), 1e-9);
    EXPECT_EQ(r.meanRelError, 0.0);          // pixel 0 is below the floor, pixel 1 exact
    EXPECT_TRUE(std::isinf(r.relErrorP99));  // no tolerance admits an error on black
    EXPECT_NEAR(r.fractionOver(), 0.5, 1e-12);
    o.relMseEpsilon = 1.0;
    EXPECT_NEAR(image::compareImages(test, ref, o).relMse, 0.5 * e * e, 1e-9);
}

TEST(ReportMetrics, SpeedUpAndCountsPerPixel) {
    EXPECT_DOUBLE_EQ(job::speedUp(10.0, 2.0), 5.0);
    EXPECT_TRUE(std::isnan(job::speedUp(10.0, 0.0)));
    EXPECT_TRUE(std::isnan(job::speedUp(std::nan(""), 1.0)));
    EXPECT_TRUE(std::isnan(job::speedUp(-1.0, 1.0)));

    image::Image ref = flat(10, 10, 1.f), test = flat(10, 10, 1.f);
    test.at(3, 3, 1) = 1.5f;  // one channel of one pixel off by 0.5
    RenderStats s;
    s.pixels = 100;
    s.totals.shadowRays = 250;
    s.totals.pairsEvaluated = 1000;
    s.timeRender = 0.5;
    s.timeBuild = 0.25;
    job::ReportOptions o;
    o.threshold = 0.1;
    const job::MethodMetrics m = job::methodMetrics(test, s, ref, 2.0, o);
    EXPECT_DOUBLE_EQ(m.speedup, 4.0);
    EXPECT_DOUBLE_EQ(m.raysPerPixel, 2.5);
    EXPECT_DOUBLE_EQ(m.pairsPerPixel, 10.0);
    EXPECT_DOUBLE_EQ(m.timeRender, 0.5);
    EXPECT_NEAR(m.rmse, std::sqrt(0.25 / 300.0), 1e-9);
    EXPECT_NEAR(m.relMse, 0.25 / (1.0 + 1e-2) / 300.0, 1e-12);
    EXPECT_NEAR(m.meanRelError, 0.5 / 100.0, 1e-9);
    EXPECT_NEAR(m.relErrorP99, 0.0, 1e-12);  // 99 of 100 pixels are exact
    EXPECT_NEAR(m.fractionOver, 0.01, 1e-12);
    const auto j = m.toJson();
    EXPECT_DOUBLE_EQ(j.at("speedup").get<double>(), 4.0);
    EXPECT_TRUE(job::methodMetrics(test, s, ref, std::nan(""), o).toJson().at("speedup").is_null());
}

TEST(ReportHtml, Base64OfTheRfc4648Vectors) {
    EXPECT_EQ(job::base64(""), "");
    EXPECT_EQ(job::base64("f"), "Zg==");
    EXPECT_EQ(job::base64("fo"), "Zm8=");
    EXPECT_EQ(job::base64("foo"), "Zm9v");
    EXPECT_EQ(job::base64("foob"), "Zm9vYg==");
    EXPECT_EQ(job::base64("fooba"), "Zm9vYmE=");
    EXPECT_EQ(job::base64("foobar"), "Zm9vYmFy");
    EXPECT_EQ(job::base64(std::string("\xff\x00\xfe", 3)), "/wD+");
    EXPECT_EQ(job::htmlEscape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
}

TEST(Report, ThePageHoldsEveryMethodImageAndColumn) {
    integrator::MethodTable table;
    integrator::registerCoreMethods(table);
    table.add(anchoredMethod());
    test::TempDir tmp;
    job::ReportOptions o = smallReport(tmp.file("out"));
    o.methods = {"lightcuts", "anchored"};
    const job::Report r = job::runReport(smallScene(), o, table);

    ASSERT_EQ(r.methods.size(), 2u);
    EXPECT_EQ(r.reference.method, "brute");
    // Same frame: the same light points for everyone.
    EXPECT_EQ(r.methods[0].stats.lightPoints, r.reference.stats.lightPoints);
    EXPECT_EQ(r.methods[1].stats.lightPoints, r.reference.stats.lightPoints);
    // The anchored method: its known counters and anchors.
    EXPECT_DOUBLE_EQ(r.methods[1].metrics.raysPerPixel, 2.0);  // its per-pixel counters
    EXPECT_DOUBLE_EQ(r.methods[1].anchorFraction, 4.0 * 3 / (16 * 12));
    EXPECT_LT(r.methods[0].anchorFraction, 0);  // lightcuts declares no anchors
    EXPECT_FALSE(r.methods[0].files.count("anchor"));

    const std::string html = readFile(tmp.file("out/report.html"));
    const auto json = nlohmann::json::parse(readFile(tmp.file("out/report.json")));
    // Every image written is embedded, byte for byte, and nothing is linked from outside.
    std::vector<std::string> pngs = {"reference.png"};
    for (const char* m : {"lightcuts", "anchored"})
        for (const char* kind : {".png", "-error.png", "-cutsize.png", "-rays.png"})
            pngs.push_back(std::string(m) + kind);
    pngs.push_back("anchored-anchor.png");
    for (const std::string& f : pngs) {
        SCOPED_TRACE(f);
        ASSERT_TRUE(std::filesystem::exists(tmp.file("out/" + f)));
        EXPECT_CONTAINS(html,
                        "data:image/png;base64," + job::base64(readFile(tmp.file("out/" + f))));
    }
    EXPECT_EQ(count(html, "<img "), pngs.size());
    EXPECT_EQ(count(html, "src=\"http"), 0u);
    for (const char* exr : {"reference.exr", "lightcuts.exr", "anchored.exr"})
        EXPECT_TRUE(std::filesystem::exists(tmp.file(std::string("out/") + exr))) << exr;
    // Every method and every column.
    for (const char* m : {"brute", "lightcuts", "anchored"}) EXPECT_CONTAINS(html, m);
    for (const char* col :
         {"render time (s)", "speed-up", "shadow rays / pixel", "pairs / pixel", "RMSE", "relMSE",
          "mean rel. error", "p99 rel. error", "pixels over threshold"})
        EXPECT_CONTAINS(html, std::string("<th>") + col + "</th>");
    EXPECT_CONTAINS(html, "FLIP is not reported");
    // The JSON has the same numbers.
    ASSERT_EQ(json.at("methods").size(), 2u);
    for (const char* key :
         {"time_render_s", "speedup", "shadow_rays_per_pixel", "pairs_per_pixel", "rmse", "rel_mse",
          "mean_rel_error", "rel_error_p99", "fraction_over_threshold"})
        EXPECT_TRUE(json["methods"][0].contains(key)) << key;
    EXPECT_DOUBLE_EQ(json["methods"][0]["rel_mse"].get<double>(), r.methods[0].metrics.relMse);
    EXPECT_DOUBLE_EQ(json.at("threshold").get<double>(), 0.02);
    // The written EXR is what was compared: comparing it again gives the same relMSE.
    const image::Image lc = image::readImage(tmp.file("out/lightcuts.exr"));
    const image::Image ref = image::readImage(tmp.file("out/reference.exr"));
    EXPECT_NEAR(image::compareImages(lc, ref, job::compareOptionsOf(o)).relMse,
                r.methods[0].metrics.relMse, 1e-12);
}

TEST(Report, AReferenceFileIsUsedAndChecked) {
    test::TempDir tmp;
    // The reference: brute force rendered by a first report.
    job::ReportOptions o = smallReport(tmp.file("first"));
    o.methods = {"lightcuts"};
    const job::Report first = job::runReport(smallScene(), o, app::methodTable());
    const std::string refFile = tmp.file("first/reference.exr");

    o.outDir = tmp.file("second");
    o.reference = refFile;
    const job::Report second = job::runReport(smallScene(), o, app::methodTable());
    EXPECT_EQ(second.referenceFile, refFile);
    EXPECT_TRUE(second.referenceTimeKnown);  // from the file's mdlc:stats
    EXPECT_DOUBLE_EQ(second.methods[0].metrics.relMse, first.methods[0].metrics.relMse);
    EXPECT_CONTAINS(readFile(tmp.file("second/report.html")), refFile);

    // Another size, another data window: refused before rendering, naming --reference.
    o.outDir = tmp.file("third");
    o.job.scene.camera.width = 20;
    std::string msg =
        test::errorMessage([&] { job::runReport(smallScene(), o, app::methodTable()); });
    EXPECT_CONTAINS(msg, "--reference " + refFile);
    EXPECT_CONTAINS(msg, "16x12");
    EXPECT_CONTAINS(msg, "20x12");
    EXPECT_FALSE(std::filesystem::exists(tmp.file("third/lightcuts.exr")));
    o.job.scene.camera.width = 16;
    o.job.render.window = image::Window{2, 2, 10, 8};
    msg = test::errorMessage([&] { job::runReport(smallScene(), o, app::methodTable()); });
    EXPECT_CONTAINS(msg, "--reference " + refFile);
    EXPECT_CONTAINS(msg, "data window");
    EXPECT_FALSE(std::filesystem::exists(tmp.file("third/lightcuts.exr")));
}

TEST(Report, BadOptionsNameTheOption) {
    test::TempDir tmp;
    job::ReportOptions o = smallReport(tmp.file("out"));
    o.methods = {"mdlc", "nope"};
    std::string msg = test::errorMessage([&] { job::checkReport(o, app::methodTable()); });
    EXPECT_CONTAINS(msg, "--methods: unknown method 'nope'");
    EXPECT_CONTAINS(msg, "brute, lightcuts, mdlc");
    o.methods = {"mdlc", "mdlc"};
    EXPECT_CONTAINS(test::errorMessage([&] { job::checkReport(o, app::methodTable()); }),
                    "--methods: 'mdlc' is given twice");
    o.methods = {};
    EXPECT_CONTAINS(test::errorMessage([&] { job::checkReport(o, app::methodTable()); }),
                    "--methods");
    o.methods = {"mdlc"};
    o.reference = tmp.file("none.exr");
    EXPECT_CONTAINS(test::errorMessage([&] { job::checkReport(o, app::methodTable()); }),
                    "--reference " + tmp.file("none.exr"));
    o.reference = "brute";
    // A folder that cannot be made (its parent is a file).
    test::writeText(tmp.file("file"), "x");
    o.outDir = tmp.file("file/out");
    EXPECT_CONTAINS(test::errorMessage([&] { job::checkReport(o, app::methodTable()); }),
                    "-o " + tmp.file("file/out"));
}

// The program: the same checks reach the user as one error line, before any rendering.
TEST(ReportCli, RendersAPageAndRefusesBadOptions) {
    test::TempDir tmp;
    const std::string scene = test::quadScene().writeGltf(tmp.file("x.gltf"));
    const std::string out = tmp.file("out");
    test::RunResult r = test::runMdlc({"report", scene, "--methods", "mdlc,lightcuts", "--width",
                                       "8", "--height", "6", "--threshold", "0.05", "-o", out},
                                      120);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_CONTAINS(r.err, "rendering the reference, brute");  // progress of the long render
    EXPECT_TRUE(std::filesystem::exists(out + "/report.html"));
    const auto json = nlohmann::json::parse(readFile(out + "/report.json"));
    EXPECT_DOUBLE_EQ(json.at("threshold").get<double>(), 0.05);
    EXPECT_EQ(json.at("methods").size(), 2u);

    const std::string out2 = tmp.file("out2");
    r = test::runMdlc({"report", scene, "--methods", "mdlc,bogus", "-o", out2, "--quiet"}, 60);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "mdlc: error: --methods: unknown method 'bogus'");
    EXPECT_FALSE(std::filesystem::exists(out2));

    test::writeText(tmp.file("plain"), "x");
    r = test::runMdlc({"report", scene, "-o", tmp.file("plain/sub"), "--quiet"}, 60);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "mdlc: error: -o " + tmp.file("plain/sub"));

    // A reference of another size is refused before anything is rendered.
    r = test::runMdlc({"report", scene, "--methods", "mdlc", "--reference", out + "/reference.exr",
                       "--width", "10", "--height", "6", "-o", out2, "--quiet"},
                      60);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "mdlc: error: --reference " + out +
                               "/reference.exr: the image is 8x6 "
                               "but the render is 10x6");
    EXPECT_FALSE(std::filesystem::exists(out2 + "/mdlc.exr"));
}

TEST(ReportCli, FramesGiveAReportPerFrameAndASummaryRow) {
    // `--frames`: a whole report per frame in DIR/frame_NNNN/, and in DIR a summary with one row
    // per frame and method and, per method, the mean over the frames and the worst frame.
    test::TempDir tmp;
    const std::string scene = test::scenesDir() + "/roulette.gltf";
    const std::string out = tmp.file("frames");
    test::RunResult r =
        test::runMdlc({"report", scene, "--methods", "mdlc,lightcuts", "--frames", "2,5-6",
                       "--width", "12", "--height", "9", "--quiet", "-o", out},
                      240);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (const char* f : {"frame_0002", "frame_0005", "frame_0006"})
        EXPECT_TRUE(std::filesystem::exists(out + "/" + f + "/report.html")) << f;
    const auto json = nlohmann::json::parse(readFile(out + "/report.json"));
    EXPECT_EQ(json.at("frames"), nlohmann::json::array({2, 5, 6}));
    ASSERT_EQ(json.at("rows").size(), 6u);
    for (const char* m : {"mdlc", "lightcuts"}) {
        const auto& s = json.at("summary").at(m);
        // The mean is the mean of the rows, and the worst frame is the one with most relMSE.
        double sum = 0, worst = -1;
        int worstFrame = -1;
        for (const auto& row : json.at("rows")) {
            if (row.at("method") != m) continue;
            sum += row.at("rel_mse").get<double>();
            if (row.at("rel_mse").get<double>() > worst)
                worst = row.at("rel_mse").get<double>(), worstFrame = row.at("frame").get<int>();
        }
        EXPECT_NEAR(s.at("mean").at("rel_mse").get<double>(), sum / 3, 1e-12 + 1e-9 * sum) << m;
        EXPECT_EQ(s.at("worst_frame").get<int>(), worstFrame) << m;
    }
    const std::string html = readFile(out + "/report.html");
    EXPECT_CONTAINS(html, "frame_0005/report.html");
    EXPECT_CONTAINS(html, "mean (worst: frame");
    EXPECT_CONTAINS(html, "FLIP");
    // A bad range is refused before anything renders.
    r = test::runMdlc({"report", scene, "--frames", "5-1", "-o", tmp.file("bad"), "--quiet"}, 60);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "--frames");
    EXPECT_FALSE(std::filesystem::exists(tmp.file("bad") + "/report.json"));
}
