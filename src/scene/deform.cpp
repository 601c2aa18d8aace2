#include "scene/deform.h"

#include <cmath>

#include "scene/mesh_attributes.h"

namespace mdlc::scene {
namespace {

vec3 unitOr(const vec3& v, const vec3& fallback) {
    const float l = glm::length(v);
    return l > 0.f && std::isfinite(l) ? v / l : fallback;
}

/// Flat normals of a triangle list whose triangles own their vertices (makeFlatNormals).
void flatNormalsOf(const PrimitiveDesc& prim, DeformedVertices& v) {
    for (size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
        const uint32_t a = prim.indices[t], b = prim.indices[t + 1], c = prim.indices[t + 2];
        const vec3 n =
            unitOr(glm::cross(v.positions[b] - v.positions[a], v.positions[c] - v.positions[a]),
                   vec3(0.f, 0.f, 1.f));
        v.normals[a] = v.normals[b] = v.normals[c] = n;
    }
}

}  // namespace

std::vector<mat4> nodeWorlds(const SceneDesc& scene, const std::vector<NodeInstance>& instances) {
    const size_t n = scene.nodes.size();
    std::vector<mat4> worlds(n);
    std::vector<uint8_t> known(n, 0);
    for (const NodeInstance& i : instances) {
        worlds[i.node] = i.world;
        known[i.node] = 1;
    }
    if (instances.size() == n) return worlds;
    std::vector<int> parent(n, -1);
    for (size_t p = 0; p < n; ++p)
        for (int c : scene.nodes[p].children) parent[c] = static_cast<int>(p);
    // Rest pose of the nodes the instances do not reach, root first (the loader guarantees a
    // forest, so each chain ends).
    for (size_t i = 0; i < n; ++i) {
        if (known[i]) continue;
        std::vector<int> chain;
        for (int v = static_cast<int>(i); v >= 0 && !known[v]; v = parent[v]) chain.push_back(v);
        const int top = parent[chain.back()];
        mat4 w = top >= 0 ? worlds[top] : mat4(1.f);
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
            w = w * scene.nodes[*it].localMatrix();
            worlds[*it] = w;
            known[*it] = 1;
        }
    }
    return worlds;
}

std::vector<mat4> jointMatrices(const SkinDesc& skin, const std::vector<mat4>& worlds) {
    std::vector<mat4> m(skin.joints.size());
    for (size_t j = 0; j < m.size(); ++j)
        m[j] = worlds[skin.joints[j]] * skin.inverseBindMatrices[j];
    return m;
}

std::span<const float> morphWeights(const NodeInstance& instance, const MeshDesc& mesh) {
    return instance.weights.empty() ? std::span<const float>(mesh.weights)
                                    : std::span<const float>(instance.weights);
}

void morphPrimitive(const PrimitiveDesc& prim, std::span<const float> weights,
                    DeformedVertices& out) {
    out.positions = prim.positions;
    out.normals = prim.normals;
    out.tangents = prim.tangents;
    const size_t nv = out.positions.size();
    const bool given = prim.normals.size() == nv;  // hand-built descriptions may have none
    if (!given) out.normals.assign(nv, vec3(0.f));
    bool any = false;
    for (size_t k = 0; k < prim.targets.size() && k < weights.size(); ++k) {
        const float w = weights[k];
        if (w == 0.f) continue;
        any = true;
        const auto& t = prim.targets[k];
        if (!t.positions.empty())
            for (size_t i = 0; i < nv; ++i) out.positions[i] += w * t.positions[i];
        if (!t.normals.empty())
            for (size_t i = 0; i < nv; ++i) out.normals[i] += w * t.normals[i];
        if (!t.tangents.empty() && out.tangents.size() == nv)
            for (size_t i = 0; i < nv; ++i) out.tangents[i] += vec4(w * t.tangents[i], 0.f);
    }
    if (!given) out.normals = computeSmoothNormals(out.positions, prim.indices);
    if (!any) return;
    if (given && prim.flatNormals)
        flatNormalsOf(prim, out);
    else if (given)
        for (size_t i = 0; i < nv; ++i) out.normals[i] = unitOr(out.normals[i], prim.normals[i]);
    for (size_t i = 0; i < out.tangents.size(); ++i)
        out.tangents[i] =
            vec4(unitOr(vec3(out.tangents[i]), vec3(prim.tangents[i])), prim.tangents[i].w);
}

void skinVertices(const PrimitiveDesc& prim, const std::vector<mat4>& joints, DeformedVertices& v) {
    const size_t nv = v.positions.size(), per = 4 * static_cast<size_t>(prim.jointSets);
    const bool tangents = v.tangents.size() == nv;
    for (size_t i = 0; i < nv; ++i) {
        mat4 m(0.f);
        for (size_t c = 0; c < per; ++c) {
            const float w = prim.weights[i * per + c];
            if (w != 0.f) m += w * joints[prim.joints[i * per + c]];
        }
        v.positions[i] = vec3(m * vec4(v.positions[i], 1.f));
        // Normals by the inverse transpose of the linear part: its columns are the cross
        // products of A's columns over det(A).
        const glm::mat3 a(m);
        const float det = glm::determinant(a);
        const vec3 n = v.normals[i];
        const vec3 sn = glm::cross(a[1], a[2]) * n.x + glm::cross(a[2], a[0]) * n.y +
                        glm::cross(a[0], a[1]) * n.z;
        v.normals[i] = unitOr(det < 0.f ? -sn : sn, n);
        if (tangents) {
            const vec4 t = v.tangents[i];
            v.tangents[i] = vec4(unitOr(a * vec3(t), vec3(t)), t.w);
        }
    }
    if (prim.flatNormals) flatNormalsOf(prim, v);
}

}  // namespace mdlc::scene
