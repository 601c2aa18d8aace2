// glTF loader, animations: node translation/rotation/scale channels and their samplers (key
// times, interpolation, output values); other channels are skipped with a warning.

#include <algorithm>
#include <cmath>
#include <map>

#include "scene/gltf/loader_internal.h"

namespace mdlc::scene::gltf_detail {
namespace {

const char* pathName(AnimPath p) {
    switch (p) {
        case AnimPath::Translation:
            return "translation";
        case AnimPath::Rotation:
            return "rotation";
        case AnimPath::Weights:
            return "weights";
        default:
            return "scale";
    }
}

}  // namespace

// --- animations ------------------------------------------------------------------------------

size_t Loader::rawChannelIndex(size_t animation, size_t channel) const {
    return animation < rawChannel_.size() && channel < rawChannel_[animation].size()
               ? rawChannel_[animation][channel]
               : channel;
}

/// Output accessor rules per spec 3.11: translation and scale FLOAT VEC3; rotation VEC4 and
/// weights SCALAR of FLOAT or normalized (UNSIGNED_)BYTE / (UNSIGNED_)SHORT.
const tinygltf::Accessor& Loader::checkOutputType(int accessor, const std::string& outPath,
                                                  OutputKind kind, const std::string& why) {
    const std::string suffix = why.empty() ? "" : " " + why;
    if (kind == OutputKind::Vec3)
        return checkAccessorType(accessor, outPath, TINYGLTF_TYPE_VEC3,
                                 {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}}, "FLOAT VEC3" + suffix);
    const bool weights = kind == OutputKind::Weights;
    return checkAccessorType(accessor, outPath, weights ? TINYGLTF_TYPE_SCALAR : TINYGLTF_TYPE_VEC4,
                             {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
                              {TINYGLTF_COMPONENT_TYPE_BYTE, true},
                              {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
                              {TINYGLTF_COMPONENT_TYPE_SHORT, true},
                              {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
                             std::string(weights ? "SCALAR" : "VEC4") +
                                 " of FLOAT or normalized BYTE, UNSIGNED_BYTE, SHORT or "
                                 "UNSIGNED_SHORT" +
                                 suffix);
}

void Loader::convertAnimations() {
    for (size_t a = 0; a < model_.animations.size(); ++a) {
        const auto& src = model_.animations[a];
        const std::string aPath = at("animations", a);
        AnimationDesc d;
        d.name = src.name;
        const size_t ns = src.samplers.size();
        std::vector<OutputKind> kinds(ns, OutputKind::Unused);
        std::vector<size_t> widths(ns, 0);              // weights samplers: the morph target count
        std::map<std::pair<int, int>, size_t> targets;  // (node, path) -> file channel
        for (size_t c = 0; c < src.channels.size(); ++c) {
            const auto& ch = src.channels[c];
            const size_t rc = rawChannelIndex(a, c);
            const std::string cPath = at(aPath + ".channels", rc);
            if (ch.sampler < 0 || static_cast<size_t>(ch.sampler) >= ns)
                fail(cPath + ".sampler", "sampler " + std::to_string(ch.sampler) +
                                             " out of range (" + count(ns, "sampler") + " in " +
                                             aPath + ")");
            // tinygltf leaves node -1 and path "" when "target" is absent or not an object.
            if (ch.target_node == -1 && ch.target_path.empty())
                fail(cPath + ".target", "missing or not a JSON object");
            const int node = ch.target_node;
            const size_t nn = out_.nodes.size();
            if (node < 0 || static_cast<size_t>(node) >= nn)
                fail(cPath + ".target.node",
                     "node " + std::to_string(node) + " out of range (" + count(nn, "node") + ")");
            AnimPath path;
            if (ch.target_path == "translation") {
                path = AnimPath::Translation;
            } else if (ch.target_path == "rotation") {
                path = AnimPath::Rotation;
            } else if (ch.target_path == "scale") {
                path = AnimPath::Scale;
            } else if (ch.target_path == "weights") {
                path = AnimPath::Weights;
            } else {
                warn(cPath + ".target.path",
                     "unknown path '" + ch.target_path + "'; channel ignored");
                continue;
            }
            if (out_.nodes[node].matrix && path != AnimPath::Weights)
                fail(cPath + ".target.node",
                     "node " + std::to_string(node) +
                         " has a matrix; an animated node must use translation, rotation "
                         "and scale instead");
            auto [it, fresh] = targets.emplace(std::make_pair(node, int(path)), rc);
            if (!fresh)
                fail(cPath + ".target", std::string("the ") + pathName(path) + " of node " +
                                            std::to_string(node) + " is already animated by " +
                                            at(aPath + ".channels", it->second));
            const OutputKind kind = path == AnimPath::Rotation  ? OutputKind::Quat
                                    : path == AnimPath::Weights ? OutputKind::Weights
                                                                : OutputKind::Vec3;
            if (path == AnimPath::Weights) {
                const int mesh = out_.nodes[node].mesh;
                const size_t targets = mesh >= 0 ? out_.meshes[mesh].morphTargets() : 0;
                if (targets == 0)
                    fail(cPath + ".target.node",
                         "node " + std::to_string(node) +
                             " has no mesh with morph targets for 'weights' to animate");
                if (widths[ch.sampler] != 0 && widths[ch.sampler] != targets)
                    fail(cPath + ".sampler",
                         at(aPath + ".samplers", ch.sampler) + " already animates " +
                             count(widths[ch.sampler], "morph target") + ", but node " +
                             std::to_string(node) + "'s mesh has " + std::to_string(targets));
                widths[ch.sampler] = targets;
            }
            checkOutputType(
                src.samplers[ch.sampler].output, at(aPath + ".samplers", ch.sampler) + ".output",
                kind,
                std::string("(") + pathName(path) + ", as animated by " + at("channels", rc) + ")");
            kinds[ch.sampler] = kind;
            d.channels.push_back({ch.sampler, node, path});
        }
        for (size_t s = 0; s < ns; ++s)
            d.samplers.push_back(
                convertSampler(src.samplers[s], at(aPath + ".samplers", s), kinds[s], widths[s]));
        for (size_t s = 0; s < ns; ++s) {
            const auto& t = d.samplers[s].times;
            d.start = s == 0 ? t.front() : std::min(d.start, t.front());
            d.end = s == 0 ? t.back() : std::max(d.end, t.back());
        }
        out_.animations.push_back(std::move(d));
    }
}

AnimationSampler Loader::convertSampler(const tinygltf::AnimationSampler& src,
                                        const std::string& sPath, OutputKind kind, size_t width) {
    AnimationSampler out;
    if (src.interpolation == "LINEAR")
        out.interp = Interpolation::Linear;
    else if (src.interpolation == "STEP")
        out.interp = Interpolation::Step;
    else if (src.interpolation == "CUBICSPLINE")
        out.interp = Interpolation::CubicSpline;
    else
        fail(sPath + ".interpolation",
             "invalid value '" + src.interpolation + "' (expected LINEAR, STEP or CUBICSPLINE)");

    const std::string inPath = sPath + ".input";
    checkUnstrided(src.input, inPath, "animation key times");
    if (const auto& in = accessorRef(src.input, inPath);
        in.minValues.empty() || in.maxValues.empty())
        warn(inPath, "accessor " + std::to_string(src.input) +
                         " has no min/max (required for animation inputs); not needed here");
    out.times = readAttribute(src.input, inPath, TINYGLTF_TYPE_SCALAR,
                              {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}}, "FLOAT SCALAR", 0);
    const auto& times = out.times;
    for (size_t k = 0; k < times.size(); ++k) {
        if (times[k] < 0.f)
            fail(inPath, "key time " + std::to_string(k) + " is negative (" +
                             std::to_string(times[k]) + ")");
        if (k > 0 && !(times[k] > times[k - 1]))
            fail(inPath, "key times must be strictly increasing, but time " + std::to_string(k) +
                             " (" + std::to_string(times[k]) + ") <= time " +
                             std::to_string(k - 1) + " (" + std::to_string(times[k - 1]) + ")");
    }

    if (out.interp == Interpolation::CubicSpline && times.size() < 2)
        warn(inPath, "a CUBICSPLINE sampler needs at least 2 keys; its one key is held");
    const std::string outPath = sPath + ".output";
    checkUnstrided(src.output, outPath, "animation output values");
    if (kind == OutputKind::Unused) {
        accessorRef(src.output, outPath);  // in range even when no channel uses it
        return out;
    }
    const bool cubic = out.interp == Interpolation::CubicSpline;
    const size_t keys = times.size(), per = cubic ? 3 : 1;
    const auto& acc = checkOutputType(src.output, outPath, kind, "");
    const bool weights = kind == OutputKind::Weights;
    const size_t w = weights ? width : 1;
    if (acc.count != keys * per * w)
        fail(outPath,
             "accessor " + std::to_string(src.output) + " has " + count(acc.count, "element") +
                 ", expected " + std::to_string(keys * per * w) +
                 (weights ? " (" + count(w, "morph target") + " × " + count(keys, "key") +
                                (cubic ? " × 3 for CUBICSPLINE: in-tangents, values, "
                                         "out-tangents; "
                                       : "; ")
                          : std::string(cubic ? " (3 per key for CUBICSPLINE: in-tangent, value, "
                                                "out-tangent; "
                                              : " (one per key; ") +
                                count(keys, "key") + " ") +
                 "in accessor " + std::to_string(src.input) + ")");
    if (weights) {
        out.weights = readAttribute(src.output, outPath, TINYGLTF_TYPE_SCALAR,
                                    {{acc.componentType, acc.normalized}}, "", 0);
        out.width = static_cast<int>(w);
        return out;
    }
    const int nc = kind == OutputKind::Quat ? 4 : 3;
    std::vector<float> v = readAttribute(
        src.output, outPath, kind == OutputKind::Quat ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
        {{acc.componentType, acc.normalized}}, "", 0);
    out.values.resize(acc.count);
    for (size_t e = 0; e < acc.count; ++e)
        out.values[e] =
            vec4(v[e * nc], v[e * nc + 1], v[e * nc + 2], nc == 4 ? v[e * nc + 3] : 0.f);
    if (kind == OutputKind::Quat) {
        // Key values (not CUBICSPLINE tangents) must be unit quaternions: normalise them,
        // warning once when some are clearly off (quantised keys are within ~0.01).
        size_t off = 0;
        float worst = 1.f;
        for (size_t k = 0; k < keys; ++k) {
            vec4& q = out.values[k * per + (cubic ? 1 : 0)];
            const float len = glm::length(q);
            if (!(len > 1e-6f))
                fail(outPath, "rotation key " + std::to_string(k) +
                                  " is a zero quaternion (length " + std::to_string(len) + ")");
            if (std::abs(len - 1.f) > 0.01f) {
                ++off;
                if (std::abs(len - 1.f) > std::abs(worst - 1.f)) worst = len;
            }
            q /= len;
        }
        if (off)
            warn(outPath, std::to_string(off) + " of " + count(keys, "rotation key") +
                              (off == 1 ? " is" : " are") + " not unit length (furthest: length " +
                              std::to_string(worst) + "); normalised");
    }
    return out;
}

}  // namespace mdlc::scene::gltf_detail
