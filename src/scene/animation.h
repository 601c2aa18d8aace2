#pragma once
// Sampling glTF animations (spec 3.11 "Animations" and Appendix C "Interpolation") and posing a
// SceneDesc at a time t, e.g. for motion blur. The data structures are in scene_desc.h; the
// loader fills them (see docs/scene-loading.md, "Animations").
//
// Times are in seconds on the file's timeline: all animations (and all of their samplers) are
// evaluated at the same t. Outside a sampler's key range its first / last key value holds.

#include <string>
#include <utility>
#include <vector>

#include "scene/scene_desc.h"

namespace mdlc::scene {

/// The value of `sampler` at time t, for a channel animating `path`:
/// - xyz = translation or scale (w = 0), or a unit quaternion (x, y, z, w) for rotation;
/// - Step: the value of the last key with time <= t;
/// - Linear: lerp for translation/scale; for rotation, slerp along the shorter arc (the second
///   key is negated when the keys' dot product is negative), as in the spec's Appendix C;
/// - CubicSpline: the spec's cubic Hermite spline, p(u) = (2u³−3u²+1)v_k + t_d(u³−2u²+u)b_k +
///   (−2u³+3u²)v_{k+1} + t_d(u³−u²)a_{k+1}, with t_d = t_{k+1} − t_k, u = (t − t_k)/t_d,
///   b_k the out-tangent of key k and a_{k+1} the in-tangent of key k+1;
/// - t <= first key time (or NaN): the first key's value; t >= last key time: the last's;
/// - rotations are normalised after interpolation (and the two keys before it).
/// A sampler without keys, or with fewer values than its keys need, yields the identity
/// transform component (0 translation, unit scale, identity rotation).
vec4 sampleAnimation(const AnimationSampler& sampler, AnimPath path, float t);

/// The morph weights of a weights sampler (AnimPath::Weights) at time t: sampler.width values,
/// interpolated per weight as sampleAnimation does for translations (Step, Linear, the spec's
/// cubic Hermite spline; clamped to the first / last key outside the key range). Zeros for a
/// sampler without keys or with too few values.
std::vector<float> sampleWeights(const AnimationSampler& sampler, float t);

/// Writes the animated TRS (and morph weights, into NodeDesc::weights) at time t into scene.nodes:
/// animation `animationIndex`, or all of them in index order when -1 (a later animation wins where
/// two target the same node and path). Components that are not animated keep their values, so call
/// it on a copy of the loaded (rest-pose) scene. Throws mdlc::Error for an animation index out of
/// range or a channel that cannot be applied (node or sampler index out of range, a node given by a
/// matrix, a sampler whose value count does not match its keys); the loader never produces
/// such channels. Nothing is modified when it throws.
void applyAnimations(SceneDesc& scene, float t, int animationIndex = -1);

/// flattenNodes() of the scene posed at time t (only the nodes are copied, not the meshes).
std::vector<NodeInstance> flattenNodesAt(const SceneDesc& scene, float t, int animationIndex = -1);

/// [start, end] of animation `animationIndex`, or the union over all animations for -1;
/// {0, 0} when there are none. Throws mdlc::Error for an index out of range.
std::pair<float, float> animationTimeRange(const SceneDesc& scene, int animationIndex = -1);

/// The animations' names in index order (empty for unnamed ones).
std::vector<std::string> animationNames(const SceneDesc& scene);

/// Selects an animation for an option such as `--animation NAME|INDEX`: a string of decimal
/// digits is an index, anything else an exact name (the first animation with that name).
/// Throws mdlc::Error naming the scene file and listing the available animations
/// ("0: 'walk', 1: (unnamed)") when there is no such animation.
int findAnimation(const SceneDesc& scene, const std::string& nameOrIndex);

}  // namespace mdlc::scene
