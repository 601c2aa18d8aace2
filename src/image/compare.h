#pragma once
// Image comparison against a reference: the error statistics every accuracy claim is made with
// (tests, benchmarks, `mdlc compare`).
//
// A pixel is "within" tolerance rel when every one of R, G, B satisfies
//   |v − r| ≤ rel · |r|   or   |v − r| ≤ absFloor
// (the absolute floor keeps near-black pixels from failing on noise far below visibility).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "image/image.h"

namespace mdlc::image {

struct CompareOptions {
    double relTolerance = 0.02;
    double absFloor = 1e-3;
    /// ε of relMSE's denominator (r² + ε), per channel; 1e-2 as in the denoising literature.
    double relMseEpsilon = 1e-2;
    /// When > 0, only the lit pixels count in every statistic: those whose reference luminance
    /// is at least litFraction × the reference's mean luminance over the compared window (a
    /// scene whose shadows are exactly black would otherwise count them as trivially within).
    /// The error map still covers every pixel.
    double litFraction = 0.0;
    /// When set, the test image's channel holding each pixel's estimated standard deviation of
    /// its luminance (`--aov stddev`): the result then says how often the luminance error is
    /// within stddevZ × it (plus 1e-6, float noise). Throws when the test image lacks it.
    std::string stddevChannel = {};
    double stddevZ = 2.576;  ///< 99% of a normal error lies within ±2.576 σ
};

struct CompareResult {
    int pixels = 0;  ///< pixels counted (the lit ones when CompareOptions::litFraction > 0)
    int within = 0;
    double litLuminance = 0;  ///< the luminance a counted pixel's reference reaches (0: all)
    double fractionWithin() const { return pixels ? static_cast<double>(within) / pixels : 1.0; }
    /// The share of pixels over the tolerance: 1 − fractionWithin().
    double fractionOver() const { return 1.0 - fractionWithin(); }
    double maxRelError = 0;   ///< over pixels whose reference exceeds the floor (per channel)
    double meanRelError = 0;  ///< mean over the same pixels of the worst channel's error
    double rmse = 0;          ///< root mean square error over all channels
    /// Relative MSE: the mean over pixels and R, G, B of (v − r)² / (r² + relMseEpsilon).
    double relMse = 0;
    /// The tolerance half (p50) and 99% (p99) of the pixels are within: quantiles over pixels
    /// of the smallest rel that admits the pixel (0 when every channel is within the floor).
    double relErrorP50 = 0, relErrorP99 = 0;
    std::vector<float> relErrorMap;  ///< per pixel, worst channel's |v − r| / max(|r|, floor)
    /// With CompareOptions::stddevChannel: the counted pixels whose luminance error is within
    /// stddevZ × their stddev, and the median over pixels with a positive stddev of
    /// |error| / stddev (0.674 for normal errors whose σ the channel holds exactly).
    int withinStddev = 0;
    double medianErrorOverStddev = 0;
    bool hasStddev = false;
    double fractionWithinStddev() const {
        return pixels ? static_cast<double>(withinStddev) / pixels : 1.0;
    }
    nlohmann::json toJson() const;
};

/// Compares the R, G, B channels over the intersection of the two data windows. Throws
/// mdlc::Error when the images do not overlap or lack R, G, B, or when no pixel is lit enough
/// to count.
CompareResult compareImages(const Image& test, const Image& reference, const CompareOptions& o);

/// False-colour picture of a per-pixel scalar map with a legend strip at the bottom:
/// values in [0, vmax] mapped through a perceptual colour ramp (black → blue → red → yellow →
/// white). Returns width × (height + legend) × 3 display-referred floats.
std::vector<float> falseColour(const std::vector<float>& values, int width, int height, float vmax,
                               int* outHeight);

}  // namespace mdlc::image
