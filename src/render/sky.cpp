#include "render/sky.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"

namespace mdlc::render {

namespace {

constexpr double kPiD = 3.14159265358979323846;
constexpr double kDeg = kPiD / 180.0;

struct Dir {
    double x, y, z;
};

/// The environment mapping at rotation 0: d = (sin θ sin φ, cos θ, sin θ cos φ), θ = vπ, φ = 2πu.
Dir mapDirection(double u, double v) {
    const double theta = v * kPiD, phi = 2.0 * kPiD * u;
    return {std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)};
}

/// Angle between unit vectors, accurate for small angles too: γ = 2 asin(|a − b| / 2).
double angleBetween(const Dir& a, const Dir& b) {
    const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return 2.0 * std::asin(std::min(1.0, 0.5 * std::sqrt(dx * dx + dy * dy + dz * dz)));
}

/// Solid angle of a pixel of row y: Δω = (2π/W)(cos(yπ/H) − cos((y+1)π/H)).
double pixelSolidAngle(int y, int w, int h) {
    return 2.0 * kPiD / w * (std::cos(kPiD * y / h) - std::cos(kPiD * (y + 1) / h));
}

void checkParam(float v, bool ok, const char* what) {
    if (std::isfinite(v) && ok) return;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
    throw Error(std::string("sky: ") + what + ", got " + buf);
}
void checkColour(const Rgb& c, const char* name) {
    for (int k = 0; k < 3; ++k)
        checkParam(c[k], c[k] >= 0.f, (std::string("the ") + name + " must be >= 0").c_str());
}

}  // namespace

vec3 sunDirection(const SkyOptions& o) {
    const double e = o.sunElevation * kDeg, a = o.sunAzimuth * kDeg;
    return vec3(static_cast<float>(std::cos(e) * std::sin(a)), static_cast<float>(std::sin(e)),
                static_cast<float>(std::cos(e) * std::cos(a)));
}

std::vector<float> makeSky(const SkyOptions& o, int w, int h) {
    if (w < 2 || h < 1)
        throw Error("sky: the map must be at least 2x1 pixels (got " + std::to_string(w) + "x" +
                    std::to_string(h) + ")");
    checkParam(o.sunElevation, std::abs(o.sunElevation) <= 90.f,
               "the sun elevation must be in [-90, 90] degrees");
    checkParam(o.sunAzimuth, true, "the sun azimuth must be finite");
    checkParam(o.sunSize, o.sunSize >= 0.f && o.sunSize < 180.f,
               "the sun size must be in [0, 180) degrees");
    checkParam(o.sunIntensity, o.sunIntensity >= 0.f, "the sun intensity must be >= 0");
    checkParam(o.glow, o.glow >= 0.f, "the glow must be >= 0");
    checkParam(o.skyIntensity, o.skyIntensity >= 0.f, "the sky intensity must be >= 0");
    checkColour(o.sunColor, "sun colour");
    checkColour(o.zenith, "zenith colour");
    checkColour(o.horizon, "horizon colour");
    checkColour(o.ground, "ground colour");

    const vec3 sf = sunDirection(o);
    const Dir sun{sf.x, sf.y, sf.z};
    const double r = 0.5 * o.sunSize * kDeg;  // angular radius
    const double glowSigma = 10.0 * kDeg;

    // Sky without the sun disk: gradient above the horizon, ground below, circumsolar glow.
    auto sky = [&](const Dir& d) {
        if (d.y < 0.0) return o.ground * o.skyIntensity;
        const float t = static_cast<float>(std::sqrt(d.y));  // sin(e)^½, e = elevation
        Rgb l = (o.horizon + (o.zenith - o.horizon) * t) * o.skyIntensity;
        if (o.glow > 0.f) {
            const double g = angleBetween(d, sun);
            l += o.sunColor *
                 (o.glow * static_cast<float>(std::exp(-g * g / (2 * glowSigma * glowSigma))));
        }
        return l;
    };

    std::vector<float> out(static_cast<size_t>(w) * h * 3, 0.f);
    constexpr int kSub = 4;  // sub-pixel samples per axis
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Rgb sum(0.f);
            for (int j = 0; j < kSub; ++j)
                for (int i = 0; i < kSub; ++i)
                    sum +=
                        sky(mapDirection((x + (i + 0.5) / kSub) / w, (y + (j + 0.5) / kSub) / h));
            sum /= static_cast<float>(kSub * kSub);
            float* p = &out[(static_cast<size_t>(y) * w + x) * 3];
            p[0] = sum.r, p[1] = sum.g, p[2] = sum.b;
        }

    if (!(o.sunIntensity > 0.f)) return out;

    // Sun coverage: fraction of each pixel inside the disk (and above the horizon), from
    // 16 × 16 samples in the pixels that can touch the disk (angular distance from the centre
    // below r + the pixel's half-diagonal, with margin).
    constexpr int kSunSub = 16;
    const double halfDiag =
        0.75 * std::sqrt((kPiD / h) * (kPiD / h) + (2 * kPiD / w) * (2 * kPiD / w));
    std::vector<double> cover(static_cast<size_t>(w) * h, 0.0);
    double covered = 0.0;  // Σ coverage · Δω
    if (r > 0.0) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Dir c = mapDirection((x + 0.5) / w, (y + 0.5) / h);
                if (angleBetween(c, sun) > r + halfDiag) continue;
                int in = 0;
                for (int j = 0; j < kSunSub; ++j)
                    for (int i = 0; i < kSunSub; ++i) {
                        const Dir d = mapDirection((x + (i + 0.5) / kSunSub) / w,
                                                   (y + (j + 0.5) / kSunSub) / h);
                        in += d.y >= 0.0 && angleBetween(d, sun) < r;
                    }
                const double f = static_cast<double>(in) / (kSunSub * kSunSub);
                cover[static_cast<size_t>(y) * w + x] = f;
                covered += f * pixelSolidAngle(y, w, h);
            }
    }
    // Ω_sun = 2π (1 − cos r) (= 4π sin²(r/2), stable for small r); L_sun = E_sun / Ω_sun.
    // Renormalised (whole disk above the horizon): pixel = cover · E_sun / Σ(cover · Δω), so the
    // discrete integral Σ L · Δω is E_sun exactly. A disk smaller than the sampling, or a point
    // sun (size 0), goes wholly into the pixel of its centre.
    const double omega = 4.0 * kPiD * std::sin(0.5 * r) * std::sin(0.5 * r);
    const bool wholeDiskUp = o.sunElevation * kDeg - r > 0.0;
    if (wholeDiskUp && !(covered > 0.0)) {
        const double theta = std::acos(std::clamp(sun.y, -1.0, 1.0));
        double u = std::atan2(sun.x, sun.z) / (2 * kPiD);
        u -= std::floor(u);
        const int x = std::min(w - 1, static_cast<int>(u * w));
        const int y = std::min(h - 1, static_cast<int>(theta / kPiD * h));
        cover[static_cast<size_t>(y) * w + x] = 1.0;
        covered = pixelSolidAngle(y, w, h);
    }
    const double perCover = wholeDiskUp ? (covered > 0.0 ? o.sunIntensity / covered : 0.0)
                                        : (omega > 0.0 ? o.sunIntensity / omega : 0.0);
    for (size_t k = 0; k < cover.size(); ++k) {
        if (cover[k] <= 0.0) continue;
        const float l = static_cast<float>(cover[k] * perCover);
        for (int c = 0; c < 3; ++c) out[k * 3 + c] += l * o.sunColor[c];
    }
    return out;
}

}  // namespace mdlc::render
