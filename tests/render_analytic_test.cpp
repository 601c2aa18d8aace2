// Analytic scenes: the brute-force renderer against closed-form radiance.
//
// A plane z = 0 seen from straight above by an orthographic camera. For each pixel we recompute
// its gather points (same seed), evaluate the closed form at each, and sum with the strengths:
//   point light        L = f(wo, wi) · I · cos θ / d²
//   directional light  L = f(wo, wi) · E · cos θ
//   spot light         L = f(wo, wi) · I · P(cos φ) · cos θ / d²,  P the glTF smooth cone
// f is the glTF BRDF written independently here in double precision. For a rough dielectric it
// is the Lambert term ρ/π·(1−F) plus a small Fresnel-weighted GGX term; the test also checks
// that a point light over the plane is within 5% of ρ/π · I cos θ / d² near normal incidence.

#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <cmath>

#include "gather/pixel_gather.h"
#include "support/desc_builder.h"

using namespace mdlc;

namespace {

/// glTF 2.0 Appendix B, independently, in double precision. n = +Z.
double gltfBrdf(double rho, double metallic, double roughness, glm::dvec3 wo, glm::dvec3 wi) {
    if (wo.z <= 0 || wi.z <= 0) return 0;
    double a = roughness * roughness, a2 = a * a;
    glm::dvec3 h = glm::normalize(wo + wi);
    double nh = h.z, nl = wi.z, nv = wo.z, vh = glm::dot(wo, h);
    double d = a2 / (M_PI * std::pow(nh * nh * (a2 - 1) + 1, 2));
    // Height-correlated Smith visibility (the current Appendix B.3.2 text; see render/brdf.h).
    double vis =
        0.5 / (nv * std::sqrt(a2 + (1 - a2) * nl * nl) + nl * std::sqrt(a2 + (1 - a2) * nv * nv));
    double spec = vis * d;
    double fd = 0.04 + 0.96 * std::pow(1 - std::abs(vh), 5);
    double fm = rho + (1 - rho) * std::pow(1 - std::abs(vh), 5);
    double dielectric = (1 - fd) * rho / M_PI + fd * spec;
    double metal = fm * spec;
    return (1 - metallic) * dielectric + metallic * metal;
}

struct PlaneScene {
    static constexpr double kRho = 0.5;
    static constexpr double kRoughness = 1.0;
    scene::SceneDesc desc;
    PlaneScene() {
        int m = test::addMaterial(desc, Rgb(static_cast<float>(kRho)), 0.f,
                                  static_cast<float>(kRoughness));
        test::addQuad(desc, 10.f, 10.f, m);
        scene::CameraDesc cam;
        scene::OrthographicCamera o;
        o.xmag = o.ymag = 1.f;
        cam.projection = o;
        test::addCamera(desc, cam, vec3(0.f, 0.f, 5.f), vec3(0.f));
    }
};

/// Sum over the pixel's gather points of strength × closed form (value at a point on z = 0).
template <class F>
double expectedPixel(const test::Prepared& p, int x, int y, F&& radiance) {
    std::vector<gather::GatherPoint> gps;
    gather::makeGatherPoints(*p.scene, p.camera, p.gather, x, y, gps);
    double sum = 0;
    for (const auto& gp : gps) {
        EXPECT_TRUE(gp.surface);
        EXPECT_NEAR(gp.position.z, 0.f, 1e-5f);
        sum += gp.strength * radiance(glm::dvec3(gp.position));
    }
    return sum;
}

void expectMatches(const test::Prepared& p, const image::Image& img, auto&& radiance,
                   double relTol = 2e-4) {
    for (int y = 0; y < img.height(); ++y) {
        for (int x = 0; x < img.width(); ++x) {
            double e = expectedPixel(p, x, y, radiance);
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(img.at(x, y, c), e, relTol * std::abs(e) + 1e-7)
                    << "pixel " << x << "," << y << " channel " << c;
        }
    }
}

}  // namespace

TEST(AnalyticRender, PointLightOverDiffusePlane) {
    PlaneScene s;
    const glm::dvec3 lp(0.3, -0.2, 1.5);
    const double I = 10.0;
    scene::PunctualLightDesc l;
    l.type = scene::PunctualType::Point;
    l.intensity = static_cast<float>(I);
    test::addLight(s.desc, l, vec3(lp));
    auto p = test::prepare(std::move(s.desc), 16, 16, 4);
    ASSERT_EQ(p.lights.omni.size(), 1u);
    image::Image img = test::renderWith(p, "brute");
    const glm::dvec3 wo(0, 0, 1);
    auto radiance = [&](glm::dvec3 x) {
        glm::dvec3 d = lp - x;
        double d2 = glm::dot(d, d);
        glm::dvec3 wi = d / std::sqrt(d2);
        return gltfBrdf(PlaneScene::kRho, 0, PlaneScene::kRoughness, wo, wi) * I * wi.z / d2;
    };
    expectMatches(p, img, radiance);
    // Near the light's foot the glTF dielectric is within 5% of the pure Lambert ρ/π·I cosθ/d².
    int cx = 10, cy = 9;  // pixel containing (0.3, -0.2): x = (0.3+1)/2·16, y = (1+0.2)/2·16
    double lambert = PlaneScene::kRho / M_PI * I / (1.5 * 1.5);
    EXPECT_NEAR(img.at(cx, cy, 0), lambert, 0.05 * lambert);
}

TEST(AnalyticRender, DirectionalLight) {
    PlaneScene s;
    const glm::dvec3 dir = glm::normalize(glm::dvec3(-0.3, -0.2, -1.0));
    const double E = 3.0;
    scene::PunctualLightDesc l;
    l.type = scene::PunctualType::Directional;
    l.intensity = static_cast<float>(E);
    test::addLight(s.desc, l, vec3(0.f, 0.f, 3.f), vec3(dir));
    auto p = test::prepare(std::move(s.desc), 12, 12, 2);
    ASSERT_EQ(p.lights.directional.size(), 1u);
    image::Image img = test::renderWith(p, "brute");
    const glm::dvec3 wo(0, 0, 1), wi = -dir;
    double f = gltfBrdf(PlaneScene::kRho, 0, PlaneScene::kRoughness, wo, wi);
    expectMatches(p, img, [&](glm::dvec3) { return f * E * wi.z; });
    // Uniform over the plane (orthographic view: wo is the same everywhere).
    EXPECT_FLOAT_EQ(img.at(0, 0, 1), img.at(11, 11, 1));
}

TEST(AnalyticRender, SpotLightConeEdges) {
    PlaneScene s;
    const double h = 2.0, I = 20.0, inner = 0.15, outer = 0.3;
    scene::PunctualLightDesc l;
    l.type = scene::PunctualType::Spot;
    l.intensity = static_cast<float>(I);
    l.innerConeAngle = static_cast<float>(inner);
    l.outerConeAngle = static_cast<float>(outer);
    test::addLight(s.desc, l, vec3(0.f, 0.f, static_cast<float>(h)), vec3(0.f, 0.f, -1.f));
    auto p = test::prepare(std::move(s.desc), 32, 32, 4);
    ASSERT_EQ(p.lights.oriented.size(), 1u);
    image::Image img = test::renderWith(p, "brute");
    const glm::dvec3 wo(0, 0, 1), lp(0, 0, h);
    const double scale = 1.0 / std::max(0.001, std::cos(inner) - std::cos(outer));
    const double offset = -std::cos(outer) * scale;
    auto radiance = [&](glm::dvec3 x) {
        glm::dvec3 d = lp - x;
        double d2 = glm::dot(d, d);
        glm::dvec3 wi = d / std::sqrt(d2);
        double cd = wi.z;  // cos between the spot axis (-Z) and the way to x
        double a = std::clamp(cd * scale + offset, 0.0, 1.0);
        return gltfBrdf(PlaneScene::kRho, 0, PlaneScene::kRoughness, wo, wi) * I * a * a * wi.z /
               d2;
    };
    expectMatches(p, img, radiance);
    // The edges by radius: dark beyond h·tan(outer), full strength inside h·tan(inner).
    const double px = 2.0 / 32.0;
    const double rOuter = h * std::tan(outer), rInner = h * std::tan(inner);
    int dark = 0, full = 0;
    for (int y = 0; y < 32; ++y) {
        for (int x = 0; x < 32; ++x) {
            double cx = -1 + (x + 0.5) * px, cy = 1 - (y + 0.5) * px;
            double r = std::hypot(cx, cy);
            if (r > rOuter + px) {
                EXPECT_EQ(img.at(x, y, 0), 0.f) << x << "," << y;
                ++dark;
            } else if (r < rInner - px) {
                double d2 = h * h + r * r;
                double c = h / std::sqrt(d2);
                double unshaped = PlaneScene::kRho / M_PI * I * c / d2;
                EXPECT_NEAR(img.at(x, y, 0), unshaped, 0.06 * unshaped);
                ++full;
            }
        }
    }
    EXPECT_GT(dark, 100);
    EXPECT_GT(full, 4);
}

TEST(AnalyticRender, EmitterSeenDirectly) {
    scene::SceneDesc d;
    int m = test::addMaterial(d, Rgb(0.f), 0.f, 1.f, Rgb(2.f, 1.f, 0.5f));
    test::addQuad(d, 10.f, 10.f, m);
    scene::CameraDesc cam;
    cam.projection = scene::OrthographicCamera{};
    test::addCamera(d, cam, vec3(0.f, 0.f, 5.f), vec3(0.f));
    auto p = test::prepare(std::move(d), 4, 4, 1, 16);
    image::Image img = test::renderWith(p, "brute");
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            EXPECT_FLOAT_EQ(img.at(x, y, 0), 2.f);
            EXPECT_FLOAT_EQ(img.at(x, y, 1), 1.f);
            EXPECT_FLOAT_EQ(img.at(x, y, 2), 0.5f);
        }
}

TEST(AnalyticRender, AreaLightPowerIsConserved) {
    // A 0.5×0.5 emitter of radiance 4: flux π·L·A. Every light point is a cosine emitter whose
    // flux is π·I, so the intensities must add up to L·A for any budget.
    scene::SceneDesc d;
    int em = test::addMaterial(d, Rgb(0.f), 0.f, 1.f, Rgb(4.f));
    test::addQuad(d, 0.25f, 0.25f, em, vec3(0.f, 0.f, 1.f),
                  glm::angleAxis(kPi, vec3(1.f, 0.f, 0.f)));
    int m = test::addMaterial(d, Rgb(0.5f), 0.f, 1.f);
    test::addQuad(d, 5.f, 5.f, m);
    for (int budget : {1, 7, 64, 1000}) {
        auto p = test::prepare(d, 4, 4, 1, budget);
        ASSERT_EQ(p.lights.oriented.size(), static_cast<size_t>(budget));
        double sum = 0;
        for (const auto& l : p.lights.oriented) {
            sum += l.intensity.g;
            EXPECT_NEAR(l.direction.z, -1.f, 1e-5f);  // the emitter faces down
            EXPECT_NEAR(l.position.z, 1.f, 1e-5f);
            EXPECT_LE(std::abs(l.position.x), 0.25f + 1e-5f);
        }
        EXPECT_NEAR(sum, 4.0 * 0.25, 1e-4) << budget;
    }
}

TEST(AnalyticRender, IdenticalForOneAndTwoThreads) {
    PlaneScene s;
    scene::PunctualLightDesc l;
    l.intensity = 5.f;
    test::addLight(s.desc, l, vec3(0.2f, 0.1f, 1.f));
    int em = test::addMaterial(s.desc, Rgb(0.f), 0.f, 1.f, Rgb(3.f));
    test::addQuad(s.desc, 0.2f, 0.2f, em, vec3(-0.5f, 0.f, 0.8f),
                  glm::angleAxis(kPi, vec3(1.f, 0.f, 0.f)));
    int box = test::addMaterial(s.desc, Rgb(0.7f, 0.3f, 0.2f), 0.5f, 0.4f);
    test::addBox(s.desc, vec3(0.3f), box, vec3(0.f, 0.f, 0.15f));
    auto p = test::prepare(std::move(s.desc), 40, 40, 3, 50);
    image::Image one, two;
    tbb::task_arena(1).execute([&] { one = test::renderWith(p, "brute"); });
    tbb::task_arena(2).execute([&] { two = test::renderWith(p, "brute"); });
    ASSERT_EQ(one.pixels.size(), two.pixels.size());
    EXPECT_EQ(0,
              std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(float)));
    // Not trivially black.
    float maxv = 0;
    for (float v : one.pixels) maxv = std::max(maxv, v);
    EXPECT_GT(maxv, 0.1f);
}
