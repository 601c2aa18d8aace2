#pragma once
// Deforming meshes (glTF 2.0 §3.7.2.2 morph targets, §3.7.3 skins): the vertices of a primitive
// at one pose, morphed first (base + Σ w_k · target_k) and then skinned
// (Σ w_i · jointMatrix[j_i] · v, jointMatrix = world(joint) · inverseBindMatrix). Skinned
// vertices are in world space: the transform of the node that instantiates the mesh is ignored,
// as the specification requires. Normals are skinned with the inverse transpose, tangents
// (xyz) with the matrix itself. The render scene calls these once per pose of a deforming mesh
// (render/render_scene.cpp); nothing here knows about Embree.

#include <span>
#include <vector>

#include "scene/scene_desc.h"

namespace mdlc::scene {

/// A primitive's vertices at one pose.
struct DeformedVertices {
    std::vector<vec3> positions, normals;
    std::vector<vec4> tangents;  ///< empty when the primitive has none
};

/// The world matrix of every node (indexed like scene.nodes) at the pose `instances`
/// (flattenNodes / flattenNodesAt); nodes outside the chosen scene get their rest pose (the
/// product of their ancestors' local matrices).
std::vector<mat4> nodeWorlds(const SceneDesc& scene, const std::vector<NodeInstance>& instances);

/// world(joints[j]) · inverseBindMatrices[j] for every joint of the skin.
std::vector<mat4> jointMatrices(const SkinDesc& skin, const std::vector<mat4>& worlds);

/// The morph weights a node instance uses: its own (node.weights, as animated), else the mesh's
/// defaults (mesh.weights).
std::span<const float> morphWeights(const NodeInstance& instance, const MeshDesc& mesh);

/// The primitive's local-space vertices morphed by `weights` (one per target; extra or missing
/// weights count as 0). Normals and tangents are renormalised; a primitive whose normals the
/// loader made flat gets flat normals of its morphed triangles instead.
void morphPrimitive(const PrimitiveDesc& prim, std::span<const float> weights,
                    DeformedVertices& out);

/// Skins `v` (local space, e.g. from morphPrimitive) in place into world space with the joint
/// matrices of the primitive's skin (jointMatrices). Requires prim.skinned() and every joint
/// value < joints.size() (the loader checks both).
void skinVertices(const PrimitiveDesc& prim, const std::vector<mat4>& joints, DeformedVertices& v);

}  // namespace mdlc::scene
