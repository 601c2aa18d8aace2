#pragma once
// Indirect light as virtual point lights (instant global illumination, Keller 1997): light
// paths are traced from the emitters (the direct light points, chosen by power); at each
// diffuse surface hit, an oriented cosine light records the path's power reflected by the
// surface's diffuse response: I = Φ · ρ_d / π (a cosine emitter of intensity I emits π·I).
//
// Clamping policy: a VPL's geometric term is clamped at the distance d_c = clamp × the scene's
// bounding-box diagonal: G = cos φ / max(d², d_c²), which removes the 1/d² singularity near
// VPLs at the cost of a documented bias (energy lost near corners). Brute force and every cut
// method evaluate VPLs through the same evalResponse(), so comparisons stay exact.

#include <vector>

#include "light/light_points.h"

namespace mdlc::light {

/// Appends the VPLs to lights.oriented (flagged with clampDist2 > 0). Uses the light points
/// already in `lights` (direct light) as the sources. Deterministic in opts.seed.
void addVirtualPointLights(const render::RenderScene& scene, const LightPointOptions& opts,
                           LightPoints& lights);

}  // namespace mdlc::light
