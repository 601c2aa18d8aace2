#include "scene/animation.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace mdlc::scene {
namespace {

vec4 identityValue(AnimPath path) {
    switch (path) {
        case AnimPath::Scale:
            return vec4(1.f, 1.f, 1.f, 0.f);
        case AnimPath::Rotation:
            return vec4(0.f, 0.f, 0.f, 1.f);
        default:
            return vec4(0.f);
    }
}

vec4 normalizeQuat(const vec4& q) {
    const float len = glm::length(q);
    return len > 1e-30f && std::isfinite(len) ? q / len : vec4(0.f, 0.f, 0.f, 1.f);
}

/// Spherical linear interpolation of unit quaternions along the shorter arc (glTF 2.0,
/// Appendix C "Spherical Linear Interpolation"), in double precision.
vec4 slerp(const vec4& a, const vec4& b, float u) {
    const glm::dvec4 qa(a), qb(b);
    double d = glm::dot(qa, qb);
    const double sign = d < 0.0 ? -1.0 : 1.0;  // q and -q are the same rotation
    d = std::abs(d);
    const double s = u;
    glm::dvec4 r;
    if (d > 0.9995) {
        // Nearly parallel: sin(theta) ~ 0; linear interpolation is accurate (and normalised).
        r = (1.0 - s) * qa + s * sign * qb;
    } else {
        const double theta = std::acos(d), sinTheta = std::sin(theta);
        r = (std::sin((1.0 - s) * theta) / sinTheta) * qa +
            (sign * std::sin(s * theta) / sinTheta) * qb;
    }
    return normalizeQuat(vec4(r));
}

std::string describe(const SceneDesc& scene) {
    return scene.sourceFile.empty() ? std::string("the scene") : scene.sourceFile;
}

std::string availableList(const SceneDesc& scene) {
    std::string s;
    for (size_t i = 0; i < scene.animations.size(); ++i) {
        if (i) s += ", ";
        const std::string& n = scene.animations[i].name;
        s += std::to_string(i) + ": " + (n.empty() ? std::string("(unnamed)") : "'" + n + "'");
    }
    return s;
}

void checkAnimationIndex(const SceneDesc& scene, int index) {
    const int n = static_cast<int>(scene.animations.size());
    if (index < -1 || index >= n)
        throw Error(describe(scene) + ": animation index " + std::to_string(index) +
                    " out of range (" + std::to_string(n) + " animation" + (n == 1 ? "" : "s") +
                    ")");
}

/// Throws mdlc::Error if a channel of animation `a` cannot be applied to `scene`.
void checkChannels(const SceneDesc& scene, size_t a) {
    const AnimationDesc& anim = scene.animations[a];
    for (size_t j = 0; j < anim.channels.size(); ++j) {
        const AnimationChannel& c = anim.channels[j];
        const std::string where = describe(scene) + ": animations[" + std::to_string(a) +
                                  "].channels[" + std::to_string(j) + "]: ";
        if (c.node < 0 || static_cast<size_t>(c.node) >= scene.nodes.size())
            throw Error(where + "node " + std::to_string(c.node) + " out of range");
        if (c.sampler < 0 || static_cast<size_t>(c.sampler) >= anim.samplers.size())
            throw Error(where + "sampler " + std::to_string(c.sampler) + " out of range");
        if (scene.nodes[c.node].matrix && c.path != AnimPath::Weights)
            throw Error(where + "node " + std::to_string(c.node) +
                        " is given by a matrix and cannot be animated");
        const AnimationSampler& s = anim.samplers[c.sampler];
        const size_t per = s.interp == Interpolation::CubicSpline ? 3 : 1;
        if (c.path == AnimPath::Weights) {
            if (s.times.empty() || s.width <= 0 ||
                s.weights.size() != s.times.size() * per * static_cast<size_t>(s.width))
                throw Error(where + "sampler " + std::to_string(c.sampler) + " has " +
                            std::to_string(s.times.size()) + " keys and " +
                            std::to_string(s.weights.size()) + " weights for " +
                            std::to_string(s.width) + " morph targets");
            continue;
        }
        if (s.times.empty() || s.values.size() != s.times.size() * per)
            throw Error(where + "sampler " + std::to_string(c.sampler) + " has " +
                        std::to_string(s.times.size()) + " keys and " +
                        std::to_string(s.values.size()) + " values");
    }
}

void apply(std::vector<NodeDesc>& nodes, const AnimationDesc& anim, float t) {
    for (const AnimationChannel& c : anim.channels) {
        NodeDesc& node = nodes[c.node];
        if (c.path == AnimPath::Weights) {
            node.weights = sampleWeights(anim.samplers[c.sampler], t);
            continue;
        }
        const vec4 v = sampleAnimation(anim.samplers[c.sampler], c.path, t);
        switch (c.path) {
            case AnimPath::Translation:
                node.translation = vec3(v);
                break;
            case AnimPath::Rotation:
                node.rotation = glm::quat(v.w, v.x, v.y, v.z);
                break;
            case AnimPath::Scale:
                node.scale = vec3(v);
                break;
            case AnimPath::Weights:
                break;
        }
    }
}

/// Validates, then writes the pose of the selected animations of `scene` into `nodes` (which
/// may be scene.nodes itself or a copy of it).
void pose(const SceneDesc& scene, std::vector<NodeDesc>& nodes, float t, int animationIndex) {
    checkAnimationIndex(scene, animationIndex);
    const size_t first = animationIndex < 0 ? 0 : static_cast<size_t>(animationIndex);
    const size_t last = animationIndex < 0 ? scene.animations.size() : first + 1;
    for (size_t a = first; a < last; ++a) checkChannels(scene, a);
    for (size_t a = first; a < last; ++a) apply(nodes, scene.animations[a], t);
}

}  // namespace

vec4 sampleAnimation(const AnimationSampler& s, AnimPath path, float t) {
    const bool rotation = path == AnimPath::Rotation;
    const bool cubic = s.interp == Interpolation::CubicSpline;
    const size_t n = s.times.size(), per = cubic ? 3 : 1;
    if (n == 0 || s.values.size() < n * per) return identityValue(path);
    auto value = [&](size_t k) { return s.values[k * per + (cubic ? 1 : 0)]; };
    auto finish = [&](const vec4& v) { return rotation ? normalizeQuat(v) : v; };

    if (!(t > s.times.front())) return finish(value(0));  // also NaN
    if (t >= s.times.back()) return finish(value(n - 1));
    // times[k] <= t < times[k + 1]
    const size_t k = static_cast<size_t>(std::upper_bound(s.times.begin(), s.times.end(), t) -
                                         s.times.begin() - 1);
    const float t0 = s.times[k], t1 = s.times[k + 1];
    const float td = t1 - t0;
    const float u = std::clamp((t - t0) / td, 0.f, 1.f);
    switch (s.interp) {
        case Interpolation::Step:
            return finish(value(k));
        case Interpolation::Linear:
            if (rotation) return slerp(normalizeQuat(value(k)), normalizeQuat(value(k + 1)), u);
            return (1.f - u) * value(k) + u * value(k + 1);
        case Interpolation::CubicSpline: {
            const float u2 = u * u, u3 = u2 * u;
            const vec4 vk = value(k), vk1 = value(k + 1);
            const vec4 bk = s.values[3 * k + 2];         // out-tangent of key k
            const vec4 ak1 = s.values[3 * (k + 1) + 0];  // in-tangent of key k + 1
            const vec4 p = (2.f * u3 - 3.f * u2 + 1.f) * vk + td * (u3 - 2.f * u2 + u) * bk +
                           (-2.f * u3 + 3.f * u2) * vk1 + td * (u3 - u2) * ak1;
            return finish(p);
        }
    }
    return finish(value(k));
}

std::vector<float> sampleWeights(const AnimationSampler& s, float t) {
    const bool cubic = s.interp == Interpolation::CubicSpline;
    const size_t n = s.times.size(), per = cubic ? 3 : 1;
    const size_t w = s.width > 0 ? static_cast<size_t>(s.width) : 0;
    std::vector<float> out(w, 0.f);
    if (n == 0 || w == 0 || s.weights.size() < n * per * w) return out;
    // Key k's value i, in-tangent (a) and out-tangent (b): the spec groups them per key.
    auto value = [&](size_t k, size_t i) { return s.weights[(k * per + (cubic ? 1 : 0)) * w + i]; };
    if (!(t > s.times.front())) {  // also NaN
        for (size_t i = 0; i < w; ++i) out[i] = value(0, i);
        return out;
    }
    if (t >= s.times.back()) {
        for (size_t i = 0; i < w; ++i) out[i] = value(n - 1, i);
        return out;
    }
    const size_t k = static_cast<size_t>(std::upper_bound(s.times.begin(), s.times.end(), t) -
                                         s.times.begin() - 1);
    const float td = s.times[k + 1] - s.times[k];
    const float u = std::clamp((t - s.times[k]) / td, 0.f, 1.f);
    for (size_t i = 0; i < w; ++i) {
        switch (s.interp) {
            case Interpolation::Step:
                out[i] = value(k, i);
                break;
            case Interpolation::Linear:
                out[i] = (1.f - u) * value(k, i) + u * value(k + 1, i);
                break;
            case Interpolation::CubicSpline: {
                const float u2 = u * u, u3 = u2 * u;
                const float bk = s.weights[(3 * k + 2) * w + i];         // out-tangent of k
                const float ak1 = s.weights[(3 * (k + 1) + 0) * w + i];  // in-tangent of k + 1
                out[i] = (2.f * u3 - 3.f * u2 + 1.f) * value(k, i) + td * (u3 - 2.f * u2 + u) * bk +
                         (-2.f * u3 + 3.f * u2) * value(k + 1, i) + td * (u3 - u2) * ak1;
                break;
            }
        }
    }
    return out;
}

void applyAnimations(SceneDesc& scene, float t, int animationIndex) {
    pose(scene, scene.nodes, t, animationIndex);
}

std::vector<NodeInstance> flattenNodesAt(const SceneDesc& scene, float t, int animationIndex) {
    SceneDesc posed;  // flattenNodes reads only nodes and rootNodes
    posed.nodes = scene.nodes;
    posed.rootNodes = scene.rootNodes;
    pose(scene, posed.nodes, t, animationIndex);
    return flattenNodes(posed);
}

std::pair<float, float> animationTimeRange(const SceneDesc& scene, int animationIndex) {
    checkAnimationIndex(scene, animationIndex);
    if (animationIndex >= 0) {
        const AnimationDesc& a = scene.animations[animationIndex];
        return {a.start, a.end};
    }
    if (scene.animations.empty()) return {0.f, 0.f};
    float lo = scene.animations[0].start, hi = scene.animations[0].end;
    for (const AnimationDesc& a : scene.animations) {
        lo = std::min(lo, a.start);
        hi = std::max(hi, a.end);
    }
    return {lo, hi};
}

std::vector<std::string> animationNames(const SceneDesc& scene) {
    std::vector<std::string> names;
    names.reserve(scene.animations.size());
    for (const AnimationDesc& a : scene.animations) names.push_back(a.name);
    return names;
}

int findAnimation(const SceneDesc& scene, const std::string& nameOrIndex) {
    const size_t n = scene.animations.size();
    if (n == 0) throw Error(describe(scene) + " has no animations");
    if (nameOrIndex.empty())
        throw Error(describe(scene) + ": empty animation name; available: " + availableList(scene));
    const bool digits =
        !nameOrIndex.empty() && std::all_of(nameOrIndex.begin(), nameOrIndex.end(),
                                            [](char c) { return c >= '0' && c <= '9'; });
    if (digits) {
        // At most 9 digits fit an int; longer strings are out of range anyway.
        if (nameOrIndex.size() <= 9) {
            const size_t i = std::stoul(nameOrIndex);
            if (i < n) return static_cast<int>(i);
        }
        throw Error(describe(scene) + ": animation index " + nameOrIndex + " out of range (" +
                    std::to_string(n) + " animation" + (n == 1 ? "" : "s") +
                    "); available: " + availableList(scene));
    }
    for (size_t i = 0; i < n; ++i)
        if (scene.animations[i].name == nameOrIndex) return static_cast<int>(i);
    throw Error(describe(scene) + ": no animation named '" + nameOrIndex +
                "'; available: " + availableList(scene) + " (give a name or an index)");
}

}  // namespace mdlc::scene
