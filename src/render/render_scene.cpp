#include "render/render_scene.h"

#include <glm/gtc/matrix_inverse.hpp>

#include <chrono>

#include "core/error.h"
#include "core/log.h"
#include "render/texture.h"
#include "scene/deform.h"

namespace mdlc::render {

namespace {

vec3 transformPoint(const mat4& m, const vec3& p) {
    return vec3(m * vec4(p, 1.f));
}

/// Area-weighted vertex normals for a primitive that somehow lacks them (the loader normally
/// provides them; this keeps the render scene self-sufficient).
std::vector<vec3> computeNormals(const std::vector<vec3>& pos, const std::vector<uint32_t>& idx) {
    std::vector<vec3> n(pos.size(), vec3(0.f));
    for (size_t i = 0; i + 2 < idx.size(); i += 3) {
        vec3 fn = glm::cross(pos[idx[i + 1]] - pos[idx[i]], pos[idx[i + 2]] - pos[idx[i]]);
        for (int k = 0; k < 3; ++k) n[idx[i + k]] += fn;
    }
    for (auto& v : n) {
        float l = glm::length(v);
        v = l > 0.f ? v / l : vec3(0.f, 0.f, 1.f);
    }
    return n;
}

}  // namespace

namespace {
/// Local-space vertices (positions, normals, tangents; normals empty = computed) placed by world
/// matrix w.
void placeVertices(const std::vector<vec3>& srcP, const std::vector<vec3>& srcNormals,
                   const std::vector<vec4>& srcT, const std::vector<uint32_t>& indices,
                   const mat4& w, bool flipped, std::vector<vec3>& positions,
                   std::vector<vec3>& normals, std::vector<vec4>& tangents) {
    const glm::mat3 nm = glm::inverseTranspose(glm::mat3(w));
    positions.clear();
    positions.reserve(srcP.size());
    for (const auto& p : srcP) positions.push_back(transformPoint(w, p));
    const auto& srcN = srcNormals.empty() ? computeNormals(srcP, indices) : srcNormals;
    normals.clear();
    normals.reserve(srcN.size());
    for (const auto& n : srcN) {
        vec3 wn = nm * n;
        float l = glm::length(wn);
        normals.push_back(l > 0.f ? wn / l : vec3(0.f, 0.f, 1.f));
    }
    tangents.clear();
    tangents.reserve(srcT.size());
    for (const auto& t : srcT) {
        vec3 wt = glm::mat3(w) * vec3(t);
        float l = glm::length(wt);
        // Handedness flips with the transform's orientation.
        tangents.push_back(vec4(l > 0.f ? wt / l : vec3(1.f, 0.f, 0.f), flipped ? -t.w : t.w));
    }
}

/// A primitive's vertices, normals and tangents placed by world matrix w.
void placePrimitive(const scene::PrimitiveDesc& prim, const mat4& w, bool flipped,
                    std::vector<vec3>& positions, std::vector<vec3>& normals,
                    std::vector<vec4>& tangents) {
    placeVertices(prim.positions, prim.normals, prim.tangents, prim.indices, w, flipped, positions,
                  normals, tangents);
}

/// What determines a deforming mesh instance's vertices at one pose: its morph weights and
/// either its joint matrices (skinned) or its node's world matrix.
struct DeformKey {
    std::vector<float> weights;
    std::vector<mat4> joints;
    mat4 world{1.f};
    bool operator==(const DeformKey&) const = default;
};

/// The world matrices of every node at a pose, computed on first use (skinning only).
class LazyWorlds {
  public:
    LazyWorlds(const scene::SceneDesc& desc, const std::vector<scene::NodeInstance>& pose)
        : desc_(desc), pose_(pose) {}
    const std::vector<mat4>& get() {
        if (!done_) worlds_ = scene::nodeWorlds(desc_, pose_), done_ = true;
        return worlds_;
    }

  private:
    const scene::SceneDesc& desc_;
    const std::vector<scene::NodeInstance>& pose_;
    std::vector<mat4> worlds_;
    bool done_ = false;
};

/// A primitive's world-space vertices for one deform key: morphed, then skinned (skinned
/// primitives of a skinned node) or placed by the node's world matrix.
void deformPrimitive(const scene::PrimitiveDesc& prim, const DeformKey& key, bool skin,
                     bool flipped, std::vector<vec3>& positions, std::vector<vec3>& normals,
                     std::vector<vec4>& tangents) {
    scene::DeformedVertices v;
    scene::morphPrimitive(prim, key.weights, v);
    if (skin) {
        scene::skinVertices(prim, key.joints, v);
        positions = std::move(v.positions);
        normals = std::move(v.normals);
        tangents = std::move(v.tangents);
    } else {
        placeVertices(v.positions, v.normals, v.tangents, prim.indices, key.world, flipped,
                      positions, normals, tangents);
    }
}

/// Where a static mesh instance stands: its place in the frame's flattened nodes, its
/// primitive and its world matrix. Two frames whose static keys are equal have the same static
/// meshes (the description being the same).
struct StaticKey {
    uint32_t instance = 0, prim = 0;
    int node = -1;
    mat4 world{1.f};
    bool operator==(const StaticKey&) const = default;
};

/// The nodes an animation channel moves, directly or through an ancestor.
std::vector<bool> animatedNodes(const scene::SceneDesc& desc) {
    std::vector<bool> animated(desc.nodes.size(), false);
    for (const auto& a : desc.animations)
        for (const auto& c : a.channels)
            if (c.node >= 0 && static_cast<size_t>(c.node) < animated.size())
                animated[c.node] = true;
    // Down the hierarchy (a forest, guaranteed by the loader; the depth bound guards
    // hand-built descriptions).
    std::vector<std::pair<int, bool>> stack;
    for (int r : desc.rootNodes) stack.push_back({r, false});
    size_t visits = 0;
    while (!stack.empty() && visits++ <= desc.nodes.size() * 2) {
        auto [n, parentAnimated] = stack.back();
        stack.pop_back();
        if (n < 0 || static_cast<size_t>(n) >= desc.nodes.size()) continue;
        if (parentAnimated) animated[n] = true;
        for (int c : desc.nodes[n].children) stack.push_back({c, animated[n]});
    }
    return animated;
}

/// A primitive's texture coordinate at barycentrics (u, v) of triangle prim (0 when absent).
vec2 uvOn(const MeshInstance& m, uint32_t prim, float u, float v) {
    if (m.uvs.empty()) return vec2(0.f);
    const uint32_t* idx = &m.indices[3 * prim];
    return (1.f - u - v) * m.uvs[idx[0]] + u * m.uvs[idx[1]] + v * m.uvs[idx[2]];
}

/// Alpha MASK (glTF 3.9.4): the hit is a surface when base alpha × texture alpha ≥ cutoff.
bool alphaPasses(const MeshInstance& m, const scene::MaterialDesc& mat,
                 const std::vector<scene::TextureImage>& images, uint32_t prim, float u, float v) {
    float alpha = mat.baseAlpha;
    if (mat.baseColorTexture.valid())
        alpha *= sampleTexture(images[mat.baseColorTexture.image], mat.baseColorTexture,
                               uvOn(m, prim, u, v))
                     .w;
    return alpha >= mat.alphaCutoff;
}

/// The alpha test of a mesh with an alpha-MASK material, or none. It holds what it reads, so it
/// may outlive the scene that made it (a shared mesh set).
AlphaTest alphaTestOf(std::shared_ptr<const MeshInstance> m, const scene::MaterialDesc& mat,
                      std::shared_ptr<const std::vector<scene::TextureImage>> images) {
    if (mat.alphaMode != scene::AlphaMode::Mask) return {};
    return [m = std::move(m), mat, images = std::move(images)](uint32_t prim, float u, float v) {
        return alphaPasses(*m, mat, *images, prim, u, v);
    };
}
}  // namespace

/// The static meshes of a scene that also has moving ones, with what every later frame that
/// shares them needs: their keys, their emitters (instant -1) and bounds, their Embree set.
struct RenderScene::StaticPart {
    const scene::SceneDesc* desc = nullptr;  ///< built from this description
    std::vector<StaticKey> keys;
    std::vector<uint32_t> ids;  ///< the meshes' indices in the scene
    std::vector<std::shared_ptr<const MeshInstance>> meshes;
    std::vector<std::vector<EmissiveTriangle>> emissive;  ///< per mesh
    Bounds3 bounds;
    std::shared_ptr<const EmbreeMeshSet> set;
};

int RenderScene::staticMeshes() const {
    return static_ ? static_cast<int>(static_->meshes.size()) : 0;
}

std::unique_ptr<RenderScene> RenderScene::build(const scene::SceneDesc& desc,
                                                std::unique_ptr<Environment> env) {
    return build(desc, std::move(env), scene::flattenNodes(desc));
}

std::unique_ptr<RenderScene> RenderScene::build(
    const scene::SceneDesc& desc, std::unique_ptr<Environment> env,
    const std::vector<scene::NodeInstance>& framePose,
    const std::vector<std::vector<scene::NodeInstance>>* instantPoses,
    const std::vector<std::vector<scene::NodeInstance>>* stepPoses, const RenderScene* previous) {
    std::unique_ptr<RenderScene> rs(new RenderScene());
    const StaticPart* prevStatic = previous && previous->static_ && previous->static_->desc == &desc
                                       ? previous->static_.get()
                                       : nullptr;
    // The textures and the environment do not move: a previous frame's are shared.
    if (previous && previous->images_->size() == desc.images.size())
        rs->images_ = previous->images_;
    else
        rs->images_ = std::make_shared<const std::vector<scene::TextureImage>>(desc.images);
    if (env)
        rs->env_ = std::move(env);
    else if (previous)
        rs->env_ = previous->env_;
    rs->materials_ = desc.materials;
    // The glTF default material (spec 3.9.6): white, metallic 1, roughness 1, single-sided.
    const int defaultMaterial = static_cast<int>(rs->materials_.size());
    scene::MaterialDesc def;
    def.name = "(default)";
    rs->materials_.push_back(def);
    for (auto& m : rs->materials_) {
        if (m.alphaMode == scene::AlphaMode::Blend) m.alphaMode = scene::AlphaMode::Opaque;
    }

    const int K =
        instantPoses && !instantPoses->empty() ? static_cast<int>(instantPoses->size()) : 1;
    if (K > 1)
        for (const auto& pose : *instantPoses)
            MDLC_CHECK(pose.size() == framePose.size(), "instant poses differ in node count");
    rs->instants_ = K;
    // Mesh poses at the Embree time steps: the given step poses, or the instants themselves.
    const std::vector<std::vector<scene::NodeInstance>>* meshPoses =
        K > 1 ? (stepPoses && !stepPoses->empty() ? stepPoses : instantPoses) : nullptr;
    const int M = meshPoses ? static_cast<int>(meshPoses->size()) : 1;
    if (M > 1)
        for (const auto& pose : *meshPoses)
            MDLC_CHECK(pose.size() == framePose.size(), "step poses differ in node count");
    rs->steps_ = M;

    // Static meshes: rigid, not animated, standing still over the shutter. They go into a mesh
    // set of their own when other meshes move or deform (so a later frame can share it), else
    // into the scene directly (a set would only add an instance to every ray).
    const std::vector<bool> animated = animatedNodes(desc);
    auto isStatic = [&](size_t ii) {
        const auto& inst = framePose[ii];
        const auto& node = desc.nodes[inst.node];
        if (node.mesh < 0 || animated[inst.node]) return false;
        const auto& mesh = desc.meshes[node.mesh];
        const bool skinnedNode =
            node.skin >= 0 && static_cast<size_t>(node.skin) < desc.skins.size();
        if (skinnedNode || mesh.morphTargets() > 0) return false;
        for (int k = 0; k < M && M > 1; ++k)
            if ((*meshPoses)[k][ii].world != inst.world) return false;
        return true;
    };
    std::vector<StaticKey> staticKeys;
    bool anyMoving = false;
    for (size_t ii = 0; ii < framePose.size(); ++ii) {
        const auto& node = desc.nodes[framePose[ii].node];
        if (node.mesh < 0) continue;
        const bool st = isStatic(ii);
        const auto& prims = desc.meshes[node.mesh].primitives;
        for (size_t pi = 0; pi < prims.size(); ++pi) {
            if (prims[pi].indices.empty() || prims[pi].positions.empty()) continue;
            if (st)
                staticKeys.push_back({static_cast<uint32_t>(ii), static_cast<uint32_t>(pi),
                                      framePose[ii].node, framePose[ii].world});
            else
                anyMoving = true;
        }
    }
    const bool split = anyMoving && !staticKeys.empty();
    const bool reuse = split && prevStatic && prevStatic->keys == staticKeys;
    auto part = std::make_shared<StaticPart>();
    if (reuse) *part = *prevStatic;
    part->desc = &desc;
    part->keys = staticKeys;
    size_t nextStatic = 0;  // the next static key, in build order
    // Node worlds per pose, for skinned meshes' joints (computed only when a skin needs them).
    LazyWorlds frameWorlds(desc, framePose);
    std::vector<LazyWorlds> stepWorlds;
    for (int k = 0; k < M && M > 1; ++k) stepWorlds.emplace_back(desc, (*meshPoses)[k]);
    using Clock = std::chrono::steady_clock;
    // A skinned or morphed mesh instance: deformed at the frame pose and, when its deformation
    // changes over the shutter, at every step (then it moves like a rigid moving mesh: one
    // Embree time step per pose, emitters copied per instant).
    auto addDeforming = [&](size_t ii) {
        const auto& inst = framePose[ii];
        const auto& node = desc.nodes[inst.node];
        const auto& mesh = desc.meshes[node.mesh];
        const bool skinnedNode =
            node.skin >= 0 && static_cast<size_t>(node.skin) < desc.skins.size();
        if (skinnedNode) {  // the loader guarantees this; hand-built descriptions may not
            const auto& sk = desc.skins[node.skin];
            bool ok = sk.inverseBindMatrices.size() == sk.joints.size();
            for (int j : sk.joints) ok = ok && j >= 0 && size_t(j) < desc.nodes.size();
            if (!ok)
                throw Error(desc.sourceFile + ": skins[" + std::to_string(node.skin) +
                            "]: joints out of range or not one inverse bind matrix per joint");
        }
        auto keyAt = [&](const scene::NodeInstance& ni, LazyWorlds& worlds) {
            DeformKey key;
            const auto wts = scene::morphWeights(ni, mesh);
            key.weights.assign(wts.begin(), wts.end());
            if (skinnedNode) key.joints = scene::jointMatrices(desc.skins[node.skin], worlds.get());
            key.world = ni.world;
            return key;
        };
        const DeformKey frameKey = keyAt(inst, frameWorlds);
        std::vector<DeformKey> stepKeys;
        bool moving = false;
        for (int k = 0; k < M && M > 1; ++k) {
            stepKeys.push_back(keyAt((*meshPoses)[k][ii], stepWorlds[k]));
            moving = moving || !(stepKeys.back() == stepKeys[0]);
        }
        if (M > 1 && !moving) moving = !(stepKeys[0] == frameKey);
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const auto& prim = mesh.primitives[pi];
            if (prim.indices.empty() || prim.positions.empty()) continue;
            // Skinned vertices are in world space; the node's transform (and its handedness)
            // does not apply to them.
            const bool skin = skinnedNode && prim.skinned();
            if (skin) {  // the loader guarantees these; hand-built descriptions may not
                const auto& sk = desc.skins[node.skin];
                bool ok = prim.joints.size() == prim.weights.size() &&
                          prim.joints.size() == prim.positions.size() * 4 * prim.jointSets;
                for (uint16_t j : prim.joints) ok = ok && j < sk.joints.size();
                if (!ok)
                    throw Error(desc.sourceFile + ": nodes[" + std::to_string(inst.node) +
                                "]: skins[" + std::to_string(node.skin) + "] does not fit " +
                                prim.jsonPath + " (joint indices, counts)");
            }
            const bool flipped = !skin && glm::determinant(glm::mat3(inst.world)) < 0.f;
            MeshInstance mi;
            mi.name = "nodes[" + std::to_string(inst.node) + "] " + prim.jsonPath;
            mi.material = prim.material >= 0 ? prim.material : defaultMaterial;
            mi.flipped = flipped;
            deformPrimitive(prim, frameKey, skin, flipped, mi.positions, mi.normals, mi.tangents);
            ++rs->deformations_;
            if (moving) {
                mi.stepPositions.resize(static_cast<size_t>(M));
                mi.stepNormals.resize(static_cast<size_t>(M));
                mi.stepTangents.resize(static_cast<size_t>(M));
                for (int k = 0; k < M; ++k) {
                    deformPrimitive(prim, stepKeys[k], skin, flipped, mi.stepPositions[k],
                                    mi.stepNormals[k], mi.stepTangents[k]);
                    ++rs->deformations_;
                    for (const auto& p : mi.stepPositions[k]) rs->bounds_.grow(p);
                }
            }
            mi.uvs = prim.uvs;
            mi.indices = prim.indices;
            if (flipped)
                for (size_t i = 0; i + 2 < mi.indices.size(); i += 3)
                    std::swap(mi.indices[i + 1], mi.indices[i + 2]);
            for (const auto& p : mi.positions) rs->bounds_.grow(p);
            rs->meshes_.push_back(std::make_shared<const MeshInstance>(std::move(mi)));
        }
        ++rs->deformedMeshes_;
    };
    // A rigid primitive placed by world matrix w at the frame time (its steps, if it moves, are
    // the caller's).
    auto placeRigid = [&](const scene::PrimitiveDesc& prim, int node, const mat4& w, bool flipped) {
        MeshInstance mi;
        mi.name = "nodes[" + std::to_string(node) + "] " + prim.jsonPath;
        mi.material = prim.material >= 0 ? prim.material : defaultMaterial;
        mi.flipped = flipped;
        placePrimitive(prim, w, flipped, mi.positions, mi.normals, mi.tangents);
        mi.uvs = prim.uvs;
        mi.indices = prim.indices;
        if (flipped) {
            // Keep the winding counter-clockwise in world space so the geometric normal
            // (v1-v0)x(v2-v0) points to the front side.
            for (size_t i = 0; i + 2 < mi.indices.size(); i += 3)
                std::swap(mi.indices[i + 1], mi.indices[i + 2]);
        }
        return mi;
    };
    for (size_t ii = 0; ii < framePose.size(); ++ii) {
        const auto& inst = framePose[ii];
        const auto& node = desc.nodes[inst.node];
        if (node.light >= 0) {
            const auto& l = desc.lights[node.light];
            auto place = [&](const mat4& world, int instant) {
                PunctualLight pl;
                pl.type = l.type;
                pl.name = l.name;
                pl.instant = instant;
                pl.position = transformPoint(world, vec3(0.f));
                vec3 d = vec3(world * vec4(0.f, 0.f, -1.f, 0.f));
                float dl = glm::length(d);
                pl.direction = dl > 0.f ? d / dl : vec3(0.f, 0.f, -1.f);
                pl.intensity = l.color * l.intensity;
                pl.range = l.range.value_or(0.f);
                pl.cosInner = std::cos(l.innerConeAngle);
                pl.cosOuter = std::cos(l.outerConeAngle);
                if (!pl.intensity.isBlack()) rs->punctual_.push_back(pl);
            };
            bool lightMoves = false;
            for (int k = 0; k < K && K > 1 && !lightMoves; ++k)
                lightMoves = (*instantPoses)[k][ii].world != inst.world;
            if (lightMoves)
                for (int k = 0; k < K; ++k) place((*instantPoses)[k][ii].world, k);
            else
                place(inst.world, -1);
        }
        if (node.mesh < 0) continue;
        const auto& mesh = desc.meshes[node.mesh];
        const bool skinnedNode =
            node.skin >= 0 && static_cast<size_t>(node.skin) < desc.skins.size();
        if (skinnedNode || mesh.morphTargets() > 0) {
            const auto t0 = Clock::now();
            addDeforming(ii);
            rs->deformSeconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
            continue;
        }
        const mat4& w = inst.world;
        const bool flipped = glm::determinant(glm::mat3(w)) < 0.f;
        // Moving: the node's world matrix differs at some instant of the shutter.
        bool moving = false;
        for (int k = 1; k < M && !moving; ++k)
            moving = (*meshPoses)[k][ii].world != (*meshPoses)[0][ii].world;
        if (M > 1 && !moving) moving = (*meshPoses)[0][ii].world != w;
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const auto& prim = mesh.primitives[pi];
            if (prim.indices.empty() || prim.positions.empty()) continue;
            if (split && !moving && !animated[inst.node] && nextStatic < staticKeys.size() &&
                staticKeys[nextStatic].instance == ii && staticKeys[nextStatic].prim == pi) {
                const size_t k = nextStatic++;
                const auto id = static_cast<uint32_t>(rs->meshes_.size());
                if (reuse) {
                    // The previous frame's mesh, at the same index (the same description and
                    // static keys give the same build order).
                    MDLC_CHECK(part->ids[k] == id, "shared static mesh out of place");
                    rs->meshes_.push_back(part->meshes[k]);
                    ++rs->sharedMeshes_;
                    continue;
                }
                MeshInstance mi = placeRigid(prim, inst.node, w, flipped);
                for (const auto& p : mi.positions) part->bounds.grow(p);
                auto shared = std::make_shared<const MeshInstance>(std::move(mi));
                part->ids.push_back(id);
                part->meshes.push_back(shared);
                rs->meshes_.push_back(std::move(shared));
                continue;
            }
            MeshInstance mi = placeRigid(prim, inst.node, w, flipped);
            if (moving) {
                mi.stepPositions.resize(static_cast<size_t>(M));
                mi.stepNormals.resize(static_cast<size_t>(M));
                mi.stepTangents.resize(static_cast<size_t>(M));
                for (int k = 0; k < M; ++k) {
                    placePrimitive(prim, (*meshPoses)[k][ii].world, flipped, mi.stepPositions[k],
                                   mi.stepNormals[k], mi.stepTangents[k]);
                    for (const auto& p : mi.stepPositions[k]) rs->bounds_.grow(p);
                }
            }
            for (const auto& p : mi.positions) rs->bounds_.grow(p);
            rs->meshes_.push_back(std::make_shared<const MeshInstance>(std::move(mi)));
        }
    }
    MDLC_CHECK(!split || nextStatic == staticKeys.size(), "static meshes missed");
    if (rs->meshes_.empty() && rs->punctual_.empty() && !rs->env_)
        throw Error(desc.sourceFile +
                    ": the scene has nothing to render (no triangles, no lights)");

    if (split) rs->bounds_.grow(part->bounds);

    // Embree: the meshes that move (or all, without a split) in the scene itself; the static
    // ones in their mesh set, built once and shared by the frames that reuse it.
    rs->accel_ = std::make_unique<EmbreeAccel>();
    std::vector<bool> inSet(rs->meshes_.size(), false);
    if (split) {
        for (uint32_t id : part->ids) inSet[id] = true;
        if (!reuse) {
            auto set = std::make_shared<EmbreeMeshSet>();
            for (size_t k = 0; k < part->ids.size(); ++k) {
                const auto& m = part->meshes[k];
                set->addMesh(part->ids[k], m->positions, m->indices,
                             alphaTestOf(m, rs->materials_[m->material], rs->images_));
            }
            set->commit();
            part->set = std::move(set);
        }
        rs->accel_->addMeshSet(part->set, static_cast<uint32_t>(rs->meshes_.size()));
    }
    for (uint32_t mi = 0; mi < rs->meshes_.size(); ++mi) {
        if (inSet[mi]) continue;
        const auto& m = rs->meshes_[mi];
        std::vector<std::span<const vec3>> steps;
        if (m->moving())
            for (const auto& sp : m->stepPositions) steps.emplace_back(sp);
        else
            steps.emplace_back(m->positions);
        rs->accel_->addMesh(mi, steps, m->indices,
                            alphaTestOf(m, rs->materials_[m->material], rs->images_));
    }
    rs->accel_->commit();

    // Emissive triangles, with a power estimate for distributing area-light samples; a moving
    // emitter has one copy per instant (each with its full power). A shared static mesh's are
    // the previous frame's.
    auto emittersOf = [&](uint32_t mi, std::vector<EmissiveTriangle>& out) {
        const auto& m = *rs->meshes_[mi];
        const auto& mat = rs->materials_[m.material];
        if (mat.emissive.isBlack()) return;
        const int copies = m.moving() ? K : 1;
        for (int k = 0; k < copies; ++k) {
            const int instant = m.moving() ? k : -1;
            for (uint32_t t = 0; 3 * t + 2 < m.indices.size(); ++t) {
                vec3 corner[3];
                rs->trianglePositions(m, t, instant >= 0 ? rs->rayTime(instant) : -1.f, corner);
                const vec3 a = corner[0], b = corner[1], c = corner[2];
                float area = 0.5f * glm::length(glm::cross(b - a, c - a));
                if (!(area > 0.f)) continue;
                // Mean radiance from four points (centroid and the three edge-inward points).
                const vec2 probes[4] = {
                    {1.f / 3, 1.f / 3}, {1.f / 6, 1.f / 6}, {2.f / 3, 1.f / 6}, {1.f / 6, 2.f / 3}};
                Rgb le(0.f);
                for (const auto& q : probes) le += rs->emissionAt(mi, t, q.x, q.y);
                le /= 4.f;
                // Flux of a Lambertian emitter: Φ = π · L · A per emitting side.
                Rgb power = le * (kPi * area * (mat.doubleSided ? 2.f : 1.f));
                if (power.luminance() > 0.f) out.push_back({mi, t, area, power, instant});
            }
        }
    };
    if (split && !reuse) {
        part->emissive.resize(part->ids.size());
        for (size_t k = 0; k < part->ids.size(); ++k) emittersOf(part->ids[k], part->emissive[k]);
    }
    for (uint32_t mi = 0, k = 0; mi < rs->meshes_.size(); ++mi) {
        if (inSet[mi]) {
            const auto& e = part->emissive[k++];
            rs->emissive_.insert(rs->emissive_.end(), e.begin(), e.end());
        } else {
            emittersOf(mi, rs->emissive_);
        }
    }
    if (split) rs->static_ = std::move(part);
    return rs;
}

StepBlend RenderScene::stepAt(float time) const {
    StepBlend b;
    if (steps_ <= 1) return b;
    const float f = std::clamp(time, 0.f, 1.f) * static_cast<float>(steps_ - 1);
    int s0 = std::min(steps_ - 1, static_cast<int>(std::floor(f)));
    float wgt = f - static_cast<float>(s0);
    // Times that are steps (up to rounding) use that step alone.
    if (wgt < 1e-4f) wgt = 0.f;
    if (wgt > 1.f - 1e-4f) {
        s0 = std::min(steps_ - 1, s0 + 1);
        wgt = 0.f;
    }
    b.s0 = s0;
    b.s1 = std::min(steps_ - 1, s0 + 1);
    b.w = wgt;
    return b;
}

void RenderScene::trianglePositions(const MeshInstance& m, uint32_t prim, float time,
                                    vec3 out[3]) const {
    const uint32_t* idx = &m.indices[3 * prim];
    if (!m.moving() || time < 0.f) {
        for (int i = 0; i < 3; ++i) out[i] = m.positions[idx[i]];
        return;
    }
    const StepBlend b = stepAt(time);
    for (int i = 0; i < 3; ++i)
        out[i] = glm::mix(m.stepPositions[b.s0][idx[i]], m.stepPositions[b.s1][idx[i]], b.w);
}

vec2 RenderScene::uvAt(const MeshInstance& m, uint32_t prim, float u, float v) const {
    return uvOn(m, prim, u, v);
}

Rgb RenderScene::emissionAt(uint32_t mesh, uint32_t prim, float u, float v) const {
    const auto& m = *meshes_[mesh];
    const auto& mat = materials_[m.material];
    Rgb e = mat.emissive;
    if (e.isBlack()) return e;
    if (mat.emissiveTexture.valid()) {
        vec4 t = sampleTexture((*images_)[mat.emissiveTexture.image], mat.emissiveTexture,
                               uvAt(m, prim, u, v));
        e *= Rgb(t.x, t.y, t.z);
    }
    return e;
}

void RenderScene::pointOn(uint32_t mesh, uint32_t prim, float u, float v, vec3* p, vec3* n,
                          int instant) const {
    vec3 corner[3];
    trianglePositions(*meshes_[mesh], prim, instant >= 0 ? rayTime(instant) : -1.f, corner);
    const vec3 a = corner[0], b = corner[1], c = corner[2];
    *p = (1.f - u - v) * a + u * b + v * c;
    *n = glm::normalize(glm::cross(b - a, c - a));
}

SurfacePoint RenderScene::surfaceAt(const Ray& ray, const Hit& hit) const {
    const auto& m = *meshes_[hit.geomId];
    const auto& mat = materials_[m.material];
    const uint32_t* idx = &m.indices[3 * hit.primId];
    const float u = hit.u, v = hit.v, w = 1.f - u - v;
    // The pose at the ray's time: the frame pose for static meshes, else the two motion steps
    // around it blended as Embree does.
    vec3 P[3], N[3];
    vec4 T[3];
    const bool hasTangents = !m.tangents.empty();
    if (!m.moving()) {
        for (int i = 0; i < 3; ++i) {
            P[i] = m.positions[idx[i]];
            N[i] = m.normals[idx[i]];
            if (hasTangents) T[i] = m.tangents[idx[i]];
        }
    } else {
        const StepBlend sb = stepAt(ray.time);
        for (int i = 0; i < 3; ++i) {
            P[i] = glm::mix(m.stepPositions[sb.s0][idx[i]], m.stepPositions[sb.s1][idx[i]], sb.w);
            N[i] = glm::mix(m.stepNormals[sb.s0][idx[i]], m.stepNormals[sb.s1][idx[i]], sb.w);
            if (hasTangents)
                T[i] = glm::mix(m.stepTangents[sb.s0][idx[i]], m.stepTangents[sb.s1][idx[i]], sb.w);
        }
    }
    SurfacePoint sp;
    sp.position = w * P[0] + u * P[1] + v * P[2];
    sp.wo = -glm::normalize(ray.dir);
    vec3 ng = glm::normalize(hit.ng);
    vec3 ns = glm::normalize(w * N[0] + u * N[1] + v * N[2]);
    if (!isFinite(ns)) ns = ng;
    sp.uv = uvAt(m, hit.primId, u, v);

    // Normal map (glTF 3.9.3): n = normalize(T·x + B·y + N·z), B = (N × T)·w, with the
    // tangent-space normal (2·rgb − 1) scaled in x and y by normalTexture.scale.
    if (mat.normalTexture.valid() && hasTangents) {
        vec4 t4 = w * T[0] + u * T[1] + v * T[2];
        vec3 t = vec3(t4);
        t = t - glm::dot(t, ns) * ns;
        float tl = glm::length(t);
        if (tl > 1e-8f) {
            t /= tl;
            vec3 b = glm::cross(ns, t) * (t4.w < 0.f ? -1.f : 1.f);
            vec4 tex = sampleTexture((*images_)[mat.normalTexture.image], mat.normalTexture, sp.uv);
            vec3 tn(2.f * tex.x - 1.f, 2.f * tex.y - 1.f, 2.f * tex.z - 1.f);
            tn.x *= mat.normalTexture.scale;
            tn.y *= mat.normalTexture.scale;
            vec3 mapped = tn.x * t + tn.y * b + tn.z * ns;
            float ml = glm::length(mapped);
            if (ml > 1e-8f) ns = mapped / ml;
        }
    }

    // Two-sided shading: geometry always reflects from the side it is seen from; emission is
    // one-sided unless the material is double-sided (glTF doubleSided).
    sp.frontFace = glm::dot(ng, sp.wo) >= 0.f;
    if (!sp.frontFace) {
        ng = -ng;
        ns = -ns;
    }
    // Keep the shading normal in the visible hemisphere of the geometric one.
    if (glm::dot(ns, sp.wo) <= 0.f) {
        ns = glm::normalize(ns - (glm::dot(ns, sp.wo) - 1e-3f) * sp.wo);
    }
    sp.ng = ng;
    sp.ns = ns;

    Rgb base = mat.baseColor;
    if (mat.baseColorTexture.valid()) {
        vec4 t = sampleTexture((*images_)[mat.baseColorTexture.image], mat.baseColorTexture, sp.uv);
        base *= Rgb(t.x, t.y, t.z);
    }
    float metallic = mat.metallic, roughness = mat.roughness;
    if (mat.metallicRoughnessTexture.valid()) {
        vec4 t = sampleTexture((*images_)[mat.metallicRoughnessTexture.image],
                               mat.metallicRoughnessTexture, sp.uv);
        roughness *= t.y;  // glTF: green = roughness, blue = metalness
        metallic *= t.z;
    }
    sp.brdf = makeBrdfParams(base, metallic, roughness);
    if (sp.frontFace || mat.doubleSided) sp.emission = emissionAt(hit.geomId, hit.primId, u, v);
    return sp;
}

}  // namespace mdlc::render
