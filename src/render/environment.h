#pragma once
// An HDR environment: a lat-long (equirectangular) radiance map at infinity. Camera rays that
// escape see it; makeEnvironmentLights() turns it into directional light points.
//
// Mapping (as pbrt's and Blender's equirectangular convention, +Y up): a direction
// d = (sin θ sin φ', cos θ, sin θ cos φ') with θ ∈ [0, π] from +Y and φ' = φ − rotation;
// pixel column u = φ / 2π, row v = θ / π (row 0 at the top = +Y).

#include <memory>
#include <string>
#include <vector>

#include "core/color.h"
#include "core/math.h"

namespace mdlc::render {

struct EnvironmentOptions {
    std::string file;           ///< lat-long image readable by OpenImageIO (EXR, HDR, ...)
    float intensity = 1.f;      ///< radiance scale
    float rotateDegrees = 0.f;  ///< rotation about +Y
};

class Environment {
  public:
    /// Reads the map. Throws mdlc::Error naming the file when it cannot be read or is empty.
    static std::unique_ptr<Environment> load(const EnvironmentOptions& opts);
    /// From pixels in memory (linear RGB, width*height*3, row 0 at the top), for tests and
    /// generated skies.
    Environment(int width, int height, std::vector<float> rgb, float intensity = 1.f,
                float rotateDegrees = 0.f);

    /// Radiance arriving from direction dir (unit or not), bilinear in the map.
    Rgb radiance(const vec3& dir) const;
    int width() const { return width_; }
    int height() const { return height_; }
    /// Pixel (x, y) radiance × intensity.
    Rgb pixel(int x, int y) const;
    /// Unit direction through the centre of map coordinates (u, v) in [0,1]².
    vec3 direction(float u, float v) const;

  private:
    int width_ = 0, height_ = 0;
    std::vector<float> rgb_;
    float intensity_ = 1.f;
    float rotation_ = 0.f;  // radians
};

}  // namespace mdlc::render
