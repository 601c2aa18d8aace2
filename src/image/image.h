#pragma once
// In-memory images: a float framebuffer with named channels and an optional data window inside
// a display window (OpenEXR's model: a --crop render holds only the window's pixels).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mdlc::image {

/// Pixel rectangle [x0, x1) × [y0, y1) in display coordinates (y down, row 0 at the top).
struct Window {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool operator==(const Window&) const = default;
};

/// Interleaved float image. channels[c] names channel c ("R", "G", "B", then AOVs such as
/// "cutsize"). pixels holds dataWindow.width() * dataWindow.height() * channels.size() floats.
struct Image {
    Window displayWindow;  ///< the full frame
    Window dataWindow;     ///< the pixels held (== displayWindow unless cropped)
    std::vector<std::string> channels;
    std::vector<float> pixels;

    int width() const { return dataWindow.width(); }
    int height() const { return dataWindow.height(); }
    int numChannels() const { return static_cast<int>(channels.size()); }
    /// Index of a channel by name, or -1.
    int channelIndex(const std::string& name) const;
    /// Value at data-window-relative (x, y).
    float& at(int x, int y, int c) {
        return pixels[(static_cast<size_t>(y) * width() + x) * channels.size() + c];
    }
    float at(int x, int y, int c) const {
        return pixels[(static_cast<size_t>(y) * width() + x) * channels.size() + c];
    }
    static Image make(Window display, Window data, std::vector<std::string> channels);
};

/// String metadata written into (and read back from) the EXR header, e.g. "mdlc:method".
using Metadata = std::map<std::string, std::string>;

/// 8-bit-or-better decoded picture as read from a texture file (values in [0,1] for integer
/// formats, unconverted for float formats). Row 0 is the top row.
struct Picture {
    int width = 0, height = 0, channels = 0;
    std::vector<float> data;  ///< width*height*channels
};

}  // namespace mdlc::image
