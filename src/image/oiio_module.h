#pragma once
// Internal to the image module: OpenImageIO, loaded only when an image needs it.
//
// Why: libOpenImageIO.so pulls in some 260 shared libraries (codecs, GDAL, DICOM, ...) whose
// loading and static initialisers cost every process 0.3-0.5 s and 120 MB before main()
// (measured: `mdlc --version` 0.27-0.47 s linked to it, 0.00 s without; docs/benchmarks.md).
// Renders, references and AOVs are EXR, which exr_io.cpp reads and writes through OpenEXR;
// OpenImageIO is needed only for PNG previews and heatmaps and for textures and environment
// maps in other formats. So its code lives in a module of its own (mdlc_oiio.so,
// oiio_module.cpp), which only mdlc_core's image_io.cpp loads, with dlopen, the first time one
// of those is asked for.
//
// The module is found at $MDLC_OIIO_MODULE when that is set (and only there); otherwise, in
// order, at ../lib/mdlc/mdlc_oiio.so from the running program (bin/mdlc, installed or in the
// build tree; the build tree's tests), at the build tree's own path, and under the install
// prefix configured at build time. A process that
// cannot find it fails the image operation that needed it with an mdlc::Error that says where it
// looked; everything else works without it.
//
// The interface is one table of functions over plain data (oiio::Api), versioned by kAbiVersion:
// the module and the program come from one build. No exception crosses it: each function
// returns its error as a message.

#include <cstddef>
#include <cstdint>
#include <string>

#include "image/image.h"

namespace mdlc::image::oiio {

inline constexpr int kAbiVersion = 1;

/// What a read asks for: the reader `format` (OpenImageIO's name, "png"), from the file `path`
/// or, when bytes is not null, from memory (then path is only a stand-in name).
struct ReadRequest {
    std::string path;
    const uint8_t* bytes = nullptr;
    size_t size = 0;
    std::string format;
    /// Keep alpha as stored (straight) instead of OpenImageIO's premultiplication on read of
    /// PNG and TGA: textures (image_io.cpp, pictureConfig).
    bool straightAlpha = false;
    bool wantMetadata = false;
    /// The largest image accepted, in bytes of float pixels (maxImageBytes()).
    uint64_t maxBytes = 0;
};

struct ReadResult {
    Image image;        ///< float pixels, all channels, windows as the file's
    Metadata metadata;  ///< string attributes (when asked), without OpenImageIO's "oiio:*"
    /// "" on success. Otherwise the reason, without the file's name; failedToOpen when it is
    /// the reader's refusal to open the data (the caller's message then names the format, as
    /// in "cannot read sky.hdr (hdr data): ...").
    std::string error;
    bool failedToOpen = false;
    /// Set (and error empty) when the image is larger than maxBytes: its size, for the caller's
    /// message.
    bool tooLarge = false;
    int64_t width = 0, height = 0, channels = 0;
};

struct Api {
    int abiVersion;
    /// Writes a w x h 8-bit RGB PNG (rgb: w*h*3 bytes, row 0 at the top) to `file`. Returns ""
    /// or OpenImageIO's error.
    std::string (*writePng8)(const std::string& file, int w, int h, const uint8_t* rgb);
    /// The reader OpenImageIO names for an extension (without the dot, any case), or "".
    std::string (*readerForExtension)(const std::string& ext);
    void (*read)(const ReadRequest& request, ReadResult* result);
};

}  // namespace mdlc::image::oiio

/// The module's one entry point (oiio_module.cpp).
extern "C" const mdlc::image::oiio::Api* mdlc_oiio_api();
