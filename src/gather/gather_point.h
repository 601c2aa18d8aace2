#pragma once
// Gather points: the camera side of the pixel sum. Each is a camera-ray sample of one pixel
// (a film position under the pixel filter, a lens position, a time) that found a surface, or
// that escaped (then it only carries the background radiance).
//
//   pixel = Σ_j S_j · ( Le_j + Σ_i M_ji G_ji V_ji I_i )        Σ_j S_j = 1

#include <cstdint>
#include <vector>

#include "core/color.h"
#include "core/math.h"
#include "render/brdf.h"

namespace mdlc::gather {

struct GatherPoint {
    vec3 position{0.f};
    vec3 ng{0.f, 0.f, 1.f};  ///< unit geometric normal, on the side of wo
    vec3 ns{0.f, 0.f, 1.f};  ///< unit shading normal, on the side of wo
    vec3 wo{0.f, 0.f, 1.f};  ///< unit, toward the camera
    BrdfParams brdf;
    Rgb emission{0.f};     ///< radiance the camera sees directly (emitter or background)
    float strength = 0.f;  ///< filter weight / N: a pixel's strengths sum to 1
    float time = 0.f;      ///< shutter-relative time in [0, 1] (the Embree ray time)
    uint16_t instant = 0;  ///< the time instant (motion blur); lights of other instants are dark
    bool surface = false;  ///< false: the camera ray escaped; only emission counts
    // What the camera ray hit, for image-space methods that compare neighbouring pixels
    // (reconstruction cuts): the mesh instance, its material, and the distance along the ray.
    uint32_t mesh = kNoMesh;
    int32_t material = -1;
    float depth = 0.f;
    static constexpr uint32_t kNoMesh = 0xFFFFFFFFu;
};

}  // namespace mdlc::gather
