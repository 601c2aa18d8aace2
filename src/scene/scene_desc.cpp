#include "scene/scene_desc.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtx/quaternion.hpp>

namespace mdlc::scene {

mat4 NodeDesc::localMatrix() const {
    if (matrix) return *matrix;
    mat4 t = glm::translate(mat4(1.f), translation);
    mat4 r = glm::mat4_cast(rotation);
    mat4 s = glm::scale(mat4(1.f), scale);
    return t * r * s;
}

std::vector<NodeInstance> flattenNodes(const SceneDesc& scene) {
    std::vector<NodeInstance> out;
    // Iterative DFS; the loader guarantees the hierarchy is a forest (no cycles, one parent).
    std::vector<NodeInstance> stack;
    for (auto it = scene.rootNodes.rbegin(); it != scene.rootNodes.rend(); ++it)
        stack.push_back({*it, scene.nodes[*it].localMatrix()});
    while (!stack.empty()) {
        NodeInstance cur = std::move(stack.back());
        stack.pop_back();
        cur.weights = scene.nodes[cur.node].weights;
        const auto& children = scene.nodes[cur.node].children;
        for (auto it = children.rbegin(); it != children.rend(); ++it)
            stack.push_back({*it, cur.world * scene.nodes[*it].localMatrix()});
        out.push_back(std::move(cur));
    }
    return out;
}

}  // namespace mdlc::scene
