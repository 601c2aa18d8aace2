#pragma once
// Indirect light as virtual point lights (instant global illumination, Keller 1997): light
// paths are traced from the emitters (the direct light points, chosen by power); at each
// diffuse surface hit, an oriented cosine light records the path's power reflected by the
// surface's diffuse response: I = Φ · ρ_d / π (a cosine emitter of intensity I emits π·I).
// docs/indirect.md has the derivation and the bookkeeping; in short:
//
//  - opts.indirect = N light paths (not VPLs): each deposits one VPL per bounce, up to
//    opts.indirectDepth, so there are at most N·depth VPLs (fewer where paths escape or meet
//    surfaces with no diffuse albedo). No VPL at the source itself: every VPL is light that has
//    bounced at least once, so direct light (the original light points) is never counted twice.
//  - Source k (flux Φ_k: omni 4πI, cosine πI, spot 2πI∫P(c)dc, directional E·πr² over the
//    scene's bounding disk) gets the e_k = N·Φ_k/Φ expected paths of systematic sampling along
//    the luminance CDF; each path carries Φ_k/e_k (RGB). Directions are stratified per source;
//    omni and spot range windows W(d) are applied to the path's power at its first hit.
//  - ρ_d = (1 − metallic)·(1 − 0.04)·baseColor (the glTF diffuse lobe with the Fresnel term at
//    its normal-incidence value F0 = 0.04). Bounces are cosine-sampled about the shading normal
//    with weight ρ_d; no Russian roulette. Emissive surfaces reflect like any other.
//  - Deterministic in opts.seed, independent of the thread count (one random stream per path,
//    output in path order).
//
// Clamping policy: a VPL's geometric term is clamped at the distance d_c = clamp × the scene's
// bounding-box diagonal: G = cos φ / max(d², d_c²), which removes the 1/d² singularity near
// VPLs at the cost of a documented bias (energy lost near corners). Brute force and every cut
// method evaluate VPLs through the same evalResponse(), so comparisons stay exact. A clamp of 0
// is stored as the smallest normal float, so clampDist2 > 0 still identifies every VPL.

#include <vector>

#include "light/light_points.h"

namespace mdlc::light {

/// Appends the VPLs to lights.oriented (flagged with clampDist2 > 0). Uses the light points
/// already in `lights` (direct light) as the sources. Deterministic in opts.seed.
void addVirtualPointLights(const render::RenderScene& scene, const LightPointOptions& opts,
                           LightPoints& lights);

}  // namespace mdlc::light
