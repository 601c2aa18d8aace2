#pragma once
// Geometry basics shared by every layer: constants, axis-aligned boxes, orthonormal frames.

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/glm.hpp>

namespace mdlc {

using glm::mat4;
using glm::vec2;
using glm::vec3;
using glm::vec4;

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 1.f / kPi;
inline constexpr float kInf = std::numeric_limits<float>::infinity();

inline bool isFinite(const vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// Axis-aligned box. An empty box has lo = +inf, hi = -inf so that grow() works from empty.
struct Bounds3 {
    vec3 lo{kInf};
    vec3 hi{-kInf};

    Bounds3() = default;
    Bounds3(const vec3& a, const vec3& b) : lo(glm::min(a, b)), hi(glm::max(a, b)) {}
    explicit Bounds3(const vec3& p) : lo(p), hi(p) {}

    bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    void grow(const vec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void grow(const Bounds3& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    vec3 center() const { return 0.5f * (lo + hi); }
    vec3 extent() const { return empty() ? vec3(0.f) : hi - lo; }
    float diagonal() const { return glm::length(extent()); }
    vec3 corner(int k) const {
        return {(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z};
    }
    bool contains(const vec3& p) const {
        return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z &&
               p.z <= hi.z;
    }
    /// Squared distance from p to the box (0 inside).
    float distance2(const vec3& p) const {
        vec3 q = glm::clamp(p, lo, hi);
        vec3 d = p - q;
        return glm::dot(d, d);
    }
};

inline Bounds3 unionOf(Bounds3 a, const Bounds3& b) {
    a.grow(b);
    return a;
}

/// The squared distance between two boxes (0 when they overlap).
inline float gap2(const Bounds3& a, const Bounds3& b) {
    const vec3 gap = glm::max(vec3(0.f), glm::max(b.lo - a.hi, a.lo - b.hi));
    return glm::dot(gap, gap);
}

/// True when a segment from a point of box a to a point of box b can meet box m. The segments'
/// union is ∪_{t∈[0,1]} C(t), with C(t) = (1 − t)·a + t·b (a Minkowski combination) the box
/// whose bounds are those of a and b interpolated at t; it meets m iff some t ∈ [0, 1] makes
/// lerp(a.lo, b.lo, t) ≤ m.hi and lerp(a.hi, b.hi, t) ≥ m.lo on every axis, six linear
/// inequalities in t, solved here. Exact for the union (a superset of every shadow ray's path
/// between the boxes), in double precision; empty boxes meet nothing.
inline bool segmentsMeetBox(const Bounds3& a, const Bounds3& b, const Bounds3& m) {
    if (a.empty() || b.empty() || m.empty()) return false;
    double t0 = 0.0, t1 = 1.0;
    // α + β t ≤ c over t ∈ [t0, t1].
    auto below = [&](double alpha, double beta, double c) {
        if (beta > 0.0)
            t1 = std::min(t1, (c - alpha) / beta);
        else if (beta < 0.0)
            t0 = std::max(t0, (c - alpha) / beta);
        else if (alpha > c)
            t1 = -1.0;
    };
    for (int k = 0; k < 3; ++k) {
        const double alo = a.lo[k], blo = b.lo[k], ahi = a.hi[k], bhi = b.hi[k];
        below(alo, blo - alo, m.hi[k]);       // lerp(a.lo, b.lo, t) ≤ m.hi
        below(-ahi, -(bhi - ahi), -m.lo[k]);  // lerp(a.hi, b.hi, t) ≥ m.lo
    }
    return t0 <= t1;
}

/// True when every segment from a point of box a to a point of box b crosses triangle tri at
/// least `margin` inside its edges, with both boxes at least `margin` away from its plane on
/// opposite sides. Then conv(a ∪ b) meets the plane in the convex hull of the 64 points where
/// the segments between the boxes' corners cross it (the polytope's edges that cross the plane
/// join a corner of a to a corner of b), and that hull lies inside the (shrunk) triangle iff
/// the 64 points do. In double precision.
inline bool triangleBlocksAllSegments(const vec3 tri[3], const Bounds3& a, const Bounds3& b,
                                      float margin) {
    if (a.empty() || b.empty()) return false;
    using d3 = glm::dvec3;
    const d3 v0(tri[0]), v1(tri[1]), v2(tri[2]);
    d3 n = glm::cross(v1 - v0, v2 - v0);
    const double len = glm::length(n);
    if (!(len > 0.0)) return false;
    n /= len;
    const double m = margin;
    d3 ca[8], cb[8];
    double da[8], db[8];
    for (int k = 0; k < 8; ++k) {
        ca[k] = d3(a.corner(k));
        cb[k] = d3(b.corner(k));
        da[k] = glm::dot(n, ca[k] - v0);
        db[k] = glm::dot(n, cb[k] - v0);
    }
    const double side = da[0] < 0.0 ? -1.0 : 1.0;
    for (int k = 0; k < 8; ++k)
        if (side * da[k] < m || side * db[k] > -m) return false;
    // Inward edge normals (in the plane) and their lengths, for distances to the edges.
    const d3 v[3] = {v0, v1, v2};
    d3 en[3];
    for (int e = 0; e < 3; ++e) {
        en[e] = glm::cross(n, v[(e + 1) % 3] - v[e]);
        const double l = glm::length(en[e]);
        if (!(l > 0.0)) return false;
        en[e] /= l;
    }
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            const d3 x = ca[i] + (cb[j] - ca[i]) * (da[i] / (da[i] - db[j]));
            for (int e = 0; e < 3; ++e)
                if (glm::dot(en[e], x - v[e]) < m) return false;
        }
    return true;
}

/// Right-handed orthonormal frame (t, b, n). toLocal/toWorld change coordinates of vectors.
struct Frame {
    vec3 t{1, 0, 0}, b{0, 1, 0}, n{0, 0, 1};

    Frame() = default;
    Frame(const vec3& t_, const vec3& b_, const vec3& n_) : t(t_), b(b_), n(n_) {}
    /// Builds a frame around the unit vector n (Duff et al. 2017, branchless ONB).
    static Frame fromZ(const vec3& n) {
        float sign = std::copysign(1.f, n.z);
        float a = -1.f / (sign + n.z);
        float bb = n.x * n.y * a;
        return Frame(vec3(1.f + sign * n.x * n.x * a, sign * bb, -sign * n.x),
                     vec3(bb, sign + n.y * n.y * a, -n.y), n);
    }
    vec3 toLocal(const vec3& v) const { return {glm::dot(v, t), glm::dot(v, b), glm::dot(v, n)}; }
    vec3 toWorld(const vec3& v) const { return v.x * t + v.y * b + v.z * n; }
};

/// The dimension of the widest of six extents: 0..2 for a's x, y, z, 3..5 for b's (the first
/// on ties). The trees split there: positions against orientations scaled to a length.
inline int widestOfSix(const vec3& a, const vec3& b) {
    int dim = 0;
    float widest = -1.f;
    for (int k = 0; k < 6; ++k) {
        const float e = k < 3 ? a[k] : b[k - 3];
        if (e > widest) {
            widest = e;
            dim = k;
        }
    }
    return dim;
}

}  // namespace mdlc
