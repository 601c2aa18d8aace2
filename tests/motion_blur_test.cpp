// Motion blur: the shutter's instants are Embree time steps; a gather point at instant k sees
// the scene posed at t_k, so a motion-blurred render is the average of static renders at its
// instants (with the same light points), and every cut method still equals brute force.

#include <gtest/gtest.h>

#include "core/sampling.h"
#include "gather/pixel_gather.h"
#include "image/compare.h"
#include "integrator/pair_eval.h"
#include "mdlc/product_cut.h"
#include "scene/animation.h"
#include "support/desc_builder.h"

using namespace mdlc;

namespace {

/// Brute-force radiance of one camera ray (all lights, shadow rays at the ray's time).
Rgb radianceAlong(const render::RenderScene& scene, const light::LightPoints& lights,
                  const render::Ray& ray) {
    gather::GatherPoint gp = gather::traceGatherPoint(scene, ray);
    if (!gp.surface) return gp.emission;
    Rgb sum = gp.emission;
    auto add = [&](const auto& all) {
        for (const auto& l : all) {
            Rgb v;
            render::Ray shadow;
            if (integrator::evalLight(gp, l, &v, &shadow) && !scene.accel().occluded(shadow))
                sum += v;
        }
    };
    add(lights.omni);
    add(lights.oriented);
    add(lights.directional);
    return sum;
}

/// For `samples` random film positions at each instant k of `blurred`, the radiance along the
/// blurred scene's camera ray at instant k must equal that along the same ray in the static
/// scene posed at times[k] (made by `posedAt`). Returns how many rays at instants k > 0
/// differ from the same ray at instant 0 (to show that the instants really differ).
template <class PosedAt>
int expectInstantsMatchStatic(const test::Prepared& blurred, const std::vector<float>& times,
                              PosedAt&& posedAt, const light::LightPointOptions& lo, int samples,
                              float tol, uint64_t seed) {
    Rng rng(seed);
    int differentFromFirst = 0;
    for (int k = 0; k < static_cast<int>(times.size()); ++k) {
        auto still = test::prepare(posedAt(times[k]), 32, 24, 1, lo);
        for (int i = 0; i < samples; ++i) {
            vec2 film(32.f * rng.uniform(), 24.f * rng.uniform());
            Rgb a = radianceAlong(
                *blurred.scene, blurred.lights,
                blurred.camera.generateRay(film, vec2(0.5f), blurred.scene->rayTime(k)));
            Rgb b = radianceAlong(*still.scene, still.lights,
                                  still.camera.generateRay(film, vec2(0.5f), 0.f));
            for (int c = 0; c < 3; ++c) {
                EXPECT_NEAR(a[c], b[c], tol * std::max(1.f, std::abs(b[c])))
                    << "instant " << k << " sample " << i;
                if (std::abs(a[c] - b[c]) > tol * std::max(1.f, std::abs(b[c]))) return -1;
            }
            if (k > 0) {
                Rgb a0 = radianceAlong(*blurred.scene, blurred.lights,
                                       blurred.camera.generateRay(film, vec2(0.5f), 0.f));
                differentFromFirst += std::abs(a0.g - a.g) > 1e-3f;
            }
        }
    }
    return differentFromFirst;
}

/// A function posing `make()` at time t.
template <class Make>
auto posedBy(Make make) {
    return [make](float t) {
        scene::SceneDesc d = make();
        scene::applyAnimations(d, t);
        return d;
    };
}

}  // namespace

TEST(MotionBlur, EachInstantSeesTheStaticSceneAtItsTime) {
    const std::vector<float> times = {0.05f, 0.3f, 0.55f, 0.8f};
    light::LightPointOptions lo;
    auto blurred = test::prepare(test::movingScene(), 32, 24, 1, lo, times);
    ASSERT_EQ(blurred.scene->instants(), 4);
    int movingMeshes = 0;
    for (size_t i = 0; i < blurred.scene->meshCount(); ++i)
        movingMeshes += blurred.scene->mesh(i).moving();
    EXPECT_EQ(movingMeshes, 2);
    // Lights are static: the static renders share the blurred render's light points.
    ASSERT_EQ(test::prepare(posedBy(test::movingScene)(times[0]), 32, 24, 1, lo).lights.omni.size(),
              blurred.lights.omni.size());
    int differentFromFirst =
        expectInstantsMatchStatic(blurred, times, posedBy(test::movingScene), lo, 400, 1e-3f, 1);
    EXPECT_GT(differentFromFirst, 20);  // the instants really differ
}

TEST(MotionBlur, BlurredPixelIsTheAverageOverInstants) {
    // With K gather points per pixel and K instants, the stratified time sample gives each
    // instant exactly one gather point: the blurred image lies between the instants' extremes
    // and its mean over the image equals the mean of the static renders (same light points).
    const std::vector<float> times = {0.1f, 0.35f, 0.6f, 0.85f};
    light::LightPointOptions lo;
    auto blurred = test::prepare(test::movingScene(), 24, 18, 16, lo, times);
    image::Image b = test::renderWith(blurred, "brute");
    double meanBlur = 0, meanStill = 0;
    for (float v : b.pixels) meanBlur += v;
    double lo0 = 1e30, hi0 = 0;
    for (float t : times) {
        scene::SceneDesc posed = test::movingScene();
        scene::applyAnimations(posed, t);
        auto still = test::prepare(std::move(posed), 24, 18, 16, lo);
        image::Image s = test::renderWith(still, "brute");
        double m = 0;
        for (float v : s.pixels) m += v;
        meanStill += m / times.size();
        lo0 = std::min(lo0, m);
        hi0 = std::max(hi0, m);
    }
    std::cout << "image sums: blurred " << meanBlur << ", static mean " << meanStill
              << ", static range " << lo0 << " .. " << hi0 << "\n";
    // The instants differ by more than the tolerance, so an instant mix-up would show.
    EXPECT_GT(hi0 - lo0, 0.02 * meanStill);
    EXPECT_NEAR(meanBlur, meanStill, 0.005 * meanStill);
}

TEST(MotionBlur, ExhaustiveCutsEqualBruteForce) {
    const std::vector<float> times = {0.f, 0.2f, 0.4f, 0.6f, 0.8f, 1.f};
    light::LightPointOptions lo;
    lo.areaSamples = 0;
    auto p = test::prepare(test::movingScene(), 16, 12, 12, lo, times);
    image::Image ref = test::renderWith(p, "brute");
    for (const char* m : {"lightcuts", "mdlc"}) {
        image::CompareResult c = test::compareExhaustive(p, m, ref);
        EXPECT_EQ(c.within, c.pixels) << m << " max rel " << c.maxRelError;
    }
}

TEST(MotionBlur, DefaultsAreWithinTwoPercent) {
    // At the defaults at least 99% of pixels are within 2% of brute force (floor 1e-3), for
    // both cut methods, on the moving scene with 6 instants and 12 gather points per pixel.
    const std::vector<float> times = {0.f, 0.2f, 0.4f, 0.6f, 0.8f, 1.f};
    auto p = test::prepare(test::movingScene(), 24, 18, 12, light::LightPointOptions{}, times);
    image::Image ref = test::renderWith(p, "brute");
    for (const char* m : {"lightcuts", "mdlc"}) {
        const image::CompareResult c =
            image::compareImages(test::renderWith(p, m), ref, {0.02, 1e-3});
        std::printf("  %s at the defaults: %.1f%% of pixels within 2%%\n", m,
                    100.0 * c.fractionWithin());
        EXPECT_GE(c.fractionWithin(), 0.99) << m;
    }
}

TEST(MotionBlur, MovingLightsExistOncePerInstant) {
    const std::vector<float> times = {0.1f, 0.4f, 0.7f};
    light::LightPointOptions lo;
    lo.areaSamples = 30;
    auto p = test::prepare(test::movingLightsScene(), 16, 12, 1, lo, times);
    int staticOmni = 0, perInstant[3] = {0, 0, 0};
    for (const auto& l : p.lights.omni) {
        if (l.instant == light::kAllInstants)
            ++staticOmni;
        else
            ++perInstant[l.instant];
    }
    EXPECT_EQ(staticOmni, 60);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(perInstant[k], 1);
    // The panel's area samples: one set per instant, each carrying the panel's full power.
    Rgb power[3];
    for (const auto& l : p.lights.oriented) {
        ASSERT_NE(l.instant, light::kAllInstants);
        power[l.instant] += l.intensity;
    }
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(power[k].g, 4.f * 0.4f * 0.4f, 0.25f) << k;
}

TEST(MotionBlur, EachInstantSeesTheMovingLightsAtItsTime) {
    const std::vector<float> times = {0.05f, 0.5f, 0.95f};
    light::LightPointOptions lo;
    lo.areaSamples = 0;  // punctual lights only: the static renders share the light points
    auto blurred = test::prepare(test::movingLightsScene(), 32, 24, 1, lo, times);
    EXPECT_GT(expectInstantsMatchStatic(blurred, times, posedBy(test::movingLightsScene), lo, 300,
                                        1e-3f, 3),
              20);
}

TEST(MotionBlur, ExhaustiveCutsEqualBruteForceWithMovingLights) {
    const std::vector<float> times = {0.f, 0.25f, 0.5f, 0.75f, 1.f};
    light::LightPointOptions lo;
    lo.areaSamples = 40;
    auto p = test::prepare(test::movingLightsScene(), 16, 12, 10, lo, times);
    image::Image ref = test::renderWith(p, "brute");
    for (const char* m : {"lightcuts", "mdlc"}) {
        image::CompareResult c = test::compareExhaustive(p, m, ref);
        EXPECT_EQ(c.within, c.pixels) << m << " max rel " << c.maxRelError;
        // And at the defaults, close to brute force.
        image::CompareResult d = image::compareImages(test::renderWith(p, m), ref, {0.06, 1e-3});
        EXPECT_GE(d.fractionWithin(), 0.9) << m;
    }
    // MDLC's other ways with moving lights: clustered across instants, and fresh estimates.
    for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
             {"moving-lights", "clustered"}, {"fresh-estimates", "on"}}) {
        integrator::MethodOptions o = test::exhaustiveOptions();
        o.set(name, value);
        const image::CompareResult c =
            image::compareImages(test::renderWith(p, "mdlc", o), ref, {1e-4, 1e-7});
        EXPECT_EQ(c.within, c.pixels) << name << " " << value << " max rel " << c.maxRelError;
    }
}

namespace {
/// test::movingLightsScene with grey lights, so that the colour caveat of docs/lightcuts.md
/// (representatives drawn by luminance) does not apply to a test of the mean over seeds.
scene::SceneDesc greyMovingLightsScene() {
    scene::SceneDesc d = test::movingLightsScene();
    for (auto& l : d.lights) l.color = Rgb(1.f);
    for (auto& m : d.materials)
        if (!m.emissive.isBlack()) m.emissive = Rgb(m.emissive.luminance());
    return d;
}

/// The signed bias of the mean of K product cuts over the image (Σ_pixels (mean − ref) / Σ ref)
/// and its standard error from the pixels' spread over the K seeds.
struct SeedBias {
    double bias = 0, stdError = 0;
    double chi2 = 0;  ///< mean over pixels of ((mean − ref) / its standard error)²: ≈ 1 unbiased
    double worst = 0;  ///< the largest |mean − ref| / ref of a pixel
};
SeedBias productCutBias(const test::Prepared& p, const light::InstantLightSets& sets,
                        const md::MdlcSettings& s, const image::Image& ref, int K) {
    md::ProductCutKernel kernel(p.scene->accel(), sets, s);
    std::vector<gather::GatherPoint> gps;
    double diff = 0, var = 0, total = 0, chi2 = 0, worst = 0;
    int n = 0;
    for (int y = 0; y < p.camera.height; ++y)
        for (int x = 0; x < p.camera.width; ++x) {
            gather::makeGatherPoints(*p.scene, p.camera, p.gather, x, y, gps);
            Rgb emitted(0.f);
            for (const auto& gp : gps) emitted += gp.emission * gp.strength;
            double sum = 0, sum2 = 0;
            for (int k = 0; k < K; ++k) {
                PixelCounters c;
                const double v =
                    (emitted + kernel.cut(gps, emitted, 5000u + static_cast<uint64_t>(k), x, y, c))
                        .luminance();
                sum += v;
                sum2 += v * v;
            }
            const double mean = sum / K;
            const double r = Rgb(ref.at(x, y, 0), ref.at(x, y, 1), ref.at(x, y, 2)).luminance();
            const double v = std::max(0.0, sum2 / K - mean * mean) / (K - 1);
            diff += mean - r;
            var += v;
            total += r;
            if (v > 0) {
                chi2 += (mean - r) * (mean - r) / v;
                ++n;
            }
            if (r > 1e-3) worst = std::max(worst, std::abs(mean - r) / r);
        }
    return {diff / total, std::sqrt(var) / total, chi2 / std::max(n, 1), worst};
}
}  // namespace

TEST(MotionBlur, MovingLightsMeanOverSeedsConvergesToBruteForce) {
    // MDLC cuts the moving lights per instant, or clusters them across instants and draws each
    // pair's representatives together at one instant (product_cut.h, "Moving lights"); either
    // way a pair's representatives share an instant and the estimate stays unbiased over their
    // choice: the mean of K renders that
    // differ only in that seed converges to brute force like 1/sqrt(K) (K = 16: 0.25 of one
    // render's RMS error; held to 0.4 for margin). A bias from stopping on an estimate over
    // instants (docs/mdlc.md, "Moving lights") would not shrink with K. Grey lights, so the
    // colour caveat of docs/lightcuts.md does not apply; the panel's area samples make 30
    // moving lights per instant.
    const std::vector<float> times = {0.f, 0.25f, 0.5f, 0.75f, 1.f};
    light::LightPointOptions lo;
    lo.areaSamples = 30;
    scene::SceneDesc d = greyMovingLightsScene();
    auto p = test::prepare(std::move(d), 12, 9, 20, lo, times);
    image::Image ref = test::renderWith(p, "brute");
    const int K = 16;
    for (const char* mode : {"per-instant", "clustered"}) {
        integrator::MethodOptions o;
        o.set("moving-lights", std::string(mode));
        const auto [singleRmse, meanRmse] = test::rmseOverSeeds(p, "mdlc", ref, K, 2000u, o);
        std::printf("  moving lights %s, rmse: one render %.3g, the mean of %d %.3g\n", mode,
                    singleRmse, K, meanRmse);
        EXPECT_GT(singleRmse, 0.0) << mode;
        EXPECT_LT(meanRmse, 0.4 * singleRmse) << mode;
    }
}

TEST(MotionBlur, ClusteredMovingLightsAreUnbiasedAndFreshEstimatesRemoveTheStopBias) {
    // Moving lights clustered across 16 instants (product_cut.h, "Moving lights"), 32 gather
    // points per pixel (two per instant). The mean of K cuts that differ only in the
    // representatives' seed must match brute force within its standard error: at the default
    // threshold, and, with fresh estimates (--fresh-estimates), at a coarse one
    // where the running estimate's stop is biased. Measured (K = 64): defaults +0.011% (std.
    // error 0.008%); τ = 0.8 +0.24% (0.07%), with fresh estimates −0.04% (0.07%).
    std::vector<float> times;
    for (int k = 0; k < 16; ++k) times.push_back(static_cast<float>(k) / 15.f);
    light::LightPointOptions lo;
    lo.areaSamples = 30;
    scene::SceneDesc d = greyMovingLightsScene();
    auto p = test::prepare(std::move(d), 12, 9, 32, lo, times);
    const image::Image ref = test::renderWith(p, "brute");
    light::InstantLightSets sets;
    sets.build(p.lights, {});
    ASSERT_NE(sets.clusteredMoving(), nullptr);
    md::MdlcSettings s{integrator::CutStop{}};
    s.stop.pixelFraction = md::kMdlcPixelFraction;
    s.clusterMovingLights = true;
    const int K = 64;
    const SeedBias defaults = productCutBias(p, sets, s, ref, K);
    s.stop.threshold = 0.8f;
    const SeedBias coarse = productCutBias(p, sets, s, ref, K);
    s.stop.freshEstimates = true;
    const SeedBias fresh = productCutBias(p, sets, s, ref, K);
    auto show = [](const char* what, const SeedBias& b) {
        std::printf(
            "  %s: mean of %d cuts %+.3f%% of brute force (std. error %.3f%%; "
            "chi2/px %.2f; worst px %.2f%%)\n",
            what, K, 100 * b.bias, 100 * b.stdError, b.chi2, 100 * b.worst);
    };
    show("defaults", defaults);
    show("threshold 0.8", coarse);
    show("threshold 0.8, fresh estimates", fresh);
    EXPECT_LT(std::abs(defaults.bias), 4.0 * defaults.stdError + 1e-4);
    EXPECT_LT(std::abs(fresh.bias), 4.0 * fresh.stdError + 1e-4);
}

TEST(MotionBlur, GatherPointsOfEveryInstantShareMovingLightClusters) {
    // The moving scene lit mostly by a ring of 1,000 point lights 0.3-0.6 m above the floor, all
    // sliding 0.3 m during the shutter, over 4 instants. MDLC pairs each instant's moving lights
    // with a gather tree of that instant's gather points, or clusters them across instants
    // and pairs them with the pixel's whole gather tree (product_cut.h, "Moving lights"); either
    // way its pairs grow with the gather points as for static lights (the target: at
    // most 10x from 1 to 256; pairing each gather point, as a leaf, with its instant's lights,
    // the code of session 9, measured 10.7x), and at 64 gather points at least 99% of the
    // pixels are within 2% of brute force. The figures of both are printed.
    const std::vector<float> times = {0.f, 0.33f, 0.67f, 1.f};
    scene::SceneDesc d = test::movingScene();
    scene::AnimationDesc anim;
    anim.name = "ring";
    anim.end = 1.f;
    Rng rng(7);
    for (int i = 0; i < 1000; ++i) {
        const float a = 2.f * kPi * rng.uniform();
        const vec3 p((1.f + 0.4f * rng.uniform()) * std::cos(a), 0.3f + 0.3f * rng.uniform(),
                     (1.f + 0.4f * rng.uniform()) * std::sin(a));
        scene::PunctualLightDesc l;
        l.intensity = 0.01f;
        const int node = test::addLight(d, l, p);
        scene::AnimationSampler slide;
        slide.times = {0.f, 1.f};
        slide.values = {vec4(p, 0.f), vec4(p + vec3(0.3f, 0.f, 0.f), 0.f)};
        anim.samplers.push_back(slide);
        anim.channels.push_back({i, node, scene::AnimPath::Translation});
    }
    d.animations.push_back(anim);
    light::LightPointOptions lo;
    const double px = 12 * 9;
    const auto p1 = test::prepare(d, 12, 9, 1, lo, times);
    const auto p256 = test::prepare(d, 12, 9, 256, lo, times);
    const auto p64 = test::prepare(std::move(d), 12, 9, 64, lo, times);
    const image::Image ref = test::renderWith(p64, "brute");
    for (const char* mode : {"per-instant", "clustered"}) {
        integrator::MethodOptions o;
        o.set("moving-lights", std::string(mode));
        PixelCounters c1, c256;
        test::renderWith(p1, "mdlc", o, &c1);
        test::renderWith(p256, "mdlc", o, &c256);
        const double growth = double(c256.pairsEvaluated) / double(c1.pairsEvaluated);
        const image::CompareResult c =
            image::compareImages(test::renderWith(p64, "mdlc", o), ref, {0.02, 1e-3});
        std::printf(
            "  %s: mdlc pairs/px %.0f at 1 gather point, %.0f at 256 (%.2fx); %.1f%% of pixels "
            "within 2%% at 64\n",
            mode, c1.pairsEvaluated / px, c256.pairsEvaluated / px, growth,
            100.0 * c.fractionWithin());
        EXPECT_LT(growth, 8.0) << mode;
        EXPECT_GE(c.fractionWithin(), 0.99) << mode;
    }
}

TEST(MotionBlur, FewerMotionStepsInterpolateLinearMotionExactly) {
    // A box sliding at constant speed (LINEAR translation): Embree's linear interpolation
    // between 3 motion steps reproduces its pose at all 9 instants, so every instant still sees
    // the static scene at its time.
    scene::SceneDesc base;
    int floorM = test::addMaterial(base, Rgb(0.6f), 0.f, 0.8f);
    int red = test::addMaterial(base, Rgb(0.8f, 0.2f, 0.1f), 0.f, 0.5f);
    test::addQuad(base, 3.f, 3.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    int slider = test::addBox(base, vec3(0.5f), red, vec3(-0.8f, 0.25f, 0.f));
    scene::AnimationDesc anim;
    scene::AnimationSampler slide;
    slide.times = {0.f, 1.f};
    slide.values = {vec4(-0.8f, 0.25f, 0.f, 0.f), vec4(0.7f, 0.25f, 0.f, 0.f)};
    anim.samplers = {slide};
    anim.channels = {{0, slider, scene::AnimPath::Translation}};
    anim.end = 1.f;
    base.animations.push_back(anim);
    scene::PunctualLightDesc l;
    l.intensity = 2.f;
    test::addLight(base, l, vec3(0.3f, 2.f, 0.5f));
    test::addPerspectiveCamera(base, 0.8f, vec3(0.f, 1.8f, 3.5f), vec3(0.f, 0.3f, 0.f));
    std::vector<float> instants;
    for (int k = 0; k < 9; ++k) instants.push_back(0.1f + 0.1f * k);
    const std::vector<float> steps = {0.1f, 0.5f, 0.9f};
    light::LightPointOptions lo;
    auto blurred = test::prepare(base, 32, 24, 1, lo, instants, steps);
    ASSERT_EQ(blurred.scene->steps(), 3);
    ASSERT_EQ(blurred.scene->instants(), 9);
    EXPECT_GT(expectInstantsMatchStatic(blurred, instants, posedBy([&] { return base; }), lo, 200,
                                        2e-3f, 4),
              20);
}
