#pragma once
// Tiny text for pictures people look at (heatmap and error-map legends): a 3×5 pixel font of
// digits, '.', '-', 'e', '+', '%' and space, scaled by an integer factor.

#include <string>
#include <vector>

namespace mdlc::image {

/// Draws text into an RGB float image (width × height × 3) with its top-left corner at (x, y);
/// characters outside the font are skipped. Pixels outside the image are clipped.
void drawText(std::vector<float>& rgb, int width, int height, int x, int y, const std::string& text,
              int scale, const float colour[3]);

/// Pixel width of text drawn at scale.
int textWidth(const std::string& text, int scale);

/// A false-colour picture of a per-pixel map with a labelled legend below it: the colour ramp
/// from 0 to vmax with "0" at the left, the label of vmax at the right and a caption.
/// Returns RGB floats of width × (*outHeight).
std::vector<float> heatmapWithLegend(const std::vector<float>& values, int width, int height,
                                     float vmax, const std::string& maxLabel,
                                     const std::string& caption, int* outHeight);

}  // namespace mdlc::image
