// glTF 2.0 metallic-roughness BRDF: parameter preparation. The evaluation itself is inline in
// brdf.h (hot path); see docs/brdf.md.

#include "render/brdf.h"

#include <cmath>

namespace mdlc {

namespace {
/// Clamps to [lo, hi]; NaN maps to nanValue (std::clamp would pass NaN through).
float clampOr(float v, float lo, float hi, float nanValue) {
    if (std::isnan(v)) return nanValue;
    return std::min(hi, std::max(lo, v));
}
}  // namespace

BrdfParams makeBrdfParams(Rgb baseColor, float metallic, float roughness) {
    BrdfParams p;
    p.baseColor = Rgb(clampOr(baseColor.r, 0.f, 1.f, 0.f), clampOr(baseColor.g, 0.f, 1.f, 0.f),
                      clampOr(baseColor.b, 0.f, 1.f, 0.f));
    p.metallic = clampOr(metallic, 0.f, 1.f, 0.f);
    p.roughness = clampOr(roughness, kMinRoughness, 1.f, 1.f);
    return p;
}

}  // namespace mdlc
