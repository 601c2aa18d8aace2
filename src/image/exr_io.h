#pragma once
// Internal to the image module: EXR files through OpenEXR itself (exr_io.cpp), the format of
// every render, reference and AOV. OpenImageIO is not involved, so a process that only reads
// and writes EXR never loads it (oiio_module.h: it pulls in some 260 shared libraries, 0.3-0.5 s
// and 120 MB at start-up).
//
// What image_io.h promises of EXR holds here: float channels named as in the file, ordered as
// OpenImageIO orders them (per layer R, G, B, then A, Z and the rest by name; orderExrChannels),
// data and display windows, string attributes as metadata (with OpenImageIO's names for the
// standard ones: capDate is "DateTime", comments "ImageDescription", owner "Copyright"), part 0
// of a multi-part file, tiled and MIP-mapped files at level 0; half and uint channels converted
// to float by value (OpenImageIO read uint channels as float normalised by 2^32 - 1; mdlc writes
// none, and no image it reads has been seen with one). Refused with an mdlc::Error naming
// the file: deep images, subsampled channels (so luminance/chroma files, which OpenImageIO 2.4
// refuses for the same reason), and every header the pre-open checks refuse (image_io.cpp,
// exrHeaderProblem).

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "core/error.h"
#include "image/image.h"

namespace mdlc::image::detail {

/// Writes img as a zip-compressed float EXR to `file` (a temporary file the caller renames into
/// place). Throws mdlc::Error naming `dest`. Metadata as image_io.h's writeExr.
void writeExrFile(const std::string& file, const std::string& dest, const Image& img,
                  const Metadata& meta);

/// Reads an EXR from a file, or from memory. `name` is what error messages call it, `what`
/// starts them ("cannot read", "cannot decode image"). An image larger than maxImageBytes() is
/// refused before its pixels are allocated (checkDecodedSize).
Image readExrFile(const std::string& path, const std::string& what, Metadata* meta);
Image decodeExr(const uint8_t* bytes, size_t size, const std::string& name, const std::string& what,
                Metadata* meta);

/// Throws mdlc::Error, starting with `what` ("cannot read sky.exr"), when a decoded image of
/// width x height x channels floats would exceed maxImageBytes(), with the size it would need
/// (image_io.cpp: every reader's wording).
void checkDecodedSize(const std::string& what, int64_t width, int64_t height, int64_t channels);

/// Runs a reader f, turning an exception other than mdlc::Error that it lets escape (OpenEXR's
/// Iex::BaseExc, std ones; e.g. std::length_error from OpenImageIO 2.4's GIF reader on a
/// malformed file, found by the envmap fuzz target) into mdlc::Error "WHAT NAME[SOURCE]: ...".
/// source names the decoder when the message should say it, e.g. " (openexr data)".
template <class F>
auto guardRead(const std::string& what, const std::string& name, F&& f, const char* source = "") {
    try {
        return f();
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(what + " " + name + source + ": " + e.what());
    }
}

}  // namespace mdlc::image::detail
