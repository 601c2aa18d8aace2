#pragma once
// Environment light points: the map is split into `count` regions of equal power (median cut
// over luminance × solid angle, Debevec 2005; regions split along their longer angular side so
// they stay compact), and each region becomes one directional light at its power centroid
// carrying the integral of its region: E = Σ_pixels L · Δω (RGB). Stratified by construction;
// deterministic (the cut positions depend only on the map).
//
// Approximation (known, and the only one): each region's light arrives from a single direction,
// the power-weighted mean direction of its pixels. The total irradiance of the map is carried
// exactly (Σ_i E_i = ∫ L dω over the pixels), but a surface sees a region's light at one
// cosine and one BRDF value instead of their average over the region, and a region is either
// wholly visible or wholly occluded. Both errors shrink with the region size (more samples), and
// vanish for a region that is a single pixel.
//
// Details (docs/environment.md):
//  - pixel power  p(x, y) = luminance(L(x, y)) · Δω(y), L = pixel(x, y) (intensity applied);
//  - Δω(y) = (2π/W) (cos θ_y − cos θ_{y+1}), θ_y = y π / H: the exact solid angle of row y's
//    pixels (= (2π/W)(π/H) sin θ_centre to second order in 1/H; sums to exactly 4π);
//  - a region [x0,x1) × [y0,y1) destined for k ≥ 2 lights is cut across its longer angular side
//    (longitude extent (x1−x0)·2π/W · sin θ_centre against latitude extent (y1−y0)·π/H) at the
//    pixel boundary whose power fraction is nearest ⌊k/2⌋/k; its halves receive
//    k₁ = round(k·P₁/P) and k − k₁ lights (= ⌊k/2⌋ and ⌈k/2⌉ whenever the cut hits the fraction
//    to within one light's share), but never 0 lights for a half with power, nor any for a half
//    without. Regions of one pixel, or destined for one light, are leaves;
//  - a pixel brighter than one light's share P/count (a sun) cannot be split: it becomes one
//    light and its unused budget would be lost. So the budget is raised until the cut places
//    `count` lights: the largest internal budget c >= count whose cut gives at most `count`
//    regions (steps c += count − regions(c), then bisection; each try is a cut without the
//    per-region sums). The result: exactly `count` lights whenever the map has at least `count`
//    pixels with power (at most a few fewer in rare cases where no budget hits `count`
//    exactly), every region of power P/c except single pixels brighter than that; with fewer
//    lit pixels than `count`, one light per lit pixel. Zero-power regions give no light;
//  - power sums come from a summed-area table (double, 8 bytes per pixel): the cut search is a
//    binary search, so one cut costs O(count·log W), the table and the region sums O(W·H)
//    (measured: 100k lights on a 1024 × 512 sky with a sun, budget search included, 0.07 s).

#include <cstdint>
#include <vector>

#include "light/light_points.h"
#include "render/environment.h"

namespace mdlc::light {

/// One median-cut region: the pixel rectangle [x0, x1) × [y0, y1), its power Σ p(x, y) and the
/// directional light it becomes.
struct EnvironmentRegion {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    double power = 0.0;
    DirectionalLight light;
};

/// Solid angle of one pixel of row y of a width × height lat-long map (all of a row's pixels
/// are equal): Δω = (2π/W)(cos(yπ/H) − cos((y+1)π/H)).
double environmentPixelSolidAngle(int y, int width, int height);

/// Work done by one medianCutEnvironment call: its cost in operations, which tests can bound
/// whatever the machine's speed.
struct MedianCutStats {
    int64_t cutPasses = 0;   ///< passes of the recursive cut: the budget search's tries + the last
    int64_t splits = 0;      ///< regions split in two, over all passes
    int64_t cutProbes = 0;   ///< power-table look-ups of the cut searches, over all passes
    int64_t pixelReads = 0;  ///< map pixels read: the table's, then the regions' sums
};

/// The median cut into (at most, and as a rule exactly) count regions of non-zero power, in a
/// deterministic order. They partition the map's pixels with power. Sets *stats to its work
/// when given.
std::vector<EnvironmentRegion> medianCutEnvironment(const render::Environment& env, int count,
                                                    MedianCutStats* stats = nullptr);

/// Appends the lights of medianCutEnvironment(env, count) to out.
void makeEnvironmentLights(const render::Environment& env, int count,
                           std::vector<DirectionalLight>& out);

}  // namespace mdlc::light
