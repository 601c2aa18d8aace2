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

/// True when every segment from a point of box a to a point of box b crosses the planar convex
/// polygon poly[0..count) (a triangle, count 3, or a quad, count 4, made of the triangles
/// (v0, v1, v2) and (v0, v2, v3) of one mesh, in cyclic order, counter-clockwise about the
/// normal of (v0, v1, v2)) at least `margin` inside its edges, with both boxes at least `margin`
/// away from its plane on opposite sides. Then conv(a ∪ b) meets a plane between them in the
/// convex hull of the 64 points where the segments between the boxes' corners cross it (the
/// polytope's edges that cross the plane join a corner of a to a corner of b), and that hull lies
/// inside the (shrunk) polygon iff the 64 points do.
///
/// A quad's fourth vertex may be off the plane P of (v0, v1, v2) by δ (a mesh's "flat" quad is
/// flat only to float precision): then the surface is the graph over the projected quad Q of a
/// continuous height |h| ≤ δ, and a segment that crosses the slab |z| ≤ δ with its part in the
/// slab projecting into Q meets it. So both boxes must be δ + margin clear of P, and the
/// crossings with the planes z = ±δ must lie in Q (convex: the part in between does too).
///
/// With an edge's inward distance F (affine) and the corners' distances s_a, s_b > 0 to P on
/// either side, the segment from corner i of a to corner j of b crosses the level z = c at
/// F = (F(a_i)(s_b,j + c) + F(b_j)(s_a,i − c)) / (s_a,i + s_b,j), and F ≥ margin there iff
///   (F(a_i) − margin)/(s_a,i − c) + (F(b_j) − margin)/(s_b,j + c) ≥ 0
/// (multiply out: both denominators are positive). The 64 conditions separate: they all hold
/// iff the smallest first term plus the smallest second term is ≥ 0, 16 terms per edge and
/// level instead of 64 crossing points. In double precision.
/// What polygonBlocksAllSegments needs of the polygon alone, computed once for a blocker that
/// several tests use (occlusion culling tries a cut's last blockers on every blocked node).
/// count 0 for a degenerate polygon (it blocks nothing).
struct ConvexBlocker {
    glm::dvec3 v0, n;    ///< a point of P and its unit normal
    glm::dvec3 v[4];     ///< the corners in P (the fourth projected)
    glm::dvec3 en[4];    ///< inward unit edge normals in P (edge e from v[e] to v[e + 1])
    double delta = 0.0;  ///< how far the fourth corner is off P
    int count = 0;
};

inline ConvexBlocker prepareBlocker(const vec3* poly, int count) {
    using d3 = glm::dvec3;
    ConvexBlocker c;
    if (count < 3 || count > 4) return c;
    c.v0 = d3(poly[0]);
    d3 n = glm::cross(d3(poly[1]) - c.v0, d3(poly[2]) - c.v0);
    const double len = glm::length(n);
    if (!(len > 0.0)) return c;
    c.n = n / len;
    for (int k = 0; k < count; ++k) c.v[k] = d3(poly[k]);
    if (count == 4) {
        const double off = glm::dot(c.n, c.v[3] - c.v0);
        c.v[3] -= off * c.n;
        c.delta = std::abs(off);
    }
    // Counter-clockwise about n: the inward normal of each edge is n × edge.
    for (int e = 0; e < count; ++e) {
        c.en[e] = glm::cross(c.n, c.v[(e + 1) % count] - c.v[e]);
        const double l = glm::length(c.en[e]);
        if (!(l > 0.0)) return ConvexBlocker{};
        c.en[e] /= l;
    }
    c.count = count;
    return c;
}

/// polygonBlocksAllSegments for a prepared polygon.
inline bool blocksAllSegments(const ConvexBlocker& c, const Bounds3& a, const Bounds3& b,
                              float margin) {
    if (a.empty() || b.empty() || c.count == 0) return false;
    using d3 = glm::dvec3;
    const double m = margin, delta = c.delta;
    // A necessary condition first, for the many blockers that prove nothing: the segment
    // between the boxes' centres crosses P inside the shrunk polygon.
    const d3 ac(a.center()), bc(b.center());
    double sA = glm::dot(c.n, ac - c.v0), sB = glm::dot(c.n, bc - c.v0);
    const double side = sA < 0.0 ? -1.0 : 1.0;
    sA *= side;
    sB *= -side;
    if (sA < delta + m || sB < delta + m) return false;
    const d3 x = ac + (bc - ac) * (sA / (sA + sB));
    for (int e = 0; e < c.count; ++e)
        if (glm::dot(c.en[e], x - c.v[e]) < m) return false;
    // A box that is one point (a gather point under lightcuts, a single light) has one corner:
    // its eight copies would only repeat the same terms (the minima are the same).
    const int na = a.lo == a.hi ? 1 : 8, nb = b.lo == b.hi ? 1 : 8;
    d3 ca[8], cb[8];
    double sa[8], sb[8];
    for (int k = 0; k < na; ++k) {
        ca[k] = d3(a.corner(k));
        sa[k] = side * glm::dot(c.n, ca[k] - c.v0);  // > 0 on a's side
        if (sa[k] < delta + m) return false;
    }
    for (int k = 0; k < nb; ++k) {
        cb[k] = d3(b.corner(k));
        sb[k] = -side * glm::dot(c.n, cb[k] - c.v0);  // > 0 on b's side
        if (sb[k] < delta + m) return false;
    }
    const int levels = delta > 0.0 ? 2 : 1;
    // 1/(s_a − c) and 1/(s_b + c) per level: the edges' terms are then products.
    double ia[2][8], ib[2][8];
    for (int lv = 0; lv < levels; ++lv) {
        const double lc = lv == 0 ? delta : -delta;
        for (int k = 0; k < na; ++k) ia[lv][k] = 1.0 / (sa[k] - lc);
        for (int k = 0; k < nb; ++k) ib[lv][k] = 1.0 / (sb[k] + lc);
    }
    for (int e = 0; e < c.count; ++e) {
        double fa[8], fb[8];
        for (int k = 0; k < na; ++k) fa[k] = glm::dot(c.en[e], ca[k] - c.v[e]) - m;
        for (int k = 0; k < nb; ++k) fb[k] = glm::dot(c.en[e], cb[k] - c.v[e]) - m;
        for (int lv = 0; lv < levels; ++lv) {
            double minA = kInf, minB = kInf;
            for (int k = 0; k < na; ++k) minA = std::min(minA, fa[k] * ia[lv][k]);
            for (int k = 0; k < nb; ++k) minB = std::min(minB, fb[k] * ib[lv][k]);
            if (!(minA + minB >= 0.0)) return false;
        }
    }
    return true;
}

inline bool polygonBlocksAllSegments(const vec3* poly, int count, const Bounds3& a,
                                     const Bounds3& b, float margin) {
    return blocksAllSegments(prepareBlocker(poly, count), a, b, margin);
}

/// A planar convex blocker for polygonBlocksAllSegments: count corners of v, in its order.
struct BlockerPolygon {
    vec3 v[4];
    int count = 3;
};

/// polygonBlocksAllSegments for the triangle tri.
inline bool triangleBlocksAllSegments(const vec3 tri[3], const Bounds3& a, const Bounds3& b,
                                      float margin) {
    return polygonBlocksAllSegments(tri, 3, a, b, margin);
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
