#include "image/annotate.h"

#include <algorithm>
#include <cstdint>

#include "image/compare.h"

namespace mdlc::image {

namespace {
// 3×5 glyphs, one row per 3-bit mask (bit 2 = left column).
struct Glyph {
    char c;
    uint8_t rows[5];
};
constexpr Glyph kFont[] = {
    {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}}, {'3', {7, 1, 7, 1, 7}},
    {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}}, {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}},
    {'8', {7, 5, 7, 5, 7}}, {'9', {7, 5, 7, 1, 7}}, {'.', {0, 0, 0, 0, 2}}, {'-', {0, 0, 7, 0, 0}},
    {'+', {0, 2, 7, 2, 0}}, {'e', {0, 7, 7, 4, 7}}, {'%', {5, 1, 2, 4, 5}}, {' ', {0, 0, 0, 0, 0}},
    {'x', {0, 5, 2, 5, 0}}, {'=', {0, 7, 0, 7, 0}},
};
const Glyph* glyph(char c) {
    for (const auto& g : kFont)
        if (g.c == c) return &g;
    return nullptr;
}
}  // namespace

int textWidth(const std::string& text, int scale) {
    return static_cast<int>(text.size()) * 4 * scale;
}

void drawText(std::vector<float>& rgb, int width, int height, int x, int y, const std::string& text,
              int scale, const float colour[3]) {
    int cx = x;
    for (char ch : text) {
        if (const Glyph* g = glyph(ch)) {
            for (int r = 0; r < 5; ++r)
                for (int col = 0; col < 3; ++col) {
                    if (!(g->rows[r] & (4 >> col))) continue;
                    for (int sy = 0; sy < scale; ++sy)
                        for (int sx = 0; sx < scale; ++sx) {
                            int px = cx + col * scale + sx, py = y + r * scale + sy;
                            if (px < 0 || py < 0 || px >= width || py >= height) continue;
                            float* p = &rgb[(static_cast<size_t>(py) * width + px) * 3];
                            p[0] = colour[0];
                            p[1] = colour[1];
                            p[2] = colour[2];
                        }
                }
        }
        cx += 4 * scale;
    }
}

std::vector<float> heatmapWithLegend(const std::vector<float>& values, int width, int height,
                                     float vmax, const std::string& maxLabel,
                                     const std::string& caption, int* outHeight) {
    int rampHeight = 0;
    std::vector<float> ramp = falseColour(values, width, height, vmax, &rampHeight);
    const int scale = width >= 256 ? 2 : 1;
    const int textRows = 5 * scale + 4;
    *outHeight = rampHeight + textRows;
    std::vector<float> rgb(static_cast<size_t>(width) * (*outHeight) * 3, 0.f);
    std::copy(ramp.begin(), ramp.end(), rgb.begin());
    const float white[3] = {1.f, 1.f, 1.f};
    const int ty = rampHeight + 2;
    drawText(rgb, width, *outHeight, 1, ty, "0", scale, white);
    drawText(rgb, width, *outHeight, width - textWidth(maxLabel, scale) - 1, ty, maxLabel, scale,
             white);
    int cw = textWidth(caption, scale);
    if (cw < width - 2 * textWidth(maxLabel, scale) - 8)
        drawText(rgb, width, *outHeight, (width - cw) / 2, ty, caption, scale, white);
    return rgb;
}

}  // namespace mdlc::image
