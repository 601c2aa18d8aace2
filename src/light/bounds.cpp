#include "light/bounds.h"

#include <algorithm>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
/// not go through a cosine at all, see sin2HalfMinLowerBoundLocal in bounds.h.)
constexpr float kCosSlack = 1e-6f;

}  // namespace

FrameTriple::FrameTriple(const Frame& f0, const Frame& f1, const Frame& f2) {
    const Frame* f[3] = {&f0, &f1, &f2};
    for (int i = 0; i < 3; ++i) {
        const vec3* rows[3] = {&f[i]->t, &f[i]->b, &f[i]->n};
        for (int a = 0; a < 3; ++a) {
            rx[4 * a + i] = rows[a]->x;
            ry[4 * a + i] = rows[a]->y;
            rz[4 * a + i] = rows[a]->z;
        }
    }
}

RotatedBoxes rotateBox(const Bounds3& b, const FrameTriple& f, const Frame* fourth) {
    alignas(16) float rx[12], ry[12], rz[12];
    std::copy(f.rx, f.rx + 12, rx);
    std::copy(f.ry, f.ry + 12, ry);
    std::copy(f.rz, f.rz + 12, rz);
    if (fourth) {
        const vec3* rows[3] = {&fourth->t, &fourth->b, &fourth->n};
        for (int a = 0; a < 3; ++a) {
            rx[4 * a + 3] = rows[a]->x;
            ry[4 * a + 3] = rows[a]->y;
            rz[4 * a + 3] = rows[a]->z;
        }
    }
    RotatedBoxes r;
    rotateLanes<12>(b, rx, ry, rz, r.lo, r.hi);
    return r;
}

namespace {

/// The lane values frameCosines finishes per frame: d² = x² + y² + z², d, z/d and r²/d², the
/// frames whose boxes hold the origin (bit f) and each frame's z_max (the horizon tests).
struct FrameLanes {
    alignas(16) float d2[4], d[4], q[4], s2[4], hiZ[4];
    int straddle;
};

/// The scalar special cases of the four bounds over the lane values (frameCosines).
inline FrameCosines finishFrames(const FrameLanes& l) {
    // cosUpperBoundLocal: 1 if the box holds 0, 0 at or below the horizon, else z/d.
    const auto upper = [&](int f) {
        if (l.straddle & (1 << f)) return 1.f;
        if (l.hiZ[f] <= 0.f) return 0.f;
        return l.d[f] > 0.f ? std::min(1.f, l.q[f] + kCosSlack) : 1.f;
    };
    FrameCosines c;
    c.normalUb = upper(0);
    c.mirrorUb = upper(1);
    c.coneUb = upper(3);
    c.viewLb = (l.straddle & 4) ? -1.f : l.d[2] > 0.f ? std::max(-1.f, l.q[2] - kCosSlack) : -1.f;
    if (l.straddle & 2)
        c.mirrorSin2Half = 0.f;
    else if (l.hiZ[1] <= 0.f)
        c.mirrorSin2Half = 0.5f * (1.f - 1e-5f);
    else if (!(l.d2[1] > 0.f))
        c.mirrorSin2Half = 0.f;
    else
        c.mirrorSin2Half = l.s2[1] / (2.f * (1.f + l.q[1])) * (1.f - 1e-5f);
    return c;
}

#if defined(__SSE2__)
/// frameCosines on a rotated box held in registers, lane f = frame f of each axis' group.
/// Per frame: the squares of x and y that each bound takes (cosUpperBoundLocal and
/// sin2HalfMinLowerBoundLocal the smallest, cosLowerBoundLocal in frame 2 the largest when
/// z_min ≥ 0), its z (z_max; z_min in frame 2), d² = x² + y² + z², d and z/d, and r²/d² for the
/// mirror's sin². The same operations in the same order as the scalar functions (std::min(a, b)
/// is _mm_min_ps(b, a), which also keeps its NaN behaviour), so every lane is bit-identical to
/// them; finishFrames then takes their special cases.
inline FrameCosines frameCosinesLanes(__m128 lx, __m128 ly, __m128 lz, __m128 hx, __m128 hy,
                                      __m128 hz) {
    FrameLanes l;
    const __m128 zero = _mm_setzero_ps();
    const __m128 sx = _mm_and_ps(_mm_cmple_ps(lx, zero), _mm_cmpge_ps(hx, zero));
    const __m128 sy = _mm_and_ps(_mm_cmple_ps(ly, zero), _mm_cmpge_ps(hy, zero));
    const __m128 sz = _mm_and_ps(_mm_cmple_ps(lz, zero), _mm_cmpge_ps(hz, zero));
    l.straddle = _mm_movemask_ps(_mm_and_ps(_mm_and_ps(sx, sy), sz));
    const __m128 lx2 = _mm_mul_ps(lx, lx), hx2 = _mm_mul_ps(hx, hx);
    const __m128 ly2 = _mm_mul_ps(ly, ly), hy2 = _mm_mul_ps(hy, hy);
    const __m128 minX = _mm_andnot_ps(sx, _mm_min_ps(hx2, lx2)), maxX = _mm_max_ps(hx2, lx2);
    const __m128 minY = _mm_andnot_ps(sy, _mm_min_ps(hy2, ly2)), maxY = _mm_max_ps(hy2, ly2);
    // Frame 2 (the view's lower bound) with z_min ≥ 0 takes the largest squares, and z_min.
    const __m128 lane2 = _mm_castsi128_ps(_mm_set_epi32(0, -1, 0, 0));
    const __m128 useMax = _mm_and_ps(lane2, _mm_cmpge_ps(lz, zero));
    const __m128 x2 = _mm_or_ps(_mm_and_ps(useMax, maxX), _mm_andnot_ps(useMax, minX));
    const __m128 y2 = _mm_or_ps(_mm_and_ps(useMax, maxY), _mm_andnot_ps(useMax, minY));
    const __m128 zz = _mm_or_ps(_mm_and_ps(lane2, lz), _mm_andnot_ps(lane2, hz));
    const __m128 r2 = _mm_add_ps(x2, y2);
    const __m128 dd = _mm_add_ps(r2, _mm_mul_ps(zz, zz));
    const __m128 dl = _mm_sqrt_ps(dd);
    _mm_store_ps(l.d2, dd);
    _mm_store_ps(l.d, dl);
    _mm_store_ps(l.q, _mm_div_ps(zz, dl));
    _mm_store_ps(l.s2, _mm_div_ps(r2, dd));
    _mm_store_ps(l.hiZ, hz);
    return finishFrames(l);
}
#endif

}  // namespace

FrameCosines frameCosines(const RotatedBoxes& r) {
#if defined(__SSE2__)
    return frameCosinesLanes(_mm_load_ps(r.lo), _mm_load_ps(r.lo + 4), _mm_load_ps(r.lo + 8),
                             _mm_load_ps(r.hi), _mm_load_ps(r.hi + 4), _mm_load_ps(r.hi + 8));
#else
    return frameCosinesScalar(r);
#endif
}

FrameCosines frameCosinesScalar(const RotatedBoxes& r) {
    FrameLanes l;
    l.straddle = 0;
    for (int f = 0; f < 4; ++f) {
        const vec3 lo = r.lower(f), hi = r.upper(f);
        if (holdsOrigin(lo, hi)) l.straddle |= 1 << f;
        const bool useMax = f == 2 && lo.z >= 0.f;
        const float xs = useMax ? maxSquare(lo.x, hi.x) : minSquare(lo.x, hi.x);
        const float ys = useMax ? maxSquare(lo.y, hi.y) : minSquare(lo.y, hi.y);
        const float z = f == 2 ? lo.z : hi.z, r2 = xs + ys;
        l.d2[f] = r2 + z * z;
        l.d[f] = std::sqrt(l.d2[f]);
        l.q[f] = z / l.d[f];
        l.s2[f] = r2 / l.d2[f];
        l.hiZ[f] = hi.z;
    }
    return finishFrames(l);
}

FrameCosines frameCosines(const Bounds3& b, const FrameTriple& f, const Frame* fourth) {
    return frameCosines(rotateBox(b, f, fourth));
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

// Lower bound of sin²(θ_min / 2) (bounds.h), θ_min the smallest angle between the frame's axis and
// the vectors of a box given as its AABB lo..hi in the frame (rotateBox), computed without
// cancellation: with r² = the smallest x² + y² and z the largest z of the rotated AABB, sin²θ =
// r²/(r² + z²), cos θ = z/√(r² + z²) and sin²(θ/2) = (1 − cos θ)/2 = sin²θ / (2(1 + cos θ)): every
// step is a product, quotient or sum of positive numbers (relative error of a few ulps), where 1 −
// cos θ would lose everything near θ = 0. 0 if the box holds the origin; ½ (θ_min ≥ π/2) if it
// lies below the horizon.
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
    return materialUpperBound(s, frameCosines(dirs, s.frames));
}

Rgb materialUpperBound(const ShadingBoundFrame& s, const FrameCosines& fc) {
    if (!s.valid) return Rgb(0.f);
    const float cN = fc.normalUb;
    if (cN <= 0.f) return Rgb(0.f);
    Rgb diffuse = s.diffuseUb * cN;

    // GGX: the half vector's angle δ to n is at least half the smallest angle between the
    // directions and the mirror direction R. D decreases in δ, so D ≤ D(δ_min), computed from
    // sin²δ_min = sin²(θ_R,min / 2) without going through a cosine (stable near the peak). The
    // absolute 1e-7 absorbs direction errors of ~1e-7 rad in wi, R and the frames (docs/bounds.md).
    const float sin2 = std::max(0.f, fc.mirrorSin2Half - 1e-7f);
    const float dUb = ggxDFromSquares(s.alpha, 1.f - sin2, sin2);

    // Fresnel: largest at the smallest V·H = cos(ψ/2), ψ the angle between wo and wi.
    const float cV = fc.viewLb;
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
    FrameCosines fc;
    if (type == LightType::Oriented) {
        // Emission toward the gather point: the cone of the members' axes (spot cones included,
        // see light_tree.cpp) widened, against directions light → point, i.e. −dirs: dirs in
        // the reversed cone frame, rotated with the material's three frames.
        const Frame back = reversed(Frame::fromZ(node.coneAxis));
        fc = frameCosines(dirs, s.frames, &back);
        cone = coneWiden(fc.coneUb, node.coneCos);
        if (cone <= 0.f) return Rgb(0.f);
    } else {
        fc = frameCosines(dirs, s.frames);
    }
    // VPLs clamp their distance (vpl.h): every member's G uses max(d², its clamp) and the node
    // keeps the smallest clamp, so max(d_min², clamp_min) bounds them all.
    const float g = distanceFactor(cone, node.box.distance2(s.position), node.clampDist2);
    return scaledBound(materialUpperBound(s, fc), node.intensity, 1.f, g);
}

}  // namespace mdlc::light
