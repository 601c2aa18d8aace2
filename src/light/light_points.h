#pragma once
// Light points: the one set of point lights that every method (brute force, lightcuts, MDLC,
// reconstruction cuts) sums over. All illumination is converted into these three types, each of
// which will get its own light tree:
//
//   omni        isotropic point light           L = f·cosθ · I / d² · W(d)
//   oriented    cosine emitter or spot light    L = f·cosθ · I · P(cos φ) / d² · W(d)
//               (area-light samples, spots)       P = max(0, cos φ) (cosine) or the glTF spot
//                                                 profile; φ = angle between the light's
//                                                 direction and the way to the gather point
//   directional light at infinity               L = f·cosθ · E
//
// with f the BRDF at the gather point, θ the angle between its shading normal and the way to the
// light, d the distance and W the glTF range window (1 without a range). Visibility multiplies
// each term. Closed set: to add a type, add a struct and a vector to LightPoints (and to
// count()), a case to LightType (and kNumLightTypes), its evaluation (integrator/pair_eval.h), its
// leaves in the light-tree build (light_tree.cpp) and its bounds (bounds.cpp,
// mdlc/pair_bounds.cpp), and its vector to brute force's sum (integrator/brute_force.cpp); the cut
// methods loop over the types 0 .. kNumLightTypes − 1.
//
// Memory per light point: 32 bytes (omni), 56 (oriented), 32 (directional).

#include <cstdint>
#include <vector>

#include "core/color.h"
#include "core/math.h"

namespace mdlc::render {
class RenderScene;
}

namespace mdlc::light {

enum class LightType : uint8_t { Omni = 0, Oriented = 1, Directional = 2 };

/// The time instant of a light point (motion blur): a light that moves during the shutter has
/// one light point per instant, each interacting only with gather points of its instant; a
/// static light has kAllInstants and serves every instant.
inline constexpr uint16_t kAllInstants = 0xFFFF;
inline constexpr int kNumLightTypes = 3;

struct OmniLight {
    vec3 position;
    Rgb intensity;    ///< radiant intensity (W/sr, or cd used as such)
    float range = 0;  ///< glTF range; 0 = none
    uint16_t instant = kAllInstants;
    uint16_t pad = 0;
};

enum class Profile : uint8_t { Cosine = 0, Spot = 1 };

struct OrientedLight {
    vec3 position;
    vec3 direction;  ///< unit: the surface normal (cosine) or the spot axis
    Rgb intensity;   ///< on-axis radiant intensity
    float range = 0;
    /// Spot profile (glTF KHR_lights_punctual): P = clamp(cosφ·scale + offset, 0, 1)²,
    /// scale = 1 / max(0.001, cos inner − cos outer), offset = −cos outer · scale.
    float spotScale = 0, spotOffset = 0;
    /// Squared clamp distance of the geometric term, G = P(cos φ)/max(d², clampDist2): 0 for
    /// emitter samples and spots, > 0 for virtual point lights (vpl.h).
    float clampDist2 = 0;
    Profile profile = Profile::Cosine;
    uint8_t pad = 0;
    uint16_t instant = kAllInstants;
};

struct DirectionalLight {
    vec3 direction;  ///< unit: the way the light travels
    Rgb irradiance;  ///< on a surface facing the light
    uint16_t instant = kAllInstants;
    uint16_t pad = 0;
    float pad2 = 0;
};

struct LightPoints {
    std::vector<OmniLight> omni;
    std::vector<OrientedLight> oriented;
    std::vector<DirectionalLight> directional;

    size_t size() const { return omni.size() + oriented.size() + directional.size(); }
    size_t count(LightType t) const {
        return t == LightType::Omni
                   ? omni.size()
                   : (t == LightType::Oriented ? oriented.size() : directional.size());
    }
};

struct LightPointOptions {
    int areaSamples = 256;  ///< budget of oriented samples over all emissive triangles
    int envSamples = 1024;  ///< directional light points from the environment (if any)
    int indirect = 0;       ///< light paths for indirect light, each leaving ≤ indirectDepth VPLs
    int indirectDepth = 1;  ///< bounces traced from the emitters (1 = one-bounce indirect)
    /// VPL distance clamp as a fraction of the scene's bounding-box diagonal (see vpl.h).
    float indirectClamp = 0.05f;
    uint64_t seed = 0;
};

/// Converts the scene's punctual lights and emissive triangles into light points.
/// Emissive triangles share the budget in proportion to their power (systematic sampling: the
/// expected count of triangle k is N·Φ_k/Φ; each sample carries an equal share Φ/N of the power,
/// so the estimate is unbiased even for triangles that receive no sample). Samples on a
/// triangle are stratified. Double-sided emitters emit from both faces (one light per face).
/// Deterministic for a seed.
LightPoints makeLightPoints(const render::RenderScene& scene, const LightPointOptions& opts);

/// The glTF range window (KHR_lights_punctual, as the Khronos sample viewer uses it):
/// W(d) = clamp(1 − (d/range)⁴, 0, 1) / 1 — the 1/d² is applied separately.
inline float rangeWindow(float d2, float range) {
    if (range <= 0.f) return 1.f;
    float r2 = d2 / (range * range);
    return std::clamp(1.f - r2 * r2, 0.f, 1.f);
}

inline float spotProfile(const OrientedLight& l, float cosPhi) {
    if (l.profile == Profile::Cosine) return std::max(0.f, cosPhi);
    float a = std::clamp(cosPhi * l.spotScale + l.spotOffset, 0.f, 1.f);
    return a * a;
}

}  // namespace mdlc::light
