#include "mdlc/pair_bounds.h"

#include "light/bounds.h"
#include "render/brdf.h"

namespace mdlc::md {

namespace {

/// Upper bound of cos(angle between any direction of a box and any direction of the cone),
/// from the box's cosine bound in the cone's frame (light::frameCosines): the cone-widened box
/// bound (light/bounds.h).
float cosUbCone(float boxCosUb, const DirCone& cone) {
    if (cone.cosAngle <= -1.f) return 1.f;
    return light::coneWiden(boxCosUb, cone.cosAngle, cone.sinAngle);
}

/// sin² of half the smallest angle between the directions of a box (its cosine bound in the
/// cone's frame) and the cone: with θ the smallest angle to the axis and β the cone's
/// half-angle, (1 − cos(max(0, θ − β)))/2, where coneWiden gives cos(θ − β) (clamped at 0 past
/// 90°, which only makes the result smaller, i.e. D's bound larger: still conservative). No
/// inverse trigonometry.
float sin2HalfMinAngle(float boxCosUb, const DirCone& cone) {
    if (cone.cosAngle <= -1.f) return 0.f;
    const float cw = light::coneWiden(boxCosUb, cone.cosAngle, cone.sinAngle);
    return std::max(0.f, 0.5f * (1.f - cw) - 1e-7f);
}

/// cos of the largest angle ψ between the directions of a box (its cosine lower bound in the
/// cone's frame) and the cone's directions: cos(min(π, θ + β)) with cos θ ≥ that bound.
float cosMaxAngleToCone(float boxCosLb, const DirCone& cone) {
    if (cone.cosAngle <= -1.f) return -1.f;
    const float cl = boxCosLb;
    const float cb = cone.cosAngle;
    if (cl < -cb) return -1.f;  // θ + β ≥ π
    const float sl = light::coneSine(cl);
    return std::max(-1.f, cl * cb - sl * cone.sinAngle - 1e-6f);
}

/// max over α ∈ [lo, hi] of the GGX D at a half-vector angle δ given by s2 = sin²δ:
/// D(δ; α) = α²/(π(sin²δ + α²cos²δ)²) increases in α up to α = tan δ and decreases after it.
float ggxDMaxOverAlpha(float s2, float lo, float hi) {
    const double c2 = 1.0 - s2;
    const double tan = c2 > 0 ? std::sqrt(s2 / c2) : 1e30;
    const double a = std::clamp(tan, static_cast<double>(lo), static_cast<double>(hi));
    const double t = s2 + a * a * c2;
    return static_cast<float>(a * a / (M_PI * t * t));
}

}  // namespace

Rgb gatherMaterialBound(const GatherNode& g, const Bounds3& dirs) {
    return gatherMaterialBound(g, light::frameCosines(dirs, g.frames));
}

Rgb gatherMaterialBound(const GatherNode& g, const light::FrameCosines& fc) {
    // The directions' cosine bounds in the cones' three frames (light::frameCosines), each
    // widened by its cone in the three functions above.
    const float cN = cosUbCone(fc.normalUb, g.normals);
    if (cN <= 0.f) return Rgb(0.f);
    const Rgb diffuse = g.maxDiffuse * cN;
    const float dUb =
        ggxDMaxOverAlpha(sin2HalfMinAngle(fc.mirrorUb, g.mirrors), g.alphaMin, g.alphaMax);
    // Fresnel at the smallest V·H = cos(ψ/2) = sqrt((1 + cos ψ)/2), ψ the widest angle
    // between wo and wi.
    const float vhMin = std::max(
        0.f,
        std::sqrt(std::max(0.f, 0.5f * (1.f + cosMaxAngleToCone(fc.viewLb, g.views)))) - 1e-6f);
    const float w = schlickWeight(vhMin);
    const float fd = kDielectricF0 + (1.f - kDielectricF0) * w;
    // Per member (1−m)F_d(w) + m(c + (1−c)w), both increasing in w: at w_max, and over the
    // members at most max(1−m)·F_d + max(m·c) + max(m·(1−c))·w.
    const Rgb specW = Rgb(g.maxDielectric * fd) + g.maxMetalTint + g.maxMetalRest * w;
    // Vis·cos θ_i = ci / (2 (co root_α(ci) + ci root_α(co))) per member (docs/bounds.md §4.2): it
    // grows with ci ≤ cN and falls with co and α (root_α(x)² = x² + α²(1 − x²) grows with both),
    // so the members' smallest n·wo and α bound it for all of them.
    const float visCos =
        cN / (2.f * (g.minNv * smithRoot(g.alphaMin, cN) + cN * smithRoot(g.alphaMin, g.minNv)));
    return (diffuse + specW * (dUb * visCos)) * light::kBoundSlack;
}

Rgb pairUpperBound(const GatherNode& g, const light::LightNode& l, light::LightType type,
                   PairBoundParts* parts, const Rgb* weight) {
    if (parts) *parts = PairBoundParts{};
    float cone = 1.f, geo = 1.f;
    light::FrameCosines fc;
    if (type == light::LightType::Directional) {
        // the way to the light
        fc = light::frameCosines(Bounds3(-l.box.hi, -l.box.lo), g.frames);
    } else {
        // Minkowski difference: vectors from any gather point to any light point.
        const Bounds3 dirs(l.box.lo - g.box.hi, l.box.hi - g.box.lo);
        if (type == light::LightType::Oriented) {
            // Against the directions light → gather, −dirs: dirs in the reversed cone frame,
            // rotated with the three material frames (light/bounds.h).
            const Frame back = light::reversed(Frame::fromZ(l.coneAxis));
            fc = light::frameCosines(dirs, g.frames, &back);
            cone = light::coneWiden(fc.coneUb, l.coneCos);
            if (cone <= 0.f) return Rgb(0.f);
        } else {
            fc = light::frameCosines(dirs, g.frames);
        }
        geo = light::distanceFactor(cone, gap2(g.box, l.box), l.clampDist2);
    }
    const Rgb m = gatherMaterialBound(g, fc);
    if (parts) *parts = PairBoundParts{m, cone};
    return weight ? light::scaledBound(m, *weight, 1.f, geo)
                  : light::scaledBound(m, l.intensity, g.strength, geo);
}

Rgb childPairUpperBound(const GatherNode& g, const light::LightNode& l, light::LightType type,
                        const PairBoundParts& parent, const Rgb* weight) {
    const float geo = type == light::LightType::Directional
                          ? 1.f
                          : light::distanceFactor(parent.cone, gap2(g.box, l.box), l.clampDist2);
    return weight ? light::scaledBound(parent.material, *weight, 1.f, geo)
                  : light::scaledBound(parent.material, l.intensity, g.strength, geo);
}

}  // namespace mdlc::md
