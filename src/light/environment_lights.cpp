// PLACEHOLDER: being implemented (median-cut environment light points).
#include "light/environment_lights.h"

namespace mdlc::light {
void makeEnvironmentLights(const render::Environment&, int, std::vector<DirectionalLight>&) {}
}  // namespace mdlc::light
