#pragma once
// The render camera: a glTF camera (or a default one framing the scene) resolved to world space,
// generating primary rays for film positions in pixel units.

#include <string>
#include <variant>
#include <vector>

#include "core/math.h"
#include "render/embree_accel.h"
#include "scene/scene_desc.h"

namespace mdlc::render {

struct Camera {
    std::string name;
    mat4 cameraToWorld{1.f};  ///< rigid (scale removed): camera looks down -Z, +Y up
    bool orthographic = false;
    float tanHalfFovY = 0.4f;  ///< perspective
    float ymag = 1.f;          ///< orthographic half height
    float aspect = 1.f;        ///< width / height of the image being rendered
    int width = 1, height = 1;
    float lensRadius = 0.f;     ///< thin lens (0 = pinhole)
    float focusDistance = 1.f;  ///< along -Z, scene units
    int node = -1;              ///< the camera's node (-1 for the default camera)
    /// Motion blur: the camera's rigid transform at each time instant (empty = static). Ray
    /// time k/(K − 1) selects instant k, matching RenderScene::rayTime.
    std::vector<mat4> instantToWorld;

    /// Primary ray through film position (px, py) in pixel units ([0,W)×[0,H), y down).
    /// lens in [0,1)² is mapped to the aperture disk (ignored for a pinhole).
    Ray generateRay(const vec2& film, const vec2& lens, float time) const;
    vec3 position() const { return vec3(cameraToWorld[3]); }
};

/// Options that pick and shape the camera.
struct CameraOptions {
    std::string select;  ///< camera name or index; empty = the first camera node in the scene
    /// Image size; 0 = derived by resolveCamera from the other side and the camera's aspect
    /// ratio (4:3 without one), 512 wide when both are 0.
    int width = 0, height = 0;
    float lensRadius = 0.f;
    float focusDistance = 0.f;  ///< 0 = distance to the scene centre
};

/// Resolves the camera at its node's world transform. Throws mdlc::Error for an unknown name or
/// index (listing the available cameras). Without any camera in the scene, a perspective camera
/// on the +Z side of the bounds looks at their centre and frames them.
Camera resolveCamera(const scene::SceneDesc& scene, const Bounds3& sceneBounds,
                     const CameraOptions& opts);
/// The same with the scene posed by `pose` (scene::flattenNodesAt: the frame time's nodes).
Camera resolveCamera(const scene::SceneDesc& scene, const std::vector<scene::NodeInstance>& pose,
                     const Bounds3& sceneBounds, const CameraOptions& opts);

/// Gives an animated camera its transform at each instant (instantPoses as for
/// RenderScene::build). A camera that does not move stays static.
void setCameraMotion(Camera& camera,
                     const std::vector<std::vector<scene::NodeInstance>>& instantPoses);

}  // namespace mdlc::render
