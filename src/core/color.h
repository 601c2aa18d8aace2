#pragma once
// Rgb: linear RGB radiometric quantities (radiance, intensity, irradiance, reflectance).
// Deliberately a type distinct from glm::vec3 so a colour can never be added to a direction.

#include <algorithm>
#include <cmath>

namespace mdlc {

struct Rgb {
    float r = 0.f, g = 0.f, b = 0.f;

    constexpr Rgb() = default;
    constexpr explicit Rgb(float v) : r(v), g(v), b(v) {}
    constexpr Rgb(float r_, float g_, float b_) : r(r_), g(g_), b(b_) {}

    constexpr float operator[](int i) const { return i == 0 ? r : (i == 1 ? g : b); }
    constexpr float& operator[](int i) { return i == 0 ? r : (i == 1 ? g : b); }

    constexpr Rgb operator+(const Rgb& o) const { return {r + o.r, g + o.g, b + o.b}; }
    constexpr Rgb operator-(const Rgb& o) const { return {r - o.r, g - o.g, b - o.b}; }
    constexpr Rgb operator*(const Rgb& o) const { return {r * o.r, g * o.g, b * o.b}; }
    constexpr Rgb operator/(const Rgb& o) const { return {r / o.r, g / o.g, b / o.b}; }
    constexpr Rgb operator*(float s) const { return {r * s, g * s, b * s}; }
    constexpr Rgb operator/(float s) const { return {r / s, g / s, b / s}; }
    constexpr Rgb& operator+=(const Rgb& o) { return *this = *this + o; }
    constexpr Rgb& operator-=(const Rgb& o) { return *this = *this - o; }
    constexpr Rgb& operator*=(const Rgb& o) { return *this = *this * o; }
    constexpr Rgb& operator*=(float s) { return *this = *this * s; }
    constexpr Rgb& operator/=(float s) { return *this = *this / s; }
    constexpr bool operator==(const Rgb& o) const = default;

    /// Rec.709 / sRGB-primaries luminance: the scalar used for every heap key, threshold and
    /// power-proportional choice in the renderer (one convention everywhere).
    constexpr float luminance() const { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }
    constexpr float maxComponent() const { return std::max(r, std::max(g, b)); }
    constexpr float average() const { return (r + g + b) * (1.f / 3.f); }
    constexpr bool isBlack() const { return r == 0.f && g == 0.f && b == 0.f; }
    bool isFinite() const { return std::isfinite(r) && std::isfinite(g) && std::isfinite(b); }
};

constexpr Rgb operator*(float s, const Rgb& c) {
    return c * s;
}

inline Rgb lerp(const Rgb& a, const Rgb& b, float t) {
    return a * (1.f - t) + b * t;
}
inline Rgb max(const Rgb& a, const Rgb& b) {
    return {std::max(a.r, b.r), std::max(a.g, b.g), std::max(a.b, b.b)};
}

/// sRGB electro-optical transfer (IEC 61966-2-1): encoded [0,1] -> linear.
inline float srgbToLinear(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

}  // namespace mdlc
