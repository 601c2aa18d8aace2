#include "render/environment.h"

#include <cmath>

#include "core/error.h"
#include "image/image_io.h"

namespace mdlc::render {

namespace {

constexpr float kTwoPi = 2.f * kPi;

/// Non-finite and negative values would break the median cut's power ordering (and are never
/// meaningful radiance): they become 0.
float sanitize(float v) {
    return std::isfinite(v) && v > 0.f ? v : 0.f;
}

}  // namespace

std::unique_ptr<Environment> Environment::load(const EnvironmentOptions& opts) {
    image::Image img;
    try {
        img = image::readImage(opts.file);
    } catch (const Error& e) {
        throw Error(std::string("environment map: ") + e.what());
    }
    const int w = img.width(), h = img.height(), nc = img.numChannels();
    if (w <= 0 || h <= 0 || (w == 1 && h == 1))
        throw Error("environment map " + opts.file + ": the image is empty or 1x1 (" +
                    std::to_string(w) + "x" + std::to_string(h) +
                    "); a lat-long map needs at least 2 pixels");
    // R, G, B by name (OpenEXR sorts channels; see readImage), else the first three channels;
    // a one- or two-channel image (grey, grey + alpha) is read as grey. Alpha is ignored.
    int ch[3] = {img.channelIndex("R"), img.channelIndex("G"), img.channelIndex("B")};
    if (ch[0] < 0 || ch[1] < 0 || ch[2] < 0) {
        if (nc >= 3) {
            ch[0] = 0, ch[1] = 1, ch[2] = 2;
        } else if (nc >= 1) {
            ch[0] = ch[1] = ch[2] = 0;
        } else {
            throw Error("environment map " + opts.file + ": the image has no channels");
        }
    }
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                rgb[(static_cast<size_t>(y) * w + x) * 3 + c] = sanitize(img.at(x, y, ch[c]));
    if (!std::isfinite(opts.intensity) || opts.intensity < 0.f)
        throw Error("environment map " + opts.file + ": --env-intensity must be >= 0");
    return std::make_unique<Environment>(w, h, std::move(rgb), opts.intensity, opts.rotateDegrees);
}

Environment::Environment(int width, int height, std::vector<float> rgb, float intensity,
                         float rotateDegrees)
    : width_(width),
      height_(height),
      rgb_(std::move(rgb)),
      intensity_(intensity),
      rotation_(rotateDegrees * (kPi / 180.f)) {
    MDLC_CHECK(width_ > 0 && height_ > 0, "environment map size must be positive");
    MDLC_CHECK(rgb_.size() == static_cast<size_t>(width_) * height_ * 3,
               "environment map pixels must hold width*height*3 floats");
    for (float& v : rgb_) v = sanitize(v);
}

Rgb Environment::pixel(int x, int y) const {
    const float* p = &rgb_[(static_cast<size_t>(y) * width_ + x) * 3];
    return Rgb(p[0], p[1], p[2]) * intensity_;
}

// d = (sin θ sin φ', cos θ, sin θ cos φ'),  θ = v π,  φ' = 2π u − rotation.
vec3 Environment::direction(float u, float v) const {
    const float theta = v * kPi;
    const float phi = u * kTwoPi - rotation_;
    const float st = std::sin(theta);
    return {st * std::sin(phi), std::cos(theta), st * std::cos(phi)};
}

// Inverse mapping: θ = acos(d_y/|d|), φ = atan2(d_x, d_z) + rotation, u = φ/2π, v = θ/π.
// Pixel (x, y) has its centre at ((x + ½)/W, (y + ½)/H); bilinear between the four nearest
// centres, wrapping around in u (the seam at φ = 0 is continuous) and clamping in v (the rows
// nearest the poles extend to them).
Rgb Environment::radiance(const vec3& dir) const {
    const float len = std::sqrt(glm::dot(dir, dir));
    if (!(len > 0.f) || !std::isfinite(len)) return Rgb(0.f);
    const float cosTheta = std::clamp(dir.y / len, -1.f, 1.f);
    const float theta = std::acos(cosTheta);
    float u = (std::atan2(dir.x, dir.z) + rotation_) * (1.f / kTwoPi);
    u -= std::floor(u);  // [0, 1)
    const float v = theta * kInvPi;

    const float fx = u * static_cast<float>(width_) - 0.5f;
    const float fy = v * static_cast<float>(height_) - 0.5f;
    const float flx = std::floor(fx), fly = std::floor(fy);
    const float tx = fx - flx, ty = fy - fly;
    int x0 = static_cast<int>(flx), y0 = static_cast<int>(fly);
    int x1 = x0 + 1, y1 = y0 + 1;
    auto wrapX = [this](int x) { return ((x % width_) + width_) % width_; };
    x0 = wrapX(x0);
    x1 = wrapX(x1);
    y0 = std::clamp(y0, 0, height_ - 1);
    y1 = std::clamp(y1, 0, height_ - 1);
    auto at = [this](int x, int y) {
        const float* p = &rgb_[(static_cast<size_t>(y) * width_ + x) * 3];
        return Rgb(p[0], p[1], p[2]);
    };
    const Rgb top = lerp(at(x0, y0), at(x1, y0), tx);
    const Rgb bottom = lerp(at(x0, y1), at(x1, y1), tx);
    return lerp(top, bottom, ty) * intensity_;
}

}  // namespace mdlc::render
