#include "mdlc/pair_bounds.h"

#include "light/bounds.h"
#include "render/brdf.h"

namespace mdlc::md {

namespace {

constexpr float kSlack = 1.f + 1e-4f;

/// Upper bound of cos(angle between any direction of dirs and any direction of the cone):
/// the cone-widened box bound (light/bounds.h).
float cosUbCone(const Bounds3& dirs, const DirCone& cone) {
    if (cone.cosAngle <= -1.f) return 1.f;
    return light::coneWiden(light::cosUpperBound(dirs, cone.frame), cone.cosAngle);
}

/// Smallest angle between the directions of dirs and the cone (0 if they meet).
double minAngleToCone(const Bounds3& dirs, const DirCone& cone) {
    if (cone.cosAngle <= -1.f) return 0.0;
    double c = light::cosUpperBound(dirs, cone.frame);
    return std::max(0.0, std::acos(std::clamp(c, -1.0, 1.0)) - cone.angle);
}

/// Largest angle between the directions of dirs and the cone's directions (≤ π).
double maxAngleToCone(const Bounds3& dirs, const DirCone& cone) {
    if (cone.cosAngle <= -1.f) return M_PI;
    double c = light::cosLowerBound(dirs, cone.frame);
    return std::min(M_PI, std::acos(std::clamp(c, -1.0, 1.0)) + cone.angle);
}

/// max over α ∈ [lo, hi] of the GGX D at half-vector angle δ: D(δ; α) = α²/(π(sin²δ + α²cos²δ)²)
/// increases in α up to α = tan δ and decreases after it.
float ggxDMaxOverAlpha(double delta, float lo, float hi) {
    double s = std::sin(delta), c = std::cos(delta);
    double s2 = s * s;
    double a = std::clamp(c > 0 ? s / c : 1e30, static_cast<double>(lo), static_cast<double>(hi));
    // Margin against the float rounding of δ near the peak (as bounds.cpp does).
    s2 = std::max(0.0, s2 - 1e-7);
    double t = s2 + a * a * (1.0 - s2);
    return static_cast<float>(a * a / (M_PI * t * t));
}

}  // namespace

Rgb gatherMaterialBound(const GatherNode& g, const Bounds3& dirs) {
    const float cN = cosUbCone(dirs, g.normals);
    if (cN <= 0.f) return Rgb(0.f);
    const Rgb diffuse = g.maxDiffuse * cN;
    const double delta = 0.5 * minAngleToCone(dirs, g.mirrors);
    const float dUb = ggxDMaxOverAlpha(delta, g.alphaMin, g.alphaMax);
    // Fresnel at the smallest V·H = cos(ψ/2), ψ the widest angle between wo and wi.
    const double psi = maxAngleToCone(dirs, g.views);
    const auto vhMin = static_cast<float>(std::max(0.0, std::cos(0.5 * psi) - 1e-6));
    const float w = schlickWeight(vhMin);
    const float fd = kDielectricF0 + (1.f - kDielectricF0) * w;
    // Per member (1−m)F_d(w) + m(c + (1−c)w), both increasing in w: at w_max, and over the
    // members at most max(1−m)·F_d + max(m·c) + max(m·(1−c))·w.
    const Rgb specW = Rgb(g.maxDielectric * fd) + g.maxMetalTint + g.maxMetalRest * w;
    return (diffuse + specW * (dUb * g.maxVis)) * kSlack;
}

Rgb pairUpperBound(const GatherNode& g, const light::LightNode& l, light::LightType type) {
    Bounds3 dirs;
    float geo = 1.f;
    if (type == light::LightType::Directional) {
        dirs = Bounds3(-l.box.hi, -l.box.lo);  // the way to the light is −d
    } else {
        // Minkowski difference: vectors from any gather point to any light point.
        dirs = Bounds3(l.box.lo - g.box.hi, l.box.hi - g.box.lo);
        vec3 gap = glm::max(vec3(0.f), glm::max(l.box.lo - g.box.hi, g.box.lo - l.box.hi));
        float d2 = std::max(glm::dot(gap, gap), l.clampDist2);
        if (type == light::LightType::Oriented) {
            Bounds3 out(-dirs.hi, -dirs.lo);  // light → gather
            float c =
                light::coneWiden(light::cosUpperBound(out, Frame::fromZ(l.coneAxis)), l.coneCos);
            if (c <= 0.f) return Rgb(0.f);
            geo = c;
        }
        geo = d2 > 0.f ? geo / (d2 / kSlack) : kInf;
    }
    Rgb m = gatherMaterialBound(g, dirs);
    Rgb ub;
    for (int k = 0; k < 3; ++k) {
        float mi = m[k] * l.intensity[k] * g.strength;
        ub[k] = mi > 0.f ? mi * geo : 0.f;
    }
    return ub;
}

}  // namespace mdlc::md
