#pragma once
// Environment light points: the map is split into `count` regions of equal power (median cut
// over luminance × solid angle, Debevec 2005; regions split along their longer angular side so
// they stay compact), and each region becomes one directional light at its power centroid
// carrying the integral of its region: E = Σ_pixels L · Δω (RGB). Stratified by construction;
// deterministic (the cut positions depend only on the map).

#include <vector>

#include "light/light_points.h"
#include "render/environment.h"

namespace mdlc::light {

void makeEnvironmentLights(const render::Environment& env, int count,
                           std::vector<DirectionalLight>& out);

}  // namespace mdlc::light
