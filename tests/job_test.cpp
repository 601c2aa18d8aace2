// The library's render structure (integrator/method.h, integrator/integrator.h, job/):
//  - method options: declarations parse, check and resolve values, and refuse bad ones with a
//    message that names the option;
//  - a method added to a table of its own (options, counters, AOVs, a whole-image render)
//    renders through the job with no edit anywhere else;
//  - the cut kernels hand back the cuts they made, and those cuts add up to what they return;
//  - one Frame renders several methods with the same light points, and the render scene
//    outlives the scene description it was built from.

#include <gtest/gtest.h>

#include "app/integrators.h"
#include "core/error.h"
#include "integrator/lightcut_kernel.h"
#include "integrator/lightcuts.h"
#include "integrator/render_driver.h"
#include "job/render_job.h"
#include "mdlc/product_cut.h"
#include "scene/gltf_loader.h"
#include "support/desc_builder.h"
#include "support/test_support.h"

using namespace mdlc;

TEST(MethodOptions, ParseChecksKindAndDomain) {
    const auto t = integrator::OptionSpec::real("threshold", "h", 0.02, 0.0, 1.0);
    EXPECT_EQ(std::get<double>(t.parse("0.5")), 0.5);
    for (const char* bad : {"-1", "nan", "inf", "2", "", "0.1x", "abc"})
        EXPECT_NE(test::errorMessage([&] { t.parse(bad); }).find("--threshold"), std::string::npos)
            << bad;
    const auto m = integrator::OptionSpec::integer("max-cut", "h", 1000, 0, 2147483647);
    EXPECT_EQ(std::get<int64_t>(m.parse("0")), 0);
    for (const char* bad : {"-1", "1.5", "99999999999999999999", "2147483648"})
        EXPECT_NE(test::errorMessage([&] { m.parse(bad); }).find("--max-cut"), std::string::npos)
            << bad;
    const auto c = integrator::OptionSpec::choice("stop-rule", "h", "pixel", {"pixel", "max"});
    EXPECT_EQ(std::get<std::string>(c.parse("max")), "max");
    const std::string e = test::errorMessage([&] { c.parse("median"); });
    EXPECT_NE(e.find("--stop-rule median"), std::string::npos) << e;
    EXPECT_NE(e.find("pixel, max"), std::string::npos) << e;
}

TEST(MethodOptions, ResolveFillsDefaultsAndRefusesWhatTheMethodDoesNotDeclare) {
    const integrator::MethodInfo& lc = app::methodTable().get("lightcuts");
    const integrator::MethodInfo& md = app::methodTable().get("mdlc");
    // Each method's own default for the shared option.
    EXPECT_EQ(lc.resolve({}).integer("max-cut"), integrator::kLightcutsMaxCut);
    EXPECT_EQ(md.resolve({}).integer("max-cut"), md::kMdlcMaxCut);
    EXPECT_EQ(lc.resolve({}).word("stop-rule"), "variance");
    EXPECT_EQ(md.resolve({}).word("stop-rule"), "variance");
    EXPECT_EQ(app::methodTable().get("recon").resolve({}).word("stop-rule"), "variance");
    EXPECT_EQ(lc.resolve({{"threshold", 0.01}}).real("threshold"), 0.01);
    // An integer given for a real option is taken as the real.
    EXPECT_EQ(lc.resolve({{"threshold", int64_t{0}}}).real("threshold"), 0.0);
    EXPECT_NE(test::errorMessage([&] {
                  lc.resolve({{"threshold", -0.5}});
              }).find("--threshold"),
              std::string::npos);
    EXPECT_NE(test::errorMessage([&] {
                  lc.resolve({{"max-cut", 1.5}});
              }).find("--max-cut"),
              std::string::npos);
    const integrator::MethodInfo& brute = app::methodTable().get("brute");
    EXPECT_NE(test::errorMessage([&] {
                  brute.resolve({{"threshold", 0.1}});
              }).find("method brute"),
              std::string::npos);
    EXPECT_NE(
        test::errorMessage([&] { app::methodTable().get("nope"); }).find("brute, lightcuts, mdlc"),
        std::string::npos);
}

namespace {

/// A method that exists only in this test: every pixel's value is its option "level", its
/// counter counts the pixels, its AOV holds the pixel's x, and its whole-image render makes two
/// passes (even columns, then odd ones), as a method with anchors would.
class TwoPassIntegrator final : public integrator::Integrator {
  public:
    explicit TwoPassIntegrator(float level) : level_(level) {}
    std::unique_ptr<integrator::PixelWorker> makeWorker(
        const integrator::RenderContext&) const override {
        struct Worker final : integrator::PixelWorker {
            float level;
            explicit Worker(float l) : level(l) {}
            integrator::PixelResult renderPixel(int px, int) override {
                integrator::PixelResult r;
                r.color = Rgb(level);
                r.counters.method[0] = 1;
                r.values[0] = static_cast<float>(px);
                return r;
            }
        };
        return std::make_unique<Worker>(level_);
    }
    image::Image render(const integrator::RenderContext& ctx,
                        const integrator::RenderTarget& target,
                        PixelCounters* totals) const override {
        image::Image img = integrator::makeTargetImage(ctx, target);
        auto worker = makeWorker(ctx);
        for (int pass = 0; pass < 2; ++pass)
            for (int y = target.window.y0; y < target.window.y1; ++y)
                for (int x = target.window.x0 + pass; x < target.window.x1; x += 2) {
                    const integrator::PixelResult r = worker->renderPixel(x, y);
                    integrator::storePixel(img, target, x, y, r);
                    *totals += r.counters;
                }
        return img;
    }

  private:
    float level_;
};

integrator::MethodInfo twoPassMethod() {
    integrator::MethodInfo m;
    m.name = "twopass";
    m.description = "test method";
    m.options = {integrator::OptionSpec::real("level", "pixel value", 0.5, 0.0, 10.0)};
    m.counters = {{"pixels_seen", "pixels rendered by the two passes"}};
    m.aovs = {
        {"column", "the pixel's x", [](const integrator::PixelResult& r) { return r.values[0]; }}};
    m.make = [](const integrator::MethodOptions& o) {
        return std::make_unique<TwoPassIntegrator>(static_cast<float>(o.real("level")));
    };
    return m;
}

}  // namespace

TEST(RenderJob, AMethodRegisteredInItsOwnTableRendersThroughTheJob) {
    integrator::MethodTable table;
    integrator::registerCoreMethods(table);
    table.add(twoPassMethod());
    EXPECT_NE(test::errorMessage([&] { table.add(twoPassMethod()); }).find("twice"),
              std::string::npos);

    scene::SceneDesc desc = test::manyLightTestScene({20, 0.3f, false, false});
    desc.sourceFile = "(in-memory)";
    job::RenderOptions o;
    o.scene.camera.width = 12;
    o.scene.camera.height = 8;
    o.scene.lights.areaSamples = 8;
    o.render.method = "twopass";
    o.render.options.set("level", 2.0);
    o.render.aovs = {"column", "cutsize"};
    o.render.window = image::Window{2, 1, 11, 7};
    o.render.progress = false;
    const job::RenderResult r = job::render(desc, o, table);
    ASSERT_EQ(r.image.channels, (std::vector<std::string>{"R", "G", "B", "column", "cutsize"}));
    EXPECT_EQ(r.image.width(), 9);
    EXPECT_EQ(r.image.height(), 6);
    for (int y = 0; y < r.image.height(); ++y)
        for (int x = 0; x < r.image.width(); ++x) {
            EXPECT_EQ(r.image.at(x, y, 0), 2.f);
            EXPECT_EQ(r.image.at(x, y, 3), static_cast<float>(x + 2));
        }
    EXPECT_EQ(r.stats.totals.method[0], 54u);
    EXPECT_EQ(r.stats.toJson()["counters"]["pixels_seen"], 54u);
    EXPECT_EQ(job::optionsJson(o, table)["level"], 2.0);
    // What the method does not declare is refused before any work.
    o.render.aovs = {"anchor"};
    EXPECT_NE(test::errorMessage([&] { job::checkOptions(o, table); }).find("'anchor'"),
              std::string::npos);
    o.render.aovs = {};
    o.render.options.set("threshold", 0.1);
    EXPECT_NE(test::errorMessage([&] { job::checkOptions(o, table); }).find("--threshold"),
              std::string::npos);
}

TEST(RenderJob, OneFrameRendersSeveralMethodsOnTheSameLightPoints) {
    // The frame is built once; its scene outlives the description (the render scene owns what
    // it reads), and every method renders from the same light points and gather points: an
    // exhaustive cut of each equals brute force from the same frame.
    job::Frame frame;
    {
        scene::SceneDesc desc = test::manyLightTestScene({60, 0.3f, true, false});
        desc.sourceFile = "(in-memory)";
        job::SceneOptions so;
        so.camera.width = 16;
        so.camera.height = 12;
        so.lights.areaSamples = 16;
        so.lights.seed = 3;
        frame = job::buildFrame(desc, job::poseFrame(desc, {}), so);
    }  // the description is gone
    job::RenderRequest req;
    req.gather.spp = 3;
    req.gather.seed = 3;
    req.seed = 3;
    req.progress = false;
    req.method = "brute";
    const job::RenderResult ref = job::renderFrame(frame, req, app::methodTable());
    EXPECT_EQ(frame.lightTrees, nullptr);  // brute force needs no trees
    for (const char* m : {"lightcuts", "mdlc"}) {
        req.method = m;
        req.options = test::exhaustiveOptions();
        const job::RenderResult r = job::renderFrame(frame, req, app::methodTable());
        EXPECT_EQ(image::compareImages(r.image, ref.image, {1e-4, 1e-7}).fractionWithin(), 1.0)
            << m;
        EXPECT_EQ(r.stats.lightPoints, ref.stats.lightPoints);
    }
    // The trees were built once (by lightcuts) and kept for mdlc.
    ASSERT_NE(frame.lightTrees, nullptr);
    const auto* trees = frame.lightTrees.get();
    EXPECT_FALSE(job::buildLightTrees(frame, 3));
    EXPECT_EQ(frame.lightTrees.get(), trees);
    EXPECT_TRUE(job::buildLightTrees(frame, 4));  // another seed: other representatives
}

TEST(CutKernels, TheCutsTheyHandBackAddUpToTheirEstimates) {
    auto p = test::prepare(test::manyLightTestScene({300, 0.3f, true, false}), 10, 8, 4, 32, 2);
    light::InstantLightSets sets;
    sets.build(p.lights, {});
    std::vector<gather::GatherPoint> gps;
    integrator::CutStop stop;  // the defaults: τ = 0.02, pixel rule
    stop.pixelFraction = integrator::kLightcutsPixelFraction;
    integrator::LightcutKernel lightcut(p.scene->accel(), sets, stop);
    md::ProductCutKernel product(p.scene->accel(), sets, md::MdlcSettings{stop});
    int cutsSeen = 0;
    for (int y = 0; y < p.camera.height; ++y)
        for (int x = 0; x < p.camera.width; ++x) {
            gather::makeGatherPoints(*p.scene, p.camera, p.gather, x, y, gps);
            for (const auto& gp : gps) {
                if (!gp.surface) continue;
                PixelCounters c, c2;
                integrator::LightcutRecord rec;
                const Rgb est = lightcut.cut(gp, c, &rec);
                EXPECT_EQ(rec.nodes.size(), c.cutSize);
                // Every refinement replaced one node by two: the cut is its roots plus one node
                // per refined node listed.
                size_t roots = 0;
                for (const light::LightSet* set : {&sets.staticSet(), sets.movingSet(gp.instant)})
                    for (int t = 0; set && t < light::kNumLightTypes; ++t)
                        roots += set->forest.tree(static_cast<light::LightType>(t)).root >= 0;
                EXPECT_EQ(roots + rec.refined.size(), c.cutSize);
                // The record changes nothing: the same cut without it.
                EXPECT_EQ(lightcut.cut(gp, c2).luminance(), est.luminance());
                Rgb sum(0.f);
                for (const auto& n : rec.nodes) {
                    sum += n.estimate;
                    if (n.visibility != integrator::Visibility::Visible) {
                        EXPECT_TRUE(n.response.isBlack());
                    }
                }
                EXPECT_NEAR(sum.luminance(), est.luminance(), 1e-5f * (1.f + est.luminance()));
                ++cutsSeen;
            }
            Rgb emitted(0.f);
            for (const auto& gp : gps) emitted += gp.emission * gp.strength;
            PixelCounters c;
            md::ProductCutRecord rec;
            const Rgb est = product.cut(gps, emitted, 2, x, y, c, &rec);
            EXPECT_EQ(rec.pairs.size(), c.cutSize);
            Rgb sum(0.f);
            for (const auto& pr : rec.pairs) {
                sum += pr.estimate;
                const auto& g = product.gatherTree().nodes[pr.gatherNode];
                EXPECT_TRUE(product.gatherTree().contains(g, pr.gatherRep));
                EXPECT_TRUE(pr.set->forest.tree(pr.type).contains(pr.lightNode, pr.lightRep));
            }
            EXPECT_NEAR(sum.luminance(), est.luminance(), 1e-5f * (1.f + est.luminance()));
        }
    EXPECT_GT(cutsSeen, 100);
}

TEST(RenderJob, TheFramePosesDoNotChangeTheDescription) {
    // Posing for a frame time reads the animations without writing the description, so one
    // loaded scene serves every frame of a range.
    const std::string file = test::scenesDir() + "/roulette.gltf";
    const scene::SceneDesc desc = scene::loadGltf(file);
    ASSERT_FALSE(desc.animations.empty());
    const auto before = scene::flattenNodes(desc);
    job::FrameTime t;
    t.frame = 12;
    t.shutter = 0.5f;
    t.timeInstants = 4;
    const job::FramePoses poses = job::poseFrame(desc, t);
    EXPECT_EQ(poses.instants.size(), 4u);
    const auto after = scene::flattenNodes(desc);
    ASSERT_EQ(before.size(), after.size());
    bool moved = false;
    for (size_t i = 0; i < before.size(); ++i) {
        EXPECT_EQ(before[i].world, after[i].world);
        moved = moved || poses.frame[i].world != before[i].world;
    }
    EXPECT_TRUE(moved);
    t.timeInstants = 5000;
    EXPECT_NE(test::errorMessage([&] { job::poseFrame(desc, t); }).find("--time-instants"),
              std::string::npos);
}
