#include "light/kd_tree.h"

#include <algorithm>
#include <cmath>

namespace mdlc::light {

double angleBetween(const vec3& a, const vec3& b) {
    glm::dvec3 da(a), db(b);
    return std::atan2(glm::length(glm::cross(da, db)), glm::dot(da, db));
}

namespace {

/// The largest float cosine whose angle is at least theta: a stored cone never shrinks by
/// rounding (near 1, float cosines are 6e-8 apart, i.e. 3.5e-4 rad).
float cosAtLeast(double theta) {
    if (theta >= M_PI) return -1.f;
    auto c = static_cast<float>(std::cos(theta));
    while (c > -1.f && std::acos(static_cast<double>(c)) < theta) c = std::nextafter(c, -2.f);
    return c;
}

}  // namespace

Cone coneUnion(const Cone& a, const Cone& b) {
    if (a.cosTheta <= -1.f || b.cosTheta <= -1.f) return {a.axis, -1.f};
    // Same axis (all samples of one emitter share their normal): the wider cone contains both.
    if (a.axis == b.axis) return {a.axis, std::min(a.cosTheta, b.cosTheta)};
    const double ta = std::acos(static_cast<double>(a.cosTheta));
    const double tb = std::acos(static_cast<double>(b.cosTheta));
    const double td = angleBetween(a.axis, b.axis);
    if (std::min(td + tb, M_PI) <= ta) return a;
    if (std::min(td + ta, M_PI) <= tb) return b;
    const double to = 0.5 * (ta + td + tb);
    if (to >= M_PI) return {a.axis, -1.f};
    const double tr = to - ta;  // rotate a.axis toward b.axis by tr
    glm::dvec3 da(a.axis), db(b.axis);
    glm::dvec3 w = glm::cross(da, db);
    double wl = glm::length(w);
    if (wl < 1e-12) {
        // Antiparallel axes (parallel ones returned above): any great circle through them.
        w = glm::cross(da, std::abs(da.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
        wl = glm::length(w);
    }
    w /= wl;
    // Rodrigues' rotation of a.axis about w by tr (w ⟂ a.axis).
    glm::dvec3 v = da * std::cos(tr) + glm::cross(w, da) * std::sin(tr);
    return {vec3(glm::normalize(v)), cosAtLeast(to + 1e-6)};
}

float mergeCost(const Cluster& a, const Cluster& b, float c, bool oriented, float cutoff) {
    Bounds3 box = unionOf(a.box, b.box);
    float lum = a.lum + b.lum;
    if (!oriented) return clusterCost(box, Cone{}, lum, 0.f);
    if (cutoff < kInf) {
        float wider = std::min(a.cone.cosTheta, b.cone.cosTheta);
        if (clusterCost(box, Cone{a.cone.axis, wider}, lum, c) > cutoff) return kInf;
    }
    return clusterCost(box, coneUnion(a.cone, b.cone), lum, c);
}

KdTree::KdTree(const std::vector<Cluster>& clusters, const std::vector<int>& live, float c,
               bool oriented)
    : clusters_(clusters), c_(c), oriented_(oriented) {
    items_ = live;
    slotOf_.assign(clusters.size(), -1);
    nodes_.reserve(2 * items_.size() / kLeafSize + 2);
    build(0, static_cast<int>(items_.size()));
    for (int i = 0; i < static_cast<int>(items_.size()); ++i) slotOf_[items_[i]] = i;
    leafOfSlot_.assign(items_.size(), -1);
    for (int n = 0; n < static_cast<int>(nodes_.size()); ++n)
        if (nodes_[n].left < 0)
            for (int i = nodes_[n].begin; i < nodes_[n].end; ++i) leafOfSlot_[i] = n;
}

void KdTree::remove(int id) {
    int slot = slotOf_[id];
    items_[slot] = -1;
    slotOf_[id] = -1;
    for (int n = leafOfSlot_[slot]; n >= 0; n = nodes_[n].parent) --nodes_[n].live;
}

void KdTree::replace(int old, int id) {
    int slot = slotOf_[old];
    items_[slot] = id;
    slotOf_[old] = -1;
    if (static_cast<int>(slotOf_.size()) <= id) slotOf_.resize(id + 1, -1);
    slotOf_[id] = slot;
    const Cluster& cl = clusters_[id];
    for (int n = leafOfSlot_[slot]; n >= 0; n = nodes_[n].parent) {
        nodes_[n].box.grow(cl.box);
        nodes_[n].axisBox.grow(cl.cone.axis);
        nodes_[n].minLum = std::min(nodes_[n].minLum, cl.lum);
        nodes_[n].maxConeCos = std::max(nodes_[n].maxConeCos, cl.cone.cosTheta);
        nodes_[n].minConeAngle =
            std::acos(static_cast<double>(std::min(1.f, nodes_[n].maxConeCos)));
    }
}

int KdTree::nearest(int self, float* bestCost) const {
    const Cluster& a = clusters_[self];
    Query q{a, a.cone.cosTheta <= -1.f ? M_PI : std::acos(static_cast<double>(a.cone.cosTheta))};
    int best = -1;
    float bestC = kInf;
    // Depth-first, nearer child first, pruning by the lower bound.
    int stack[128];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        int ni = stack[--sp];
        const Node& n = nodes_[ni];
        if (n.live == 0) continue;
        if (lowerBound(q, n, bestC) > bestC) continue;
        if (n.left < 0) {
            for (int i = n.begin; i < n.end; ++i) {
                int id = items_[i];
                if (id < 0 || id == self) continue;
                float cst = mergeCost(a, clusters_[id], c_, oriented_, bestC);
                if (cst < bestC || (cst == bestC && id < best)) {
                    bestC = cst;
                    best = id;
                }
            }
            continue;
        }
        float lbL = lowerBound(q, nodes_[n.left]), lbR = lowerBound(q, nodes_[n.right]);
        // Push the farther first so the nearer is explored first.
        if (lbL < lbR) {
            stack[sp++] = n.right;
            stack[sp++] = n.left;
        } else {
            stack[sp++] = n.left;
            stack[sp++] = n.right;
        }
    }
    *bestCost = bestC;
    return best;
}

int KdTree::build(int begin, int end) {
    int ni = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{});
    Bounds3 box, centroids, axes;
    float minLum = kInf, maxCos = -1.f;
    for (int i = begin; i < end; ++i) {
        const Cluster& cl = clusters_[items_[i]];
        box.grow(cl.box);
        centroids.grow(cl.box.center());
        axes.grow(cl.cone.axis);
        minLum = std::min(minLum, cl.lum);
        maxCos = std::max(maxCos, cl.cone.cosTheta);
    }
    Node n;
    n.box = box;
    n.axisBox = axes;
    n.minLum = minLum;
    n.maxConeCos = maxCos;
    n.minConeAngle = std::acos(static_cast<double>(std::clamp(maxCos, -1.f, 1.f)));
    n.begin = begin;
    n.end = end;
    n.live = end - begin;
    if (end - begin > kLeafSize) {
        // Split at the median of the centres' widest axis. Position alone: (1 − cos β)² is
        // quartic in small angles, so position dominates the cost of near neighbours; the
        // nodes' axis boxes still tighten the bound.
        const vec3 e = centroids.extent();
        const int axis = (e.x >= e.y && e.x >= e.z) ? 0 : (e.y >= e.z ? 1 : 2);
        int mid = (begin + end) / 2;
        std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                         [&](int x, int y) {
                             float kx = clusters_[x].box.center()[axis];
                             float ky = clusters_[y].box.center()[axis];
                             return kx < ky || (kx == ky && x < y);
                         });
        n.left = build(begin, mid);
        n.right = build(mid, end);
        nodes_[n.left].parent = ni;
        nodes_[n.right].parent = ni;
    }
    nodes_[ni] = n;
    return ni;
}

/// A lower bound of mergeCost(a, b) for every cluster b in node n: the union's box is at
/// least a's box stretched to reach n's box on each axis, its luminance at least
/// a.lum + n.minLum, and its cone half-angle at least max(β_a, β_b, (β_a + θ + β_b)/2)
/// with θ the angle between the axes, here at least the angle from a's axis to n's box of
/// axes and β_b at least n's narrowest cone.
float KdTree::lowerBound(const Query& q, const Node& n, float cutoff) const {
    const Cluster& a = q.a;
    vec3 ext = a.box.extent();
    vec3 gap = glm::max(vec3(0.f), glm::max(n.box.lo - a.box.hi, a.box.lo - n.box.hi));
    vec3 e = ext + gap;
    float a2 = glm::dot(e, e);
    float ang = 0.f;
    if (oriented_ && c_ > 0.f) {
        // Cheap first: the union is at least as wide as a's own cone.
        float angA = c_ * (1.f - a.cone.cosTheta);
        float cheap = (a.lum + n.minLum) * (a2 + angA * angA) * (1.f - 1e-5f);
        if (cheap > cutoff) return cheap;
        double betaB = n.minConeAngle;
        // Angle to the node's axes: unit vectors v in the axis box are at least the box
        // distance d from a's axis, and the chord |a − v| = 2 sin(θ/2) ≥ d.
        double d = std::sqrt(static_cast<double>(n.axisBox.distance2(a.cone.axis)));
        double theta = d > 0.0 ? 2.0 * std::asin(std::min(1.0, 0.5 * d)) : 0.0;
        double beta = std::max({q.angle, betaB, 0.5 * (q.angle + theta + betaB)});
        ang = c_ * static_cast<float>(1.0 - std::cos(std::min(beta, M_PI)));
    }
    return (a.lum + n.minLum) * (a2 + ang * ang) * (1.f - 1e-5f);
}

}  // namespace mdlc::light
