// Tests of the glTF 2.0 Appendix B metallic-roughness BRDF (src/render/brdf.h).
//
// The reference values here are computed independently of the implementation: the spec's
// formulas are re-typed below in double precision from spherical angles, with the spec's own
// variable names (N, V, L, H, χ⁺), and never call the helpers under test. Quadratures are
// deterministic (fixed-seed Monte Carlo with estimated standard errors, or midpoint grids).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/math.h"
#include "render/brdf.h"

namespace mdlc {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Independent double-precision reference of Appendix B.

struct D3 {
    double x = 0, y = 0, z = 0;
};
D3 operator+(D3 a, D3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
D3 operator*(double s, D3 a) {
    return {s * a.x, s * a.y, s * a.z};
}
double dot(D3 a, D3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
D3 normalized(D3 a) {
    return (1.0 / std::sqrt(dot(a, a))) * a;
}
D3 fromAngles(double theta, double phi) {
    return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}
vec3 toF(D3 a) {
    return vec3(float(a.x), float(a.y), float(a.z));
}
double chiPlus(double x) {
    return x > 0 ? 1.0 : 0.0;
}

/// specular_brdf(α) of B.3.2 = G D / (4 |N·L| |N·V|), G in the form the renderer is built with.
double refSpecular(double alpha, D3 N, D3 V, D3 L, SmithForm form = kSmithForm) {
    const D3 H = normalized(L + V);
    const double NdotL = dot(N, L), NdotV = dot(N, V), NdotH = dot(N, H);
    const double HdotL = dot(H, L), HdotV = dot(H, V);
    const double a2 = alpha * alpha;
    const double D = a2 * chiPlus(NdotH) / (kPiD * std::pow(NdotH * NdotH * (a2 - 1.0) + 1.0, 2.0));
    const double rootL = std::sqrt(a2 + (1.0 - a2) * NdotL * NdotL);
    const double rootV = std::sqrt(a2 + (1.0 - a2) * NdotV * NdotV);
    double G;
    if (form == SmithForm::HeightCorrelated) {
        G = 2.0 * std::abs(NdotL) * std::abs(NdotV) * chiPlus(HdotL) * chiPlus(HdotV) /
            (std::abs(NdotV) * rootL + std::abs(NdotL) * rootV);
    } else {
        G = (2.0 * std::abs(NdotL) * chiPlus(HdotL) / (std::abs(NdotL) + rootL)) *
            (2.0 * std::abs(NdotV) * chiPlus(HdotV) / (std::abs(NdotV) + rootV));
    }
    return G * D / (4.0 * std::abs(NdotL) * std::abs(NdotV));
}

double mixD(double a, double b, double t) {
    return (1.0 - t) * a + t * b;
}

/// Appendix B.3.5 for one colour channel c, with N = +Z. Zero below the horizon.
double refBrdf(double c, double metallic, double roughness, D3 V, D3 L) {
    const D3 N{0, 0, 1};
    if (dot(N, V) <= 0 || dot(N, L) <= 0) return 0.0;
    const double alpha = roughness * roughness;
    const D3 H = normalized(L + V);
    const double VdotH = dot(V, H);
    const double spec = refSpecular(alpha, N, V, L);
    const double metal = spec * (c + (1.0 - c) * std::pow(1.0 - std::abs(VdotH), 5.0));
    const double dielectric =
        mixD(c / kPiD, spec, 0.04 + (1.0 - 0.04) * std::pow(1.0 - std::abs(VdotH), 5.0));
    return mixD(dielectric, metal, metallic);
}

/// GGX D in double (the sampling density of the quadratures below).
double refD(double alpha, double cosH) {
    const double a2 = alpha * alpha;
    const double t = cosH * cosH * (a2 - 1.0) + 1.0;
    return cosH > 0 ? a2 / (kPiD * t * t) : 0.0;
}

/// Maps (u, v) in [0,1)² to a half vector distributed as D(h) cosθ_h dω_h (Walter et al. 2007):
/// θ_h = atan(α sqrt(u / (1 − u))), φ_h = 2π v.
D3 ggxHalfVector(double alpha, double u, double v) {
    const double theta = std::atan(alpha * std::sqrt(u / (1.0 - u)));
    return fromAngles(theta, 2.0 * kPiD * v);
}

D3 reflectAbout(D3 V, D3 H) {
    return (2.0 * dot(V, H)) * H + (-1.0 * V);
}

/// Small fixed-seed generator (splitmix64), identical on every platform.
struct Rng {
    uint64_t s;
    explicit Rng(uint64_t seed) : s(seed) {}
    uint64_t next() {
        uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0,1)
};

struct Estimate {
    double mean = 0, stderr_ = 0;
};
struct Accumulator {
    double sum = 0, sum2 = 0;
    int n = 0;
    void add(double x) {
        sum += x;
        sum2 += x * x;
        ++n;
    }
    Estimate get() const {
        double m = sum / n;
        double var = std::max(0.0, sum2 / n - m * m);
        return {m, std::sqrt(var / (n - 1))};
    }
};

D3 viewDir(double cosThetaO) {
    return fromAngles(std::acos(cosThetaO), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Pointwise properties.

TEST(Brdf, MakeParamsClamps) {
    BrdfParams p = makeBrdfParams(Rgb(1.5f, -0.2f, 0.5f), 2.f, 0.f);
    EXPECT_EQ(p.baseColor, Rgb(1.f, 0.f, 0.5f));
    EXPECT_EQ(p.metallic, 1.f);
    EXPECT_EQ(p.roughness, kMinRoughness);
    p = makeBrdfParams(Rgb(0.3f), -1.f, 7.f);
    EXPECT_EQ(p.metallic, 0.f);
    EXPECT_EQ(p.roughness, 1.f);
    p = makeBrdfParams(Rgb(0.3f), std::nanf(""), std::nanf(""));
    EXPECT_EQ(p.metallic, 0.f);
    EXPECT_EQ(p.roughness, 1.f);
    p = makeBrdfParams(Rgb(0.3f), 0.25f, 0.4f);
    EXPECT_EQ(p.metallic, 0.25f);
    EXPECT_EQ(p.roughness, 0.4f);
    EXPECT_FLOAT_EQ(p.alpha(), 0.16f);
}

TEST(Brdf, ZeroBelowHorizon) {
    const BrdfParams p = makeBrdfParams(Rgb(0.8f, 0.5f, 0.2f), 0.3f, 0.4f);
    const vec3 up = glm::normalize(vec3(0.2f, -0.1f, 0.9f));
    const vec3 down = glm::normalize(vec3(0.3f, 0.4f, -0.5f));
    const vec3 flat = glm::normalize(vec3(1.f, 1.f, 0.f));
    EXPECT_TRUE(evalBrdfLocal(p, up, down).isBlack());
    EXPECT_TRUE(evalBrdfLocal(p, down, up).isBlack());
    EXPECT_TRUE(evalBrdfLocal(p, down, down).isBlack());
    EXPECT_TRUE(evalBrdfLocal(p, up, flat).isBlack());
    EXPECT_TRUE(evalBrdfLocal(p, flat, up).isBlack());
    EXPECT_FALSE(evalBrdfLocal(p, up, up).isBlack());
    const vec3 n = glm::normalize(vec3(1.f, 2.f, 3.f));
    const Frame f = Frame::fromZ(n);
    EXPECT_TRUE(evalBrdf(p, n, f.toWorld(up), f.toWorld(down)).isBlack());
    EXPECT_TRUE(evalBrdf(p, n, f.toWorld(down), f.toWorld(up)).isBlack());
    EXPECT_FALSE(evalBrdf(p, n, f.toWorld(up), f.toWorld(up)).isBlack());
}

/// Random unit direction in the upper hemisphere with cosθ in [minCos, 1].
vec3 randomUpper(Rng& rng, double minCos = 0.02) {
    double c = minCos + (1.0 - minCos) * rng.uniform();
    return toF(fromAngles(std::acos(c), 2.0 * kPiD * rng.uniform()));
}

TEST(Brdf, Reciprocity) {
    Rng rng(7);
    for (int i = 0; i < 20000; ++i) {
        const BrdfParams p = makeBrdfParams(
            Rgb(float(rng.uniform()), float(rng.uniform()), float(rng.uniform())),
            float(rng.uniform()), float(kMinRoughness + rng.uniform() * (1.0 - kMinRoughness)));
        const vec3 wo = randomUpper(rng), wi = randomUpper(rng);
        const Rgb a = evalBrdfLocal(p, wo, wi), b = evalBrdfLocal(p, wi, wo);
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(a[k], b[k], 1e-5f * std::max(1.f, a[k])) << i;
        // Also through a world normal.
        const vec3 n = glm::normalize(vec3(float(rng.uniform() - 0.5), float(rng.uniform() - 0.5),
                                           float(rng.uniform() - 0.5)));
        const Frame f = Frame::fromZ(n);
        const Rgb c = evalBrdf(p, n, f.toWorld(wo), f.toWorld(wi));
        const Rgb d = evalBrdf(p, n, f.toWorld(wi), f.toWorld(wo));
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(c[k], d[k], 1e-5f * std::max(1.f, c[k])) << i;
    }
}

TEST(Brdf, MatchesSpecFormulaPointwise) {
    Rng rng(11);
    const float roughnesses[] = {kMinRoughness, 0.1f, 0.3f, 0.7f, 1.f};
    double worst = 0;
    for (int i = 0; i < 20000; ++i) {
        const double r = roughnesses[i % 5];
        const double m = rng.uniform() < 0.3 ? double(i % 2) : rng.uniform();
        const double cr = rng.uniform(), cg = rng.uniform(), cb = rng.uniform();
        const BrdfParams p =
            makeBrdfParams(Rgb(float(cr), float(cg), float(cb)), float(m), float(r));
        const D3 V = fromAngles(std::acos(0.02 + 0.98 * rng.uniform()), 2 * kPiD * rng.uniform());
        D3 L;
        if (i % 3 == 0) {
            // Half vector drawn from the lobe itself, so the peak region is well exercised.
            L = reflectAbout(V, ggxHalfVector(r * r, rng.uniform(), rng.uniform()));
            if (L.z <= 0.02) continue;
        } else {
            L = fromAngles(std::acos(0.02 + 0.98 * rng.uniform()), 2 * kPiD * rng.uniform());
        }
        const vec3 wo = toF(V), wi = toF(L);
        // Compare against the reference at the float-rounded directions.
        const D3 Vf{wo.x, wo.y, wo.z}, Lf{wi.x, wi.y, wi.z};
        const Rgb got = evalBrdfLocal(p, wo, wi);
        const double c[3] = {p.baseColor.r, p.baseColor.g, p.baseColor.b};
        for (int k = 0; k < 3; ++k) {
            const double want =
                refBrdf(c[k], p.metallic, p.roughness, normalized(Vf), normalized(Lf));
            const double rel = std::abs(got[k] - want) / std::max(want, 1e-3);
            worst = std::max(worst, rel);
            ASSERT_LT(rel, 2e-3) << "i=" << i << " r=" << r << " m=" << m << " got " << got[k]
                                 << " want " << want;
        }
    }
    // Typical float accuracy; the bound above leaves room for the sharpest lobe's peak.
    RecordProperty("worstRelativeError", std::to_string(worst));
}

TEST(Brdf, WorldNormalMatchesLocalFrame) {
    Rng rng(13);
    for (int i = 0; i < 5000; ++i) {
        const BrdfParams p = makeBrdfParams(Rgb(0.9f, 0.6f, 0.3f), float(rng.uniform()),
                                            float(0.05 + 0.95 * rng.uniform()));
        const vec3 n = glm::normalize(vec3(float(rng.uniform() - 0.5), float(rng.uniform() - 0.5),
                                           float(rng.uniform() - 0.5)));
        const Frame f = Frame::fromZ(n);
        const vec3 wo = randomUpper(rng, 0.05), wi = randomUpper(rng, 0.05);
        const Rgb a = evalBrdfLocal(p, wo, wi);
        const Rgb b = evalBrdf(p, n, f.toWorld(wo), f.toWorld(wi));
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(a[k], b[k], 2e-3f * std::max(1.f, a[k])) << i;
    }
}

TEST(Brdf, LambertLimit) {
    // metallic 0, roughness 1: α = 1 makes D = 1/π and G1 = 2 cos/(cos + 1); the BRDF is
    // (1 − F) c/π + F spec, close to Lambert c/π away from grazing.
    const BrdfParams p = makeBrdfParams(Rgb(0.8f, 0.5f, 0.2f), 0.f, 1.f);
    const double c[3] = {0.8, 0.5, 0.2};
    for (double thO = 0; thO <= 1.05; thO += 0.15) {
        for (double thI = 0; thI <= 1.05; thI += 0.15) {
            for (double phi = 0; phi < 2 * kPiD; phi += 0.7) {
                const D3 V = fromAngles(thO, 0.0), L = fromAngles(thI, phi);
                const double NdotL = L.z, NdotV = V.z;
                const D3 H = normalized(L + V);
                // Written out for α = 1 with angles:
                const double F = 0.04 + 0.96 * std::pow(1.0 - dot(V, H), 5.0);
                const double G = (2 * NdotL / (NdotL + 1.0)) * (2 * NdotV / (NdotV + 1.0));
                const double Gc = 2 * NdotL * NdotV / (NdotV + NdotL);  // height-correlated
                const double spec =
                    (kSmithForm == SmithForm::Separable ? G : Gc) / kPiD / (4 * NdotL * NdotV);
                const Rgb got = evalBrdfLocal(p, toF(V), toF(L));
                for (int k = 0; k < 3; ++k) {
                    const double want = (1.0 - F) * c[k] / kPiD + F * spec;
                    EXPECT_NEAR(got[k], want, 1e-5 + 1e-4 * want);
                    // And it is Lambert-like within the Fresnel weight and the specular layer.
                    EXPECT_NEAR(got[k], c[k] / kPiD, 0.09 * c[k] / kPiD + 0.02);
                }
            }
        }
    }
}

TEST(Brdf, Helpers) {
    // D is normalised: ∫ D cosθ_h dω_h = π ∫_0^1 D dy with y = sin²θ_h; log-spaced trapezoid.
    for (float r : {kMinRoughness, 0.1f, 0.3f, 1.f}) {
        const float a = r * r;
        double integral = 0, prevY = 0, prevF = ggxDFromSquares(a, 1.f, 0.f);
        const int n = 20000;
        for (int i = 0; i <= n; ++i) {
            const double y = std::pow(10.0, -14.0 + 14.0 * i / n);
            const double fy = ggxDFromSquares(a, float(1.0 - y), float(y));
            integral += 0.5 * (fy + prevF) * (y - prevY);
            prevY = y;
            prevF = fy;
        }
        EXPECT_NEAR(kPiD * integral, 1.0, 2e-3) << "roughness " << r;
        EXPECT_NEAR(ggxD(a, 1.f), 1.0 / (kPiD * a * a), 1e-3 / (kPiD * a * a));
        for (double th = 0; th < 1.5; th += 0.1) {
            const double ch = std::cos(th);
            EXPECT_NEAR(ggxD(a, float(ch)), refD(a, ch), 1e-3 * refD(a, ch) + 1e-6);
            EXPECT_NEAR(ggxDFromSquares(a, float(ch * ch), float(1 - ch * ch)), refD(a, ch),
                        1e-4 * refD(a, ch) + 1e-6);
        }
        EXPECT_EQ(ggxD(a, 0.f), 0.f);
        EXPECT_EQ(ggxD(a, -0.5f), 0.f);
        for (float ci : {0.05f, 0.3f, 0.7f, 1.f}) {
            EXPECT_NEAR(smithG1(a, ci), 1.0 / (1.0 + smithLambda(a, ci)), 1e-5);
            const double g1 =
                2 * ci / (ci + std::sqrt(double(a) * a + (1 - double(a) * a) * ci * ci));
            EXPECT_NEAR(smithG1(a, ci), g1, 1e-5);
            for (float co : {0.05f, 0.5f, 1.f}) {
                for (SmithForm form : {SmithForm::HeightCorrelated, SmithForm::Separable}) {
                    const float g2 = smithG2(a, ci, co, form);
                    EXPECT_LE(g2, std::min(smithG1(a, ci), smithG1(a, co)) + 1e-6f);
                    EXPECT_NEAR(smithVisibility(a, ci, co, form) * 4.f * ci * co, g2, 1e-5f);
                    // Against the spec's printed G through the reference (specular lobe at H = N).
                    const D3 N{0, 0, 1}, V = fromAngles(std::acos(co), 0.0);
                    const D3 L =
                        fromAngles(std::acos(ci), kPiD);  // H off N unless ci = co; D divided out
                    const double ref = refSpecular(a, N, V, L, form);
                    const double D = refD(a, normalized(L + V).z);
                    EXPECT_NEAR(smithVisibility(a, ci, co, form), ref / D, 1e-4 * ref / D);
                }
                EXPECT_GE(smithG2(a, ci, co, SmithForm::HeightCorrelated),
                          smithG2(a, ci, co, SmithForm::Separable) - 1e-6f);
            }
        }
    }
    EXPECT_EQ(schlickWeight(1.f), 0.f);
    EXPECT_EQ(schlickWeight(0.f), 1.f);
    EXPECT_FLOAT_EQ(schlickWeight(0.5f), 1.f / 32.f);
    EXPECT_FLOAT_EQ(schlickWeight(-0.5f), 1.f / 32.f);  // |V·H|
    EXPECT_FLOAT_EQ(dielectricFresnel(1.f), 0.04f);
    EXPECT_FLOAT_EQ(dielectricFresnel(0.f), 1.f);
    EXPECT_EQ(conductorFresnel(Rgb(0.2f, 0.5f, 1.f), 1.f), Rgb(0.2f, 0.5f, 1.f));
    EXPECT_EQ(conductorFresnel(Rgb(0.2f, 0.5f, 1.f), 0.f), Rgb(1.f));
}

// ---------------------------------------------------------------------------------------------
// Directional albedo E(wo) = ∫ f(wo, wi) cosθ_i dω_i.

constexpr int kSamples = 1 << 18;

/// Metal, baseColor 1: MC with half vectors sampled ∝ D cosθ_h (pdf_i = D cosθ_h / (4 V·H)),
/// f from the implementation. Also accumulates the same estimate for the other Smith form
/// through the helpers, so both forms are furnace-tested.
void metalAlbedoMC(float roughness, double cosO, Estimate& impl, Estimate& otherForm) {
    const BrdfParams p = makeBrdfParams(Rgb(1.f), 1.f, roughness);
    const double alpha = double(p.roughness) * p.roughness;
    const D3 V = viewDir(cosO);
    const vec3 wo = toF(V);
    const SmithForm other =
        kSmithForm == SmithForm::Separable ? SmithForm::HeightCorrelated : SmithForm::Separable;
    Rng rng(1234 + uint64_t(roughness * 1000) * 7919 + uint64_t(cosO * 1000));
    Accumulator acc, accOther;
    for (int i = 0; i < kSamples; ++i) {
        const D3 H = ggxHalfVector(alpha, rng.uniform(), rng.uniform());
        const D3 L = reflectAbout(V, H);
        const double VdotH = dot(V, H);
        if (L.z <= 0 || VdotH <= 0) {
            acc.add(0);
            accOther.add(0);
            continue;
        }
        const double pdf = refD(alpha, H.z) * H.z / (4.0 * VdotH);
        const vec3 wi = toF(L);
        acc.add(evalBrdfLocal(p, wo, wi).r * L.z / pdf);
        // Fresnel is exactly 1 for baseColor 1, so f = Vis · D.
        const float spec =
            smithVisibility(p.alpha(), wi.z, wo.z, other) *
            ggxDFromSquares(p.alpha(), float(H.z * H.z), float(H.x * H.x + H.y * H.y));
        accOther.add(spec * L.z / pdf);
    }
    impl = acc.get();
    otherForm = accOther.get();
}

/// Independent reference of the specular albedo (Fresnel weight fw(V·H) given), double precision,
/// deterministic midpoint grid in the (u, v) that maps to D cosθ_h (weight 4 (V·H)/cosθ_h per unit
/// of u·v). u = 1 − (1 − s)³ with a uniform grid in s refines the GGX tail (u → 1), whose
/// half vectors reflect below the horizon: that tail is where the albedo of a sharp lobe loses
/// its last ~α² of energy, and a uniform grid in u would not resolve it.
template <class FresnelFn>
double refSpecularAlbedoGrid(double alpha, double cosO, FresnelFn fw, int n = 768) {
    const D3 N{0, 0, 1}, V = viewDir(cosO);
    double sum = 0;
    for (int is = 0; is < n; ++is) {
        const double s = (is + 0.5) / n;
        const double u = 1.0 - std::pow(1.0 - s, 3.0);
        const double dudS = 3.0 * (1.0 - s) * (1.0 - s);
        // φ symmetric about the view plane: integrate v in [0, 1/2) and double.
        for (int iv = 0; iv < n / 2; ++iv) {
            const D3 H = ggxHalfVector(alpha, u, (iv + 0.5) / n);
            const D3 L = reflectAbout(V, H);
            const double VdotH = dot(V, H);
            if (L.z <= 0 || VdotH <= 0) continue;
            // f cosθ_i / pdf with pdf = D cosθ_h / (4 V·H); D cancels analytically but keep the
            // spec's formula whole for independence.
            const double f = fw(VdotH) * refSpecular(alpha, N, V, L);
            sum += dudS * f * L.z * 4.0 * VdotH / (refD(alpha, H.z) * H.z);
        }
    }
    return 2.0 * sum / (double(n) * n);
}

/// Independent reference of the Fresnel-weighted diffuse albedo ∫ (1 − F(V·H)) c/π cosθ_i dω_i
/// (c = 1) on a uniform midpoint grid in (θ_i, φ_i), double precision.
double refDiffuseAlbedoGrid(double cosO, int nTheta = 256, int nPhi = 256) {
    const D3 V = viewDir(cosO);
    double sum = 0;
    const double dth = 0.5 * kPiD / nTheta, dph = kPiD / nPhi;  // φ in [0, π), doubled
    for (int it = 0; it < nTheta; ++it) {
        const double th = (it + 0.5) * dth;
        for (int ip = 0; ip < nPhi; ++ip) {
            const D3 L = fromAngles(th, (ip + 0.5) * dph);
            const D3 H = normalized(L + V);
            const double F = 0.04 + 0.96 * std::pow(1.0 - std::abs(dot(V, H)), 5.0);
            sum += (1.0 - F) / kPiD * L.z * std::sin(th);
        }
    }
    return 2.0 * sum * dth * dph;
}

const float kFurnaceRoughness[] = {kMinRoughness, 0.1f, 0.2f, 0.5f, 1.f};
const double kFurnaceCos[] = {1.0, 0.8, 0.5, 0.3, 0.15, 0.05};

TEST(Brdf, WhiteFurnaceMetal) {
    for (float r : kFurnaceRoughness) {
        for (double cosO : kFurnaceCos) {
            Estimate e, eOther;
            metalAlbedoMC(r, cosO, e, eOther);
            const double alpha = double(r) * r;
            const double ref = refSpecularAlbedoGrid(alpha, cosO, [](double) { return 1.0; });
            SCOPED_TRACE(testing::Message()
                         << "roughness " << r << " cosθo " << cosO << " E " << e.mean << " ± "
                         << e.stderr_ << " (other form " << eOther.mean << ") grid " << ref);
            // Energy conservation of the single-scattering lobe (both Smith forms).
            EXPECT_LE(e.mean, 1.0 + 4 * e.stderr_ + 1e-4);
            EXPECT_LE(eOther.mean, 1.0 + 4 * eOther.stderr_ + 1e-4);
            // ...and it agrees with the independent deterministic quadrature.
            EXPECT_NEAR(e.mean, ref, 4 * e.stderr_ + 5e-4);
            // Single scattering loses energy only at high roughness and grazing view.
            EXPECT_GT(e.mean, 0.2);
            if (r <= 0.2f && cosO >= 0.3) {
                EXPECT_GT(e.mean, 0.95);
            }
        }
    }
    // Not tiny (guards against a test that would pass with f = 0).
    Estimate e, eOther;
    metalAlbedoMC(0.5f, 1.0, e, eOther);
    EXPECT_GT(e.mean, 0.5);
    EXPECT_GT(e.mean, 0.9);
    // Closed form at roughness 1, normal incidence: D = 1/π, Vis = 1/(2 (1 + cosθ_i)) in both
    // Smith forms, so E = ∫_0^1 c/(1 + c) dc = 1 − ln 2.
    metalAlbedoMC(1.f, 1.0, e, eOther);
    EXPECT_NEAR(e.mean, 1.0 - std::log(2.0), 4 * e.stderr_ + 1e-4);
    EXPECT_NEAR(refSpecularAlbedoGrid(1.0, 1.0, [](double) { return 1.0; }), 1.0 - std::log(2.0),
                1e-4);
}

/// Dielectric, baseColor 1: MC with a mixture of cosine-weighted and D cosθ_h (reflected)
/// sampling (one-sample balance heuristic), f from the implementation.
Estimate dielectricAlbedoMC(float roughness, double cosO) {
    const BrdfParams p = makeBrdfParams(Rgb(1.f), 0.f, roughness);
    const double alpha = double(p.roughness) * p.roughness;
    const D3 V = viewDir(cosO);
    const vec3 wo = toF(V);
    Rng rng(99 + uint64_t(roughness * 1000) * 104729 + uint64_t(cosO * 1000));
    Accumulator acc;
    for (int i = 0; i < kSamples; ++i) {
        const double u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        D3 L;
        if (u0 < 0.5) {
            L = fromAngles(std::asin(std::sqrt(u1)), 2 * kPiD * u2);  // cosine-weighted
        } else {
            L = reflectAbout(V, ggxHalfVector(alpha, u1, u2));
        }
        if (L.z <= 0) {
            acc.add(0);
            continue;
        }
        const D3 H = normalized(L + V);
        const double pdf = 0.5 * L.z / kPiD + 0.5 * refD(alpha, H.z) * H.z / (4.0 * dot(V, H));
        const Rgb f = evalBrdfLocal(p, wo, toF(L));
        EXPECT_EQ(f.r, f.g);
        EXPECT_EQ(f.r, f.b);
        acc.add(f.r * L.z / pdf);
    }
    return acc.get();
}

TEST(Brdf, DielectricAlbedoMatchesIndependentQuadrature) {
    const float roughs[] = {kMinRoughness, 0.1f, 0.3f, 0.6f, 1.f};
    const double coss[] = {1.0, 0.6, 0.3, 0.1, 0.05};
    for (float r : roughs) {
        for (double cosO : coss) {
            const Estimate e = dielectricAlbedoMC(r, cosO);
            const double alpha = double(r) * r;
            const double spec = refSpecularAlbedoGrid(
                alpha, cosO, [](double vh) { return 0.04 + 0.96 * std::pow(1.0 - vh, 5.0); }, 512);
            const double diff = refDiffuseAlbedoGrid(cosO);
            const double ref = spec + diff;
            SCOPED_TRACE(testing::Message()
                         << "roughness " << r << " cosθo " << cosO << " E " << e.mean << " ± "
                         << e.stderr_ << " ref " << ref << " (specular " << spec << ", diffuse "
                         << diff << ")");
            EXPECT_NEAR(e.mean, ref, 4 * e.stderr_ + 1e-3);
        }
    }
}

TEST(Brdf, DielectricSpecMixExceedsOneAtGrazing) {
    // The spec's dielectric mix (1 − F(V·H)) c/π + F(V·H) spec weights the diffuse lobe with the
    // Fresnel term of the *half vector*, so at grazing view most of the diffuse lobe (whose half
    // vectors are far from V) keeps nearly full weight while the specular lobe (whose half
    // vectors are near N, so V·H ≈ cosθ_o is small and F is large) reflects strongly. With a
    // white base colour the directional albedo then exceeds 1. This is Appendix B's formula
    // (B.3.6.3 says so: "it is not very accurate and breaks ... energy conservation"), not a bug.
    for (float r : {kMinRoughness, 0.1f, 0.2f}) {
        const double cosO = 0.1;
        const Estimate e = dielectricAlbedoMC(r, cosO);
        const double alpha = double(r) * r;
        const double ref =
            refSpecularAlbedoGrid(
                alpha, cosO, [](double vh) { return 0.04 + 0.96 * std::pow(1.0 - vh, 5.0); }, 512) +
            refDiffuseAlbedoGrid(cosO);
        SCOPED_TRACE(testing::Message() << "roughness " << r << " E " << e.mean << " ± "
                                        << e.stderr_ << " ref " << ref);
        EXPECT_GT(ref, 1.1);
        EXPECT_GT(e.mean - 4 * e.stderr_, 1.1);
    }
    // At normal incidence the same mix conserves energy (to within 1e-4 for sharp lobes, where
    // 0.04 specular + 0.96 diffuse ≈ 1, and clearly below 1 for rough ones): the excess is a
    // grazing-view effect.
    Estimate e = dielectricAlbedoMC(kMinRoughness, 1.0);
    EXPECT_NEAR(e.mean, 1.0, 4 * e.stderr_ + 1e-3);
    e = dielectricAlbedoMC(1.f, 1.0);
    EXPECT_LT(e.mean + 4 * e.stderr_, 1.0);
    EXPECT_GT(e.mean, 0.9);
}

}  // namespace
}  // namespace mdlc
