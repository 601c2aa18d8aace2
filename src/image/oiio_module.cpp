// The OpenImageIO module (oiio_module.h): PNG writing and reading of the formats other than
// EXR. The only file in the project that includes OpenImageIO; built alone into mdlc_oiio.so,
// with none of mdlc_core's code in it (only headers of plain data), so that the program and the
// module share no definitions.

#include "image/oiio_module.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cstddef>
#include <exception>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace mdlc::image::oiio {
namespace {

// OIIO keeps a per-thread global error for failures that happen before an ImageInput/Output
// exists (create/open). Always fetch it so it does not linger and get attached to, or printed
// after, an unrelated later call.
std::string globalError() {
    std::string e = OIIO::geterror();
    return e.empty() ? "unknown OpenImageIO error" : e;
}

template <class T>
std::string errorOf(T& io) {
    std::string e = io.geterror();
    if (e.empty()) e = OIIO::geterror();
    return e.empty() ? "unknown OpenImageIO error" : e;
}

/// A failure inside a read, carried to read()'s boundary (it never leaves the module).
struct Failure {
    std::string message;
    bool atOpen = false;  ///< the reader could not open the data (ReadResult::failedToOpen)
};

std::string writePng8(const std::string& file, int w, int h, const uint8_t* rgb) {
    try {
        OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
        spec.attribute("compression", "zip");  // PNG's deflate; OIIO's default level
        // Create by format name, not by the file's extension: the format is the writer's
        // contract, whatever the user called the file.
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create("png");
        if (!out) return globalError();
        if (!out->open(file, spec)) return errorOf(*out);
        if (!out->write_image(spec.format, rgb)) {
            std::string e = errorOf(*out);
            out->close();
            (void)out->geterror();
            return e;
        }
        // Only a successful close means the file is complete.
        if (!out->close()) return errorOf(*out);
        return "";
    } catch (const std::exception& e) {
        return e.what();
    }
}

std::string readerForExtension(const std::string& extension) {
    // "openexr:exr,sxr,mxr;tiff:tif,tiff,...;..." (OIIO's own "extension_list").
    static const std::map<std::string, std::string> byExtension = [] {
        std::map<std::string, std::string> m;
        for (const std::string& entry :
             OIIO::Strutil::splits(OIIO::get_string_attribute("extension_list"), ";")) {
            const size_t colon = entry.find(':');
            if (colon == std::string::npos) continue;
            for (const std::string& ext : OIIO::Strutil::splits(entry.substr(colon + 1), ","))
                m.emplace(ext, entry.substr(0, colon));
        }
        return m;
    }();
    const auto it = byExtension.find(OIIO::Strutil::lower(extension));
    return it == byExtension.end() ? "" : it->second;
}

/// Reads subimage 0 / MIP level 0 of an open input as float, all channels, into `out`
/// (width x height x channels floats). Reading as FLOAT makes OIIO normalise integer formats
/// to [0,1] (UINT8 255 -> 1.0) and pass float formats through unchanged.
///
/// Why not just read_image: OpenImageIO 2.4 converts a scanline file through a buffer of
/// max(64 MiB / scanline, 256) rows, whatever the image's height, so every read of a
/// 16 x 16 PNG allocated 64 MiB (under ASan, with its shadow, that was 79% of fuzz_envmap's
/// time), even when no conversion was needed (an HDR file). Scanline files with one pixel
/// format are read here: float ones straight into `out`, others in native chunks of about
/// 4 MiB converted with the same conversion. Tiled files and per-channel formats keep
/// read_image.
void readFloatPixels(OIIO::ImageInput& in, float* out) {
    const OIIO::ImageSpec& spec = in.spec();
    const OIIO::TypeDesc native = spec.format;
    if (spec.tile_width != 0 || !spec.channelformats.empty()) {
        if (!in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, out))
            throw Failure{errorOf(in)};
        return;
    }
    if (native == OIIO::TypeDesc::FLOAT) {  // the file's own pixels, straight into `out`
        if (!in.read_scanlines(0, 0, spec.y, spec.y + spec.height, 0, 0, spec.nchannels,
                               OIIO::TypeDesc::UNKNOWN, out))
            throw Failure{errorOf(in)};
        return;
    }
    const size_t values = static_cast<size_t>(spec.width) * spec.nchannels;  // per scanline
    const size_t lineBytes = values * native.size();
    const int rows = static_cast<int>(
        std::clamp<size_t>((size_t(4) << 20) / std::max<size_t>(lineBytes, 1), 1, spec.height));
    std::vector<std::byte> buf(rows * lineBytes);
    for (int y = 0; y < spec.height; y += rows) {
        const int n = std::min(rows, spec.height - y);
        if (!in.read_scanlines(0, 0, spec.y + y, spec.y + y + n, 0, 0, spec.nchannels,
                               OIIO::TypeDesc::UNKNOWN, buf.data()) ||
            !OIIO::convert_pixel_values(native, buf.data(), OIIO::TypeDesc::FLOAT,
                                        out + static_cast<size_t>(y) * values,
                                        static_cast<int>(n * values)))
            throw Failure{errorOf(in)};
    }
}

void readImpl(const ReadRequest& q, ReadResult* r) {
    OIIO::ImageSpec config;
    // Textures keep straight (unassociated) alpha as stored. OIIO otherwise premultiplies PNG/TGA
    // colour by alpha on read, which would darken glTF base colours whose alpha is coverage,
    // not a premultiplied matte.
    if (q.straightAlpha) config.attribute("oiio:UnassociatedAlpha", 1);
    std::unique_ptr<OIIO::Filesystem::IOMemReader> proxy;
    std::unique_ptr<OIIO::ImageInput> in;
    OIIO::ImageSpec spec;
    if (q.bytes) {
        // The reader pulls the bytes through this proxy instead of a file; OIIO 2.4 takes it as
        // the "oiio:ioproxy" configuration attribute (a pointer) of open().
        proxy = std::make_unique<OIIO::Filesystem::IOMemReader>(q.bytes, q.size);
        void* proxyPtr = proxy.get();
        config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxyPtr);
        in = OIIO::ImageInput::create(q.format, false, &config, proxy.get());
        if (!in) throw Failure{globalError()};
        // A reader without proxy support would open the name from disk instead; the name given
        // to OIIO is a stand-in, so that even then it could not read a real file.
        if (!in->supports("ioproxy"))
            throw Failure{"OpenImageIO cannot read " + q.format + " data from memory"};
        if (!in->open("mdlc-in-memory-image", spec, config)) throw Failure{errorOf(*in), true};
    } else {
        in = OIIO::ImageInput::create(q.format, false, &config);
        if (!in) throw Failure{globalError()};
        if (!in->open(q.path, spec, config)) throw Failure{errorOf(*in), true};
    }
    spec = in->spec();
    if (spec.depth > 1) throw Failure{"volume images are not supported"};
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) throw Failure{"empty image"};
    // Refused before any pixel memory is allocated: a header of a few bytes can claim any size
    // (a 100-byte HDR file saying 100000 x 100000). At most (2^31)^3 * 4: long double holds the
    // product exactly enough to compare.
    const long double bytes = static_cast<long double>(spec.width) * spec.height * spec.nchannels *
                              static_cast<long double>(sizeof(float));
    if (bytes > static_cast<long double>(q.maxBytes)) {
        r->tooLarge = true;
        r->width = spec.width, r->height = spec.height, r->channels = spec.nchannels;
        return;
    }
    Image& img = r->image;
    img.dataWindow = {spec.x, spec.y, spec.x + spec.width, spec.y + spec.height};
    img.displayWindow = {spec.full_x, spec.full_y, spec.full_x + spec.full_width,
                         spec.full_y + spec.full_height};
    img.channels = spec.channelnames;
    img.channels.resize(spec.nchannels);
    img.pixels.resize(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
    readFloatPixels(*in, img.pixels.data());
    if (q.wantMetadata) {
        // Only string-typed attributes, without the "oiio:*" hints OIIO synthesises on read
        // (e.g. oiio:ColorSpace), which are not in the file, and without an empty DateTime.
        for (const OIIO::ParamValue& p : spec.extra_attribs) {
            if (p.type() != OIIO::TypeString || p.nvalues() != 1) continue;
            std::string name = p.name().string(), value = p.get_string();
            if (name.rfind("oiio:", 0) == 0) continue;
            if (name == "DateTime" && value.empty()) continue;
            r->metadata[name] = value;
        }
    }
}

void read(const ReadRequest& q, ReadResult* r) {
    *r = ReadResult();
    try {
        readImpl(q, r);
    } catch (const Failure& f) {
        r->error = f.message;
        r->failedToOpen = f.atOpen;
    } catch (const std::exception& e) {
        // E.g. std::length_error from OpenImageIO 2.4's GIF reader (GIFInput::seek_subimage) on a
        // malformed file, found by the envmap fuzz target.
        r->error = e.what();
    }
    if (!r->error.empty()) r->image = Image();
}

const Api kApi = {kAbiVersion, &writePng8, &readerForExtension, &read};

}  // namespace
}  // namespace mdlc::image::oiio

extern "C" __attribute__((visibility("default"))) const mdlc::image::oiio::Api* mdlc_oiio_api() {
    return &mdlc::image::oiio::kApi;
}
