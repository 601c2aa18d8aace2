#include "light/bounds.h"

#include <algorithm>

#include "render/brdf.h"

namespace mdlc::light {

namespace {

/// AABBs of a box of vectors in N frames given by their rows (lane k: rotation row
/// (rx[k], ry[k], rz[k])): centre rotated, half extents summed with absolute rotation entries
/// (exactly the AABB of the 8 rotated corners), lane by lane. rotateBox runs it over its 12
/// lanes, the scalar cosine bounds over one frame's 3, with the same arithmetic in the same
/// order, so both give bit-identical bounds.
template <int N>
inline __attribute__((always_inline)) void rotateLanes(const Bounds3& b, const float* rx,
                                                       const float* ry, const float* rz, float* lo,
                                                       float* hi) {
    const vec3 c = b.center();
    const vec3 e = 0.5f * (b.hi - b.lo);
    // Pad by the float error of the rotation so the AABB surely contains the rotated box. A
    // rotated component's error is relative to |c| (a dot product of a unit row with c), not to
    // the component itself, which can cancel to ~0 (a vector near the axis' horizon): the pad
    // is 1e-6 (~16 ulps) of |c|₁ + h, some 5× the worst rounding of the two dot products.
    const float cAbs = std::abs(c.x) + std::abs(c.y) + std::abs(c.z);
    for (int k = 0; k < N; ++k) {
        const float cl = c.x * rx[k] + c.y * ry[k] + c.z * rz[k];
        float h = std::abs(rx[k]) * e.x + std::abs(ry[k]) * e.y + std::abs(rz[k]) * e.z;
        h += (h + cAbs) * 1e-6f;
        lo[k] = cl - h;
        hi[k] = cl + h;
    }
}

/// The AABB of a box of vectors in one frame's coordinates (rotateLanes over its rows).
inline void rotatedBox(const Bounds3& b, const Frame& f, vec3* lo, vec3* hi) {
    const float rx[3] = {f.t.x, f.b.x, f.n.x}, ry[3] = {f.t.y, f.b.y, f.n.y},
                rz[3] = {f.t.z, f.b.z, f.n.z};
    float l[3], h[3];
    rotateLanes<3>(b, rx, ry, rz, l, h);
    *lo = vec3(l[0], l[1], l[2]);
    *hi = vec3(h[0], h[1], h[2]);
}

float minSquare(float lo, float hi) {
    return (lo <= 0.f && hi >= 0.f) ? 0.f : std::min(lo * lo, hi * hi);
}
float maxSquare(float lo, float hi) {
    return std::max(lo * lo, hi * hi);
}

bool holdsOrigin(const vec3& lo, const vec3& hi) {
    return lo.x <= 0.f && hi.x >= 0.f && lo.y <= 0.f && hi.y >= 0.f && lo.z <= 0.f && hi.z >= 0.f;
}

/// Absolute slack of the cosine bounds over boxes: a float cosine near ±1 is only resolved to an
/// ulp of 6e-8, and the few roundings of z/|v| reach ~2 ulps; 1e-6 covers them with a wide
/// margin. It is not added where a bound is exactly 0 (a box at or below the axis' horizon),
/// so clusters behind a surface keep their zero bound. (Near the GGX peak the mirror bound does
/// not go through a cosine at all, see sin2HalfMinLowerBoundLocal.)
constexpr float kCosSlack = 1e-6f;

/// Lower bound of sin²(θ_min / 2), θ_min the smallest angle between the frame's axis and the
/// vectors of a box given as its AABB lo..hi in the frame (rotateBox), computed without
/// cancellation: with r² = the smallest x² + y² and z the largest z of the rotated AABB, sin²θ =
/// r²/(r² + z²), cos θ = z/√(r² + z²) and sin²(θ/2) = (1 − cos θ)/2 = sin²θ / (2(1 + cos θ)): every
/// step is a product, quotient or sum of positive numbers (relative error of a few ulps), where 1 −
/// cos θ would lose everything near θ = 0. 0 if the box holds the origin; ½ (θ_min ≥ π/2) if it
/// lies below the horizon.
float sin2HalfMinLowerBoundLocal(const vec3& lo, const vec3& hi) {
    if (holdsOrigin(lo, hi)) return 0.f;
    if (hi.z <= 0.f) return 0.5f * (1.f - 1e-5f);
    const float r2 = minSquare(lo.x, hi.x) + minSquare(lo.y, hi.y);
    const float d2 = r2 + hi.z * hi.z;
    if (!(d2 > 0.f)) return 0.f;
    const float sin2 = r2 / d2;
    const float cosT = hi.z / std::sqrt(d2);
    return sin2 / (2.f * (1.f + cosT)) * (1.f - 1e-5f);
}

}  // namespace

FrameTriple::FrameTriple(const Frame& f0, const Frame& f1, const Frame& f2) {
    const Frame* f[3] = {&f0, &f1, &f2};
    for (int i = 0; i < 3; ++i) {
        const vec3* rows[3] = {&f[i]->t, &f[i]->b, &f[i]->n};
        for (int a = 0; a < 3; ++a) {
            rx[3 * i + a] = rows[a]->x;
            ry[3 * i + a] = rows[a]->y;
            rz[3 * i + a] = rows[a]->z;
        }
    }
}

RotatedBoxes rotateBox(const Bounds3& b, const FrameTriple& f, const Frame* fourth) {
    alignas(16) float rx[12], ry[12], rz[12];
    std::copy(f.rx, f.rx + 9, rx);
    std::copy(f.ry, f.ry + 9, ry);
    std::copy(f.rz, f.rz + 9, rz);
    const Frame none(vec3(0.f), vec3(0.f), vec3(0.f));
    const Frame& g = fourth ? *fourth : none;
    rx[9] = g.t.x, rx[10] = g.b.x, rx[11] = g.n.x;
    ry[9] = g.t.y, ry[10] = g.b.y, ry[11] = g.n.y;
    rz[9] = g.t.z, rz[10] = g.b.z, rz[11] = g.n.z;
    RotatedBoxes r;
    rotateLanes<12>(b, rx, ry, rz, r.lo, r.hi);
    return r;
}

float cosUpperBound(const Bounds3& dirs, const Frame& f) {
    vec3 lo, hi;
    rotatedBox(dirs, f, &lo, &hi);
    return cosUpperBoundLocal(lo, hi);
}

float cosLowerBound(const Bounds3& dirs, const Frame& f) {
    vec3 lo, hi;
    rotatedBox(dirs, f, &lo, &hi);
    return cosLowerBoundLocal(lo, hi);
}

float cosUpperBoundLocal(const vec3& lo, const vec3& hi) {
    if (holdsOrigin(lo, hi)) return 1.f;
    if (hi.z <= 0.f) return 0.f;  // every direction is at or below the horizon of the axis
    float x2 = minSquare(lo.x, hi.x), y2 = minSquare(lo.y, hi.y);
    float d = std::sqrt(x2 + y2 + hi.z * hi.z);
    return d > 0.f ? std::min(1.f, hi.z / d + kCosSlack) : 1.f;
}

float cosLowerBoundLocal(const vec3& lo, const vec3& hi) {
    if (holdsOrigin(lo, hi)) return -1.f;
    float x2, y2;
    if (lo.z >= 0.f) {
        // z/|v| grows with z and shrinks with x² + y²: the minimum is at z_min, largest x², y².
        x2 = maxSquare(lo.x, hi.x);
        y2 = maxSquare(lo.y, hi.y);
    } else {
        // Negative z: most negative with the smallest x² + y².
        x2 = minSquare(lo.x, hi.x);
        y2 = minSquare(lo.y, hi.y);
    }
    float d = std::sqrt(x2 + y2 + lo.z * lo.z);
    return d > 0.f ? std::max(-1.f, lo.z / d - kCosSlack) : -1.f;
}

float coneWiden(float cosTheta, float cosBeta) {
    return coneWiden(cosTheta, cosBeta, coneSine(cosBeta));
}

float coneWiden(float cosTheta, float cosBeta, float sb) {
    if (cosBeta <= -1.f) return 1.f;
    if (cosTheta >= cosBeta) return 1.f;  // θ_min ≤ β: the cone reaches the axis direction
    // sin from cos as √((1 − c)(1 + c)): no cancellation of 1 − c² near c = ±1. A cone of one
    // direction (β = 0, e.g. panels that all face one way) needs no sine: sinθ sinβ = 0.
    const float st = sb > 0.f ? coneSine(cosTheta) : 0.f;
    // cos(θ − β) = cosθ cosβ + sinθ sinβ (θ > β here, both in [0, π]). The rounding error of
    // the sum (sines included) is below ~10 ulps of |cosθ cosβ| + sinθ sinβ; the slack is 4e-6
    // of that, i.e. relative to the terms, not absolute: with β = 0 (a cone of one direction)
    // the result is exactly cosθ, and a cluster behind the gather point (cosθ clamped to 0 by
    // cosUpperBound) keeps its exact zero bound, so it is still pruned.
    const float a = cosTheta * cosBeta, b = st * sb;
    return std::clamp(a + b + 4e-6f * (std::abs(a) + b), 0.f, 1.f);
}

ShadingBoundFrame makeShadingBoundFrame(const gather::GatherPoint& gp) {
    ShadingBoundFrame s;
    s.position = gp.position;
    s.valid = gp.surface;
    if (!gp.surface) return s;
    const vec3 n = gp.ns, wo = gp.wo;
    const float nv = std::max(0.f, glm::dot(n, wo));
    vec3 r = 2.f * nv * n - wo;
    float rl = glm::length(r);
    r = rl > 0.f ? r / rl : n;
    s.frames = FrameTriple(Frame::fromZ(n), Frame::fromZ(r), Frame::fromZ(wo));
    const BrdfParams& p = gp.brdf;
    s.metallic = p.metallic;
    s.alpha = p.alpha();
    s.diffuseUb = p.baseColor * ((1.f - p.metallic) * (1.f - kDielectricF0) * kInvPi);
    s.fresnelF0 = p.baseColor;
    // VisCos decreases in n·wo (below): a lower bound of it keeps the bound conservative. The
    // float dot product is off by a few 1e-8; at grazing views, where n·wo is itself ~1e-4,
    // that is a relative error the multiplicative slack would not cover.
    const float nvLo = std::max(0.f, nv - 1e-6f);
    s.nDotWo = nvLo;
    s.rootWo = smithRoot(s.alpha, nvLo);
    return s;
}

Rgb materialUpperBound(const ShadingBoundFrame& s, const Bounds3& dirs) {
    if (!s.valid) return Rgb(0.f);
    return materialUpperBound(s, rotateBox(dirs, s.frames));
}

Rgb materialUpperBound(const ShadingBoundFrame& s, const RotatedBoxes& r) {
    if (!s.valid) return Rgb(0.f);
    const float cN = cosUpperBoundLocal(r.lower(0), r.upper(0));
    if (cN <= 0.f) return Rgb(0.f);
    Rgb diffuse = s.diffuseUb * cN;

    // GGX: the half vector's angle δ to n is at least half the smallest angle between the
    // directions and the mirror direction R. D decreases in δ, so D ≤ D(δ_min), computed from
    // sin²δ_min = sin²(θ_R,min / 2) without going through a cosine (stable near the peak). The
    // absolute 1e-7 absorbs direction errors of ~1e-7 rad in wi, R and the frames (docs/bounds.md).
    const float sin2 = std::max(0.f, sin2HalfMinLowerBoundLocal(r.lower(1), r.upper(1)) - 1e-7f);
    const float dUb = ggxDFromSquares(s.alpha, 1.f - sin2, sin2);

    // Fresnel: largest at the smallest V·H = cos(ψ/2), ψ the angle between wo and wi.
    const float cV = cosLowerBoundLocal(r.lower(2), r.upper(2));
    const float vhMin = std::sqrt(std::max(0.f, 0.5f * (1.f + cV)));
    const float w = schlickWeight(vhMin);
    const float fd = kDielectricF0 + (1.f - kDielectricF0) * w;
    const Rgb fm = s.fresnelF0 * (1.f - w) + Rgb(w);
    const Rgb specW = Rgb((1.f - s.metallic) * fd) + fm * s.metallic;
    // Vis·cos θ_i: the height-correlated Vis·n·l = n·l / (2 (n·v root(n·l) + n·l root(n·v))) grows
    // with n·l (its derivative is ∝ n·v α² / root(n·l) ≥ 0), so over D it is at most its value at
    // cN = cos_ub(n, D); the separable form is smaller (docs/bounds.md §4.2). The ratio tends to
    // 1/(2 root(n·v)) as cN → 1 with n·v → 0, and to 0 for light at the horizon.
    const float visCos = cN / (2.f * (s.nDotWo * smithRoot(s.alpha, cN) + cN * s.rootWo));
    return (diffuse + specW * (dUb * visCos)) * kBoundSlack;
}

Rgb clusterUpperBound(const ShadingBoundFrame& s, const LightNode& node, LightType type) {
    if (!s.valid) return Rgb(0.f);
    if (type == LightType::Directional) {
        // The node box holds travel directions d; the way to the light is −d.
        return scaledBound(materialUpperBound(s, Bounds3(-node.box.hi, -node.box.lo)),
                           node.intensity, 1.f, 1.f);
    }
    const Bounds3 dirs(node.box.lo - s.position, node.box.hi - s.position);
    float cone = 1.f;
    RotatedBoxes r;
    if (type == LightType::Oriented) {
        // Emission toward the gather point: the cone of the members' axes (spot cones included,
        // see light_tree.cpp) widened, against directions light → point, i.e. −dirs: dirs in
        // the reversed cone frame, rotated with the material's three frames.
        const Frame back = reversed(Frame::fromZ(node.coneAxis));
        r = rotateBox(dirs, s.frames, &back);
        cone = coneWiden(cosUpperBoundLocal(r.lower(3), r.upper(3)), node.coneCos);
        if (cone <= 0.f) return Rgb(0.f);
    } else {
        r = rotateBox(dirs, s.frames);
    }
    // VPLs clamp their distance (vpl.h): every member's G uses max(d², its clamp) and the node
    // keeps the smallest clamp, so max(d_min², clamp_min) bounds them all.
    const float g = distanceFactor(cone, node.box.distance2(s.position), node.clampDist2);
    return scaledBound(materialUpperBound(s, r), node.intensity, 1.f, g);
}

}  // namespace mdlc::light
