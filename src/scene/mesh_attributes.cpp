#include "scene/mesh_attributes.h"

#include <cmath>
#include <type_traits>

namespace mdlc::scene {

std::vector<uint32_t> stripToTriangles(const std::vector<uint32_t>& strip) {
    std::vector<uint32_t> out;
    if (strip.size() < 3) return out;
    out.reserve((strip.size() - 2) * 3);
    for (size_t i = 0; i + 2 < strip.size(); ++i) {
        out.push_back(strip[i]);
        out.push_back(strip[i + 1 + i % 2]);
        out.push_back(strip[i + 2 - i % 2]);
    }
    return out;
}

std::vector<uint32_t> fanToTriangles(const std::vector<uint32_t>& fan) {
    std::vector<uint32_t> out;
    if (fan.size() < 3) return out;
    out.reserve((fan.size() - 2) * 3);
    for (size_t i = 0; i + 2 < fan.size(); ++i) {
        out.push_back(fan[i + 1]);
        out.push_back(fan[i + 2]);
        out.push_back(fan[0]);
    }
    return out;
}

std::vector<vec3> computeSmoothNormals(const std::vector<vec3>& positions,
                                       const std::vector<uint32_t>& indices) {
    std::vector<vec3> acc(positions.size(), vec3(0.f));
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        uint32_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
        // The unnormalized cross product has length 2 * area: area weighting for free.
        vec3 n = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
        acc[a] += n;
        acc[b] += n;
        acc[c] += n;
    }
    for (vec3& n : acc) {
        float len = glm::length(n);
        n = (len > 0.f && std::isfinite(len)) ? n / len : vec3(0.f, 0.f, 1.f);
    }
    return acc;
}

void makeFlatNormals(PrimitiveDesc& prim) {
    const size_t nIdx = prim.indices.size();
    std::vector<vec3> pos(nIdx), nrm(nIdx);
    std::vector<vec2> uv(prim.uvs.empty() ? 0 : nIdx);
    std::vector<vec4> tan(prim.tangents.empty() ? 0 : nIdx);
    for (size_t t = 0; t + 2 < nIdx; t += 3) {
        for (int k = 0; k < 3; ++k) {
            uint32_t v = prim.indices[t + k];
            pos[t + k] = prim.positions[v];
            if (!uv.empty()) uv[t + k] = prim.uvs[v];
            if (!tan.empty()) tan[t + k] = prim.tangents[v];
        }
        vec3 n = glm::cross(pos[t + 1] - pos[t], pos[t + 2] - pos[t]);
        float len = glm::length(n);
        n = (len > 0.f && std::isfinite(len)) ? n / len : vec3(0.f, 0.f, 1.f);
        nrm[t] = nrm[t + 1] = nrm[t + 2] = n;
    }
    // Skin influences and morph displacements follow their vertices.
    auto expand = [&](auto& v, size_t per) {
        if (v.empty()) return;
        std::remove_reference_t<decltype(v)> e(nIdx * per);
        for (size_t i = 0; i < nIdx; ++i)
            for (size_t c = 0; c < per; ++c) e[i * per + c] = v[prim.indices[i] * per + c];
        v = std::move(e);
    };
    const size_t influences = 4 * static_cast<size_t>(prim.jointSets);
    expand(prim.joints, influences);
    expand(prim.weights, influences);
    for (auto& t : prim.targets) {
        expand(t.positions, 1);
        expand(t.normals, 1);
        expand(t.tangents, 1);
    }
    prim.positions = std::move(pos);
    prim.normals = std::move(nrm);
    prim.uvs = std::move(uv);
    prim.tangents = std::move(tan);
    prim.flatNormals = true;
    for (size_t i = 0; i < nIdx; ++i) prim.indices[i] = static_cast<uint32_t>(i);
}

namespace {
float cornerAngle(const vec3& e1, const vec3& e2) {
    float l1 = glm::length(e1), l2 = glm::length(e2);
    if (!(l1 > 0.f) || !(l2 > 0.f)) return 0.f;
    return std::acos(std::clamp(glm::dot(e1, e2) / (l1 * l2), -1.f, 1.f));
}
}  // namespace

void computeTangents(PrimitiveDesc& prim) {
    const size_t nv = prim.positions.size();
    std::vector<vec3> tAcc(nv, vec3(0.f)), bAcc(nv, vec3(0.f));
    const auto& P = prim.positions;
    const auto& UV = prim.uvs;
    for (size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
        uint32_t v[3] = {prim.indices[t], prim.indices[t + 1], prim.indices[t + 2]};
        vec3 e1 = P[v[1]] - P[v[0]], e2 = P[v[2]] - P[v[0]];
        vec2 d1 = UV[v[1]] - UV[v[0]], d2 = UV[v[2]] - UV[v[0]];
        float det = d1.x * d2.y - d2.x * d1.y;
        if (!(std::abs(det) > 0.f) || !std::isfinite(det)) continue;
        float r = 1.f / det;
        vec3 dPdu = (e1 * d2.y - e2 * d1.y) * r;
        vec3 dPdv = (e2 * d1.x - e1 * d2.x) * r;
        float lu = glm::length(dPdu), lv = glm::length(dPdv);
        if (!(lu > 0.f) || !(lv > 0.f) || !std::isfinite(lu) || !std::isfinite(lv)) continue;
        // Normalized per-triangle directions weighted by corner angle (as MikkTSpace does), so
        // neither triangle size nor UV scale biases a shared vertex.
        vec3 tu = dPdu / lu, bv = -dPdv / lv;  // -dP/dv: glTF's v axis points down the image
        for (int k = 0; k < 3; ++k) {
            const vec3& p0 = P[v[k]];
            float w = cornerAngle(P[v[(k + 1) % 3]] - p0, P[v[(k + 2) % 3]] - p0);
            tAcc[v[k]] += w * tu;
            bAcc[v[k]] += w * bv;
        }
    }
    prim.tangents.resize(nv);
    for (size_t i = 0; i < nv; ++i) {
        const vec3& n = prim.normals[i];
        vec3 t = tAcc[i] - n * glm::dot(n, tAcc[i]);
        float len = glm::length(t);
        if (len > 1e-12f && std::isfinite(len)) {
            t /= len;
        } else {
            t = Frame::fromZ(n).t;
        }
        float w = glm::dot(glm::cross(n, t), bAcc[i]) < 0.f ? -1.f : 1.f;
        prim.tangents[i] = vec4(t, w);
    }
}

}  // namespace mdlc::scene
