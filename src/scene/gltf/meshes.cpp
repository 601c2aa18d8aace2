// glTF loader, meshes: primitives become triangle lists with unit normals (flat ones when the
// file has none), optional UVs and tangents; strips and fans are triangulated.

#include <cmath>
#include <cstdint>
#include <limits>

#include "scene/gltf/loader_internal.h"
#include "scene/mesh_attributes.h"

namespace mdlc::scene::gltf_detail {

// --- meshes ----------------------------------------------------------------------------------

void Loader::convertMeshes() {
    for (size_t mi = 0; mi < model_.meshes.size(); ++mi) {
        const auto& mesh = model_.meshes[mi];
        MeshDesc md;
        md.name = mesh.name;
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const std::string path = at(at("meshes", mi) + ".primitives", pi);
            if (auto p = convertPrimitive(mesh.primitives[pi], path))
                md.primitives.push_back(std::move(*p));
        }
        out_.meshes.push_back(std::move(md));
    }
}

std::optional<PrimitiveDesc> Loader::convertPrimitive(const tinygltf::Primitive& prim,
                                                      const std::string& path) {
    if (prim.mode < 0 || prim.mode > 6)
        fail(path + ".mode", "invalid primitive mode " + std::to_string(prim.mode));
    if (prim.material < -1 || prim.material >= static_cast<int>(model_.materials.size()))
        fail(path + ".material", "material " + std::to_string(prim.material) + " out of range (" +
                                     count(model_.materials.size(), "material") + ")");
    // Every attribute must name an existing accessor, even those we do not read.
    for (const auto& [name, acc] : prim.attributes) accessorRef(acc, path + ".attributes." + name);
    if (prim.indices != -1) accessorRef(prim.indices, path + ".indices");
    if (prim.mode < TINYGLTF_MODE_TRIANGLES) {
        warn(path, std::string("mode ") + std::to_string(prim.mode) + " (" + modeName(prim.mode) +
                       ") is not supported; primitive skipped");
        return std::nullopt;
    }
    auto attr = [&](const char* name) {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
    };
    const int posAcc = attr("POSITION");
    if (posAcc < 0) {
        warn(path + ".attributes", "no POSITION; primitive skipped");
        return std::nullopt;
    }
    const ComponentRule kFloat{TINYGLTF_COMPONENT_TYPE_FLOAT, false};
    PrimitiveDesc p;
    p.jsonPath = path;
    p.material = prim.material;
    {
        const std::string aPath = path + ".attributes.POSITION";
        auto v = readAttribute(posAcc, aPath, TINYGLTF_TYPE_VEC3, {kFloat}, "FLOAT VEC3", 0);
        p.positions.resize(v.size() / 3);
        for (size_t i = 0; i < p.positions.size(); ++i)
            p.positions[i] = vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    }
    const size_t nv = p.positions.size();
    if (nv > std::numeric_limits<uint32_t>::max())
        fail(path + ".attributes.POSITION", "too many vertices");
    const int nrmAcc = attr("NORMAL");
    if (nrmAcc >= 0) {
        auto v = readAttribute(nrmAcc, path + ".attributes.NORMAL", TINYGLTF_TYPE_VEC3, {kFloat},
                               "FLOAT VEC3", nv);
        p.normals.resize(nv);
        for (size_t i = 0; i < nv; ++i) p.normals[i] = vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    }
    if (const int uvAcc = attr("TEXCOORD_0"); uvAcc >= 0) {
        auto v = readAttribute(
            uvAcc, path + ".attributes.TEXCOORD_0", TINYGLTF_TYPE_VEC2,
            {kFloat,
             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
            "VEC2 of FLOAT, normalized UNSIGNED_BYTE or normalized UNSIGNED_SHORT", nv);
        p.uvs.resize(nv);
        for (size_t i = 0; i < nv; ++i) p.uvs[i] = vec2(v[2 * i], v[2 * i + 1]);
    }
    if (const int tanAcc = attr("TANGENT"); tanAcc >= 0) {
        auto v = readAttribute(tanAcc, path + ".attributes.TANGENT", TINYGLTF_TYPE_VEC4, {kFloat},
                               "FLOAT VEC4", nv);
        // Per spec, tangents given without normals are ignored (flat normals replace them).
        if (nrmAcc >= 0) {
            p.tangents.resize(nv);
            for (size_t i = 0; i < nv; ++i)
                p.tangents[i] = vec4(v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]);
        }
    }

    // Indices: read, range-check, then triangulate strips and fans.
    std::vector<uint32_t> idx;
    const std::string idxPath =
        prim.indices >= 0 ? path + ".indices" : path + ".attributes.POSITION";
    if (prim.indices >= 0) {
        const auto& acc = accessorRef(prim.indices, idxPath);
        if (acc.type != TINYGLTF_TYPE_SCALAR ||
            (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
             acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
             acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
            fail(idxPath, "accessor " + std::to_string(prim.indices) + " is " +
                              componentTypeName(acc.componentType) + " " + typeName(acc.type) +
                              ", expected SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or "
                              "UNSIGNED_INT");
        idx = decode<uint32_t>(layout(prim.indices, idxPath), prim.indices);
        for (uint32_t i : idx)
            if (i >= nv)
                fail(idxPath,
                     "index " + std::to_string(i) + " >= vertex count " + std::to_string(nv));
    } else {
        idx.resize(nv);
        for (size_t i = 0; i < nv; ++i) idx[i] = static_cast<uint32_t>(i);
    }
    if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP)
        idx = stripToTriangles(idx);
    else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN)
        idx = fanToTriangles(idx);
    else if (idx.size() % 3 != 0)
        fail(idxPath,
             "count " + std::to_string(idx.size()) + " is not a multiple of 3 (mode TRIANGLES)");
    if (idx.empty()) {
        warn(path, "no triangles; primitive skipped");
        return std::nullopt;
    }
    p.indices = std::move(idx);

    if (p.normals.empty()) {
        makeFlatNormals(p);
    } else {
        // Given normals should be unit length; repair degenerate ones from the geometry.
        std::vector<vec3> smooth;
        for (size_t i = 0; i < p.normals.size(); ++i) {
            float len = glm::length(p.normals[i]);
            if (len > 1e-20f && std::isfinite(len)) {
                p.normals[i] /= len;
            } else {
                if (smooth.empty()) smooth = computeSmoothNormals(p.positions, p.indices);
                p.normals[i] = smooth[i];
            }
        }
    }
    for (auto& t : p.tangents) {
        vec3 xyz(t);
        float len = glm::length(xyz);
        float w = t.w < 0.f ? -1.f : 1.f;
        t = len > 1e-20f ? vec4(xyz / len, w) : vec4(0.f, 0.f, 0.f, w);
    }
    const bool needTangents = p.material >= 0 && materialNeedsTangents_[p.material];
    if (needTangents && p.tangents.empty()) {
        if (p.uvs.empty())
            warn(path, "material " + std::to_string(p.material) +
                           " has a normal texture but the primitive has no TEXCOORD_0; the "
                           "normal texture cannot be applied");
        else
            computeTangents(p);
    }
    // Given tangents that degenerated (zero xyz) get a computed frame instead.
    for (size_t i = 0; i < p.tangents.size(); ++i)
        if (p.tangents[i].x == 0.f && p.tangents[i].y == 0.f && p.tangents[i].z == 0.f)
            p.tangents[i] = vec4(Frame::fromZ(p.normals[i]).t, p.tangents[i].w);
    return p;
}

}  // namespace mdlc::scene::gltf_detail
