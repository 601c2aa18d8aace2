// PLACEHOLDER: being implemented (environment map loading and lookup).
#include "render/environment.h"

#include "core/error.h"

namespace mdlc::render {
std::unique_ptr<Environment> Environment::load(const EnvironmentOptions& opts) {
    throw Error(opts.file + ": environment maps are not implemented yet");
}
Environment::Environment(int width, int height, std::vector<float> rgb, float intensity,
                         float rotateDegrees)
    : width_(width),
      height_(height),
      rgb_(std::move(rgb)),
      intensity_(intensity),
      rotation_(rotateDegrees) {}
Rgb Environment::radiance(const vec3&) const {
    return Rgb(0.f);
}
Rgb Environment::pixel(int, int) const {
    return Rgb(0.f);
}
vec3 Environment::direction(float, float) const {
    return vec3(0.f, 1.f, 0.f);
}
}  // namespace mdlc::render
