// glTF loader, skins (spec 3.7.3): each skin's joints and inverse bind matrices, the nodes that
// use a skin, and the joint values of the meshes they instantiate.

#include <cmath>
#include <set>

#include "scene/gltf/loader_internal.h"

namespace mdlc::scene::gltf_detail {

void Loader::convertSkins() {
    const size_t nn = out_.nodes.size();
    for (size_t i = 0; i < model_.skins.size(); ++i) {
        const auto& src = model_.skins[i];
        const std::string path = at("skins", i);
        SkinDesc d;
        d.name = src.name;
        if (src.joints.empty()) fail(path + ".joints", "a skin needs at least one joint");
        for (size_t j = 0; j < src.joints.size(); ++j) {
            const int n = src.joints[j];
            if (n < 0 || static_cast<size_t>(n) >= nn)
                fail(at(path + ".joints", j),
                     "node " + std::to_string(n) + " out of range (" + count(nn, "node") + ")");
            d.joints.push_back(n);
        }
        const size_t nj = d.joints.size();
        {
            // Duplicate joints and joints without a common root are invalid (validator
            // DUPLICATE_ELEMENTS, SKIN_NO_COMMON_ROOT) but skin as given: joint matrices come
            // from each joint's world transform.
            std::set<int> seen;
            for (size_t j = 0; j < nj; ++j)
                if (!seen.insert(d.joints[j]).second) {
                    warn(at(path + ".joints", j),
                         "node " + std::to_string(d.joints[j]) + " is listed twice");
                    break;
                }
            auto root = [&](int v) {
                while (parent_[v] >= 0) v = parent_[v];
                return v;
            };
            const int r0 = root(d.joints[0]);
            for (size_t j = 1; j < nj; ++j)
                if (root(d.joints[j]) != r0) {
                    warn(path + ".joints", "the joints have no common root (" +
                                               at("nodes", d.joints[0]) + " and " +
                                               at("nodes", d.joints[j]) + ")");
                    break;
                }
        }
        if (src.inverseBindMatrices >= 0) {
            const std::string ibm = path + ".inverseBindMatrices";
            checkUnstrided(src.inverseBindMatrices, ibm, "inverse bind matrices");
            const auto& acc =
                checkAccessorType(src.inverseBindMatrices, ibm, TINYGLTF_TYPE_MAT4,
                                  {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}}, "FLOAT MAT4");
            if (acc.count < nj)
                fail(ibm, "accessor " + std::to_string(src.inverseBindMatrices) + " has " +
                              count(acc.count, "element") + ", expected at least " +
                              std::to_string(nj) + " (one per joint)");
            std::vector<float> v =
                decode<float>(layout(src.inverseBindMatrices, ibm), src.inverseBindMatrices);
            for (size_t e = 0; e < nj; ++e) {
                mat4 m;
                for (int c = 0; c < 4; ++c)  // column-major, as glm
                    for (int r = 0; r < 4; ++r) {
                        const float x = v[16 * e + 4 * c + r];
                        if (!std::isfinite(x))
                            fail(ibm, "matrix " + std::to_string(e) + " is not finite");
                        m[c][r] = x;
                    }
                d.inverseBindMatrices.push_back(m);
            }
        } else {
            d.inverseBindMatrices.assign(nj, mat4(1.f));
        }
        if (src.skeleton >= 0 || src.skeleton < -1) {
            if (src.skeleton < 0 || static_cast<size_t>(src.skeleton) >= nn)
                fail(path + ".skeleton", "node " + std::to_string(src.skeleton) +
                                             " out of range (" + count(nn, "node") + ")");
            d.skeleton = src.skeleton;
            // The skeleton root is informative (skinning uses the joints' world transforms),
            // but it should be an ancestor of (or equal to) every joint.
            for (size_t j = 0; j < nj; ++j) {
                int v = d.joints[j];
                while (v >= 0 && v != d.skeleton) v = parent_[v];
                if (v < 0) {
                    warn(path + ".skeleton",
                         "node " + std::to_string(d.skeleton) + " is not an ancestor of joint " +
                             at("nodes", d.joints[j]) + " (" + at(path + ".joints", j) +
                             "); the skin is rendered from its joints anyway");
                    break;
                }
            }
        }
        out_.skins.push_back(std::move(d));
    }
    // Skinned nodes: the skin in range, and every joint value of their mesh within its joints.
    for (size_t i = 0; i < nn; ++i) {
        const int s = model_.nodes[i].skin;
        const std::string path = at("nodes", i);
        if (s == -1) continue;
        if (s < 0 || static_cast<size_t>(s) >= out_.skins.size())
            fail(path + ".skin", "skin " + std::to_string(s) + " out of range (" +
                                     count(out_.skins.size(), "skin") + ")");
        NodeDesc& node = out_.nodes[i];
        node.skin = s;
        if (node.mesh < 0) {
            warn(path + ".skin", "the node has no mesh; skin ignored");
            continue;
        }
        const size_t nj = out_.skins[s].joints.size();
        for (const PrimitiveDesc& p : out_.meshes[node.mesh].primitives) {
            if (!p.skinned()) {
                warn(p.jsonPath + ".attributes",
                     "no JOINTS_0 / WEIGHTS_0, but " + path + " skins it; rendered unskinned");
                continue;
            }
            const size_t per = 4 * static_cast<size_t>(p.jointSets);
            for (size_t k = 0; k < p.joints.size(); ++k)
                if (p.joints[k] >= nj)
                    fail(p.jsonPath + ".attributes.JOINTS_" + std::to_string((k % per) / 4),
                         "vertex " + std::to_string(k / per) + " has joint " +
                             std::to_string(p.joints[k]) + " >= the " + count(nj, "joint") +
                             " of " + at("skins", s) + " (" + path + ".skin)");
        }
    }
}

}  // namespace mdlc::scene::gltf_detail
