// glTF loader, cameras, lights, nodes, scenes: camera projections, KHR_lights_punctual lights,
// the node forest (no node with two parents, no cycle) with its transforms, and the chosen
// scene's roots.

#include <cmath>
#include <cstdint>
#include <set>

#include "scene/gltf/loader_internal.h"

namespace mdlc::scene::gltf_detail {

// --- cameras, lights, nodes, scenes ----------------------------------------------------------

void Loader::convertCameras() {
    for (size_t i = 0; i < model_.cameras.size(); ++i) {
        const auto& c = model_.cameras[i];
        const std::string path = at("cameras", i);
        CameraDesc d;
        d.name = c.name;
        if (c.type == "perspective") {
            const auto& pc = c.perspective;
            const std::string pp = path + ".perspective";
            if (!std::isfinite(pc.yfov) || pc.yfov <= 0.0 || pc.yfov >= kPi)
                fail(pp + ".yfov", "must be in (0, pi), got " + std::to_string(pc.yfov));
            if (!std::isfinite(pc.znear) || pc.znear <= 0.0)
                fail(pp + ".znear", "must be > 0, got " + std::to_string(pc.znear));
            if (!std::isfinite(pc.aspectRatio) || pc.aspectRatio < 0.0)
                fail(pp + ".aspectRatio", "must be > 0");
            PerspectiveCamera p;
            p.yfov = float(pc.yfov);
            p.znear = float(pc.znear);
            if (pc.aspectRatio > 0.0) p.aspectRatio = float(pc.aspectRatio);
            d.projection = p;
        } else {  // tinygltf accepts only "perspective" and "orthographic"
            const auto& oc = c.orthographic;
            const std::string op = path + ".orthographic";
            OrthographicCamera o;
            auto mag = [&](double v, const std::string& p) {
                if (!std::isfinite(v) || v == 0.0) fail(p, "must be a non-zero number");
                if (v < 0.0) warn(p, "negative; its absolute value is used");
                return float(std::abs(v));
            };
            o.xmag = mag(oc.xmag, op + ".xmag");
            o.ymag = mag(oc.ymag, op + ".ymag");
            d.projection = o;
        }
        out_.cameras.push_back(std::move(d));
    }
}

void Loader::convertLights() {
    for (size_t i = 0; i < model_.lights.size(); ++i) {
        const auto& l = model_.lights[i];
        const std::string path = at("extensions.KHR_lights_punctual.lights", i);
        PunctualLightDesc d;
        d.name = l.name;
        if (l.type == "point")
            d.type = PunctualType::Point;
        else if (l.type == "spot")
            d.type = PunctualType::Spot;
        else if (l.type == "directional")
            d.type = PunctualType::Directional;
        else
            fail(path + ".type", "invalid light type '" + l.type + "'");
        if (!l.color.empty()) {
            if (l.color.size() != 3 || !finiteAll(l.color))
                fail(path + ".color", "expected 3 numbers");
            d.color = Rgb(float(l.color[0]), float(l.color[1]), float(l.color[2]));
            if (d.color.r < 0.f || d.color.g < 0.f || d.color.b < 0.f)
                fail(path + ".color", "must not be negative");
        }
        if (!std::isfinite(l.intensity) || l.intensity < 0.0)
            fail(path + ".intensity", "must be a finite number >= 0");
        d.intensity = float(l.intensity);
        if (!std::isfinite(l.range) || l.range < 0.0) fail(path + ".range", "must be > 0");
        // tinygltf stores an absent range as 0, which is not a legal range either.
        if (l.range > 0.0 && d.type != PunctualType::Directional) d.range = float(l.range);
        if (d.type == PunctualType::Spot) {
            const std::string sp = path + ".spot";
            double inner = l.spot.innerConeAngle, outer = l.spot.outerConeAngle;
            if (!std::isfinite(outer) || outer <= 0.0 || outer > kPi / 2 + 1e-6)
                fail(sp + ".outerConeAngle", "must be in (0, pi/2]");
            if (!std::isfinite(inner) || inner < 0.0) fail(sp + ".innerConeAngle", "must be >= 0");
            if (inner >= outer) {
                // Exporters write inner == outer for hard-edged spots; keep a tiny falloff
                // band so the smoothstep between the cones never divides by zero.
                warn(sp + ".innerConeAngle", "not less than outerConeAngle; clamped");
                inner = outer * 0.999;
            }
            d.innerConeAngle = float(inner);
            d.outerConeAngle = float(outer);
        }
        out_.lights.push_back(std::move(d));
    }
}

void Loader::convertNodes() {
    const size_t n = model_.nodes.size();
    std::vector<int> parent(n, -1);
    out_.nodes.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const auto& src = model_.nodes[i];
        const std::string path = at("nodes", i);
        NodeDesc& d = out_.nodes[i];
        d.name = src.name;
        auto index = [&](int v, size_t size, const std::string& p, const char* what) {
            if (v < -1 || v >= static_cast<int>(size))
                fail(p, std::string(what) + " " + std::to_string(v) + " out of range (" +
                            count(size, what) + ")");
            return v;
        };
        d.mesh = index(src.mesh, model_.meshes.size(), path + ".mesh", "mesh");
        d.camera = index(src.camera, model_.cameras.size(), path + ".camera", "camera");
        if (auto it = src.extensions.find("KHR_lights_punctual"); it != src.extensions.end()) {
            const std::string lp = path + ".extensions.KHR_lights_punctual.light";
            const auto& ext = it->second;
            if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsInt())
                fail(lp, "missing or not an integer");
            d.light = ext.Get("light").GetNumberAsInt();
            if (d.light < 0) fail(lp, "must not be negative");
            index(d.light, model_.lights.size(), lp, "light");
        }
        for (size_t k = 0; k < src.children.size(); ++k) {
            const int c = src.children[k];
            const std::string cp = at(path + ".children", k);
            if (c < 0 || static_cast<size_t>(c) >= n)
                fail(cp, "node " + std::to_string(c) + " out of range (" + count(n, "node") + ")");
            if (static_cast<size_t>(c) == i) fail(cp, "a node cannot be its own child");
            if (parent[c] >= 0)
                fail(cp, "node " + std::to_string(c) + " already has parent " +
                             at("nodes", parent[c]) + " (a node has at most one parent)");
            parent[c] = static_cast<int>(i);
            d.children.push_back(c);
        }
        convertTransform(src, path, d);
        if (!src.weights.empty()) {
            const size_t targets = d.mesh >= 0 ? out_.meshes[d.mesh].morphTargets() : 0;
            if (src.weights.size() != targets)
                fail(path + ".weights",
                     count(src.weights.size(), "weight") + " for " +
                         count(targets, "morph target") +
                         (d.mesh >= 0 ? " of " + at("meshes", d.mesh) : std::string(" (no mesh)")) +
                         " (one weight per target)");
            if (!finiteAll(src.weights)) fail(path + ".weights", "weights must be finite");
            for (double w : src.weights) d.weights.push_back(float(w));
        }
    }
    // With at most one parent per node, the graph has a cycle iff some parent chain loops.
    std::vector<uint8_t> state(n, 0);  // 0 unvisited, 1 on the current chain, 2 known acyclic
    for (size_t i = 0; i < n; ++i) {
        std::vector<size_t> chain;
        int v = static_cast<int>(i);
        while (v >= 0 && state[v] == 0) {
            state[v] = 1;
            chain.push_back(v);
            v = parent[v];
        }
        if (v >= 0 && state[v] == 1)
            fail(at("nodes", v) + ".children",
                 "the node hierarchy has a cycle through " + at("nodes", v));
        for (size_t c : chain) state[c] = 2;
    }
    parent_ = std::move(parent);
}

void Loader::convertTransform(const tinygltf::Node& src, const std::string& path, NodeDesc& d) {
    auto check = [&](const std::vector<double>& v, size_t size, const char* name) {
        if (v.empty()) return false;
        if (v.size() != size || !finiteAll(v))
            fail(path + "." + name, "expected " + std::to_string(size) + " finite numbers");
        return true;
    };
    if (check(src.matrix, 16, "matrix")) {
        mat4 m;
        for (int c = 0; c < 4; ++c)  // glTF matrices are column-major, as glm's
            for (int r = 0; r < 4; ++r) m[c][r] = float(src.matrix[c * 4 + r]);
        // It must be decomposable to TRS. A projective last row would break every ray and
        // normal transform (error); rounding noise in it (exporters print 1e-17) is removed;
        // shear renders as given (warning).
        constexpr float kEps = 1e-6f;
        if (std::abs(m[0][3]) > kEps || std::abs(m[1][3]) > kEps || std::abs(m[2][3]) > kEps ||
            std::abs(m[3][3] - 1.f) > kEps)
            fail(path + ".matrix", "the last row must be (0, 0, 0, 1): a node transform is affine");
        m[0][3] = m[1][3] = m[2][3] = 0.f;
        m[3][3] = 1.f;
        bool shear = false;
        for (int a = 0; a < 3; ++a)
            for (int b = a + 1; b < 3; ++b) {
                const vec3 ca(m[a]), cb(m[b]);
                const float la = glm::length(ca), lb = glm::length(cb);
                shear |= la > 0.f && lb > 0.f && std::abs(glm::dot(ca, cb)) > 1e-3f * la * lb;
            }
        if (shear)
            warn(path + ".matrix",
                 "has shear (not decomposable to translation, rotation and scale); used as "
                 "given");
        d.matrix = m;
        return;
    }
    if (check(src.translation, 3, "translation"))
        d.translation = vec3(src.translation[0], src.translation[1], src.translation[2]);
    if (check(src.rotation, 4, "rotation")) {
        glm::quat q(float(src.rotation[3]), float(src.rotation[0]), float(src.rotation[1]),
                    float(src.rotation[2]));  // glTF [x, y, z, w]
        float len = glm::length(q);
        if (!(len > 1e-12f)) fail(path + ".rotation", "zero quaternion");
        if (std::abs(len - 1.f) > 0.01f)  // quantised quaternions are within that
            warn(path + ".rotation",
                 "not a unit quaternion (length " + std::to_string(len) + "); normalised");
        d.rotation = q / len;
    }
    if (check(src.scale, 3, "scale")) d.scale = vec3(src.scale[0], src.scale[1], src.scale[2]);
}

void Loader::checkSceneRoots(size_t scene, bool chosen) {
    const std::string path = at("scenes", scene);
    const auto& roots = model_.scenes[scene].nodes;
    std::set<int> seen;
    for (size_t k = 0; k < roots.size(); ++k) {
        const int r = roots[k];
        const std::string rp = at(path + ".nodes", k);
        if (r < 0 || static_cast<size_t>(r) >= model_.nodes.size())
            fail(rp, "node " + std::to_string(r) + " out of range (" +
                         count(model_.nodes.size(), "node") + ")");
        if (parent_[r] >= 0)
            fail(rp, "node " + std::to_string(r) + " is a child of " + at("nodes", parent_[r]) +
                         ", not a root");
        if (!seen.insert(r).second) fail(rp, "node " + std::to_string(r) + " listed twice");
        if (chosen) out_.rootNodes.push_back(r);
    }
}

void Loader::chooseScene() {
    const size_t ns = model_.scenes.size();
    int s;
    if (opts_.sceneIndex >= 0) {
        if (static_cast<size_t>(opts_.sceneIndex) >= ns)
            fail(at("scenes", opts_.sceneIndex), "scene index " + std::to_string(opts_.sceneIndex) +
                                                     " out of range (" + count(ns, "scene") + ")");
        s = opts_.sceneIndex;
    } else if (opts_.sceneIndex < -1) {
        fail("", "invalid scene index " + std::to_string(opts_.sceneIndex));
    } else if (model_.defaultScene >= 0) {
        if (static_cast<size_t>(model_.defaultScene) >= ns)
            fail("scene", "scene " + std::to_string(model_.defaultScene) + " out of range (" +
                              count(ns, "scene") + ")");
        s = model_.defaultScene;
    } else {
        if (ns == 0) fail("scenes", "the file has no scenes; nothing to render");
        s = 0;
    }
    // Every scene's roots are checked (the other scenes are not rendered, but a broken one
    // is a broken file); the chosen one's become rootNodes.
    for (size_t k = 0; k < ns; ++k) checkSceneRoots(k, static_cast<int>(k) == s);
    const std::string path = at("scenes", s);
    bool hasContent = false;
    for (const auto& inst : flattenNodes(out_)) {
        const NodeDesc& nd = out_.nodes[inst.node];
        if (nd.light >= 0 || (nd.mesh >= 0 && !out_.meshes[nd.mesh].primitives.empty())) {
            hasContent = true;
            break;
        }
    }
    if (!hasContent)
        fail(path, "the scene has no triangle meshes and no lights; nothing to render");
}

}  // namespace mdlc::scene::gltf_detail
