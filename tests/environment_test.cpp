// Environment maps: lat-long lookup (pixel centres, rotation, wrap-around), loading, the
// median-cut directional light points (energy, counts, directions, power balance, cost in
// counted operations), the analytic sky, rendering with an environment (background, a lit plane
// against an independent sum, lightcuts against brute force) and the command line (make-sky, a
// missing --env file).

#include <gtest/gtest.h>

#include "image/compare.h"

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "gather/pixel_gather.h"
#include "image/image_io.h"
#include "light/environment_lights.h"
#include "render/camera.h"
#include "render/environment.h"
#include "render/sky.h"
#include "support/desc_builder.h"
#include "support/test_support.h"

using namespace mdlc;

namespace {

constexpr double kPiD = 3.14159265358979323846;

/// Direction of azimuth phi (from +Z toward +X) and polar angle theta (from +Y).
vec3 dirOf(double phi, double theta) {
    return vec3(static_cast<float>(std::sin(theta) * std::sin(phi)),
                static_cast<float>(std::cos(theta)),
                static_cast<float>(std::sin(theta) * std::cos(phi)));
}

/// Each pixel a distinct colour.
std::vector<float> patternMap(int w, int h) {
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
            p[0] = 1.f + x;
            p[1] = 1.f + y;
            p[2] = 1.f + x + w * y;
        }
    return rgb;
}

/// A smooth, strictly positive map: linear in the direction's components.
std::vector<float> smoothMap(int w, int h) {
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            vec3 d = dirOf(2 * kPiD * (x + 0.5) / w, kPiD * (y + 0.5) / h);
            float* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
            p[0] = 1.2f + 0.5f * d.x + 0.7f * d.y;
            p[1] = 1.0f + 0.3f * d.z + 0.5f * d.y;
            p[2] = 0.8f + 0.6f * d.y + 0.1f * d.x;
        }
    return rgb;
}

double relErr(double a, double b) {
    return std::abs(a - b) / std::max(std::abs(b), 1e-30);
}

void expectRgbNear(const Rgb& a, const Rgb& b, double rel) {
    for (int c = 0; c < 3; ++c) EXPECT_LE(relErr(a[c], b[c]), rel) << "channel " << c;
}

/// ∫ L dω of the map, in double: Σ_pixels L · Δω.
glm::dvec3 mapIntegral(const render::Environment& env) {
    glm::dvec3 s(0.0);
    for (int y = 0; y < env.height(); ++y) {
        double dw = light::environmentPixelSolidAngle(y, env.width(), env.height());
        for (int x = 0; x < env.width(); ++x) {
            Rgb l = env.pixel(x, y);
            s += glm::dvec3(l.r, l.g, l.b) * dw;
        }
    }
    return s;
}

glm::dvec3 lightsTotal(const std::vector<light::DirectionalLight>& lights) {
    glm::dvec3 s(0.0);
    for (const auto& l : lights) s += glm::dvec3(l.irradiance.r, l.irradiance.g, l.irradiance.b);
    return s;
}

/// Map coordinates (u in [0,1), v in [0,1]) of a world direction, at rotation 0.
vec2 mapUv(const vec3& d) {
    double u = std::atan2(d.x, d.z) / (2 * kPiD);
    u -= std::floor(u);
    double v = std::acos(std::clamp(static_cast<double>(d.y), -1.0, 1.0)) / kPiD;
    return vec2(static_cast<float>(u), static_cast<float>(v));
}

/// Like test::prepare, with an environment.
test::Prepared prepareWithEnv(scene::SceneDesc desc, std::unique_ptr<render::Environment> env,
                              int width, int height, int spp, int envSamples, uint64_t seed = 1) {
    light::LightPointOptions lo;
    lo.areaSamples = 64;
    lo.envSamples = envSamples;
    lo.seed = seed;
    return test::prepare(std::move(desc), width, height, spp, lo, {}, {}, std::move(env));
}

/// glTF 2.0 Appendix B in double precision, n = +Z (as render_analytic_test.cpp).
double gltfBrdf(double rho, double metallic, double roughness, glm::dvec3 wo, glm::dvec3 wi) {
    if (wo.z <= 0 || wi.z <= 0) return 0;
    double a = roughness * roughness, a2 = a * a;
    glm::dvec3 h = glm::normalize(wo + wi);
    double nh = h.z, nl = wi.z, nv = wo.z, vh = glm::dot(wo, h);
    double d = a2 / (kPiD * std::pow(nh * nh * (a2 - 1) + 1, 2));
    double vis =
        0.5 / (nv * std::sqrt(a2 + (1 - a2) * nl * nl) + nl * std::sqrt(a2 + (1 - a2) * nv * nv));
    double spec = vis * d;
    double fd = 0.04 + 0.96 * std::pow(1 - std::abs(vh), 5);
    double fm = rho + (1 - rho) * std::pow(1 - std::abs(vh), 5);
    return (1 - metallic) * ((1 - fd) * rho / kPiD + fd * spec) + metallic * fm * spec;
}

}  // namespace

// ---- lookup ---------------------------------------------------------------------------------

TEST(EnvironmentLookup, DirectionConvention) {
    render::Environment env(4, 2, std::vector<float>(24, 1.f));
    auto near = [](vec3 a, vec3 b) { return glm::length(a - b) < 1e-6f; };
    EXPECT_TRUE(near(env.direction(0.f, 0.5f), vec3(0, 0, 1)));     // u = 0: +Z
    EXPECT_TRUE(near(env.direction(0.25f, 0.5f), vec3(1, 0, 0)));   // u = ¼: +X
    EXPECT_TRUE(near(env.direction(0.5f, 0.5f), vec3(0, 0, -1)));   // u = ½: −Z
    EXPECT_TRUE(near(env.direction(0.75f, 0.5f), vec3(-1, 0, 0)));  // u = ¾: −X
    EXPECT_TRUE(near(env.direction(0.3f, 0.f), vec3(0, 1, 0)));     // v = 0: +Y (top row)
    EXPECT_TRUE(near(env.direction(0.3f, 1.f), vec3(0, -1, 0)));    // v = 1: −Y
    // Rotation 90°: φ' = φ − 90°, the content of u = ¼ (+X) is now seen toward +Z.
    render::Environment rot(4, 2, std::vector<float>(24, 1.f), 1.f, 90.f);
    EXPECT_TRUE(near(rot.direction(0.25f, 0.5f), vec3(0, 0, 1)));
    EXPECT_TRUE(near(rot.direction(0.5f, 0.5f), vec3(1, 0, 0)));
}

TEST(EnvironmentLookup, PixelCentresGiveThePixelColour) {
    const int w = 16, h = 8;
    render::Environment env(w, h, patternMap(w, h), 2.f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            vec3 d = env.direction((x + 0.5f) / w, (y + 0.5f) / h);
            Rgb expect = Rgb(1.f + x, 1.f + y, 1.f + x + w * y) * 2.f;
            expectRgbNear(env.pixel(x, y), expect, 0.0);
            expectRgbNear(env.radiance(d), expect, 1e-4);
            // Independent of the direction's length.
            expectRgbNear(env.radiance(d * 7.f), expect, 1e-4);
        }
}

TEST(EnvironmentLookup, RotationMovesThePatternAboutY) {
    const int w = 16, h = 8;
    render::Environment plain(w, h, patternMap(w, h));
    render::Environment rot(w, h, patternMap(w, h), 1.f, 90.f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double theta = kPiD * (y + 0.5) / h, phi = 2 * kPiD * (x + 0.5) / w;
            // Documented: pixel (x, y) is seen at azimuth φ' = φ − rotation.
            expectRgbNear(rot.radiance(dirOf(phi - kPiD / 2, theta)), plain.pixel(x, y), 1e-4);
            expectRgbNear(rot.radiance(rot.direction((x + 0.5f) / w, (y + 0.5f) / h)),
                          plain.pixel(x, y), 1e-4);
        }
    // The map's +X content (u = ¼) toward +Z.
    expectRgbNear(rot.radiance(vec3(0, 0, 1)), plain.radiance(vec3(1, 0, 0)), 1e-5);
}

TEST(EnvironmentLookup, WrapsAroundInUAndClampsInV) {
    const int w = 16, h = 8;
    render::Environment env(w, h, patternMap(w, h));
    for (int y = 0; y < h; ++y) {
        const double theta = kPiD * (y + 0.5) / h;
        // Exactly on the seam (φ = 0): halfway between the last and the first column.
        Rgb seam = env.radiance(dirOf(0.0, theta));
        expectRgbNear(seam, (env.pixel(0, y) + env.pixel(w - 1, y)) * 0.5f, 1e-4);
        // Continuous across it.
        Rgb a = env.radiance(dirOf(-1e-4, theta)), b = env.radiance(dirOf(1e-4, theta));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 2e-3 * std::abs(seam[c]));
        // Bilinear in between: a quarter of the way from column 3's centre to column 4's.
        Rgb q = env.radiance(dirOf(2 * kPiD * (3.75) / w, theta));
        expectRgbNear(q, env.pixel(3, y) * 0.75f + env.pixel(4, y) * 0.25f, 1e-4);
    }
    // Beyond the first and last row centres the rows extend to the poles (no blending with
    // anything else): at the poles, only row 0 / row h−1 contribute.
    Rgb top = env.radiance(dirOf(2 * kPiD * 5.5 / w, 0.01 * kPiD / h));
    expectRgbNear(top, env.pixel(5, 0), 1e-3);
    Rgb bottom = env.radiance(dirOf(2 * kPiD * 5.5 / w, kPiD * (1 - 0.01 / h)));
    expectRgbNear(bottom, env.pixel(5, h - 1), 1e-3);
}

// ---- loading --------------------------------------------------------------------------------

TEST(EnvironmentLoad, ReadsThreeAndFourChannelExr) {
    test::TempDir tmp;
    const int w = 8, h = 4;
    for (bool alpha : {false, true}) {
        std::vector<std::string> ch = {"R", "G", "B"};
        if (alpha) ch.push_back("A");
        image::Window win{0, 0, w, h};
        image::Image img = image::Image::make(win, win, ch);
        std::vector<float> rgb = patternMap(w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                for (int c = 0; c < 3; ++c)
                    img.at(x, y, c) = rgb[(static_cast<size_t>(y) * w + x) * 3 + c];
                if (alpha) img.at(x, y, 3) = 0.25f;
            }
        const std::string file = tmp.file(alpha ? "rgba.exr" : "rgb.exr");
        image::writeExr(file, img, {});
        render::EnvironmentOptions o;
        o.file = file;
        o.intensity = 3.f;
        auto env = render::Environment::load(o);
        ASSERT_EQ(env->width(), w);
        ASSERT_EQ(env->height(), h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                expectRgbNear(env->pixel(x, y), Rgb(1.f + x, 1.f + y, 1.f + x + w * y) * 3.f, 0);
    }
}

TEST(EnvironmentLoad, ReadsAGreyMapAsGrey) {
    test::TempDir tmp;
    image::Window win{0, 0, 4, 2};
    image::Image img = image::Image::make(win, win, {"Y"});
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) img.at(x, y, 0) = 0.5f + x + 10 * y;
    render::EnvironmentOptions o;
    o.file = tmp.file("grey.exr");
    image::writeExr(o.file, img, {});
    auto env = render::Environment::load(o);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) expectRgbNear(env->pixel(x, y), Rgb(0.5f + x + 10 * y), 0);
}

TEST(EnvironmentLoad, RejectsMissingAndDegenerateMaps) {
    test::TempDir tmp;
    render::EnvironmentOptions o;
    o.file = tmp.file("missing.exr");
    try {
        render::Environment::load(o);
        FAIL() << "no exception";
    } catch (const Error& e) {
        EXPECT_CONTAINS(e.what(), o.file);
    }
    image::Window one{0, 0, 1, 1};
    image::Image img = image::Image::make(one, one, {"R", "G", "B"});
    o.file = tmp.file("one.exr");
    image::writeExr(o.file, img, {});
    try {
        render::Environment::load(o);
        FAIL() << "no exception";
    } catch (const Error& e) {
        EXPECT_CONTAINS(e.what(), o.file);
        EXPECT_CONTAINS(e.what(), "1x1");
    }
}

// ---- median cut -----------------------------------------------------------------------------

TEST(EnvironmentLights, TotalIrradianceIsTheMapIntegral) {
    render::Environment env(128, 64, smoothMap(128, 64), 1.5f, 33.f);
    const glm::dvec3 integral = mapIntegral(env);
    for (int count : {1, 2, 3, 5, 7, 64, 100, 1000, 4096}) {
        SCOPED_TRACE(count);
        std::vector<light::DirectionalLight> lights;
        light::makeEnvironmentLights(env, count, lights);
        EXPECT_EQ(static_cast<int>(lights.size()), count);
        glm::dvec3 total = lightsTotal(lights);
        for (int c = 0; c < 3; ++c) EXPECT_LE(relErr(total[c], integral[c]), 1e-4);
        for (const auto& l : lights) EXPECT_NEAR(glm::length(l.direction), 1.f, 1e-5f);
    }
}

TEST(EnvironmentLights, ConstantWhiteMapIntegratesTo4Pi) {
    render::Environment env(64, 32, std::vector<float>(64 * 32 * 3, 1.f));
    for (int count : {1, 6, 256}) {
        std::vector<light::DirectionalLight> lights;
        light::makeEnvironmentLights(env, count, lights);
        EXPECT_EQ(static_cast<int>(lights.size()), count);
        glm::dvec3 total = lightsTotal(lights);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(total[c], 4 * kPiD, 4 * kPiD * 1e-5);
    }
}

TEST(EnvironmentLights, AppendsToExistingLights) {
    render::Environment env(32, 16, smoothMap(32, 16));
    std::vector<light::DirectionalLight> lights(3);
    light::makeEnvironmentLights(env, 10, lights);
    EXPECT_EQ(lights.size(), 13u);
    std::vector<light::DirectionalLight> none;
    light::makeEnvironmentLights(env, 0, none);
    EXPECT_TRUE(none.empty());
}

TEST(EnvironmentLights, ConcentratedAndBlackMaps) {
    // Black except a 2 × 2 spot: at most 4 lights whatever the budget, carrying all the power.
    const int w = 64, h = 32;
    std::vector<float> rgb(w * h * 3, 0.f);
    for (int y : {10, 11})
        for (int x : {40, 41})
            for (int c = 0; c < 3; ++c) rgb[(y * w + x) * 3 + c] = 100.f + x + c;
    render::Environment spot(w, h, rgb);
    const glm::dvec3 integral = mapIntegral(spot);
    for (int count : {1, 3, 4, 64, 1000}) {
        std::vector<light::DirectionalLight> lights;
        light::makeEnvironmentLights(spot, count, lights);
        EXPECT_EQ(static_cast<int>(lights.size()), std::min(count, 4));
        glm::dvec3 total = lightsTotal(lights);
        for (int c = 0; c < 3; ++c) EXPECT_LE(relErr(total[c], integral[c]), 1e-5);
        for (const auto& l : lights) {
            // Light arrives from the spot: −direction is inside its 2 × 2 pixels.
            vec2 uv = mapUv(-l.direction);
            EXPECT_GE(uv.x * w, 40.f - 1e-3f);
            EXPECT_LE(uv.x * w, 42.f + 1e-3f);
            EXPECT_GE(uv.y * h, 10.f - 1e-3f);
            EXPECT_LE(uv.y * h, 12.f + 1e-3f);
        }
    }
    render::Environment black(w, h, std::vector<float>(w * h * 3, 0.f));
    std::vector<light::DirectionalLight> lights;
    light::makeEnvironmentLights(black, 100, lights);
    EXPECT_TRUE(lights.empty());
}

TEST(EnvironmentLights, EachLightComesFromItsRegion) {
    const int w = 256, h = 128;
    render::Environment env(w, h, smoothMap(w, h));
    for (int count : {64, 256, 999}) {
        SCOPED_TRACE(count);
        auto regions = light::medianCutEnvironment(env, count);
        ASSERT_EQ(static_cast<int>(regions.size()), count);
        // The regions partition the map.
        long area = 0;
        for (const auto& r : regions) area += long(r.x1 - r.x0) * (r.y1 - r.y0);
        EXPECT_EQ(area, long(w) * h);
        int outside = 0;
        for (const auto& r : regions) {
            vec2 uv = mapUv(-r.light.direction);
            float ux = uv.x * w, vy = uv.y * h;
            if (r.x0 == 0 && ux > r.x1 + 0.5f) ux -= w;  // the seam
            bool in =
                ux >= r.x0 - 0.5f && ux <= r.x1 + 0.5f && vy >= r.y0 - 0.5f && vy <= r.y1 + 0.5f;
            outside += !in;
        }
        EXPECT_EQ(outside, 0);
    }
}

TEST(EnvironmentLights, RegionsHaveRoughlyEqualPower) {
    const int w = 256, h = 128;
    render::Environment env(w, h, smoothMap(w, h));
    for (int count : {16, 64, 100, 256}) {
        auto regions = light::medianCutEnvironment(env, count);
        double lo = 1e300, hi = 0;
        for (const auto& r : regions) {
            lo = std::min(lo, r.power);
            hi = std::max(hi, r.power);
        }
        EXPECT_LT(hi / lo, 3.0) << count << " regions";
        std::printf("[ median cut ] %d regions: max/min power %.3f\n", count, hi / lo);
    }
    // A sky with a sun (2°, ~45% of the power in a few pixels): the sun's pixels are
    // single-pixel lights, the budget is all placed, and the regions away from the sun (whose
    // neighbourhood holds the cut's pixel-rounding leftovers) share the rest equally.
    render::SkyOptions so;
    render::Environment sky(w, h, render::makeSky(so, w, h));
    const vec3 sun = render::sunDirection(so);
    for (int count : {64, 256, 1000}) {
        auto regions = light::medianCutEnvironment(sky, count);
        EXPECT_EQ(static_cast<int>(regions.size()), count);
        double lo = 1e300, hi = 0;
        int singles = 0, nearSun = 0;
        for (const auto& r : regions) {
            singles += (r.x1 - r.x0) * (r.y1 - r.y0) == 1;
            // Regions with any pixel within 10° of the sun are left out.
            bool near = false;
            for (int y = r.y0; y < r.y1 && !near; ++y)
                for (int x = r.x0; x < r.x1 && !near; ++x)
                    near = glm::dot(sky.direction((x + 0.5f) / w, (y + 0.5f) / h), sun) >
                           std::cos(10.0 * kPiD / 180);
            if (near) {
                ++nearSun;
                continue;
            }
            lo = std::min(lo, r.power);
            hi = std::max(hi, r.power);
        }
        EXPECT_GT(singles, 0);
        EXPECT_LT(hi / lo, 3.0) << count << " regions";
        std::printf(
            "[ median cut ] sky, %d regions: %d single pixels, %d near the sun, others max/min "
            "power %.3f\n",
            count, singles, nearSun, hi / lo);
    }
}

TEST(EnvironmentLights, RotationRotatesTheLights) {
    const int w = 64, h = 32;
    render::Environment plain(w, h, smoothMap(w, h));
    render::Environment rot(w, h, smoothMap(w, h), 1.f, 40.f);
    std::vector<light::DirectionalLight> a, b;
    light::makeEnvironmentLights(plain, 50, a);
    light::makeEnvironmentLights(rot, 50, b);
    ASSERT_EQ(a.size(), b.size());
    const double r = -40.0 * kPiD / 180.0;  // azimuth φ' = φ − 40°
    for (size_t i = 0; i < a.size(); ++i) {
        vec3 d = a[i].direction;
        vec3 e(static_cast<float>(d.x * std::cos(r) + d.z * std::sin(r)), d.y,
               static_cast<float>(-d.x * std::sin(r) + d.z * std::cos(r)));
        EXPECT_LT(glm::length(e - b[i].direction), 1e-5f) << i;
        expectRgbNear(a[i].irradiance, b[i].irradiance, 1e-6);
    }
}

TEST(EnvironmentLights, HundredThousandLightsOnA1kMapTakeLinearWork) {
    // The cost of the cut in counted operations (not seconds, which depend on the machine and
    // its load), against what environment_lights.h promises: the pixels are read once for the
    // summed-area table and once more for the regions' sums (which partition the lit pixels),
    // each split's cut is a binary search over at most max(W, H) pixel boundaries, and the
    // budget search takes O(log count) passes of the cut. A cut that summed pixels per split,
    // searched linearly, or stepped its budget slowly fails here on any machine.
    render::SkyOptions so;
    const int w = 1024, h = 512, count = 100000;
    render::Environment env(w, h, render::makeSky(so, w, h));
    light::MedianCutStats st;
    const auto regions = light::medianCutEnvironment(env, count, &st);
    std::printf(
        "[ median cut ] %d lights on %dx%d: %zu regions, %lld passes, %lld splits, %lld probes, "
        "%lld pixel reads\n",
        count, w, h, regions.size(), static_cast<long long>(st.cutPasses),
        static_cast<long long>(st.splits), static_cast<long long>(st.cutProbes),
        static_cast<long long>(st.pixelReads));
    EXPECT_LE(st.pixelReads, 2LL * w * h);
    // The budget search: steps that approach count from below, then bisection.
    EXPECT_LE(st.cutPasses, 2 + 2 * static_cast<int>(std::ceil(std::log2(count))));
    // Each pass makes about count regions (its budget stays near count), one split per region
    // but for the few halves without power that are dropped: at most 2·count splits a pass.
    EXPECT_LE(st.splits, st.cutPasses * 2LL * count);
    // nearestCut: at most ceil(log2 n) probes to bisect n boundaries, then 2 to pick the nearer.
    // Most of the 100k regions are a few pixels wide, where a linear search costs as little, so
    // the search is also measured with 64 lights, whose regions are hundreds of pixels wide.
    const int64_t maxProbes = static_cast<int>(std::ceil(std::log2(std::max(w, h)))) + 2;
    EXPECT_LE(st.cutProbes, st.splits * maxProbes);
    light::MedianCutStats few;
    EXPECT_EQ(light::medianCutEnvironment(env, 64, &few).size(), 64u);
    std::printf("[ median cut ] 64 lights: %lld passes, %lld splits, %lld probes\n",
                static_cast<long long>(few.cutPasses), static_cast<long long>(few.splits),
                static_cast<long long>(few.cutProbes));
    EXPECT_LE(few.cutProbes, few.splits * maxProbes);
    EXPECT_LE(few.pixelReads, 2LL * w * h);
    std::vector<light::DirectionalLight> lights;
    light::makeEnvironmentLights(env, count, lights);
    EXPECT_GT(lights.size(), 50000u);  // the sun's few pixels take many of the budget's lights
    glm::dvec3 total = lightsTotal(lights), integral = mapIntegral(env);
    for (int c = 0; c < 3; ++c) EXPECT_LE(relErr(total[c], integral[c]), 1e-4);
}

// ---- irradiance from the lights ---------------------------------------------------------------

TEST(EnvironmentLights, FurnaceIrradianceIsPiL) {
    // Constant L: a surface of normal n gets E = ∫_{n·ω>0} L cos θ dω = π L.
    const int w = 256, h = 128;
    const float L = 0.7f;
    render::Environment env(w, h, std::vector<float>(w * h * 3, L));
    std::vector<light::DirectionalLight> lights;
    light::makeEnvironmentLights(env, 4096, lights);
    ASSERT_EQ(lights.size(), 4096u);
    for (vec3 n : {vec3(0, 1, 0), vec3(0, 0, 1), glm::normalize(vec3(0.3f, 0.8f, 0.5f)),
                   glm::normalize(vec3(-0.7f, -0.2f, 0.4f))}) {
        double e = 0;
        for (const auto& l : lights) e += std::max(0.f, glm::dot(n, -l.direction)) * l.irradiance.r;
        EXPECT_LE(relErr(e, kPiD * L), 0.02) << n.x << " " << n.y << " " << n.z;
        std::printf("[ furnace ] n = (%.2f %.2f %.2f): E / (pi L) = %.5f\n", n.x, n.y, n.z,
                    e / (kPiD * L));
    }
}

// ---- sky ------------------------------------------------------------------------------------

TEST(Sky, SunCarriesItsIrradianceAndGroundIsBelow) {
    for (float size : {0.f, 0.53f, 2.f, 10.f}) {
        SCOPED_TRACE(size);
        render::SkyOptions o;
        o.skyIntensity = 0.f;
        o.glow = 0.f;
        o.sunSize = size;
        o.sunIntensity = 5.f;
        o.sunColor = Rgb(1.f, 0.5f, 0.25f);
        const int w = 128, h = 64;
        render::Environment env(w, h, render::makeSky(o, w, h));
        glm::dvec3 e = mapIntegral(env);
        EXPECT_LE(relErr(e.x, 5.0), 1e-5);
        EXPECT_LE(relErr(e.y, 2.5), 1e-5);
        // One directional light: the sun, from the sun.
        std::vector<light::DirectionalLight> lights;
        light::makeEnvironmentLights(env, 1, lights);
        ASSERT_EQ(lights.size(), 1u);
        EXPECT_GT(glm::dot(-lights[0].direction, render::sunDirection(o)),
                  std::cos(std::max(size, 3.f) * kPiD / 180));
    }
    render::SkyOptions o;
    const int w = 64, h = 32;
    render::Environment env(w, h, render::makeSky(o, w, h));
    expectRgbNear(env.pixel(5, h - 3), o.ground, 1e-5);                        // below
    EXPECT_GT(env.pixel(5, h / 2 - 2).luminance(), o.ground.luminance() * 3);  // above
    // Zenith bluer than the horizon.
    Rgb top = env.pixel(w / 2, 0), hor = env.pixel(w / 2, h / 2 - 1);
    EXPECT_GT(top.b / top.r, hor.b / hor.r);
    // A horizontal surface under the default sky: sky ≈ 2π(h/2 + 2(z − h)/5) + glow, sun 3 sin 35°.
    render::SkyOptions noSun;
    noSun.sunIntensity = 0.f;
    render::Environment skyOnly(256, 128, render::makeSky(noSun, 256, 128));
    double eSky = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 256; ++x)
            eSky += skyOnly.pixel(x, y).luminance() *
                    light::environmentPixelSolidAngle(y, 256, 128) *
                    std::cos(kPiD * (y + .5) / 128);
    std::printf("[ sky ] default sky: horizontal irradiance %.3f from the sky, %.3f from the sun\n",
                eSky, 3.0 * std::sin(35.0 * kPiD / 180));
    EXPECT_GT(eSky, 1.0);
    EXPECT_LT(eSky, 1.6);
}

// ---- rendering ------------------------------------------------------------------------------

TEST(EnvironmentRender, EscapingCameraRaysSeeTheEnvironment) {
    scene::SceneDesc d;
    int m = test::addMaterial(d, Rgb(0.5f), 0.f, 1.f);
    test::addQuad(d, 0.5f, 0.5f, m, vec3(0.f, 0.f, 10.f));  // behind the camera
    test::addPerspectiveCamera(d, 1.2f, vec3(0.f), vec3(0.3f, 0.6f, -1.f));
    auto env = std::make_unique<render::Environment>(64, 32, smoothMap(64, 32), 1.3f, 25.f);
    const render::Environment* e = env.get();
    auto p = prepareWithEnv(std::move(d), std::move(env), 24, 16, 2, 64);
    image::Image img = test::renderWith(p, "brute");
    std::vector<gather::GatherPoint> gps;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 24; ++x) {
            gather::makeGatherPoints(*p.scene, p.camera, p.gather, x, y, gps);
            Rgb expect(0.f);
            for (const auto& gp : gps) {
                ASSERT_FALSE(gp.surface);
                expect += e->radiance(-gp.wo) * gp.strength;
            }
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(x, y, c), expect[c], 1e-5f * expect[c]);
            // And about the radiance through the pixel's centre (a smooth map).
            render::Ray r = p.camera.generateRay(vec2(x + 0.5f, y + 0.5f), vec2(0.5f), 0.5f);
            Rgb centre = e->radiance(r.dir);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(x, y, c), centre[c], 0.03f * centre[c]);
        }
}

TEST(EnvironmentRender, LitPlaneEqualsTheSumOverTheLights) {
    // A rough dielectric plane z = 0 facing +Z under an environment, no occluders: each pixel is
    // Σ_j S_j Σ_i f(wo_j, wi_i) · cos θ_i · E_i over the lights above the plane, f written
    // independently in double precision.
    const double rho = 0.6;
    for (bool constant : {true, false}) {
        SCOPED_TRACE(constant ? "constant map" : "smooth map");
        scene::SceneDesc d;
        int m = test::addMaterial(d, Rgb(static_cast<float>(rho)), 0.f, 1.f);
        test::addQuad(d, 10.f, 10.f, m);
        scene::CameraDesc cam;
        scene::OrthographicCamera o;
        o.xmag = o.ymag = 1.f;
        cam.projection = o;
        test::addCamera(d, cam, vec3(0.f, -3.f, 4.f), vec3(0.f));
        const int w = 64, h = 32;
        auto env = std::make_unique<render::Environment>(
            w, h, constant ? std::vector<float>(w * h * 3, 0.5f) : smoothMap(w, h));
        auto p = prepareWithEnv(std::move(d), std::move(env), 12, 12, 2, 512);
        ASSERT_EQ(p.lights.directional.size(), 512u);
        image::Image img = test::renderWith(p, "brute");
        std::vector<gather::GatherPoint> gps;
        double irradiance = 0;  // Σ_{cos>0} E_i cos θ_i, for the constant map
        for (const auto& l : p.lights.directional)
            irradiance += std::max(0.f, -l.direction.z) * l.irradiance.r;
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 12; ++x) {
                gather::makeGatherPoints(*p.scene, p.camera, p.gather, x, y, gps);
                glm::dvec3 expect(0.0);
                for (const auto& gp : gps) {
                    ASSERT_TRUE(gp.surface);
                    glm::dvec3 wo(gp.wo);
                    for (const auto& l : p.lights.directional) {
                        glm::dvec3 wi(-l.direction);
                        if (wi.z <= 0) continue;
                        double f = gltfBrdf(rho, 0, 1, wo, wi) * wi.z;
                        expect += gp.strength * f *
                                  glm::dvec3(l.irradiance.r, l.irradiance.g, l.irradiance.b);
                    }
                }
                for (int c = 0; c < 3; ++c) EXPECT_LE(relErr(img.at(x, y, c), expect[c]), 1e-4);
            }
        if (constant) {
            EXPECT_LE(relErr(irradiance, kPiD * 0.5), 0.02);
            // Rough dielectric: close to Lambert ρ/π · E = ρ L (a few % of Fresnel either way).
            EXPECT_NEAR(img.at(6, 6, 0), rho * 0.5, 0.1 * rho * 0.5);
        }
    }
}

namespace {
scene::SceneDesc outdoorScene() {
    scene::SceneDesc d;
    int floorM = test::addMaterial(d, Rgb(0.6f, 0.6f, 0.55f), 0.f, 0.8f);
    int metal = test::addMaterial(d, Rgb(0.9f, 0.7f, 0.4f), 1.f, 0.3f);
    int plastic = test::addMaterial(d, Rgb(0.2f, 0.4f, 0.8f), 0.f, 0.4f);
    test::addQuad(d, 4.f, 4.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    test::addBox(d, vec3(0.8f), metal, vec3(-0.7f, 0.4f, 0.f));
    test::addBox(d, vec3(0.6f, 1.2f, 0.6f), plastic, vec3(0.8f, 0.6f, -0.5f));
    test::addPerspectiveCamera(d, 0.9f, vec3(0.f, 1.6f, 4.f), vec3(0.f, 0.6f, 0.f));
    return d;
}
}  // namespace

TEST(EnvironmentRender, ExhaustiveLightcutsEqualsBruteForce) {
    render::SkyOptions so;
    so.sunElevation = 40.f;
    so.sunAzimuth = 60.f;
    auto env = std::make_unique<render::Environment>(128, 64, render::makeSky(so, 128, 64));
    auto p = prepareWithEnv(outdoorScene(), std::move(env), 24, 18, 2, 600);
    ASSERT_EQ(p.lights.directional.size(), 600u);
    ASSERT_TRUE(p.lights.omni.empty());
    ASSERT_TRUE(p.lights.oriented.empty());
    PixelCounters cb, cl;
    image::Image ref = test::renderWith(p, "brute", {}, &cb);
    const image::CompareResult cmp = test::compareExhaustive(p, "lightcuts", ref, &cl);
    const double maxRel = cmp.maxRelError;
    EXPECT_EQ(cmp.within, cmp.pixels) << "max rel " << maxRel;
    EXPECT_LT(maxRel, 1e-4);
    EXPECT_LE(cl.pairsEvaluated, cb.pairsEvaluated);

    // At the defaults at least 99% of pixels are within 2% of brute force (floor 1e-3).
    const image::CompareResult d =
        image::compareImages(test::renderWith(p, "lightcuts"), ref, {0.02, 1e-3});
    std::printf("[ lightcuts ] environment scene at defaults: %.1f%% of pixels within 2%%\n",
                100.0 * d.fractionWithin());
    EXPECT_GE(d.fractionWithin(), 0.99);
}

// ---- command line ---------------------------------------------------------------------------

TEST(EnvironmentCli, MakeSkyWritesAReadableMap) {
    test::TempDir tmp;
    const std::string out = tmp.file("sky.exr");
    test::RunResult r =
        test::runMdlc({"make-sky", out, "--width", "64", "--height", "32", "--sun-elevation", "30",
                       "--sun-azimuth", "90", "--sun-size", "5", "--sun-intensity", "4", "--zenith",
                       "0.1", "0.2", "0.6"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    image::Metadata meta;
    image::Image img = image::readImage(out, &meta);
    EXPECT_EQ(img.width(), 64);
    EXPECT_EQ(img.height(), 32);
    EXPECT_GE(img.channelIndex("B"), 0);
    EXPECT_TRUE(meta.count("mdlc:sky"));
    render::EnvironmentOptions o;
    o.file = out;
    auto env = render::Environment::load(o);
    // The brightest pixel is the sun's: azimuth 90° = u ¼, elevation 30° = v ⅓.
    int bx = 0, by = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x)
            if (env->pixel(x, y).luminance() > env->pixel(bx, by).luminance()) bx = x, by = y;
    EXPECT_NEAR(bx, 16, 1);
    EXPECT_NEAR(by, 32 / 3.0, 1);
    // A render with it.
    const std::string img2 = tmp.file("render.exr");
    r = test::runMdlc({"render", test::scenesDir() + "/default.gltf", "-o", img2, "--env", out,
                       "--env-samples", "64", "--width", "16", "--height", "16", "--quiet"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(img2));
}

TEST(EnvironmentCli, MissingEnvFileFailsNamingIt) {
    test::TempDir tmp;
    const std::string missing = tmp.file("no_such_sky.exr"), out = tmp.file("out.exr");
    test::RunResult r =
        test::runMdlc({"render", test::scenesDir() + "/default.gltf", "-o", out, "--env", missing,
                       "--width", "8", "--height", "8", "--quiet"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_CONTAINS(r.err, "mdlc: error: ");
    EXPECT_CONTAINS(r.err, missing);
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(EnvironmentCli, CommittedSkyIsSmallAndLoads) {
    const std::string file = test::scenesDir() + "/sky.exr";
    ASSERT_TRUE(std::filesystem::exists(file));
    EXPECT_LT(std::filesystem::file_size(file), 500u * 1024u);
    render::EnvironmentOptions o;
    o.file = file;
    auto env = render::Environment::load(o);
    EXPECT_GE(env->width(), 2 * env->height() - 1);
    std::vector<light::DirectionalLight> lights;
    light::makeEnvironmentLights(*env, 256, lights);
    EXPECT_EQ(lights.size(), 256u);
}
