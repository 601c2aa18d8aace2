// Image helpers that do not touch any image library.

#include "image/image.h"

#include <string>

#include "core/error.h"

namespace mdlc::image {

int Image::channelIndex(const std::string& name) const {
    for (size_t i = 0; i < channels.size(); ++i)
        if (channels[i] == name) return static_cast<int>(i);
    return -1;
}

Image Image::make(Window display, Window data, std::vector<std::string> channelNames) {
    if (data.width() < 0 || data.height() < 0 || display.width() < 0 || display.height() < 0)
        throw Error("image window has a negative size");
    Image img;
    img.displayWindow = display;
    img.dataWindow = data;
    img.channels = std::move(channelNames);
    img.pixels.assign(static_cast<size_t>(data.width()) * static_cast<size_t>(data.height()) *
                          img.channels.size(),
                      0.f);
    return img;
}

}  // namespace mdlc::image
