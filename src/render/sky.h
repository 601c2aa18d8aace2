#pragma once
// An analytic sky for scenes and tests that need an environment without downloading one: a
// lat-long map (environment.h's mapping, rotation 0) of
//
//   sky    (elevation e > 0)  L = s · (horizon + (zenith − horizon) · sin(e)^½)
//                                 + glow · sunColor · exp(−γ² / (2 · (10°)²))
//   ground (e < 0)            L = s · ground
//   sun disk (γ < size/2)     L = sunColor · E_sun / Ω_sun,   Ω_sun = 2π (1 − cos(size/2))
//
// with γ the angle to the sun, s = skyIntensity and E_sun = sunIntensity: the sun disk's
// irradiance on a surface facing it (like a glTF directional light's intensity, lux used as
// irradiance), independent of its size. The sky colours are radiances. Every pixel is the mean
// of 4 × 4 sub-pixel samples (16 × 16 for pixels the sun touches), and the sun's coverage is
// renormalised so that Σ_pixels L_sun · Δω = E_sun · sunColor exactly whenever the disk is wholly
// above the horizon (a sun smaller than a pixel still carries its full irradiance). The sun
// below the horizon is hidden by the ground.
//
// Directions: elevation e above the horizon (the XZ plane) and azimuth a measured from +Z
// toward +X: toward the sun = (cos e sin a, sin e, cos e cos a) (so azimuth 0 is the map's
// column u = 0 and azimuth 90° is u = ¼).

#include <vector>

#include "core/color.h"
#include "core/math.h"

namespace mdlc::render {

struct SkyOptions {
    float sunElevation = 35.f;  ///< degrees above the horizon
    float sunAzimuth = 30.f;    ///< degrees, from +Z toward +X
    float sunSize = 2.f;        ///< angular diameter, degrees (0 = a one-pixel sun)
    float sunIntensity = 3.f;   ///< irradiance of the disk at normal incidence (× sunColor)
    Rgb sunColor{1.f, 0.93f, 0.82f};
    Rgb zenith{0.16f, 0.3f, 0.7f};   ///< radiance straight up
    Rgb horizon{0.7f, 0.8f, 0.95f};  ///< radiance at the horizon
    Rgb ground{0.1f, 0.09f, 0.08f};  ///< radiance below the horizon
    float glow = 0.3f;               ///< circumsolar glow radiance (× sunColor), 0 = none
    float skyIntensity = 1.f;        ///< scales zenith, horizon and ground
};

/// Unit direction toward the sun's centre.
vec3 sunDirection(const SkyOptions& o);

/// The sky as linear RGB, width*height*3 floats, row 0 at the top (+Y). Throws mdlc::Error for
/// a size below 2 × 1 or a negative/non-finite parameter.
std::vector<float> makeSky(const SkyOptions& o, int width, int height);

}  // namespace mdlc::render
