// Randomised trials that the light-cut error bounds of src/light/bounds.cpp are conservative:
// a bound must never be below the exact value (docs/bounds.md has the derivations).
//
//   - cosUpperBound / cosLowerBound over random boxes of vectors (thin, straddling the
//     coordinate planes, far, behind the axis) against the exact cosine in double;
//   - coneWiden against directions sampled in random cones;
//   - materialUpperBound against the renderer's own float evalBrdf·cos θ_i *and* an independent
//     double-precision re-typing of glTF Appendix B in both Smith forms, for random materials
//     (roughness down to kMinRoughness, many trials at 0.05 / 0.06 / 0.1), grazing views
//     (n·wo down to 1e-3) and boxes of every size, many of them placed on the mirror direction
//     (the GGX peak) or on the horizon; views down to n·wo = 1e-7 against the double BRDF only;
//     plus the two lemmas it rests on (mirror angle ≤ 2·angle(h, n), Vis·cos ≤ 1/(2 root(wo)));
//   - clusterUpperBound against the exact sum of evalLight over every member of every node of
//     real light trees (buildLightTree) of each type, with visibility 1.
//
// Roughness below kMinRoughness is not tried: makeBrdfParams clamps it (the renderer never
// shades with a smaller one), so the bounds need only hold on [kMinRoughness, 1].
//
// Every trial family tracks the worst exact/bound ratio (printed and recorded as a test
// property) and asserts it is ≤ 1; separate tests assert the bounds are reasonably tight in easy
// cases, so the suite can fail both ways.
//
// tests/CMakeLists.txt builds this file twice: as bounds_test (label "accuracy", a few seconds)
// and as bounds_slow_test with MDLC_BOUNDS_TRIAL_SCALE=10 (label "slow": 10x the trials, other
// seeds, suites suffixed "Slow" so that the ctest names stay distinct):
//
//   ctest --test-dir build -L slow -R Bounds

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/math.h"
#include "core/sampling.h"
#include "gather/gather_point.h"
#include "integrator/pair_eval.h"
#include "light/bounds.h"
#include "light/light_points.h"
#include "light/light_tree.h"
#include "render/brdf.h"

#ifndef MDLC_BOUNDS_TRIAL_SCALE
#define MDLC_BOUNDS_TRIAL_SCALE 1
#endif
#if MDLC_BOUNDS_TRIAL_SCALE > 1
#define MDLC_BOUNDS_SUITE(name) name##Slow
#else
#define MDLC_BOUNDS_SUITE(name) name
#endif

namespace mdlc {
namespace {

using glm::dvec3;
using light::LightType;

constexpr int kScale = MDLC_BOUNDS_TRIAL_SCALE;
/// Different seeds for the big run, so that it explores new trials.
constexpr uint64_t kSeedBase = 0x5eedull * kScale;
constexpr double kPiD = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Random generation.

class Gen {
  public:
    explicit Gen(uint64_t seed) : rng_(streamSeed(kSeedBase, seed)) {}
    float uni() { return rng_.uniform(); }
    float uni(float a, float b) { return a + (b - a) * rng_.uniform(); }
    /// Log-uniform in [a, b] (a, b > 0).
    float logUni(float a, float b) { return std::exp(uni(std::log(a), std::log(b))); }
    bool chance(float p) { return rng_.uniform() < p; }
    uint32_t below(uint32_t n) { return rng_.below(n); }
    vec3 unitVec() {
        float z = uni(-1.f, 1.f), phi = uni(0.f, 2.f * kPi);
        float r = std::sqrt(std::max(0.f, 1.f - z * z));
        return glm::normalize(vec3(r * std::cos(phi), r * std::sin(phi), z));
    }
    /// A unit vector at cosine cosT from the unit axis a, random azimuth.
    vec3 around(const vec3& a, float cosT) {
        Frame f = Frame::fromZ(a);
        float phi = uni(0.f, 2.f * kPi);
        float st = std::sqrt(std::max(0.f, 1.f - cosT * cosT));
        return glm::normalize(f.toWorld(vec3(st * std::cos(phi), st * std::sin(phi), cosT)));
    }
    /// Uniform in the box (clamped so rounding never leaves it).
    vec3 inBox(const Bounds3& b) {
        vec3 u(uni(), uni(), uni());
        return glm::clamp(b.lo + u * (b.hi - b.lo), b.lo, b.hi);
    }
    /// Half extents: each axis independently log-uniform in [a, b]·scale, or all equal.
    vec3 halfExtents(float scale, float a, float b) {
        if (chance(0.3f)) return vec3(scale * logUni(a, b));
        return scale * vec3(logUni(a, b), logUni(a, b), logUni(a, b));
    }

  private:
    Rng rng_;
};

std::string str(const vec3& v) {
    std::ostringstream o;
    o.precision(9);
    o << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return o.str();
}
std::string str(const Bounds3& b) {
    std::ostringstream o;
    o << "[" << str(b.lo) << " .. " << str(b.hi) << "]";
    return o.str();
}

/// The worst exact/bound ratio of a trial family, with a description of the trial.
struct Worst {
    explicit Worst(std::string n) : name(std::move(n)) {}
    std::string name;
    double ratio = 0;
    std::string what;
    long long trials = 0;

    /// exact ≥ 0, bound ≥ 0; a zero (or NaN) bound under a positive exact value is +inf.
    void add(double exact, double bound, const std::function<std::string()>& describe) {
        ++trials;
        if (!(exact > 0)) return;
        double r = bound > 0 ? exact / bound : kInf;
        if (std::isnan(bound)) r = kInf;
        if (r > ratio) {
            ratio = r;
            what = describe();
        }
    }
    void report() const {
        std::ostringstream o;
        o.precision(9);
        o << ratio;
        ::testing::Test::RecordProperty(name + "_worst_exact_over_bound", o.str());
        ::testing::Test::RecordProperty(name + "_trials", std::to_string(trials));
        std::cout << "[ bounds ] " << name << ": worst exact/bound = " << o.str() << " over "
                  << trials << " trials\n";
        if (!what.empty()) std::cout << "           at " << what << "\n";
    }
};

dvec3 toD(const vec3& v) {
    return dvec3(v.x, v.y, v.z);
}

double exactCos(const vec3& axis, const vec3& v) {
    dvec3 a = toD(axis), w = toD(v);
    // Clamped: the double quotient of parallel vectors can round to 1 + 2e-16.
    return std::clamp(glm::dot(a, w) / (glm::length(a) * glm::length(w)), -1.0, 1.0);
}

/// The angle between two vectors, accurate for small angles too (atan2 of |a × b| and a·b).
double exactAngle(const vec3& a, const vec3& b) {
    const dvec3 x = toD(a), y = toD(b);
    return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y));
}

// ---------------------------------------------------------------------------------------------
// Independent double-precision glTF Appendix B (B.3.2–B.3.5), times cos θ_i.

double refBrdfCos(const BrdfParams& p, int channel, const dvec3& n, const dvec3& wo,
                  const dvec3& wi, SmithForm form) {
    const double NdotV = glm::dot(n, wo), NdotL = glm::dot(n, wi);
    if (NdotV <= 0 || NdotL <= 0) return 0;
    const dvec3 H = glm::normalize(wo + wi);
    const double NdotH = glm::dot(n, H), VdotH = glm::dot(wo, H);
    const dvec3 cr = glm::cross(n, H);
    const double sin2 = glm::dot(cr, cr), cos2 = NdotH * NdotH;
    const double r = p.roughness, alpha = r * r, a2 = alpha * alpha;
    const double t = sin2 + a2 * cos2;
    const double D = a2 / (kPiD * t * t);
    const double rootL = std::sqrt(a2 + (1 - a2) * NdotL * NdotL);
    const double rootV = std::sqrt(a2 + (1 - a2) * NdotV * NdotV);
    const double vis = form == SmithForm::HeightCorrelated
                           ? 0.5 / (NdotV * rootL + NdotL * rootV)
                           : 1.0 / ((NdotL + rootL) * (NdotV + rootV));
    const double spec = vis * D;
    const double w = std::pow(std::max(0.0, 1.0 - std::abs(VdotH)), 5.0);
    const double F = 0.04 + 0.96 * w;
    const double c = p.baseColor[channel], m = p.metallic;
    const double dielectric = (1 - F) * c / kPiD + F * spec;
    const double metal = spec * (c + (1 - c) * w);
    return ((1 - m) * dielectric + m * metal) * NdotL;
}

// ---------------------------------------------------------------------------------------------
// Random gather points (materials, normals, views).

float randomRoughness(Gen& g) {
    float u = g.uni();
    if (u < 0.30f) return kMinRoughness;
    if (u < 0.40f) return 0.06f;
    if (u < 0.50f) return 0.1f;
    if (u < 0.60f) return kMinRoughness * g.uni(1.f, 1.5f);
    if (u < 0.65f) return 1.f;
    return g.uni(kMinRoughness, 1.f);
}

float randomMetallic(Gen& g) {
    switch (g.below(3)) {
        case 0:
            return 0.f;
        case 1:
            return 1.f;
        default:
            return g.uni();
    }
}

Rgb randomColor(Gen& g) {
    Rgb c;
    for (int k = 0; k < 3; ++k) {
        float u = g.uni();
        c[k] = u < 0.1f ? 0.f : (u < 0.2f ? 1.f : g.uni());
    }
    return c;
}

/// cos θ_o: mostly uniform, often grazing (down to 1e-3), sometimes exactly normal incidence.
float randomCosO(Gen& g) {
    float u = g.uni();
    if (u < 0.25f) return g.logUni(1e-3f, 3e-2f);
    if (u < 0.30f) return 1.f;
    return g.uni(1e-3f, 1.f);
}

/// With extremeGrazing, cos θ_o is log-uniform in [1e-7, 1e-3] instead.
gather::GatherPoint randomGatherPoint(Gen& g, bool extremeGrazing = false) {
    gather::GatherPoint gp;
    gp.surface = true;
    gp.ns = g.chance(0.1f) ? vec3(0, 0, g.chance(0.5f) ? 1.f : -1.f) : g.unitVec();
    gp.ng = gp.ns;
    gp.wo = g.around(gp.ns, extremeGrazing ? g.logUni(1e-7f, 1e-3f) : randomCosO(g));
    gp.brdf = makeBrdfParams(randomColor(g), randomMetallic(g), randomRoughness(g));
    return gp;
}

vec3 mirrorOf(const gather::GatherPoint& gp) {
    return glm::normalize(2.f * glm::dot(gp.ns, gp.wo) * gp.ns - gp.wo);
}

std::string describe(const gather::GatherPoint& gp) {
    std::ostringstream o;
    o.precision(9);
    o << "n=" << str(gp.ns) << " wo=" << str(gp.wo) << " n.wo=" << glm::dot(gp.ns, gp.wo)
      << " rough=" << gp.brdf.roughness << " metal=" << gp.brdf.metallic << " c=("
      << gp.brdf.baseColor.r << "," << gp.brdf.baseColor.g << "," << gp.brdf.baseColor.b << ")";
    return o.str();
}

// ---------------------------------------------------------------------------------------------
// Cosine bounds over boxes of vectors.

/// A random box of vectors of one of several kinds, relative to the unit axis a.
Bounds3 randomCosBox(Gen& g, const vec3& a, int* kind) {
    *kind = static_cast<int>(g.below(7));
    vec3 c, h;
    switch (*kind) {
        case 0:  // anywhere, any size
            c = g.unitVec() * g.logUni(1e-2f, 1e2f);
            h = g.halfExtents(glm::length(c), 1e-6f, 3.f);
            break;
        case 1: {  // straddling one or more of the coordinate planes through the origin
            c = g.unitVec() * g.logUni(1e-1f, 1e1f);
            h = g.halfExtents(glm::length(c), 1e-3f, 0.5f);
            for (int k = 0; k < 3; ++k)
                if (g.chance(0.5f)) c[k] = g.uni(-0.9f, 0.9f) * h[k];
            break;
        }
        case 2: {  // thin: one or two extents (near) zero
            c = g.unitVec() * g.logUni(1e-1f, 1e1f);
            h = g.halfExtents(glm::length(c), 1e-3f, 1.f);
            int k = static_cast<int>(g.below(3));
            h[k] = g.chance(0.5f) ? 0.f : h[k] * 1e-6f;
            if (g.chance(0.5f)) h[(k + 1) % 3] = 0.f;
            break;
        }
        case 3:  // far away
            c = g.unitVec() * g.logUni(1e3f, 1e6f);
            h = g.halfExtents(glm::length(c), 1e-6f, 0.3f);
            break;
        case 4:  // behind the axis
            c = glm::normalize(-a + 0.5f * g.unitVec()) * g.logUni(1e-1f, 1e2f);
            h = g.halfExtents(glm::length(c), 1e-6f, 1.f);
            break;
        case 5:  // around the axis ray, nearly containing it
            c = (a + g.unitVec() * g.logUni(1e-6f, 0.3f)) * g.logUni(1e-1f, 1e2f);
            h = g.halfExtents(glm::length(c), 1e-7f, 0.3f);
            break;
        default:  // near the axis' horizon (cos ≈ 0)
            c = g.around(a, g.uni(-1e-2f, 1e-2f)) * g.logUni(1e-1f, 1e2f);
            h = g.halfExtents(glm::length(c), 1e-7f, 0.1f);
            break;
    }
    return Bounds3(c - h, c + h);
}

vec3 randomAxis(Gen& g) {
    switch (g.below(8)) {  // Frame::fromZ branches on the sign of z: try the axes themselves
        case 0:
            return vec3(0, 0, g.chance(0.5f) ? 1.f : -1.f);
        case 1:
            return vec3(g.chance(0.5f) ? 1.f : -1.f, 0, 0);
        default:
            return g.unitVec();
    }
}

TEST(MDLC_BOUNDS_SUITE(CosineBounds), ConservativeOverRandomBoxes) {
    Gen g(1);
    Worst upper("cos_upper"), lower{"cos_lower"};
    double worstUpperExcess = 0, worstLowerExcess = 0;  // exact − ub, lb − exact
    std::string upperAt, lowerAt;
    const int boxes = 400000 * kScale;
    for (int i = 0; i < boxes; ++i) {
        const vec3 a = randomAxis(g);
        int kind;
        const Bounds3 b = randomCosBox(g, a, &kind);
        const Frame f = Frame::fromZ(a);
        const float ub = light::cosUpperBound(b, f);
        const float lb = light::cosLowerBound(b, f);
        ASSERT_LE(ub, 1.f);
        ASSERT_GE(lb, -1.f);
        for (int j = 0; j < 10; ++j) {
            vec3 v = j < 8 ? b.corner(j) : g.inBox(b);
            if (j == 8) v = glm::clamp(a * glm::length(b.center()), b.lo, b.hi);  // nearest the ray
            if (v == vec3(0.f)) continue;
            const double c = exactCos(a, v);
            auto what = [&] {
                std::ostringstream o;
                o.precision(9);
                o << "kind " << kind << " axis " << str(a) << " box " << str(b) << " v " << str(v)
                  << " cos " << c << " ub " << ub << " lb " << lb;
                return o.str();
            };
            // Ratios on the cosine shifted to [0, 2] (cos can be negative).
            upper.add(1 + c, 1 + double(ub), what);
            lower.add(1 - c, 1 - double(lb), what);
            if (c - ub > worstUpperExcess) {
                worstUpperExcess = c - ub;
                upperAt = what();
            }
            if (lb - c > worstLowerExcess) {
                worstLowerExcess = lb - c;
                lowerAt = what();
            }
        }
    }
    upper.report();
    lower.report();
    std::cout << "[ bounds ] cos: worst (exact − ub) = " << worstUpperExcess
              << ", worst (lb − exact) = " << worstLowerExcess << "\n";
    EXPECT_LE(worstUpperExcess, 0.0) << upperAt;
    EXPECT_LE(worstLowerExcess, 0.0) << lowerAt;
    EXPECT_LE(upper.ratio, 1.0) << upper.what;
    EXPECT_LE(lower.ratio, 1.0) << lower.what;
}

TEST(MDLC_BOUNDS_SUITE(CosineBounds), ExactForDegenerateBoxAndOneOnTheAxis) {
    Gen g(2);
    for (int i = 0; i < 20000; ++i) {
        const vec3 a = randomAxis(g);
        const Frame f = Frame::fromZ(a);
        const vec3 v = g.unitVec() * g.logUni(1e-3f, 1e4f);
        const Bounds3 point(v);
        const double c = exactCos(a, v);
        // (The upper bound is clamped at 0: an upper bound of max(0, cos).)
        ASSERT_NEAR(light::cosUpperBound(point, f), std::max(0.0, c), 1e-5)
            << str(a) << " " << str(v);
        ASSERT_NEAR(light::cosLowerBound(point, f), c, 1e-5) << str(a) << " " << str(v);
        // A box containing a point of the axis ray (t·a, t > 0) reaches cosine 1; one
        // containing a point of the opposite ray reaches −1.
        const float t = g.logUni(1e-2f, 1e3f);
        const vec3 h = g.halfExtents(t, 1e-4f, 2.f);
        const vec3 onAxis = a * t + (g.inBox(Bounds3(-h, h)) * 0.999f);
        ASSERT_EQ(light::cosUpperBound(Bounds3(onAxis - h, onAxis + h), f), 1.f);
        ASSERT_EQ(light::cosLowerBound(Bounds3(-onAxis - h, -onAxis + h), f), -1.f);
        // A box holding the origin: every direction.
        ASSERT_EQ(light::cosUpperBound(Bounds3(-h, h * 0.5f), f), 1.f);
        ASSERT_EQ(light::cosLowerBound(Bounds3(-h, h * 0.5f), f), -1.f);
    }
}

TEST(MDLC_BOUNDS_SUITE(CosineBounds), TightForSmallFarBoxes) {
    // A box of angular radius ρ seen from the origin: ub − cos ≤ ρ (and lb likewise).
    Gen g(3);
    for (int i = 0; i < 20000; ++i) {
        const vec3 a = randomAxis(g);
        const Frame f = Frame::fromZ(a);
        const vec3 c = g.unitVec() * g.logUni(1.f, 1e3f);
        const float rho = g.logUni(1e-5f, 1e-2f);
        const vec3 h(glm::length(c) * rho / std::sqrt(3.f));
        const Bounds3 b(c - h, c + h);
        const double cc = exactCos(a, c);
        ASSERT_LE(light::cosUpperBound(b, f) - std::max(0.0, cc), 2.5 * rho)
            << str(a) << " " << str(b);
        ASSERT_LE(cc - light::cosLowerBound(b, f), 2.5 * rho) << str(a) << " " << str(b);
    }
}

TEST(MDLC_BOUNDS_SUITE(CosineBounds), FourFramePassEqualsTheScalarBoundsBitForBit) {
    // light::frameCosines finishes a box rotated into four frames in SIMD lanes; every lane must
    // be the scalar bound of that frame exactly (the images depend on it), including the special
    // cases: boxes holding the origin, at or below a horizon, degenerate, and with NaN corners.
    Gen g(31);
    const auto same = [](float a, float b) {
        return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
    };
    int special = 0;
    for (int i = 0; i < 200000; ++i) {
        const Frame f0 = Frame::fromZ(randomAxis(g)), f1 = Frame::fromZ(randomAxis(g)),
                    f2 = Frame::fromZ(randomAxis(g)), f3 = Frame::fromZ(randomAxis(g));
        int kind;
        Bounds3 b = randomCosBox(g, f0.n, &kind);
        switch (g.below(12)) {
            case 0:  // holds the origin
                b = Bounds3(-b.hi - vec3(1e-3f), b.hi);
                break;
            case 1:  // one vector
                b = Bounds3(b.lo);
                break;
            case 2:  // the zero vector
                b = Bounds3(vec3(0.f));
                break;
            case 3:  // a NaN corner
                b.hi.y = std::numeric_limits<float>::quiet_NaN();
                break;
            case 4:  // in the plane of frame 1's or frame 2's horizon
                b = Bounds3(f1.t * 2.f + f2.b * 0.5f);
                break;
            default:
                break;
        }
        const light::FrameTriple frames(f0, f1, f2);
        const bool withFourth = g.chance(0.5f);
        const light::RotatedBoxes r = light::rotateBox(b, frames, withFourth ? &f3 : nullptr);
        const light::FrameCosines c = light::frameCosines(r);
        // The upper bounds by frame (frame 2's lane holds the view's lower bound).
        const auto upper = [](const light::FrameCosines& x, int f) {
            return f == 0 ? x.normalUb : f == 1 ? x.mirrorUb : x.coneUb;
        };
        // The scalar pass of machines without SSE2 gives the same values.
        const light::FrameCosines scalar = light::frameCosinesScalar(r);
        for (int f : {0, 1, 3})
            ASSERT_TRUE(same(upper(scalar, f), upper(c, f))) << "scalar frame " << f;
        ASSERT_TRUE(same(scalar.viewLb, c.viewLb));
        ASSERT_TRUE(same(scalar.mirrorSin2Half, c.mirrorSin2Half));
        for (int f : {0, 1, 3})
            ASSERT_TRUE(same(upper(c, f), light::cosUpperBoundLocal(r.lower(f), r.upper(f))))
                << "frame " << f << " box " << str(b) << ": " << upper(c, f);
        ASSERT_TRUE(same(c.viewLb, light::cosLowerBoundLocal(r.lower(2), r.upper(2)))) << str(b);
        ASSERT_TRUE(
            same(c.mirrorSin2Half, light::sin2HalfMinLowerBoundLocal(r.lower(1), r.upper(1))))
            << str(b);
        // The rotated frames are the scalar ones: frame f's box is cosUpperBound's.
        const Frame* fs[4] = {&f0, &f1, &f2, &f3};
        for (int f = 0; f < (withFourth ? 4 : 3); ++f) {
            if (f == 2) {
                ASSERT_TRUE(same(c.viewLb, light::cosLowerBound(b, *fs[f])));
            } else {
                ASSERT_TRUE(same(upper(c, f), light::cosUpperBound(b, *fs[f]))) << "frame " << f;
            }
        }
        if (c.normalUb == 1.f || c.normalUb == 0.f || std::isnan(c.mirrorSin2Half)) ++special;
    }
    EXPECT_GT(special, 1000);  // the special cases were reached
}

// ---------------------------------------------------------------------------------------------
// Cone widening.

TEST(MDLC_BOUNDS_SUITE(ConeWiden), ConservativeOverRandomCones) {
    Gen g(4);
    Worst worst("cone_widen");
    for (int i = 0; i < 400000 * kScale; ++i) {
        const vec3 axis = g.unitVec(), v = g.unitVec();
        float cosBeta;
        switch (g.below(6)) {
            case 0:
                cosBeta = 1.f;
                break;
            case 1:
                cosBeta = -1.f;
                break;
            case 2:
                cosBeta = std::cos(g.logUni(1e-5f, 1e-1f));
                break;
            default:
                cosBeta = g.uni(-1.f, 1.f);
                break;
        }
        // θ_min: the exact angle between axis and v, or less (a raised cosine); the float
        // cosine is rounded up so that it really is an upper bound of the exact one.
        const double exactCosTheta = exactCos(axis, v);
        float cosTheta = static_cast<float>(exactCosTheta);
        if (double(cosTheta) < exactCosTheta) cosTheta = std::nextafter(cosTheta, 2.f);
        if (g.chance(0.3f)) cosTheta = std::min(1.f, cosTheta + g.logUni(1e-6f, 0.3f));
        const float w = light::coneWiden(cosTheta, cosBeta);
        ASSERT_GE(w, 0.f);
        ASSERT_LE(w, 1.f);
        const double beta = std::acos(double(cosBeta));
        for (int j = 0; j < 8; ++j) {
            // A direction d within the cone: uniform, on its rim, or the rim point nearest v.
            vec3 d;
            if (j == 0) {
                const vec3 perp = v - glm::dot(v, axis) * axis;
                const float pl = glm::length(perp);
                const vec3 u = pl > 1e-6f ? perp / pl : Frame::fromZ(axis).t;
                const double ang = std::min(beta, std::acos(std::clamp(double(cosTheta), -1., 1.)));
                d = glm::normalize(float(std::cos(ang)) * axis + float(std::sin(ang)) * u);
            } else {
                const float cd = j < 4 ? cosBeta : g.uni(cosBeta, 1.f);
                d = g.around(axis, cd);
            }
            // Angle(d, axis) may exceed β by rounding; the bound is only promised within the cone.
            if (exactAngle(axis, d) > beta) continue;
            // cos(angle(v, d)) for v at angle ≥ θ_min from the axis is at most cos(θ_min − β).
            // Here v is at exactly θ (or more, when cosTheta was raised).
            const double c = exactCos(v, d);
            worst.add(1 + c, 1 + double(w), [&] {
                std::ostringstream o;
                o.precision(9);
                o << "axis " << str(axis) << " v " << str(v) << " d " << str(d) << " cosTheta "
                  << cosTheta << " cosBeta " << cosBeta << " widened " << w << " exact " << c;
                return o.str();
            });
        }
    }
    worst.report();
    EXPECT_LE(worst.ratio, 1.0) << worst.what;
}

TEST(MDLC_BOUNDS_SUITE(ConeWiden), ExactValues) {
    EXPECT_EQ(light::coneWiden(0.3f, -1.f), 1.f);
    EXPECT_EQ(light::coneWiden(0.9f, 0.5f), 1.f);
    // (Within the bounds' absolute cosine slack of 1e-6.)
    EXPECT_NEAR(light::coneWiden(std::cos(1.0f), std::cos(0.25f)), std::cos(0.75f), 3e-6);
    EXPECT_EQ(light::coneWiden(std::cos(2.5f), std::cos(0.5f)), 0.f);  // clamped
    EXPECT_NEAR(light::coneWiden(0.25f, 1.f), 0.25f, 3e-6);
}

// ---------------------------------------------------------------------------------------------
// The material bound.

/// A random box of vectors from the gather point (the directions to a cluster).
Bounds3 randomMaterialBox(Gen& g, const gather::GatherPoint& gp, const vec3& R, int* kind) {
    *kind = static_cast<int>(g.below(8));
    vec3 c, h;
    const vec3 n = gp.ns;
    switch (*kind) {
        case 0:  // anywhere, any size
            c = g.unitVec() * g.logUni(1e-2f, 1e2f);
            h = g.halfExtents(glm::length(c), 1e-6f, 3.f);
            break;
        case 1:
        case 2:
        case 3: {  // on or near the mirror direction: the GGX peak
            const float dist = g.logUni(1e-2f, 1e3f);
            const float off = g.chance(0.2f) ? 0.f : g.logUni(1e-7f, 0.2f);
            c = (R + g.unitVec() * off) * dist;
            h = g.halfExtents(dist, 1e-7f, *kind == 3 ? 1e-4f : 0.5f);
            break;
        }
        case 4: {  // near the horizon (cos θ_i ≈ 0, either side)
            const float eps = g.logUni(1e-5f, 0.1f) * (g.chance(0.7f) ? 1.f : -1.f);
            const float dist = g.logUni(1e-1f, 1e2f);
            c = g.around(n, std::sin(eps)) * dist;
            h = g.halfExtents(dist, 1e-6f, 0.3f);
            break;
        }
        case 5:  // huge
            c = g.unitVec() * g.logUni(1e-1f, 1e1f);
            h = vec3(g.logUni(1e1f, 1e4f), g.logUni(1e1f, 1e4f), g.logUni(1e1f, 1e4f));
            break;
        case 6: {  // near-degenerate, in the upper hemisphere
            const float dist = g.logUni(1e-2f, 1e3f);
            c = g.unitVec();
            if (glm::dot(c, n) < 0.f) c -= 2.f * glm::dot(c, n) * n;
            c *= dist;
            h = g.halfExtents(dist, 1e-8f, 1e-5f);
            break;
        }
        default:  // far away
            c = g.unitVec() * g.logUni(1e3f, 1e5f);
            h = vec3(g.logUni(1.f, 1e4f), g.logUni(1.f, 1e4f), g.logUni(1.f, 1e4f));
            break;
    }
    return Bounds3(c - h, c + h);
}

/// Runs `boxes` (box, K directions) trials; returns the three worst-ratio trackers
/// (float evalBrdf, double height-correlated, double separable).
void materialTrials(uint64_t seed, int boxes, bool extremeGrazing, Worst* wf, Worst* whc,
                    Worst* wsep) {
    Gen g(seed);
    int gpLeft = 0;
    gather::GatherPoint gp;
    light::ShadingBoundFrame sb;
    vec3 R;
    dvec3 nd, wod;
    for (int i = 0; i < boxes; ++i) {
        if (gpLeft-- <= 0) {  // a few boxes per gather point
            gp = randomGatherPoint(g, extremeGrazing);
            sb = light::makeShadingBoundFrame(gp);
            R = mirrorOf(gp);
            nd = toD(gp.ns);
            wod = toD(gp.wo);
            gpLeft = 8;
        }
        int kind;
        const Bounds3 b = randomMaterialBox(g, gp, R, &kind);
        const Rgb ub = light::materialUpperBound(sb, b);
        for (int j = 0; j < 16; ++j) {
            vec3 v;
            if (j == 0)
                v = glm::clamp(R * glm::length(b.center()), b.lo, b.hi);  // nearest the peak
            else if (j == 1)
                v = b.corner(static_cast<int>(g.below(8)));
            else
                v = g.inBox(b);
            if (!(glm::dot(v, v) > 1e-30f)) continue;
            const vec3 wi = glm::normalize(v);
            const dvec3 wid = glm::normalize(toD(v));
            const Rgb f = evalBrdf(gp.brdf, gp.ns, gp.wo, wi) * std::max(0.f, glm::dot(gp.ns, wi));
            for (int k = 0; k < 3; ++k) {
                auto what = [&] {
                    std::ostringstream o;
                    o.precision(9);
                    o << "box kind " << kind << " " << str(b) << " v " << str(v) << " channel " << k
                      << " bound " << ub[k] << " float " << f[k] << " double "
                      << refBrdfCos(gp.brdf, k, nd, wod, wid, SmithForm::HeightCorrelated) << " | "
                      << describe(gp);
                    return o.str();
                };
                wf->add(f[k], ub[k], what);
                whc->add(refBrdfCos(gp.brdf, k, nd, wod, wid, SmithForm::HeightCorrelated), ub[k],
                         what);
                wsep->add(refBrdfCos(gp.brdf, k, nd, wod, wid, SmithForm::Separable), ub[k], what);
            }
        }
    }
}

TEST(MDLC_BOUNDS_SUITE(MaterialBound), MirrorLemma) {
    // The key lemma of the GGX bound (docs/bounds.md): wi = Ref_h(wo), R = Ref_n(wo) ⇒
    // angle(wi, R) ≤ 2·angle(h, n), with equality when wo ⟂ n × h. In double.
    Gen g(8);
    auto reflect = [](const dvec3& v, const dvec3& a) { return 2.0 * glm::dot(v, a) * a - v; };
    auto angle = [](const dvec3& a, const dvec3& b) {
        return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
    };
    double worstEqualityGap = 0;
    for (int i = 0; i < 100000; ++i) {
        const dvec3 n = glm::normalize(toD(g.unitVec())), h = glm::normalize(toD(g.unitVec()));
        const dvec3 wo = glm::normalize(toD(g.unitVec()));
        const double delta = angle(h, n);
        const double lhs = angle(reflect(wo, h), reflect(wo, n));
        ASSERT_LE(lhs, 2.0 * delta + 1e-9);
        // wo in the plane of n and h (⟂ their cross product): the rotation moves it by 2δ.
        const dvec3 inPlane = glm::normalize(n * double(g.uni(-1.f, 1.f)) + h);
        const double eq = angle(reflect(inPlane, h), reflect(inPlane, n));
        worstEqualityGap = std::max(worstEqualityGap,
                                    std::abs(eq - std::min(2.0 * delta, 2.0 * kPiD - 2.0 * delta)));
    }
    EXPECT_LT(worstEqualityGap, 1e-6);
}

TEST(MDLC_BOUNDS_SUITE(MaterialBound), VisibilityTimesCosineFactor) {
    // Vis·cos θ_i ≤ 1/(2 sqrt(α² + (1−α²)(n·wo)²)) for both Smith forms (docs/bounds.md),
    // approached by the height-correlated form as n·wo → 0.
    Gen g(9);
    double closest = 0;
    for (int i = 0; i < 200000; ++i) {
        const float r = randomRoughness(g), alpha = r * r;
        const float co = randomCosO(g), ci = g.chance(0.1f) ? 1.f : g.uni(1e-4f, 1.f);
        const double ub = 0.5 / smithRoot(alpha, co);
        for (SmithForm form : {SmithForm::HeightCorrelated, SmithForm::Separable}) {
            const double v = double(smithVisibility(alpha, ci, co, form)) * ci;
            ASSERT_LE(v, ub * (1 + 1e-6)) << alpha << " " << ci << " " << co;
            closest = std::max(closest, v / ub);
        }
    }
    EXPECT_GT(closest, 0.99);
}

TEST(MDLC_BOUNDS_SUITE(MaterialBound), ConservativeOverRandomBoxes) {
    Worst wf("material_float"), whc{"material_double_height_correlated"},
        wsep{"material_double_separable"};
    materialTrials(5, 750000 * kScale, false, &wf, &whc, &wsep);
    wf.report();
    whc.report();
    wsep.report();
    EXPECT_LE(wf.ratio, 1.0) << wf.what;
    EXPECT_LE(whc.ratio, 1.0) << whc.what;
    EXPECT_LE(wsep.ratio, 1.0) << wsep.what;
}

TEST(MDLC_BOUNDS_SUITE(MaterialBound), ConservativeAtExtremeGrazingAgainstTheExactBrdf) {
    // n·wo in [1e-7, 1e-3], below the range above. The bound still holds against the exact
    // (double) BRDF. The renderer's float evalBrdf is not asserted here: when wo is that close
    // to the horizon, wo + wi can be as short as n·wi and the half vector's direction inherits
    // the ~1e-7 norm errors of the float unit vectors divided by |wo + wi|, which moves a sharp
    // lobe's D by more than the bound's 1e-4 slack (a float *evaluation* error: a hill-climbing
    // search found evalBrdf 2 % above the exact BRDF, and 1.2 % above the bound, at n·wo = 3e-7,
    // roughness 0.05; see docs/bounds.md §7). Its worst ratio is only printed.
    Worst wf("material_float_extreme_grazing"), whc("material_double_hc_extreme_grazing"),
        wsep("material_double_separable_extreme_grazing");
    materialTrials(15, 150000 * kScale, true, &wf, &whc, &wsep);
    wf.report();
    whc.report();
    wsep.report();
    EXPECT_LE(whc.ratio, 1.0) << whc.what;
    EXPECT_LE(wsep.ratio, 1.0) << wsep.what;
}

TEST(MDLC_BOUNDS_SUITE(MaterialBound), ZeroBelowTheHorizonAndForNonSurfaces) {
    Gen g(6);
    for (int i = 0; i < 10000; ++i) {
        gather::GatherPoint gp = randomGatherPoint(g);
        const light::ShadingBoundFrame sb = light::makeShadingBoundFrame(gp);
        // A box entirely below the tangent plane.
        const vec3 c = -gp.ns * g.logUni(0.1f, 10.f);
        const vec3 h = g.halfExtents(glm::length(c), 1e-6f, 0.5f);
        ASSERT_TRUE(light::materialUpperBound(sb, Bounds3(c - h, c + h)).isBlack());
        gp.surface = false;
        ASSERT_TRUE(
            light::materialUpperBound(light::makeShadingBoundFrame(gp), Bounds3(gp.ns, gp.ns * 2.f))
                .isBlack());
    }
}

TEST(MDLC_BOUNDS_SUITE(MaterialBound), TightInEasyCases) {
    Gen g(7);
    double worstDiffuse = 0, worstPeak = 0;
    for (int i = 0; i < 20000; ++i) {
        // A rough grey dielectric, a moderate view, a tiny far box well above the horizon.
        gather::GatherPoint gp;
        gp.surface = true;
        gp.ns = gp.ng = g.unitVec();
        gp.wo = g.around(gp.ns, g.uni(0.5f, 1.f));
        gp.brdf = makeBrdfParams(Rgb(g.uni(0.5f, 1.f)), 0.f, 1.f);
        const light::ShadingBoundFrame sb = light::makeShadingBoundFrame(gp);
        const vec3 c = g.around(gp.ns, g.uni(0.3f, 1.f)) * 100.f;
        const Bounds3 b(c - vec3(0.01f), c + vec3(0.01f));
        const Rgb ub = light::materialUpperBound(sb, b);
        for (int j = 0; j < 4; ++j) {
            const vec3 wi = glm::normalize(g.inBox(b));
            const Rgb f = evalBrdf(gp.brdf, gp.ns, gp.wo, wi) * glm::dot(gp.ns, wi);
            for (int k = 0; k < 3; ++k) worstDiffuse = std::max(worstDiffuse, double(ub[k] / f[k]));
        }
        // The GGX peak of a smooth metal: a point box on the mirror direction. The bound's
        // Vis·cos factor VisCos(cos_ub) is the peak's own 1/(4 root(wo)) there (docs/bounds.md
        // §4.2; the wo-only factor 1/(2 root(wo)) was twice it).
        gp.brdf = makeBrdfParams(Rgb(1.f), 1.f, g.uni(kMinRoughness, 0.3f));
        gp.wo = g.around(gp.ns, g.uni(0.2f, 1.f));
        const light::ShadingBoundFrame sm = light::makeShadingBoundFrame(gp);
        const vec3 R = mirrorOf(gp);
        const Rgb up = light::materialUpperBound(sm, Bounds3(R * 10.f));
        const Rgb fp = evalBrdf(gp.brdf, gp.ns, gp.wo, R) * glm::dot(gp.ns, R);
        for (int k = 0; k < 3; ++k) worstPeak = std::max(worstPeak, double(up[k] / fp[k]));
    }
    std::cout << "[ bounds ] material: worst bound/exact for tiny far boxes on rough dielectrics "
              << worstDiffuse << ", at the GGX peak of smooth metals " << worstPeak << "\n";
    EXPECT_LT(worstDiffuse, 2.0);
    EXPECT_LT(worstPeak, 1.01);
}

// ---------------------------------------------------------------------------------------------
// The cluster bound over real light trees.

/// A handful of lights of one type around a random centre, spread by a random amount.
light::LightPoints randomCluster(Gen& g, LightType type, vec3* center, vec3* axis) {
    light::LightPoints L;
    const int n = 1 + static_cast<int>(g.below(8));
    *center = g.unitVec() * g.logUni(1e-1f, 1e1f);
    *axis = g.unitVec();
    const float spread = g.logUni(1e-4f, 3.f);
    const float dirSpread = g.chance(0.5f) ? g.logUni(1e-4f, 0.5f) : g.logUni(0.5f, 4.f);
    auto intensity = [&] {
        Rgb I = randomColor(g) * g.logUni(0.1f, 10.f);
        return I;
    };
    auto range = [&] { return g.chance(0.3f) ? g.logUni(0.5f, 50.f) : 0.f; };
    for (int i = 0; i < n; ++i) {
        const vec3 p = *center + g.unitVec() * spread * g.uni();
        const vec3 d = glm::normalize(*axis + g.unitVec() * dirSpread * g.uni());
        switch (type) {
            case LightType::Omni:
                L.omni.push_back({p, intensity(), range()});
                break;
            case LightType::Oriented: {
                light::OrientedLight o;
                o.position = p;
                o.direction = d;
                o.intensity = intensity();
                o.range = range();
                if (g.chance(0.5f)) {  // glTF spot: outer ≤ π/2, inner < outer
                    const float outer = g.uni(0.02f, kPi / 2.f);
                    const float inner = g.chance(0.2f) ? 0.f : outer * g.uni(0.f, 0.999f);
                    const float ci = std::cos(inner), co = std::cos(outer);
                    o.profile = light::Profile::Spot;
                    o.spotScale = 1.f / std::max(0.001f, ci - co);
                    o.spotOffset = -co * o.spotScale;
                }
                L.oriented.push_back(o);
                break;
            }
            case LightType::Directional:
                L.directional.push_back({d, intensity()});
                break;
        }
    }
    return L;
}

/// Leaves (light indices) of every node; children come before parents.
std::vector<std::vector<uint32_t>> leavesOf(const light::LightTree& t) {
    // The tree's depth-first leaf ranges: node n holds the lights at positions
    // [rangeBegin[n], rangeEnd[n]) (checkLightTree checks them against the children).
    std::vector<uint32_t> lightAt(t.leafPos.size());
    for (size_t i = 0; i < t.leafPos.size(); ++i) lightAt[t.leafPos[i]] = static_cast<uint32_t>(i);
    std::vector<std::vector<uint32_t>> out(t.nodes.size());
    for (size_t i = 0; i < t.nodes.size(); ++i)
        out[i].assign(lightAt.begin() + t.rangeBegin[i], lightAt.begin() + t.rangeEnd[i]);
    return out;
}

Rgb exactSum(const gather::GatherPoint& gp, const light::LightPoints& L, LightType type,
             const std::vector<uint32_t>& members) {
    Rgb sum(0.f);
    render::Ray ray;
    for (uint32_t i : members) {
        Rgb v;
        bool nz = false;
        switch (type) {
            case LightType::Omni:
                nz = integrator::evalLight(gp, L.omni[i], &v, &ray);
                break;
            case LightType::Oriented:
                nz = integrator::evalLight(gp, L.oriented[i], &v, &ray);
                break;
            case LightType::Directional:
                nz = integrator::evalLight(gp, L.directional[i], &v, &ray);
                break;
        }
        if (nz) sum += v;
    }
    return sum;
}

/// A gather point at p whose mirror direction points to `target` half of the time.
gather::GatherPoint clusterGatherPoint(Gen& g, const vec3& p, const vec3& towardLights) {
    gather::GatherPoint gp = randomGatherPoint(g);
    gp.position = p;
    if (g.chance(0.5f)) {
        // n with n·u > 0, wo its reflection about n: R = u, the GGX peak toward the lights.
        const vec3 u = towardLights;
        gp.ns = g.around(u, g.chance(0.3f) ? g.logUni(1e-3f, 3e-2f) : g.uni(1e-3f, 1.f));
        gp.wo = glm::normalize(2.f * glm::dot(gp.ns, u) * gp.ns - u);
        if (!(glm::dot(gp.ns, gp.wo) > 0.f)) gp.wo = gp.ns;
    }
    gp.ng = gp.ns;
    if (g.chance(0.3f)) {  // a geometric normal tilted from the shading normal, still facing wo
        const vec3 ng = glm::normalize(gp.ns + 0.3f * g.unitVec());
        if (glm::dot(ng, gp.wo) > 0.f) gp.ng = ng;
    }
    return gp;
}

const char* typeName(LightType t) {
    switch (t) {
        case LightType::Omni:
            return "omni";
        case LightType::Oriented:
            return "oriented";
        case LightType::Directional:
            return "directional";
    }
    return "?";
}

void clusterTrials(LightType type, uint64_t seed, int trees, Worst* worst, Worst* inside) {
    Gen g(seed);
    for (int t = 0; t < trees; ++t) {
        vec3 center, axis;
        const light::LightPoints L = randomCluster(g, type, &center, &axis);
        light::LightTreeOptions opts;
        opts.seed = static_cast<uint64_t>(t);
        const light::LightTree tree = light::buildLightTree(L, type, opts);
        const auto leaves = leavesOf(tree);
        for (int q = 0; q < 6; ++q) {
            // Gather point: in front of the lights' axis or anywhere, at a random distance.
            const float dist = g.logUni(1e-2f, 1e2f);
            const vec3 dir =
                g.chance(0.5f) ? glm::normalize(axis + g.unitVec() * g.uni()) : g.unitVec();
            const vec3 p = center + dir * dist;
            const vec3 toward = type == LightType::Directional ? -axis : glm::normalize(center - p);
            const gather::GatherPoint gp = clusterGatherPoint(g, p, toward);
            const light::ShadingBoundFrame sb = light::makeShadingBoundFrame(gp);
            for (size_t ni = 0; ni < tree.nodes.size(); ++ni) {
                const light::LightNode& node = tree.nodes[ni];
                const bool in = type != LightType::Directional && node.box.contains(p);
                const Rgb ub = light::clusterUpperBound(sb, node, type);
                const Rgb ex = exactSum(gp, L, type, leaves[ni]);
                for (int k = 0; k < 3; ++k)
                    (in ? inside : worst)->add(ex[k], ub[k], [&] {
                        std::ostringstream o;
                        o.precision(9);
                        o << typeName(type) << " node " << ni << " of " << tree.nodes.size()
                          << " box " << str(node.box) << " cone " << str(node.coneAxis) << " cos "
                          << node.coneCos << " p " << str(p) << " channel " << k << " exact "
                          << ex[k] << " bound " << ub[k] << " | " << describe(gp);
                        return o.str();
                    });
            }
            // A gather point inside the root's box (omni/oriented): +inf, or at least ≥ exact.
            const light::LightNode& root = tree.nodes[tree.root];
            if (type != LightType::Directional && !(root.box.extent() == vec3(0.f))) {
                const vec3 pin = g.inBox(root.box);
                const gather::GatherPoint gi = clusterGatherPoint(g, pin, g.unitVec());
                const Rgb ub =
                    light::clusterUpperBound(light::makeShadingBoundFrame(gi), root, type);
                const Rgb ex = exactSum(gi, L, type, leaves[tree.root]);
                for (int k = 0; k < 3; ++k) {
                    inside->add(ex[k], ub[k],
                                [&] { return std::string("inside root box ") + str(root.box); });
                    if (root.intensity[k] > 0.f) {
                        EXPECT_EQ(ub[k], kInf) << str(root.box);
                    }
                }
            }
        }
    }
}

void checkClusterType(LightType type) {
    Worst worst(std::string("cluster_") + typeName(type));
    Worst inside(std::string("cluster_") + typeName(type) + "_inside");
    clusterTrials(type, 10 + static_cast<uint64_t>(type), 25000 * kScale, &worst, &inside);
    worst.report();
    if (type != LightType::Directional) inside.report();
    EXPECT_LE(worst.ratio, 1.0) << worst.what;
    EXPECT_LE(inside.ratio, 1.0) << inside.what;
}

TEST(MDLC_BOUNDS_SUITE(ClusterBound), OmniConservativeOverRandomTrees) {
    checkClusterType(LightType::Omni);
}
TEST(MDLC_BOUNDS_SUITE(ClusterBound), OrientedConservativeOverRandomTrees) {
    checkClusterType(LightType::Oriented);
}
TEST(MDLC_BOUNDS_SUITE(ClusterBound), DirectionalConservativeOverRandomTrees) {
    checkClusterType(LightType::Directional);
}

TEST(MDLC_BOUNDS_SUITE(ClusterBoundTightness), TinyFarClusterOnDiffuseSurface) {
    // Four lights within 1e-3 of each other at distance ≈ 10, a rough grey dielectric, the
    // cluster well above the horizon (and, for oriented lights, facing the point).
    Gen g(20);
    for (LightType type : {LightType::Omni, LightType::Oriented, LightType::Directional}) {
        double worst = 0;
        for (int t = 0; t < 2000; ++t) {
            gather::GatherPoint gp;
            gp.surface = true;
            gp.ns = gp.ng = g.unitVec();
            gp.wo = g.around(gp.ns, g.uni(0.5f, 1.f));
            gp.brdf = makeBrdfParams(Rgb(g.uni(0.5f, 1.f)), 0.f, 1.f);
            const vec3 u = g.around(gp.ns, g.uni(0.3f, 1.f));  // toward the lights
            const vec3 center = gp.position + 10.f * u;
            const vec3 facing = g.around(-u, g.uni(0.5f, 1.f));
            light::LightPoints L;
            for (int i = 0; i < 4; ++i) {
                const vec3 p = center + g.unitVec() * 1e-3f;
                const Rgb I(g.uni(0.5f, 1.f), g.uni(0.5f, 1.f), g.uni(0.5f, 1.f));
                const vec3 d = glm::normalize(facing + g.unitVec() * 1e-4f);
                if (type == LightType::Omni) L.omni.push_back({p, I, 0.f});
                if (type == LightType::Oriented) {
                    light::OrientedLight o;
                    o.position = p;
                    o.direction = d;
                    o.intensity = I;
                    L.oriented.push_back(o);
                }
                if (type == LightType::Directional)
                    L.directional.push_back({glm::normalize(-u + g.unitVec() * 1e-4f), I});
            }
            const light::LightTree tree = light::buildLightTree(L, type, {});
            const light::LightNode& root = tree.nodes[tree.root];
            const Rgb ub = light::clusterUpperBound(light::makeShadingBoundFrame(gp), root, type);
            const Rgb ex = exactSum(gp, L, type, leavesOf(tree)[tree.root]);
            for (int k = 0; k < 3; ++k) {
                ASSERT_GT(ex[k], 0.f);
                worst = std::max(worst, double(ub[k] / ex[k]));
            }
        }
        std::cout << "[ bounds ] " << typeName(type)
                  << ": worst bound/exact for tiny far clusters on rough dielectrics " << worst
                  << "\n";
        EXPECT_LT(worst, 2.0) << typeName(type);
        EXPECT_GE(worst, 1.0) << typeName(type);
    }
}

}  // namespace
}  // namespace mdlc
