// Virtual point lights (light/vpl.h):
//  - power bookkeeping: in a closed diffuse box every path is caught, so the VPLs' total flux
//    Σ π·I is ρ_d·Φ (depth 1) and Φ·(ρ_d + … + ρ_d^k) (depth k), up to one path's power per
//    source (systematic sampling); in open scenes, the caught fraction matches the solid angle
//    or the area within the sampling error for N paths;
//  - determinism (seed, thread count);
//  - VPLs lie on surfaces and face the side the light came from;
//  - the distance clamp of the geometric term;
//  - lightcuts with an exhaustive cut equals brute force with the VPLs on, and indirect light
//    brightens what direct light leaves dark;
//  - the CLI option.

#include <gtest/gtest.h>

#include "image/compare.h"

#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "integrator/pair_eval.h"
#include "light/vpl.h"
#include "support/desc_builder.h"
#include "support/test_support.h"

using namespace mdlc;

namespace {

const Rgb kWhite(0.8f, 0.6f, 0.4f);  // "white" walls, a different albedo per channel
/// The diffuse albedo addVirtualPointLights uses: (1 − metallic)(1 − 0.04)·baseColor.
const Rgb kRho = kWhite * 0.96f;

/// A closed box [-1,1]³ (seen from inside: two-sided shading) with the material `white`.
scene::SceneDesc closedBox(int* white = nullptr) {
    scene::SceneDesc d;
    int m = test::addMaterial(d, kWhite, 0.f, 1.f);
    test::addBox(d, vec3(2.f), m);
    if (white) *white = m;
    return d;
}

scene::PunctualLightDesc pointLight(float intensity, Rgb color = Rgb(1.f)) {
    scene::PunctualLightDesc l;
    l.type = scene::PunctualType::Point;
    l.intensity = intensity;
    l.color = color;
    return l;
}

light::LightPointOptions vplOptions(int paths, int depth, uint64_t seed = 1, int areaSamples = 64) {
    light::LightPointOptions lo;
    lo.indirect = paths;
    lo.indirectDepth = depth;
    lo.areaSamples = areaSamples;
    lo.seed = seed;
    return lo;
}

/// The VPLs of a prepared scene: the oriented lights with a clamp.
std::vector<light::OrientedLight> vplsOf(const light::LightPoints& lp) {
    std::vector<light::OrientedLight> v;
    for (const auto& o : lp.oriented)
        if (o.clampDist2 > 0.f) v.push_back(o);
    return v;
}

/// Σ π·I over the VPLs (their emitted flux), per channel, in double.
glm::dvec3 vplFlux(const std::vector<light::OrientedLight>& v) {
    glm::dvec3 s(0.0);
    for (const auto& o : v) s += glm::dvec3(o.intensity.r, o.intensity.g, o.intensity.b) * M_PI;
    return s;
}

glm::dvec3 toD(const Rgb& c) {
    return {c.r, c.g, c.b};
}

void expectFluxNear(const glm::dvec3& got, const glm::dvec3& want, double relTol,
                    const char* what) {
    double worst = 0;
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(got[k], want[k], relTol * want[k]) << what << " channel " << k;
        worst = std::max(worst, std::abs(got[k] / want[k] - 1));
    }
    std::printf("  %s: flux relative error %.2e (tolerance %.2e)\n", what, worst, relTol);
}

/// ∫_{-1}^{1} P(c) dc of the glTF smooth spot profile, by the midpoint rule in double.
double spotProfileIntegral(double inner, double outer) {
    const double ci = std::cos(inner), co = std::cos(outer);
    const double scale = 1.0 / std::max(0.001, ci - co), offset = -co * scale;
    const int steps = 200000;
    double s = 0;
    for (int i = 0; i < steps; ++i) {
        double c = -1.0 + (i + 0.5) * 2.0 / steps;
        double a = std::clamp(c * scale + offset, 0.0, 1.0);
        s += a * a;
    }
    return s * 2.0 / steps;
}

/// Distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
float pointTriangleDistance(vec3 p, vec3 a, vec3 b, vec3 c) {
    vec3 ab = b - a, ac = c - a, ap = p - a;
    float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    vec3 q;
    if (d1 <= 0 && d2 <= 0) {
        q = a;
    } else {
        vec3 bp = p - b;
        float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
        vec3 cp = p - c;
        float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
        float vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
        if (d3 >= 0 && d4 <= d3) {
            q = b;
        } else if (d6 >= 0 && d5 <= d6) {
            q = c;
        } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
            q = a + ab * (d1 / (d1 - d3));
        } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
            q = a + ac * (d2 / (d2 - d6));
        } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
            q = b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
        } else {
            float den = 1.f / (va + vb + vc);
            q = a + ab * (vb * den) + ac * (vc * den);
        }
    }
    return glm::length(p - q);
}

float distanceToScene(const render::RenderScene& s, vec3 p) {
    float best = kInf;
    for (size_t i = 0; i < s.meshCount(); ++i) {
        const auto& m = s.mesh(i);
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
            best = std::min(best, pointTriangleDistance(p, m.positions[m.indices[t]],
                                                        m.positions[m.indices[t + 1]],
                                                        m.positions[m.indices[t + 2]]));
    }
    return best;
}

/// A small Cornell-like box (open at +Z) with a box inside, lit by an emissive quad under the
/// ceiling that faces down: the ceiling gets no direct light at all.
scene::SceneDesc cornellBox() {
    scene::SceneDesc d;
    int white = test::addMaterial(d, Rgb(0.75f), 0.f, 1.f);
    int red = test::addMaterial(d, Rgb(0.7f, 0.1f, 0.1f), 0.f, 1.f);
    int green = test::addMaterial(d, Rgb(0.1f, 0.6f, 0.15f), 0.f, 0.6f);
    int em = test::addMaterial(d, Rgb(0.f), 0.f, 1.f, Rgb(15.f, 13.f, 10.f));
    const glm::quat toUp = glm::angleAxis(-kPi / 2, vec3(1, 0, 0));   // +Z -> +Y
    const glm::quat toDown = glm::angleAxis(kPi / 2, vec3(1, 0, 0));  // +Z -> -Y
    test::addQuad(d, 1.f, 1.f, white, vec3(0.f, 0.f, 0.f), toUp);     // floor y = 0
    test::addQuad(d, 1.f, 1.f, white, vec3(0.f, 2.f, 0.f), toDown);   // ceiling y = 2
    test::addQuad(d, 1.f, 1.f, white, vec3(0.f, 1.f, -1.f));          // back z = -1
    test::addQuad(d, 1.f, 1.f, red, vec3(-1.f, 1.f, 0.f),
                  glm::angleAxis(kPi / 2, vec3(0, 1, 0)));  // left x = -1
    test::addQuad(d, 1.f, 1.f, green, vec3(1.f, 1.f, 0.f),
                  glm::angleAxis(-kPi / 2, vec3(0, 1, 0)));  // right x = 1
    test::addBox(d, vec3(0.6f, 1.f, 0.6f), white, vec3(-0.35f, 0.5f, -0.3f));
    test::addQuad(d, 0.3f, 0.3f, em, vec3(0.f, 1.98f, 0.f), toDown);
    test::addPerspectiveCamera(d, 0.9f, vec3(0.f, 1.f, 3.2f), vec3(0.f, 1.f, 0.f));
    return d;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Power bookkeeping

TEST(Vpl, ClosedBoxPointLightDepthOne) {
    auto d = closedBox();
    const float I = 3.f;
    test::addLight(d, pointLight(I, Rgb(1.f, 0.9f, 0.7f)), vec3(0.3f, -0.2f, 0.1f));
    const int n = 4000;
    auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(n, 1));
    auto v = vplsOf(p.lights);
    // Every path hits a wall (closed box) and deposits exactly one VPL.
    EXPECT_EQ(v.size(), static_cast<size_t>(n));
    const glm::dvec3 phi = toD(Rgb(1.f, 0.9f, 0.7f) * I) * (4.0 * M_PI);
    // One source: every path carries Φ/N, so the total is exact up to float rounding.
    expectFluxNear(vplFlux(v), toD(kRho) * phi, 1e-4, "depth 1");
}

TEST(Vpl, ClosedBoxDepthK) {
    for (int depth : {2, 4}) {
        auto d = closedBox();
        const float I = 2.f;
        test::addLight(d, pointLight(I), vec3(-0.4f, 0.5f, 0.2f));
        const int n = 3000;
        auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(n, depth, 7));
        auto v = vplsOf(p.lights);
        // Cosine-sampled bounces are lost only when they dip under the geometric normal, which
        // cannot happen on flat faces: n·depth VPLs.
        EXPECT_EQ(v.size(), static_cast<size_t>(n * depth)) << "depth " << depth;
        glm::dvec3 series(0.0), rk(1.0);
        for (int k = 1; k <= depth; ++k) {
            rk *= toD(kRho);
            series += rk;
        }
        expectFluxNear(vplFlux(v), series * (4.0 * M_PI * I), 1e-4, "depth k");
    }
}

TEST(Vpl, ClosedBoxMixedSources) {
    // A point light, a spot and an emissive quad (64 cosine samples) in one closed box: the
    // sources share the N paths in proportion to their power (systematic sampling); the total
    // is right up to one path's power per source, i.e. relative error <= sources / N.
    int white = 0;
    auto d = closedBox(&white);
    test::addLight(d, pointLight(1.5f), vec3(0.5f, 0.5f, 0.5f));
    scene::PunctualLightDesc spot;
    spot.type = scene::PunctualType::Spot;
    spot.intensity = 8.f;
    spot.color = Rgb(0.9f, 1.f, 0.8f);
    spot.innerConeAngle = 0.25f;
    spot.outerConeAngle = 0.6f;
    test::addLight(d, spot, vec3(-0.5f, 0.6f, 0.f), vec3(0.2f, -1.f, 0.1f));
    const Rgb le(4.f, 3.f, 2.f);
    // The emitter reflects like the walls (same base colour), so ρ_d is the same everywhere.
    int em = test::addMaterial(d, kWhite, 0.f, 1.f, le);
    test::addQuad(d, 0.25f, 0.2f, em, vec3(0.f, 0.9f, 0.f), glm::angleAxis(kPi / 2, vec3(1, 0, 0)));
    const int n = 20000;
    auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(n, 1, 3, 64));
    ASSERT_EQ(p.lights.omni.size(), 1u);
    const size_t sources = 1 + 1 + 64;
    ASSERT_EQ(p.lights.oriented.size(), sources - 1 + vplsOf(p.lights).size());
    const glm::dvec3 phiOmni = glm::dvec3(4.0 * M_PI * 1.5);
    const glm::dvec3 phiSpot = toD(spot.color * spot.intensity) * (2.0 * M_PI) *
                               spotProfileIntegral(spot.innerConeAngle, spot.outerConeAngle);
    const glm::dvec3 phiQuad = toD(le) * (M_PI * 0.5 * 0.4);  // π·Le·A, one-sided
    const glm::dvec3 phi = phiOmni + phiSpot + phiQuad;
    auto v = vplsOf(p.lights);
    EXPECT_GT(v.size(), static_cast<size_t>(n) * 99 / 100);
    expectFluxNear(vplFlux(v), toD(kRho) * phi, double(sources) / n, "mixed");
}

TEST(Vpl, SpotPowerAlone) {
    // The spot's flux 2π·I·∫P(c)dc with a wide smooth edge and with a hard edge.
    for (auto [inner, outer] : {std::pair{0.f, 0.9f}, std::pair{0.4f, 0.4005f}}) {
        auto d = closedBox();
        scene::PunctualLightDesc spot;
        spot.type = scene::PunctualType::Spot;
        spot.intensity = 5.f;
        spot.innerConeAngle = inner;
        spot.outerConeAngle = outer;
        test::addLight(d, spot, vec3(0.f, 0.3f, 0.f), vec3(0.f, -1.f, 0.f));
        auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(2000, 1));
        double phi = 2.0 * M_PI * 5.0 * spotProfileIntegral(inner, outer);
        expectFluxNear(vplFlux(vplsOf(p.lights)), toD(kRho) * phi, 1e-3, "spot");
        // All VPLs within the outer cone, as seen from the spot.
        for (const auto& o : vplsOf(p.lights)) {
            vec3 w = glm::normalize(o.position - vec3(0.f, 0.3f, 0.f));
            EXPECT_GE(-w.y, std::cos(outer) - 1e-4f);
        }
    }
}

TEST(Vpl, OpenScenePointLightSolidAngle) {
    // A 2a × 2b floor at distance h under an omni light: the caught flux is I·Ω with
    // Ω = 4·asin(ab / sqrt((a² + h²)(b² + h²))). N paths: a caught fraction q has a binomial
    // standard error sqrt(q(1 − q)/N) without stratification (less with it); allow 3σ.
    scene::SceneDesc d;
    int m = test::addMaterial(d, kWhite, 0.f, 1.f);
    const double a = 1.0, b = 0.6, h = 0.8, I = 4.0;
    test::addQuad(d, float(a), float(b), m);
    test::addLight(d, pointLight(float(I)), vec3(0.f, 0.f, float(h)));
    const int n = 5000;
    auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(n, 1, 11));
    const double omega = 4.0 * std::asin(a * b / std::sqrt((a * a + h * h) * (b * b + h * h)));
    const double q = omega / (4.0 * M_PI);
    const double tol = 3.0 * std::sqrt(q * (1 - q) / n) / q;
    auto v = vplsOf(p.lights);
    EXPECT_NEAR(double(v.size()) / n, q, 3.0 * std::sqrt(q * (1 - q) / n));
    expectFluxNear(vplFlux(v), toD(kRho) * (I * omega), tol, "open omni");
}

TEST(Vpl, RangeWindowAppliedAtTheFirstHit) {
    // An omni light with a glTF range over a 2 × 2 floor: the flux reaching the floor is
    // ∫ I·W(d)·cosθ/d² dA (the same window the direct light uses), integrated here on a grid.
    scene::SceneDesc d;
    int m = test::addMaterial(d, kWhite, 0.f, 1.f);
    test::addQuad(d, 1.f, 1.f, m);
    const double h = 0.5, I = 3.0, range = 1.2;
    auto l = pointLight(float(I));
    l.range = float(range);
    test::addLight(d, l, vec3(0.f, 0.f, float(h)));
    const int n = 20000;
    auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(n, 1, 2));
    double flux = 0, fluxNoWindow = 0;
    const int g = 1000;
    for (int i = 0; i < g; ++i)
        for (int j = 0; j < g; ++j) {
            double x = -1 + (i + 0.5) * 2.0 / g, y = -1 + (j + 0.5) * 2.0 / g;
            double d2 = x * x + y * y + h * h;
            double r2 = d2 / (range * range);
            double w = std::clamp(1 - r2 * r2, 0.0, 1.0);
            double e = I * h / (d2 * std::sqrt(d2)) * (4.0 / (double(g) * g));
            flux += e * w;
            fluxNoWindow += e;
        }
    ASSERT_LT(flux, 0.8 * fluxNoWindow);  // the window matters here
    // Caught fraction q of the sphere: binomial 3σ, as above (the window only lowers weights).
    const double q = fluxNoWindow / (4 * M_PI * I);
    const double tol = 3.0 * std::sqrt(q * (1 - q) / n) / q;
    expectFluxNear(vplFlux(vplsOf(p.lights)), toD(kRho) * flux, tol, "range");
}

TEST(Vpl, ZeroClampStillFlagsVpls) {
    auto d = closedBox();
    test::addLight(d, pointLight(1.f), vec3(0.f));
    auto lo = vplOptions(100, 1);
    lo.indirectClamp = 0.f;
    auto p = test::prepare(std::move(d), 4, 4, 1, lo);
    auto v = vplsOf(p.lights);
    ASSERT_EQ(v.size(), 100u);
    for (const auto& o : v) EXPECT_LE(o.clampDist2, 1e-30f);
}

TEST(Vpl, DirectionalLightPower) {
    // A directional light onto a 2 × 2 quad: the caught flux is E·A·cosθ. The paths start on
    // the disk of the scene's bounding sphere (area π r²) perpendicular to the direction.
    scene::SceneDesc d;
    int m = test::addMaterial(d, kWhite, 0.f, 1.f);
    test::addQuad(d, 1.f, 1.f, m);
    scene::PunctualLightDesc sun;
    sun.type = scene::PunctualType::Directional;
    sun.intensity = 2.f;
    const vec3 dir = glm::normalize(vec3(0.3f, 0.f, -1.f));
    test::addLight(d, sun, vec3(0.f, 0.f, 3.f), dir);
    const int n = 5000;
    auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(n, 1, 5));
    const double r = 0.5 * p.scene->bounds().diagonal();
    const double cosT = -dir.z;
    const double q = 4.0 * cosT / (M_PI * r * r);  // projected area / disk area
    const double tol = 3.0 * std::sqrt(q * (1 - q) / n) / q;
    expectFluxNear(vplFlux(vplsOf(p.lights)), toD(kRho) * (2.0 * 4.0 * cosT), tol, "sun");
}

TEST(Vpl, BlackLightLastGetsNoPath) {
    // A black light after a bright one: all paths go to the bright one, none carries Φ/0.
    auto d = closedBox();
    test::addLight(d, pointLight(1.f), vec3(0.1f));
    test::addLight(d, pointLight(0.f), vec3(-0.1f));
    auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(1000, 1));
    auto v = vplsOf(p.lights);
    ASSERT_EQ(v.size(), 1000u);
    for (const auto& o : v) ASSERT_TRUE(o.intensity.isFinite());
    expectFluxNear(vplFlux(v), toD(kRho) * (4.0 * M_PI), 1e-4, "black light");
}

TEST(Vpl, BlackAndMetalSurfacesMakeNoVpls) {
    scene::SceneDesc d;
    int black = test::addMaterial(d, Rgb(0.f), 0.f, 1.f);
    int metal = test::addMaterial(d, Rgb(0.9f), 1.f, 0.3f);
    test::addQuad(d, 1.f, 1.f, black);
    test::addQuad(d, 1.f, 1.f, metal, vec3(0.f, 0.f, 2.f));
    test::addLight(d, pointLight(1.f), vec3(0.f, 0.f, 1.f));
    auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(500, 3));
    EXPECT_TRUE(vplsOf(p.lights).empty());
}

// ---------------------------------------------------------------------------------------------
// Determinism

TEST(Vpl, DeterministicInSeedAndThreads) {
    auto make = [](uint64_t seed, int threads) {
        light::LightPoints lp;
        tbb::task_arena(threads).execute([&] {
            int white = 0;
            auto d = closedBox(&white);
            test::addLight(d, pointLight(1.f), vec3(0.2f, 0.1f, 0.f));
            test::addBox(d, vec3(0.5f), white, vec3(-0.3f, -0.5f, 0.2f));
            lp = test::prepare(std::move(d), 4, 4, 1, vplOptions(3000, 3, seed)).lights;
        });
        return vplsOf(lp);
    };
    auto a = make(42, 2), b = make(42, 2), c = make(42, 1), e = make(43, 2);
    auto same = [](const std::vector<light::OrientedLight>& x,
                   const std::vector<light::OrientedLight>& y) {
        return x.size() == y.size() &&
               std::memcmp(x.data(), y.data(), x.size() * sizeof(light::OrientedLight)) == 0;
    };
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(same(a, b));
    EXPECT_TRUE(same(a, c)) << "depends on the thread count";
    EXPECT_FALSE(same(a, e)) << "seed has no effect";
}

// ---------------------------------------------------------------------------------------------
// Geometry

TEST(Vpl, OnSurfacesAndFacingTheLight) {
    int white = 0;
    auto d = closedBox(&white);
    const vec3 lightPos(0.4f, 0.5f, 0.3f);
    test::addLight(d, pointLight(1.f), lightPos);
    const vec3 innerCenter(-0.3f, -0.4f, -0.2f), innerSize(0.6f, 0.8f, 0.5f);
    test::addBox(d, innerSize, white, innerCenter);
    for (int depth : {1, 3}) {
        auto p = test::prepare(d, 4, 4, 1, vplOptions(1500, depth, 9));
        auto v = vplsOf(p.lights);
        ASSERT_GT(v.size(), 1400u * depth);
        const Bounds3 inner(innerCenter - 0.5f * innerSize - 1e-3f,
                            innerCenter + 0.5f * innerSize + 1e-3f);
        for (const auto& o : v) {
            ASSERT_LT(distanceToScene(*p.scene, o.position), 1e-3f);
            EXPECT_NEAR(glm::length(o.direction), 1.f, 1e-5f);
            if (depth == 1) {
                // Deposited where the light's ray arrived: facing the light.
                EXPECT_GT(glm::dot(o.direction, lightPos - o.position), 0.f);
            } else if (inner.contains(o.position)) {
                // On the inner box (nothing inside it): facing out.
                EXPECT_GT(glm::dot(o.direction, o.position - innerCenter), 0.f);
            } else {
                // On the outer walls: facing in.
                EXPECT_GT(glm::dot(o.direction, -o.position), 0.f);
            }
        }
    }
}

TEST(Vpl, NotDepositedAtTheSource) {
    // An emissive quad alone (nothing to bounce off): no VPL, although 64 area samples exist.
    scene::SceneDesc d;
    int em = test::addMaterial(d, Rgb(0.8f), 0.f, 1.f, Rgb(1.f));
    test::addQuad(d, 0.5f, 0.5f, em);
    auto p = test::prepare(std::move(d), 4, 4, 1, vplOptions(1000, 2));
    EXPECT_EQ(p.lights.oriented.size(), 64u);
    EXPECT_TRUE(vplsOf(p.lights).empty());
}

// ---------------------------------------------------------------------------------------------
// Clamping

TEST(Vpl, ClampedGeometricTerm) {
    auto d = closedBox();
    test::addLight(d, pointLight(1.f), vec3(0.f));
    auto lo = vplOptions(200, 1);
    lo.indirectClamp = 0.1f;
    auto p = test::prepare(std::move(d), 4, 4, 1, lo);
    auto v = vplsOf(p.lights);
    ASSERT_FALSE(v.empty());
    const float diag = p.scene->bounds().diagonal();
    const float c2 = (0.1f * diag) * (0.1f * diag);
    const light::OrientedLight& l = v.front();
    EXPECT_NEAR(l.clampDist2, c2, 1e-5f * c2);
    EXPECT_EQ(l.profile, light::Profile::Cosine);

    const Frame f = Frame::fromZ(l.direction);
    const vec3 off = glm::normalize(l.direction + 0.4f * f.t);  // 22° off the VPL's axis
    for (float dist : {0.01f * std::sqrt(c2), 0.5f * std::sqrt(c2), 3.f * std::sqrt(c2)}) {
        gather::GatherPoint gp;
        gp.position = l.position + off * dist;
        gp.ng = gp.ns = glm::normalize(-off + 0.3f * f.b);  // facing the VPL, tilted
        gp.wo = glm::normalize(gp.ns + 0.5f * f.t);
        gp.brdf = makeBrdfParams(Rgb(0.5f, 0.4f, 0.3f), 0.f, 0.7f);
        gp.surface = true;
        Rgb resp;
        render::Ray shadow;
        ASSERT_TRUE(integrator::evalResponse(gp, l, &resp, &shadow));
        const vec3 wi = -off;
        const float cosTheta = glm::dot(gp.ns, wi), cosPhi = glm::dot(l.direction, off);
        const float d2 = dist * dist;
        const Rgb fr = evalBrdf(gp.brdf, gp.ns, gp.wo, wi);
        // Inside the clamp distance the 1/d² is replaced by 1/clampDist2.
        const Rgb want = fr * (cosTheta * cosPhi / std::max(d2, c2));
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(resp[k], want[k], 2e-4f * want[k]) << dist;
        if (d2 < c2) {
            const Rgb unclamped = fr * (cosTheta * cosPhi / d2);
            EXPECT_LT(resp.r, 0.5f * unclamped.r);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Integrators with indirect light

TEST(Vpl, LightcutsExhaustiveEqualsBruteForceWithIndirect) {
    auto lo = vplOptions(1500, 2, 4, 64);
    auto p = test::prepare(cornellBox(), 24, 18, 1, lo);
    const size_t numVpl = vplsOf(p.lights).size();
    EXPECT_GE(numVpl, 1000u);
    EXPECT_LE(numVpl, 3000u);
    PixelCounters cb, cl;
    image::Image ref = test::renderWith(p, "brute", {}, &cb);
    const image::CompareResult cmp = test::compareExhaustive(p, "lightcuts", ref, &cl);
    const double maxRel = cmp.maxRelError;
    EXPECT_EQ(cmp.within, cmp.pixels) << "max rel " << maxRel;
    std::printf("  %zu VPLs, exhaustive cut vs brute force: max relative %.2e\n", numVpl, maxRel);
    EXPECT_LE(cl.pairsEvaluated, cb.pairsEvaluated);
    // At the defaults at least 99% of pixels are within 2% (floor 1e-3).
    const image::CompareResult d =
        image::compareImages(test::renderWith(p, "lightcuts"), ref, {0.02, 1e-3});
    std::printf("  at the defaults: %.1f%% of pixels within 2%%\n", 100.0 * d.fractionWithin());
    EXPECT_GE(d.fractionWithin(), 0.99);

    // Direct light only, same gather points and area samples: indirect light only adds, and
    // it lights the ceiling, which the downward-facing emitter cannot reach directly.
    auto pd = test::prepare(cornellBox(), 24, 18, 1, vplOptions(0, 1, 4, 64));
    ASSERT_TRUE(vplsOf(pd.lights).empty());
    image::Image direct = test::renderWith(pd, "brute");
    int darkLit = 0;
    double sumDirect = 0, sumIndirect = 0;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x) {
            for (int k = 0; k < 3; ++k) {
                ASSERT_GE(ref.at(x, y, k), direct.at(x, y, k) * (1 - 1e-5) - 1e-7) << x << "," << y;
                sumDirect += direct.at(x, y, k);
                sumIndirect += ref.at(x, y, k);
            }
            if (direct.at(x, y, 1) < 1e-6f && ref.at(x, y, 1) > 1e-3f) ++darkLit;
        }
    std::printf("  %d pixels lit only indirectly; image sum with/without indirect %.3f\n", darkLit,
                sumIndirect / sumDirect);
    EXPECT_GT(darkLit, 20) << "pixels with no direct light that indirect light reaches";
    EXPECT_GT(sumIndirect, 1.1 * sumDirect);
}

TEST(Vpl, Cli) {
    test::TempDir tmp;
    const std::string out = tmp.file("x.exr");
    auto r = test::runMdlc({"render", test::scenesDir() + "/cornell_area.gltf", "--indirect", "500",
                            "--width", "32", "-o", out},
                           120);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(out));
    EXPECT_NE(r.err.find("virtual point lights"), std::string::npos) << r.err;
}
