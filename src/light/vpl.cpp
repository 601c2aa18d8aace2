// PLACEHOLDER: being implemented (virtual point lights).
#include "light/vpl.h"

namespace mdlc::light {
void addVirtualPointLights(const render::RenderScene&, const LightPointOptions&, LightPoints&) {}
}  // namespace mdlc::light
