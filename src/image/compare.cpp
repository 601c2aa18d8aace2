#include "image/compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/color.h"
#include "core/error.h"

namespace mdlc::image {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}

nlohmann::json CompareResult::toJson() const {
    nlohmann::json j = {{"pixels", pixels},
                        {"within", within},
                        {"fraction_within", fractionWithin()},
                        {"max_rel_error", maxRelError},
                        {"mean_rel_error", meanRelError},
                        {"rmse", rmse},
                        {"rel_mse", relMse},
                        {"rel_error_p50", relErrorP50},
                        {"rel_error_p99", relErrorP99},
                        {"lit_luminance", litLuminance}};
    if (hasStddev) {
        j["fraction_within_stddev"] = fractionWithinStddev();
        j["median_error_over_stddev"] = medianErrorOverStddev;
    }
    return j;
}

CompareResult compareImages(const Image& test, const Image& ref, const CompareOptions& o) {
    const int tr = test.channelIndex("R"), tg = test.channelIndex("G"), tb = test.channelIndex("B");
    const int rr = ref.channelIndex("R"), rg = ref.channelIndex("G"), rb = ref.channelIndex("B");
    if (tr < 0 || tg < 0 || tb < 0 || rr < 0 || rg < 0 || rb < 0)
        throw Error("compare: both images need R, G and B channels");
    Window w{std::max(test.dataWindow.x0, ref.dataWindow.x0),
             std::max(test.dataWindow.y0, ref.dataWindow.y0),
             std::min(test.dataWindow.x1, ref.dataWindow.x1),
             std::min(test.dataWindow.y1, ref.dataWindow.y1)};
    if (w.width() <= 0 || w.height() <= 0) throw Error("compare: the data windows do not overlap");
    CompareResult r;
    r.relErrorMap.assign(static_cast<size_t>(w.width()) * w.height(), 0.f);
    const int sc = o.stddevChannel.empty() ? -1 : test.channelIndex(o.stddevChannel);
    if (!o.stddevChannel.empty() && sc < 0)
        throw Error("compare: the test image has no channel '" + o.stddevChannel +
                    "' (render it with --aov " + o.stddevChannel + ")");
    r.hasStddev = sc >= 0;
    std::vector<double> overStddev;  // per pixel with a positive stddev: |error| / stddev
    double sumRel = 0, sumSq = 0, sumRelSq = 0;
    int counted = 0;
    std::vector<double> needed;  // per pixel: the smallest tolerance that admits it
    needed.reserve(r.relErrorMap.size());
    const int tc[3] = {tr, tg, tb}, rc[3] = {rr, rg, rb};
    auto refLuminance = [&](int x, int y) {
        const int rx = x - ref.dataWindow.x0, ry = y - ref.dataWindow.y0;
        return static_cast<double>(
            Rgb(ref.at(rx, ry, rr), ref.at(rx, ry, rg), ref.at(rx, ry, rb)).luminance());
    };
    if (o.litFraction > 0.0) {
        double mean = 0;
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x) mean += refLuminance(x, y);
        mean /= static_cast<double>(w.width()) * w.height();
        r.litLuminance = o.litFraction * mean;
    }
    for (int y = w.y0; y < w.y1; ++y) {
        for (int x = w.x0; x < w.x1; ++x) {
            const bool counts = o.litFraction <= 0.0 || refLuminance(x, y) >= r.litLuminance;
            bool ok = true, bright = false;
            double worst = 0, need = 0;
            double maxRel = 0, sq = 0, relSq = 0;
            for (int k = 0; k < 3; ++k) {
                double v = test.at(x - test.dataWindow.x0, y - test.dataWindow.y0, tc[k]);
                double ref0 = ref.at(x - ref.dataWindow.x0, y - ref.dataWindow.y0, rc[k]);
                double err = std::abs(v - ref0);
                sq += err * err;
                relSq += err * err / (ref0 * ref0 + o.relMseEpsilon);
                if (err > o.relTolerance * std::abs(ref0) && err > o.absFloor) ok = false;
                if (err > o.absFloor)
                    need = std::max(need, ref0 != 0 ? err / std::abs(ref0) : kInfinity);
                double rel = err / std::max(std::abs(ref0), o.absFloor);
                worst = std::max(worst, rel);
                if (std::abs(ref0) > o.absFloor) {
                    bright = true;
                    maxRel = std::max(maxRel, err / std::abs(ref0));
                }
            }
            r.relErrorMap[static_cast<size_t>(y - w.y0) * w.width() + (x - w.x0)] =
                static_cast<float>(worst);
            if (!counts) continue;
            if (sc >= 0) {
                const int tx = x - test.dataWindow.x0, ty = y - test.dataWindow.y0;
                const double lt =
                    Rgb(test.at(tx, ty, tr), test.at(tx, ty, tg), test.at(tx, ty, tb)).luminance();
                const double err = std::abs(lt - refLuminance(x, y));
                const double sd = test.at(tx, ty, sc);
                r.withinStddev += err <= o.stddevZ * sd + 1e-6;
                if (sd > 0) overStddev.push_back(err / sd);
            }
            sumSq += sq;
            sumRelSq += relSq;
            r.maxRelError = std::max(r.maxRelError, maxRel);
            if (bright) {
                sumRel += worst;
                ++counted;
            }
            r.within += ok;
            ++r.pixels;
            needed.push_back(need);
        }
    }
    if (r.pixels == 0)
        throw Error("compare: no pixel's reference reaches " + std::to_string(o.litFraction) +
                    " x the reference's mean luminance");
    auto quantile = [&](double q) {
        const auto k = static_cast<size_t>(std::ceil(q * static_cast<double>(needed.size()))) - 1;
        std::nth_element(needed.begin(), needed.begin() + static_cast<long>(k), needed.end());
        return needed[k];
    };
    if (!overStddev.empty()) {
        const auto mid = overStddev.begin() + static_cast<long>(overStddev.size() / 2);
        std::nth_element(overStddev.begin(), mid, overStddev.end());
        r.medianErrorOverStddev = *mid;
    }
    r.relErrorP50 = quantile(0.5);
    r.relErrorP99 = quantile(0.99);
    r.meanRelError = counted ? sumRel / counted : 0.0;
    r.rmse = std::sqrt(sumSq / (3.0 * r.pixels));
    r.relMse = sumRelSq / (3.0 * r.pixels);
    return r;
}

namespace {
/// Piecewise-linear ramp through black, blue, magenta-red, yellow, white (inferno-like).
void ramp(float t, float* rgb) {
    static const float stops[5][3] = {{0.f, 0.f, 0.f},
                                      {0.1f, 0.1f, 0.8f},
                                      {0.85f, 0.15f, 0.3f},
                                      {1.f, 0.85f, 0.1f},
                                      {1.f, 1.f, 1.f}};
    t = std::clamp(t, 0.f, 1.f) * 4.f;
    int i = std::min(3, static_cast<int>(t));
    float f = t - static_cast<float>(i);
    for (int k = 0; k < 3; ++k) rgb[k] = stops[i][k] * (1.f - f) + stops[i + 1][k] * f;
}
}  // namespace

std::vector<float> falseColour(const std::vector<float>& values, int width, int height, float vmax,
                               int* outHeight) {
    const int legend = std::max(6, height / 12);
    *outHeight = height + legend;
    std::vector<float> rgb(static_cast<size_t>(width) * (*outHeight) * 3, 0.f);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            float v = values[static_cast<size_t>(y) * width + x];
            ramp(vmax > 0.f ? v / vmax : 0.f, &rgb[(static_cast<size_t>(y) * width + x) * 3]);
        }
    // Legend: the ramp from 0 (left) to vmax (right), with a one-pixel gap above it.
    for (int y = height + 1; y < *outHeight; ++y)
        for (int x = 0; x < width; ++x)
            ramp(width > 1 ? static_cast<float>(x) / (width - 1) : 0.f,
                 &rgb[(static_cast<size_t>(y) * width + x) * 3]);
    return rgb;
}

}  // namespace mdlc::image
