#pragma once
// The only module that talks to OpenImageIO and OpenColorIO.
//
// Every writer goes through a temporary file in the destination's directory that is renamed into
// place only once it is complete, so a killed render never leaves a half-written image.

#include <cstdint>
#include <string>

#include "image/image.h"

namespace mdlc::image {

/// Writes a 32-bit float EXR of all of img's channels, its data window inside its display
/// window, and each metadata entry as a string attribute. Throws mdlc::Error naming the path.
void writeExr(const std::string& path, const Image& img, const Metadata& meta);

/// Reads an EXR (or any OIIO-readable image) back as float, with its windows, channel names and
/// string metadata. Throws mdlc::Error naming the path.
Image readImage(const std::string& path, Metadata* meta = nullptr);

/// Display options for previews. Empty strings mean: $OCIO if set, else the built-in config
/// (linear Rec.709 scene-linear -> sRGB display); the config's default display and view.
struct DisplayOptions {
    std::string ocioConfig;  ///< path to a config.ocio; overrides $OCIO
    std::string display;
    std::string view;
    float exposure = 0.f;  ///< stops, applied in scene-linear before the view transform
};

/// Writes an 8-bit PNG of img's R, G, B channels through an OCIO display transform.
/// Throws mdlc::Error for an unknown display/view/config or a write failure.
void writePngPreview(const std::string& path, const Image& img, const DisplayOptions& opts);

/// Writes an 8-bit sRGB-encoded PNG of already display-referred RGB data in [0,1]
/// (heatmaps, legends): width*height*3 floats, row 0 at the top.
void writePngDisplay(const std::string& path, int width, int height,
                     const std::vector<float>& rgb);

/// Decodes a texture from a file or from memory (PNG, JPEG, EXR, HDR, ... as OIIO supports).
/// Throws mdlc::Error with nameForErrors in the message on failure.
Picture readPicture(const std::string& path);
Picture decodePicture(const uint8_t* bytes, size_t size, const std::string& nameForErrors);

/// Writes `contents` to `path` atomically (temporary file + rename). For JSON statistics etc.
void writeFileAtomic(const std::string& path, const std::string& contents);

}  // namespace mdlc::image
