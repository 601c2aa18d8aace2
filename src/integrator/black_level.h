#pragma once
// The black level: where a cut stops caring about relative error (#12, "dark pixels").
//
// The bounds ignore visibility (V_ub = 1), so the bounds of a pixel whose lights are all blocked
// stay near what the pixel would receive unblocked, while its estimate is 0: under a purely
// relative threshold such a pixel refines to the cap, costing more than brute force for a
// black result. Its remaining error is invisible long before that. The cut's total is therefore
// floored (CutStop::floor): a pixel darker than the floor is held to the absolute error
// τ × floor of a pixel at the floor, never less.
//
// The floor is relative to the image, so that it means the same at any radiance scale:
//
//     floor = max(kRadianceFloor, blackLevel × mean luminance of the image)
//
// The mean comes from a probe before the render: every kProbeSpacing-th pixel of the camera's
// full frame (so a crop, a tile of a farm or a window gets the floor of the whole frame),
// rendered by the same method with a small cap (a cut's estimate is unbiased at any size, and
// the mean of many pixels needs no more), and summed in pixel order (the same for any thread
// count). Its pairs and rays are counted in the render's totals.
//
// What it buys, and why it is off by default (docs/lightcuts.md, "Dark pixels"): at 0.1, the
// dark pixels' error budget τ × 0.1 × mean is about 1.1e-3 of a display's white when the mean
// is shown at middle grey (18%), a few 8-bit steps near black. On the test scene lit through an
// opening it cut MDLC's pairs by a quarter at the same accuracy; but pixels darker than the
// floor that are not black lose their relative threshold (under --stop-rule max, the lightcuts
// test scene's pixels within 6% fell from 99% to 97.5%), so it is the user's choice.

#include "core/stats.h"
#include "integrator/cut_rule.h"
#include "integrator/integrator.h"

namespace mdlc::integrator {

/// Pixels between probe pixels, in x and in y (the probe renders 1/64 of the frame's pixels).
inline constexpr int kProbeSpacing = 8;

struct LevelProbe {
    double meanLuminance = 0;  ///< mean luminance of the probe pixels
    int pixels = 0;            ///< probe pixels rendered
    PixelCounters counters;    ///< what they cost
};

/// Renders the probe pixels of ctx.camera's full frame with `probe`'s workers.
LevelProbe probeImageLevel(const Integrator& probe, const RenderContext& ctx);

/// True when the stop's floor needs a probe: a black level is set and the threshold is not 0
/// (an exhaustive cut does not depend on its floor).
inline bool needsBlackLevelProbe(const CutStop& s) {
    return s.blackLevel > 0.f && s.threshold > 0.f;
}

/// max(kRadianceFloor, s.blackLevel × meanLuminance).
float blackFloor(const CutStop& s, double meanLuminance);

/// The probe's stop: the same rule and threshold with the cap `probeCap` and the absolute floor.
CutStop probeStop(CutStop s, int probeCap);

}  // namespace mdlc::integrator
