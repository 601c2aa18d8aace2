// glTF loader, meshes: primitives become triangle lists with unit normals (flat ones when the
// file has none), optional UVs and tangents; strips and fans are triangulated.

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>

#include "scene/gltf/loader_internal.h"
#include "scene/mesh_attributes.h"

namespace mdlc::scene::gltf_detail {

// --- meshes ----------------------------------------------------------------------------------

void Loader::convertMeshes() {
    for (size_t mi = 0; mi < model_.meshes.size(); ++mi) {
        const auto& mesh = model_.meshes[mi];
        const std::string mPath = at("meshes", mi);
        MeshDesc md;
        md.name = mesh.name;
        // Every primitive of a mesh has the same number of morph targets (spec 3.7.2.2), which
        // mesh.weights (the default weights) must match.
        const size_t targets = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
        for (size_t pi = 1; pi < mesh.primitives.size(); ++pi)
            if (mesh.primitives[pi].targets.size() != targets)
                fail(at(mPath + ".primitives", pi) + ".targets",
                     count(mesh.primitives[pi].targets.size(), "morph target") + ", but " + mPath +
                         ".primitives[0] has " + std::to_string(targets) +
                         " (all primitives of a mesh have the same number)");
        if (!mesh.weights.empty() && mesh.weights.size() != targets)
            fail(mPath + ".weights", count(mesh.weights.size(), "weight") + " for " +
                                         count(targets, "morph target") +
                                         " (one weight per target)");
        if (!finiteAll(mesh.weights)) fail(mPath + ".weights", "weights must be finite");
        md.weights.assign(targets, 0.f);
        for (size_t k = 0; k < mesh.weights.size(); ++k) md.weights[k] = float(mesh.weights[k]);
        weightsWarned_ = false;
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const std::string path = at(mPath + ".primitives", pi);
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
    checkAttributeSet(prim, path);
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
        if (const auto& acc = accessorRef(posAcc, aPath);
            acc.minValues.size() != 3 || acc.maxValues.size() != 3)
            warn(aPath, "accessor " + std::to_string(posAcc) +
                            " has no min/max (required for POSITION); not needed here");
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
        } else {
            warn(path + ".attributes.TANGENT",
                 "TANGENT without NORMAL; ignored (flat normals are made, with their own "
                 "tangents)");
        }
    }

    readSkinAttributes(prim, path, p);
    readMorphTargets(prim, path, p, nrmAcc >= 0);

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
        checkUnstrided(prim.indices, idxPath, "indices");
        idx = decode<uint32_t>(layout(prim.indices, idxPath), prim.indices);
        // The largest value of the type is the primitive-restart value, which glTF forbids; in
        // range it would still draw here, but not the same triangles as on a GPU.
        const uint32_t restart = acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ? 0xFFu
                                 : acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                     ? 0xFFFFu
                                     : 0xFFFFFFFFu;
        size_t restarts = 0;
        for (uint32_t i : idx) {
            if (i >= nv)
                fail(idxPath,
                     "index " + std::to_string(i) + " >= vertex count " + std::to_string(nv));
            restarts += i == restart;
        }
        if (restarts)
            warn(idxPath, std::to_string(restarts) + " indices are the primitive-restart value " +
                              std::to_string(restart) + ", which glTF forbids");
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
        size_t nonUnit = 0;
        for (size_t i = 0; i < p.normals.size(); ++i) {
            float len = glm::length(p.normals[i]);
            nonUnit += std::abs(len - 1.f) > 0.01f;
            if (len > 1e-20f && std::isfinite(len)) {
                p.normals[i] /= len;
            } else {
                if (smooth.empty()) smooth = computeSmoothNormals(p.positions, p.indices);
                p.normals[i] = smooth[i];
            }
        }
        if (nonUnit)
            warn(path + ".attributes.NORMAL", std::to_string(nonUnit) + " of " +
                                                  count(p.normals.size(), "normal") +
                                                  " are not unit length; normalised");
    }
    size_t badTangents = 0;
    for (auto& t : p.tangents) {
        vec3 xyz(t);
        float len = glm::length(xyz);
        float w = t.w < 0.f ? -1.f : 1.f;
        badTangents += std::abs(len - 1.f) > 0.01f || (t.w != 1.f && t.w != -1.f);
        t = len > 1e-20f ? vec4(xyz / len, w) : vec4(0.f, 0.f, 0.f, w);
    }
    if (badTangents)
        warn(path + ".attributes.TANGENT",
             std::to_string(badTangents) + " of " + count(p.tangents.size(), "tangent") +
                 " have a non-unit xyz or a w other than 1 or -1; normalised, w set to its sign");
    if (p.uvs.empty() && p.material >= 0) {
        const MaterialDesc& m = out_.materials[p.material];
        for (const auto& [ref, name] :
             {std::pair{&m.baseColorTexture, "baseColorTexture"},
              std::pair{&m.metallicRoughnessTexture, "metallicRoughnessTexture"},
              std::pair{&m.emissiveTexture, "emissiveTexture"}})
            if (ref->valid())
                warn(path, "material " + std::to_string(p.material) + " has a " + name +
                               " but the primitive has no TEXCOORD_0; the texture cannot be "
                               "applied");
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

/// Attribute names and counts (spec 3.7.2.1): names are POSITION, NORMAL, TANGENT,
/// TEXCOORD_n, COLOR_n, JOINTS_n, WEIGHTS_n or application-specific "_NAME"; each indexed
/// semantic numbered from 0 without gaps; every accessor with the POSITION count. Attributes
/// that are read are checked again, with an error, where they are read; for the others (and for
/// TEXCOORD_n / COLOR_n gaps) this warns. A gap in JOINTS_n / WEIGHTS_n is an error: the sets
/// after it would be ignored and the skin deformed wrongly. A morph target for an attribute the
/// primitive does not have warns.
void Loader::checkAttributeSet(const tinygltf::Primitive& prim, const std::string& path) {
    static const char* kIndexed[] = {"TEXCOORD_", "COLOR_", "JOINTS_", "WEIGHTS_"};
    std::map<std::string, std::set<long>> sets;
    auto posIt = prim.attributes.find("POSITION");
    const size_t posCount = posIt == prim.attributes.end()
                                ? 0
                                : model_.accessors[static_cast<size_t>(posIt->second)].count;
    for (const auto& [name, acc] : prim.attributes) {
        const std::string aPath = path + ".attributes." + name;
        bool valid = name == "POSITION" || name == "NORMAL" || name == "TANGENT" ||
                     (!name.empty() && name[0] == '_');
        for (const char* prefix : kIndexed) {
            const std::string pre = prefix;
            if (name.rfind(pre, 0) != 0 || name.size() == pre.size() ||
                name.size() > pre.size() + 6)
                continue;
            const std::string n = name.substr(pre.size());
            if (n.find_first_not_of("0123456789") != std::string::npos ||
                (n.size() > 1 && n[0] == '0'))
                continue;
            sets[pre].insert(std::stol(n));
            valid = true;
        }
        if (!valid) warn(aPath, "'" + name + "' is not a glTF attribute name; ignored");
        // Vertex data must start on 4-byte boundaries (a GPU's vertex fetch); read correctly
        // here regardless.
        if (const auto& a = model_.accessors[static_cast<size_t>(acc)];
            a.bufferView >= 0 && static_cast<size_t>(a.bufferView) < model_.bufferViews.size() &&
            (model_.bufferViews[a.bufferView].byteOffset + a.byteOffset) % 4)
            warn(aPath, "the data of accessor " + std::to_string(acc) +
                            " do not start on a 4-byte boundary (vertex attributes must)");
        const size_t c = model_.accessors[static_cast<size_t>(acc)].count;
        const bool read = name == "POSITION" || name == "NORMAL" || name == "TANGENT" ||
                          name == "TEXCOORD_0" || name.rfind("JOINTS_", 0) == 0 ||
                          name.rfind("WEIGHTS_", 0) == 0;
        if (posCount && c != posCount && !read)  // read ones fail where they are read
            warn(aPath, "accessor " + std::to_string(acc) + " has " + count(c, "element") +
                            ", but POSITION has " + std::to_string(posCount) +
                            " (all attributes of a primitive have the same count)");
    }
    for (const auto& [pre, ns] : sets) {
        long expect = 0;
        for (long n : ns) {
            if (n != expect) {
                const std::string msg = pre + std::to_string(n) + " without " + pre +
                                        std::to_string(expect) +
                                        " (attribute sets are numbered from 0 without gaps)";
                if (pre == "JOINTS_" || pre == "WEIGHTS_")
                    fail(path + ".attributes." + pre + std::to_string(n), msg);
                warn(path + ".attributes." + pre + std::to_string(n), msg + "; ignored");
                break;
            }
            ++expect;
        }
    }
    for (size_t k = 0; k < prim.targets.size(); ++k)
        for (const auto& [name, acc] : prim.targets[k])
            if (!prim.attributes.count(name))
                warn(at(path + ".targets", k) + "." + name,
                     "a morph target for " + name +
                         ", which the primitive does not have (a target displaces an attribute "
                         "of the primitive)");
}

/// JOINTS_n / WEIGHTS_n (spec 3.7.3.1): sets n = 0, 1, ... as long as JOINTS_n exists; each
/// needs its WEIGHTS_n. Joint values are range-checked against the skins that use the mesh
/// (convertSkins); weights are normalised to sum 1, with one warning per mesh when some vertex's
/// weights are off by more than quantisation.
void Loader::readSkinAttributes(const tinygltf::Primitive& prim, const std::string& path,
                                PrimitiveDesc& p) {
    const size_t nv = p.positions.size();
    std::vector<std::vector<float>> joints, weights;
    for (int n = 0;; ++n) {
        const std::string j = "JOINTS_" + std::to_string(n), w = "WEIGHTS_" + std::to_string(n);
        auto ji = prim.attributes.find(j), wi = prim.attributes.find(w);
        if (ji == prim.attributes.end()) {
            if (wi != prim.attributes.end()) fail(path + ".attributes." + w, w + " without " + j);
            break;
        }
        if (wi == prim.attributes.end()) fail(path + ".attributes." + j, j + " without " + w);
        joints.push_back(readAttribute(ji->second, path + ".attributes." + j, TINYGLTF_TYPE_VEC4,
                                       {{TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false},
                                        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false}},
                                       "VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT", nv));
        weights.push_back(readAttribute(
            wi->second, path + ".attributes." + w, TINYGLTF_TYPE_VEC4,
            {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
            "VEC4 of FLOAT, normalized UNSIGNED_BYTE or normalized UNSIGNED_SHORT", nv));
        for (float v : weights.back())
            if (v < 0.f) fail(path + ".attributes." + w, "weights must not be negative");
    }
    if (joints.empty()) return;
    const size_t sets = joints.size(), per = 4 * sets;
    p.jointSets = static_cast<int>(sets);
    p.joints.resize(nv * per);
    p.weights.resize(nv * per);
    size_t off = 0, zero = 0, duplicate = 0;
    for (size_t v = 0; v < nv; ++v) {
        // A joint used twice with non-zero weights (validator ACCESSOR_JOINTS_INDEX_DUPLICATE)
        // skins as the sum of its weights; warned.
        bool dup = false;
        for (size_t i = 0; i < per && !dup; ++i)
            for (size_t k = i + 1; k < per && !dup; ++k)
                dup = weights[i / 4][4 * v + i % 4] > 0.f && weights[k / 4][4 * v + k % 4] > 0.f &&
                      joints[i / 4][4 * v + i % 4] == joints[k / 4][4 * v + k % 4];
        duplicate += dup;
        double sum = 0.0;
        for (size_t s = 0; s < sets; ++s)
            for (size_t c = 0; c < 4; ++c) {
                p.joints[v * per + 4 * s + c] = static_cast<uint16_t>(joints[s][4 * v + c]);
                p.weights[v * per + 4 * s + c] = weights[s][4 * v + c];
                sum += weights[s][4 * v + c];
            }
        if (std::abs(sum - 1.0) > 0.01) ++off;
        if (sum > 0.0) {
            for (size_t i = 0; i < per; ++i)
                p.weights[v * per + i] = float(p.weights[v * per + i] / sum);
        } else {
            ++zero;  // no influence at all: the first joint carries the vertex
            p.weights[v * per] = 1.f;
        }
    }
    if (duplicate)
        warn(path + ".attributes.JOINTS_0",
             std::to_string(duplicate) + " of " + std::to_string(nv) +
                 " vertices use a joint twice with non-zero weights; their weights add up");
    if (off && !weightsWarned_) {
        weightsWarned_ = true;
        warn(path + ".attributes.WEIGHTS_0",
             std::to_string(off) + " of " + std::to_string(nv) + " vertices" +
                 " have skin weights that do not sum to 1" +
                 (zero ? " (" + std::to_string(zero) + " sum to 0: weight 1 on their first joint)"
                       : std::string()) +
                 "; normalised (warned once per mesh)");
    }
}

/// targets[k].POSITION / NORMAL / TANGENT displacements (spec 3.7.2.2): VEC3 of FLOAT or
/// normalized BYTE / SHORT, one per vertex (the POSITION count). Other target attributes are
/// ignored; TANGENT displacements are ignored when the primitive has no NORMAL (as its tangents
/// are).
void Loader::readMorphTargets(const tinygltf::Primitive& prim, const std::string& path,
                              PrimitiveDesc& p, bool hasNormals) {
    const size_t nv = p.positions.size();
    const std::vector<ComponentRule> rules = {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
                                              {TINYGLTF_COMPONENT_TYPE_BYTE, true},
                                              {TINYGLTF_COMPONENT_TYPE_SHORT, true}};
    for (size_t k = 0; k < prim.targets.size(); ++k) {
        const std::string tPath = at(path + ".targets", k);
        PrimitiveDesc::MorphTarget t;
        auto read = [&](const char* name, std::vector<vec3>& out) {
            auto it = prim.targets[k].find(name);
            if (it == prim.targets[k].end()) return;
            auto v = readAttribute(it->second, tPath + "." + name, TINYGLTF_TYPE_VEC3, rules,
                                   "VEC3 of FLOAT, normalized BYTE or normalized SHORT", nv);
            out.resize(nv);
            for (size_t i = 0; i < nv; ++i) out[i] = vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        };
        for (const auto& [name, acc] : prim.targets[k]) accessorRef(acc, tPath + "." + name);
        read("POSITION", t.positions);
        read("NORMAL", t.normals);
        if (hasNormals) read("TANGENT", t.tangents);
        p.targets.push_back(std::move(t));
    }
}

}  // namespace mdlc::scene::gltf_detail
