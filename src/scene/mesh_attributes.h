#pragma once
// Derived per-vertex attributes for triangle primitives: triangulation of strips and fans, flat
// and smooth normals, and tangent frames from UVs. Used by the glTF loader; independent of it so
// procedural geometry (tests, analytic scenes) can reuse the same conventions.
//
// All functions expect indices that are already validated (< positions.size()).

#include <cstdint>
#include <vector>

#include "scene/scene_desc.h"

namespace mdlc::scene {

/// TRIANGLE_STRIP -> triangle list with glTF 2.0's ordering (spec 3.7.2.1), which keeps every
/// triangle's winding consistent: triangle i = (v[i], v[i+1+i%2], v[i+2-i%2]).
std::vector<uint32_t> stripToTriangles(const std::vector<uint32_t>& strip);
/// TRIANGLE_FAN -> triangle list, triangle i = (v[i+1], v[i+2], v[0]) as in the spec.
std::vector<uint32_t> fanToTriangles(const std::vector<uint32_t>& fan);

/// Area-weighted vertex normals (sum of unnormalized face normals, then normalized). A vertex
/// whose faces are all degenerate gets (0, 0, 1).
std::vector<vec3> computeSmoothNormals(const std::vector<vec3>& positions,
                                       const std::vector<uint32_t>& indices);

/// Flat shading as glTF requires when NORMAL is absent: every triangle gets its own three
/// vertices (positions, uvs, tangents, skin influences and morph displacements are duplicated,
/// indices become 0..3T-1; flatNormals is set) and the normal
/// of its plane. Degenerate triangles get (0, 0, 1); they have no area and are never hit.
void makeFlatNormals(PrimitiveDesc& prim);

/// Per-vertex tangents from positions, normals and uvs (all required), MikkTSpace-like: each
/// triangle's dP/du and -dP/dv directions are accumulated per corner weighted by the corner
/// angle, then Gram-Schmidt-orthogonalized against the vertex normal.
///
/// Handedness follows glTF: bitangent = cross(normal, tangent.xyz) * w must point towards
/// *decreasing* v (glTF UVs have v = 0 at the image top and normal maps have +Y up), so an
/// unmirrored mapping gets w = +1, as the Khronos sample viewer's derivative tangents imply.
/// Vertices whose triangles have degenerate UVs get an arbitrary tangent orthogonal to the normal.
void computeTangents(PrimitiveDesc& prim);

}  // namespace mdlc::scene
