#pragma once
// Per-pixel gather-point generation: stratified film samples under the pixel filter, lens
// samples (depth of field) and shutter times, each traced into the scene.

#include <cstdint>
#include <string>
#include <vector>

#include "gather/gather_point.h"
#include "render/camera.h"
#include "render/render_scene.h"

namespace mdlc::gather {

enum class PixelFilter { Box, Gaussian };

struct GatherOptions {
    int spp = 1;
    PixelFilter filter = PixelFilter::Box;
    /// Gaussian: support radius in pixels and standard deviation (pbrt's truncated Gaussian,
    /// w(x) = max(0, e^{−x²/2σ²} − e^{−r²/2σ²}) per axis).
    float filterRadius = 1.5f;
    float filterSigma = 0.5f;
    uint64_t seed = 0;
};

/// Parses "box" or "gaussian"; throws mdlc::Error otherwise.
PixelFilter parseFilter(const std::string& name);
const char* filterName(PixelFilter f);

/// The gather point a camera ray makes: the surface it hits (shading frame, material, the
/// emission it sees), or, when it escapes, just the environment's radiance. Carries the ray's
/// time; strength is left 0.
GatherPoint traceGatherPoint(const render::RenderScene& scene, const render::Ray& ray);

/// Fills out with the spp gather points of pixel (px, py) (display coordinates). Strengths are
/// filter weights normalised to sum to 1. Deterministic in (seed, px, py).
/// Sample s uses three independent correlated multi-jittered patterns: film (2D), lens (2D)
/// and time (1D), so each dimension is stratified on its own.
void makeGatherPoints(const render::RenderScene& scene, const render::Camera& camera,
                      const GatherOptions& opts, int px, int py, std::vector<GatherPoint>& out);

}  // namespace mdlc::gather
