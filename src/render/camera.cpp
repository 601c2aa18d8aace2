#include "render/camera.h"

#include <charconv>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"

namespace mdlc::render {

Ray Camera::generateRay(const vec2& film, const vec2& lens, float time) const {
    // Film position -> normalised screen coordinates in [-1, 1] (y up).
    float sx = 2.f * film.x / static_cast<float>(width) - 1.f;
    float sy = 1.f - 2.f * film.y / static_cast<float>(height);
    vec3 org, dir;
    if (orthographic) {
        org = vec3(sx * ymag * aspect, sy * ymag, 0.f);
        dir = vec3(0.f, 0.f, -1.f);
    } else {
        org = vec3(0.f);
        dir = glm::normalize(vec3(sx * tanHalfFovY * aspect, sy * tanHalfFovY, -1.f));
        if (lensRadius > 0.f) {
            // Thin lens: all rays through the film point meet on the plane z = -focusDistance.
            // Concentric disk mapping (Shirley-Chiu) keeps the lens samples stratified.
            vec2 o = 2.f * lens - vec2(1.f);
            vec2 d(0.f);
            if (o.x != 0.f || o.y != 0.f) {
                float r, theta;
                if (std::abs(o.x) > std::abs(o.y)) {
                    r = o.x;
                    theta = (kPi / 4.f) * (o.y / o.x);
                } else {
                    r = o.y;
                    theta = kPi / 2.f - (kPi / 4.f) * (o.x / o.y);
                }
                d = r * vec2(std::cos(theta), std::sin(theta));
            }
            vec3 focus = dir * (focusDistance / -dir.z);
            org = vec3(d * lensRadius, 0.f);
            dir = glm::normalize(focus - org);
        }
    }
    const mat4* m = &cameraToWorld;
    if (!instantToWorld.empty()) {
        const int n = static_cast<int>(instantToWorld.size());
        int k = n > 1 ? static_cast<int>(std::lround(time * float(n - 1))) : 0;
        m = &instantToWorld[static_cast<size_t>(std::clamp(k, 0, n - 1))];
    }
    Ray r;
    r.org = vec3(*m * vec4(org, 1.f));
    r.dir = glm::normalize(vec3(*m * vec4(dir, 0.f)));
    r.tnear = 0.f;
    r.tfar = kInf;
    r.time = time;
    return r;
}

namespace {
/// Removes scale and shear from a node's world matrix, keeping its rotation and translation.
mat4 rigid(const mat4& m) {
    vec3 x = glm::normalize(vec3(m[0]));
    vec3 y = vec3(m[1]);
    y = glm::normalize(y - glm::dot(y, x) * x);
    vec3 z = glm::cross(x, y);
    if (glm::dot(z, vec3(m[2])) < 0.f) z = -z;
    mat4 r(1.f);
    r[0] = vec4(x, 0.f);
    r[1] = vec4(y, 0.f);
    r[2] = vec4(z, 0.f);
    r[3] = m[3];
    return r;
}
}  // namespace

Camera resolveCamera(const scene::SceneDesc& scene, const Bounds3& bounds,
                     const CameraOptions& opts) {
    return resolveCamera(scene, scene::flattenNodes(scene), bounds, opts);
}

Camera resolveCamera(const scene::SceneDesc& scene,
                     const std::vector<scene::NodeInstance>& instances, const Bounds3& bounds,
                     const CameraOptions& opts) {
    // Camera nodes in hierarchy order.
    std::vector<scene::NodeInstance> camNodes;
    for (const auto& inst : instances)
        if (scene.nodes[inst.node].camera >= 0) camNodes.push_back(inst);

    Camera cam;
    const scene::NodeInstance* chosen = nullptr;
    if (!opts.select.empty()) {
        int index = -1;
        auto [ptr, ec] =
            std::from_chars(opts.select.data(), opts.select.data() + opts.select.size(), index);
        bool isIndex = ec == std::errc() && ptr == opts.select.data() + opts.select.size();
        for (const auto& inst : camNodes) {
            int ci = scene.nodes[inst.node].camera;
            if ((isIndex && ci == index) || scene.cameras[ci].name == opts.select ||
                scene.nodes[inst.node].name == opts.select) {
                chosen = &inst;
                break;
            }
        }
        if (!chosen) {
            std::string list;
            for (const auto& inst : camNodes) {
                int ci = scene.nodes[inst.node].camera;
                list += (list.empty() ? "" : ", ") + std::to_string(ci) + " \"" +
                        scene.cameras[ci].name + "\"";
            }
            throw Error(
                scene.sourceFile + ": --camera " + opts.select +
                ": no such camera in the scene (cameras: " + (list.empty() ? "none" : list) + ")");
        }
    } else if (!camNodes.empty()) {
        chosen = &camNodes.front();
    }

    std::optional<float> cameraAspect;
    if (chosen) {
        const auto& desc = scene.cameras[scene.nodes[chosen->node].camera];
        cam.name = desc.name;
        cam.node = chosen->node;
        cam.cameraToWorld = rigid(chosen->world);
        if (auto* p = std::get_if<scene::PerspectiveCamera>(&desc.projection)) {
            cam.tanHalfFovY = std::tan(0.5f * p->yfov);
            cameraAspect = p->aspectRatio;
        } else {
            const auto& o = std::get<scene::OrthographicCamera>(desc.projection);
            cam.orthographic = true;
            cam.ymag = o.ymag;
            cameraAspect = o.xmag / o.ymag;
        }
    } else {
        // Default: look along -Z at the bounds' centre from far enough to see the bounding sphere.
        cam.name = "default";
        float yfov = 0.8f;
        cam.tanHalfFovY = std::tan(0.5f * yfov);
        vec3 c = bounds.empty() ? vec3(0.f) : bounds.center();
        float r = bounds.empty() ? 1.f : std::max(1e-3f, 0.5f * bounds.diagonal());
        float dist = r / std::sin(0.5f * yfov) * 1.05f;
        cam.cameraToWorld = glm::translate(mat4(1.f), c + vec3(0.f, 0.f, dist));
    }

    // Image size: explicit, or derived from one side and the camera's aspect ratio.
    float aspect = cameraAspect.value_or(4.f / 3.f);
    int w = opts.width, h = opts.height;
    if (w <= 0 && h <= 0) w = 512;
    if (w <= 0) w = std::max(1, static_cast<int>(std::lround(h * aspect)));
    if (h <= 0) h = std::max(1, static_cast<int>(std::lround(w / aspect)));
    cam.width = w;
    cam.height = h;
    cam.aspect = static_cast<float>(w) / static_cast<float>(h);
    cam.lensRadius = opts.lensRadius;
    cam.focusDistance = opts.focusDistance;
    if (cam.focusDistance <= 0.f) {
        vec3 c = bounds.empty() ? vec3(0.f) : bounds.center();
        cam.focusDistance = std::max(1e-3f, glm::length(c - cam.position()));
    }
    return cam;
}

void setCameraMotion(Camera& camera,
                     const std::vector<std::vector<scene::NodeInstance>>& instantPoses) {
    camera.instantToWorld.clear();
    if (camera.node < 0 || instantPoses.size() < 2) return;
    std::vector<mat4> m;
    for (const auto& pose : instantPoses)
        for (const auto& inst : pose)
            if (inst.node == camera.node) {
                m.push_back(rigid(inst.world));
                break;
            }
    if (m.size() != instantPoses.size()) return;
    bool moves = false;
    for (const auto& x : m) moves = moves || x != m.front();
    if (moves) camera.instantToWorld = std::move(m);
}

}  // namespace mdlc::render
