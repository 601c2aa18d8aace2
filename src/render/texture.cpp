#include "render/texture.h"

#include <cmath>

namespace mdlc::render {

namespace {
/// Maps an integer texel coordinate into [0, n) by the wrap mode.
int wrapIndex(int i, int n, scene::Wrap w) {
    switch (w) {
        case scene::Wrap::ClampToEdge:
            return i < 0 ? 0 : (i >= n ? n - 1 : i);
        case scene::Wrap::MirroredRepeat: {
            int period = 2 * n;
            int m = ((i % period) + period) % period;
            return m < n ? m : period - 1 - m;
        }
        case scene::Wrap::Repeat:
        default:
            return ((i % n) + n) % n;
    }
}

vec4 texel(const scene::TextureImage& img, int x, int y) {
    const float* p = &img.rgba[(static_cast<size_t>(y) * img.width + x) * 4];
    return {p[0], p[1], p[2], p[3]};
}
}  // namespace

vec4 sampleTexture(const scene::TextureImage& img, const scene::TextureRef& ref, const vec2& uv) {
    if (img.width <= 0 || img.height <= 0) return vec4(1.f);
    // Texel centres sit at (i + 0.5) / n.
    float fx = uv.x * img.width - 0.5f;
    float fy = uv.y * img.height - 0.5f;
    if (!std::isfinite(fx) || !std::isfinite(fy)) return texel(img, 0, 0);
    if (ref.filter == scene::Filter::Nearest) {
        int x = wrapIndex(static_cast<int>(std::floor(fx + 0.5f)), img.width, ref.wrapS);
        int y = wrapIndex(static_cast<int>(std::floor(fy + 0.5f)), img.height, ref.wrapT);
        return texel(img, x, y);
    }
    float x0f = std::floor(fx), y0f = std::floor(fy);
    float tx = fx - x0f, ty = fy - y0f;
    int x0 = static_cast<int>(x0f), y0 = static_cast<int>(y0f);
    int xa = wrapIndex(x0, img.width, ref.wrapS), xb = wrapIndex(x0 + 1, img.width, ref.wrapS);
    int ya = wrapIndex(y0, img.height, ref.wrapT), yb = wrapIndex(y0 + 1, img.height, ref.wrapT);
    vec4 top = glm::mix(texel(img, xa, ya), texel(img, xb, ya), tx);
    vec4 bottom = glm::mix(texel(img, xa, yb), texel(img, xb, yb), tx);
    return glm::mix(top, bottom, ty);
}

}  // namespace mdlc::render
