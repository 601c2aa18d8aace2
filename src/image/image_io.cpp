// Image I/O: EXR through OpenEXR (exr_io.cpp); PNG writing and the other formats' reading
// through OpenImageIO's module, loaded on first use (oiio_module.h). Every writer goes through
// detail::TempFile (atomic_file.h).

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "image/atomic_file.h"
#include "image/exr_io.h"
#include "image/image_io.h"
#include "image/oiio_module.h"

namespace mdlc::image {
namespace {

/// OpenImageIO's module (oiio_module.h), loaded the first time it is needed; `what` starts the
/// error message when it cannot be ("cannot write heat.png").
const oiio::Api& oiioModule(const std::string& what) {
    struct Loaded {
        const oiio::Api* api = nullptr;
        std::string error;
    };
    static const Loaded loaded = [] {
        // $MDLC_OIIO_MODULE, when set, is the only place looked at.
        std::vector<std::string> candidates;
        std::error_code ec;
        if (const char* env = std::getenv("MDLC_OIIO_MODULE"); env && *env) {
            candidates.emplace_back(env);
        } else {
            const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
            if (!ec)
                candidates.push_back(
                    (exe.parent_path().parent_path() / "lib" / "mdlc" / "mdlc_oiio.so").string());
#ifdef MDLC_OIIO_MODULE_BUILD_PATH
            candidates.emplace_back(MDLC_OIIO_MODULE_BUILD_PATH);
#endif
#ifdef MDLC_OIIO_MODULE_INSTALL_PATH
            candidates.emplace_back(MDLC_OIIO_MODULE_INSTALL_PATH);
#endif
        }
        Loaded l;
        std::string tried;
        for (const std::string& c : candidates) {
            if (!std::filesystem::exists(c, ec)) {
                tried += (tried.empty() ? "" : ", ") + c + " (absent)";
                continue;
            }
            void* handle = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!handle) {
                const char* e = dlerror();
                tried += (tried.empty() ? "" : ", ") + c + " (" + (e ? e : "dlopen failed") + ")";
                continue;
            }
            using Entry = const oiio::Api* (*)();
            const auto entry = reinterpret_cast<Entry>(dlsym(handle, "mdlc_oiio_api"));
            const oiio::Api* api = entry ? entry() : nullptr;
            if (!api || api->abiVersion != oiio::kAbiVersion) {
                tried += (tried.empty() ? "" : ", ") + c + " (not this build's module)";
                continue;
            }
            l.api = api;  // never closed: the module lives as long as the process
            return l;
        }
        l.error =
            "formats other than EXR need OpenImageIO's module mdlc_oiio.so, which could not be "
            "loaded (tried " +
            tried + "); set MDLC_OIIO_MODULE to its path";
        return l;
    }();
    if (!loaded.api) throw Error(what + ": " + loaded.error);
    return *loaded.api;
}

std::atomic<uint64_t> gMaxImageBytes{0};  // 0: not set, the physical memory

/// The refusal of an image too large for maxImageBytes(), with the size it would need.
std::string tooLargeMessage(int64_t width, int64_t height, int64_t channels, long double bytes) {
    char need[64], have[64];
    std::snprintf(need, sizeof need, "%.3Lg", bytes / (1024.L * 1024.L * 1024.L));
    std::snprintf(have, sizeof have, "%.3g", double(maxImageBytes()) / (1024. * 1024. * 1024.));
    return "a " + std::to_string(width) + " x " + std::to_string(height) + " image of " +
           std::to_string(channels) + " channels needs " + need + " GiB as float, more than the " +
           have + " GiB limit";
}

}  // namespace

void detail::checkDecodedSize(const std::string& what, int64_t width, int64_t height,
                              int64_t channels) {
    // At most (2^31)^3 * 4: long double holds the product exactly enough to compare.
    const long double bytes = static_cast<long double>(width) * height * channels *
                              static_cast<long double>(sizeof(float));
    if (bytes > static_cast<long double>(maxImageBytes()))
        throw Error(what + ": " + tooLargeMessage(width, height, channels, bytes));
}

namespace {

/// The number of bytes OpenEXR (3.1) reads for a header attribute value of type `type` at v
/// (avail bytes left in the data), whatever size the file states: its readers of the
/// fixed-size types read their fields, a chlist is read channel by channel up to its empty
/// name, and a preview reads its width x height pixels (seen for chlist and box2i in fuzz
/// inputs, tests/fuzz/regress/envmap/; taken from the value layout for the others, so a size
/// that differs is refused rather than trusted). -1 for the types read at the stated
/// size (string, stringvector, floatvector, idmanifest, and any type OpenEXR does not know).
/// -2 when the value runs past the end of the data. maxName: the longest name a channel may
/// have.
int64_t exrValueLength(const std::string& type, const uint8_t* v, size_t avail, size_t maxName) {
    static const std::map<std::string, int64_t> fixed = {
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
    if (auto it = fixed.find(type); it != fixed.end()) return it->second;
    if (type == "preview") {  // uint32 width, height, then width x height RGBA bytes
        if (avail < 8) return -2;
        uint32_t w, h;
        std::memcpy(&w, v, 4);
        std::memcpy(&h, v + 4, 4);
        // Unsigned, and against what is there before multiplying by 4: w·h fits 64 bits, but
        // w·h·4 need not (a fuzz input: w·h = 3.4e18).
        const uint64_t pixels = uint64_t{w} * uint64_t{h};
        if (pixels > (avail - 8) / 4) return -2;
        return 8 + static_cast<int64_t>(pixels) * 4;
    }
    if (type == "chlist") {  // per channel: name, NUL, 16 bytes; then an empty name
        size_t k = 0;
        for (;;) {
            const size_t start = k;
            while (k < avail && v[k] != 0 && k - start <= maxName) ++k;
            if (k >= avail || k - start > maxName) return -2;
            if (k == start) return int64_t(k) + 1;  // the list's closing NUL
            k += 1 + 16;
            if (k > avail) return -2;
        }
    }
    return -1;
}

/// OpenEXR (3.1) allocates each header attribute at the size the file states before reading
/// it: a 173-byte file whose "Software" string claims 1.6 GB makes it allocate that much and
/// spend seconds failing. So the headers are walked first (name, type, 4-byte size, value;
/// each header ends with an empty name, a multi-part file's list with one more), and a size
/// past the end of the data is refused. The walk must keep OpenEXR's position: OpenEXR reads a
/// value of a type it knows at that type's length (exrValueLength), not at the stated size, so
/// a stated size that differs from that length is refused too (found by fuzz_envmap: a
/// chlist stated as 19 bytes, which OpenEXR read as 23, put it on a string claiming 1.6 GB that
/// this walk had never seen). Bytes after the magic and version: at, n. Returns an error message
/// (without the file's name), or "" when the headers are in bounds (anything else is left to
/// OpenEXR).
std::string exrHeaderProblem(const uint8_t* b, size_t n) {
    if (n < 8) return "invalid EXR: truncated header";
    uint32_t version;
    std::memcpy(&version, b + 4, 4);
    const bool multipart = (version & 0x1000u) != 0;
    const size_t maxName = (version & 0x400u) ? 256 : 32;
    size_t at = 8;
    auto readString = [&](std::string& out) {
        out.clear();
        while (at < n && b[at] != 0) {
            if (out.size() >= maxName) return false;
            out += static_cast<char>(b[at++]);
        }
        if (at >= n) return false;
        ++at;  // the terminating NUL
        return true;
    };
    std::string name, type;
    // The sizes OpenEXR allocates buffers for when it opens the file (line or tile buffers of
    // the data window's width), checked against maxImageBytes() as readImage checks the image.
    int64_t width = 0, height = 0, channels = 0, tileW = 0, tileH = 0;
    auto sizeProblem = [&]() -> std::string {
        const long double limit = static_cast<long double>(maxImageBytes());
        const long double px = static_cast<long double>(std::max<int64_t>(channels, 1)) * 4;
        // 256: the most scanlines OpenEXR reads per chunk (DWAB), its line buffer's height.
        const long double lines = static_cast<long double>(std::min<int64_t>(height, 256));
        // The larger of the image and OpenEXR's line buffer (the tile buffer of a tiled file).
        const long double bytes = std::max({static_cast<long double>(width) * height * px,
                                            static_cast<long double>(width) * lines * px,
                                            static_cast<long double>(tileW) * tileH * px});
        if (bytes > limit) return tooLargeMessage(width, height, channels, bytes);
        return "";
    };
    for (;;) {
        if (!readString(name)) return "invalid EXR: truncated header";
        if (name.empty()) {
            if (std::string p = sizeProblem(); !p.empty()) return p;
            width = height = channels = tileW = tileH = 0;
            // End of a header: a single-part file has one; a multi-part list ends with an
            // empty header (one more NUL).
            if (!multipart) return "";
            if (at < n && b[at] == 0) return "";
            continue;
        }
        if (!readString(type)) return "invalid EXR: truncated header";
        if (n - at < 4) return "invalid EXR: truncated header";
        int32_t size;
        std::memcpy(&size, b + at, 4);
        at += 4;
        if (size < 0 || static_cast<size_t>(size) > n - at)
            return "invalid EXR: header attribute '" + name + "' claims " + std::to_string(size) +
                   " bytes, past the end of the file";
        const uint8_t* v = b + at;
        const int64_t length = exrValueLength(type, v, n - at, maxName);
        if (length == -2)
            return "invalid EXR: header attribute '" + name + "' (" + type +
                   ") runs past the end of the file";
        if (length >= 0 && length != size)
            return "invalid EXR: header attribute '" + name + "' has " + std::to_string(size) +
                   " bytes, but its type " + type + " holds " + std::to_string(length);
        auto i32 = [&](int k) {
            int32_t x;
            std::memcpy(&x, v + 4 * k, 4);
            return static_cast<int64_t>(x);
        };
        if (name == "dataWindow" && type == "box2i") {
            width = std::max<int64_t>(0, i32(2) - i32(0) + 1);
            height = std::max<int64_t>(0, i32(3) - i32(1) + 1);
        } else if (name == "tiles" && type == "tiledesc") {
            uint32_t tx, ty;
            std::memcpy(&tx, v, 4);
            std::memcpy(&ty, v + 4, 4);
            tileW = tx, tileH = ty;
        } else if (name == "channels" && type == "chlist") {
            // name\0 + 16 bytes per channel, then a NUL.
            for (int32_t k = 0; k < size && v[k] != 0; ++channels) {
                while (k < size && v[k] != 0) ++k;
                k += 17;
            }
        }
        at += static_cast<size_t>(size);
    }
}

bool isExr(const uint8_t* b, size_t n) {
    return n >= 4 && std::memcmp(b, "\x76\x2f\x31\x01", 4) == 0;
}

/// exrHeaderProblem for a file: reads the file when it is an EXR (the header is at its start;
/// a missing or unreadable file is left to openByContent's message). Throws mdlc::Error naming it.
/// True when the file is an EXR (its first bytes are OpenEXR's magic number).
bool checkExrFile(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    uint8_t magic[4];
    const bool exr = std::fread(magic, 1, 4, f) == 4 && isExr(magic, 4);
    std::vector<uint8_t> bytes;
    if (exr && std::fseek(f, 0, SEEK_END) == 0) {
        const long size = std::ftell(f);
        // The header alone: at most the whole file; attributes of a real file are small, so
        // 16 MiB covers any header a writer produces (a larger one is left to OpenEXR).
        const long want = std::min<long>(size, 16l << 20);
        bytes.resize(want > 0 ? static_cast<size_t>(want) : 0);
        std::rewind(f);
        bytes.resize(std::fread(bytes.data(), 1, bytes.size(), f));
        std::fclose(f);
        // Judged only when the whole file was read (a file over 16 MiB is left to OpenEXR).
        if (size <= want && bytes.size() == static_cast<size_t>(size)) {
            const std::string problem = exrHeaderProblem(bytes.data(), bytes.size());
            if (!problem.empty()) throw Error("cannot read " + path + ": " + problem);
        }
        return true;
    }
    std::fclose(f);
    return exr;
}

uint8_t quantize8(float v) {
    // Round to nearest, clamp to [0,255]; NaN -> 0 (std::clamp would propagate it).
    if (!(v > 0.f)) return 0;
    if (v >= 1.f) return 255;
    return static_cast<uint8_t>(std::lround(v * 255.f));
}

void writePng8(const std::string& path, int width, int height, const std::vector<float>& rgb) {
    std::vector<uint8_t> bytes(rgb.size());
    for (size_t i = 0; i < rgb.size(); ++i) bytes[i] = quantize8(rgb[i]);
    const oiio::Api& oiio = oiioModule("cannot write " + path);
    detail::TempFile tmp(path, ".png");
    const std::string error = oiio.writePng8(tmp.path(), width, height, bytes.data());
    if (!error.empty()) throw Error("cannot write " + path + ": " + error);
    tmp.commit();
}

/// A format name for the bytes' signature, or nullptr. Used so that in-memory data is handed to
/// the right reader directly rather than relying on a (possibly absent or wrong) extension.
const char* sniffFormat(const uint8_t* b, size_t n) {
    auto starts = [&](const char* sig, size_t len) {
        return n >= len && std::memcmp(b, sig, len) == 0;
    };
    if (starts("\x89PNG\r\n\x1a\n", 8)) return "png";
    if (starts("\xff\xd8\xff", 3)) return "jpeg";
    if (starts("\x76\x2f\x31\x01", 4)) return "openexr";
    if (starts("#?RADIANCE", 10) || starts("#?RGBE", 6)) return "hdr";
    if (starts("II*\0", 4) || starts("MM\0*", 4)) return "tiff";
    if (starts("BM", 2)) return "bmp";
    if (starts("GIF", 3)) return "gif";  // giflib checks only these three bytes
    if (n >= 12 && starts("RIFF", 4) && std::memcmp(b + 8, "WEBP", 4) == 0) return "webp";
    return nullptr;
}

/// The size problem ("" when none) of an image whose reader allocates its whole canvas when it
/// opens the file, before checkImageSize can see the spec: OpenImageIO 2.4's GIF reader sizes
/// an RGBA canvas from the logical screen, and its WebP reader decodes the image in open().
/// Their headers state the size in the first 30 bytes, so it is checked against
/// maxImageBytes() (as 4 float channels, what readImage would need) before the reader runs.
/// Found by fuzz_envmap: two GIFs of its corpus cost 1.5 s per read.
std::string preOpenSizeProblem(const char* format, const uint8_t* b, size_t n) {
    auto u16 = [&](size_t at) { return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8; };
    auto u24 = [&](size_t at) { return u16(at) | uint32_t(b[at + 2]) << 16; };
    int64_t width = 0, height = 0;
    if (std::strcmp(format, "gif") == 0 && n >= 10) {
        width = u16(6);  // logical screen width, height (GIF89a §18)
        height = u16(8);
    } else if (std::strcmp(format, "webp") == 0 && n >= 30) {
        if (std::memcmp(b + 12, "VP8X", 4) == 0) {  // extended: 24-bit canvas size minus one
            width = int64_t(u24(24)) + 1;
            height = int64_t(u24(27)) + 1;
        } else if (std::memcmp(b + 12, "VP8L", 4) == 0 && b[20] == 0x2f) {  // lossless: 14 bits
            const uint32_t bits = u16(21) | uint32_t(u16(23)) << 16;
            width = int64_t(bits & 0x3fff) + 1;
            height = int64_t((bits >> 14) & 0x3fff) + 1;
        } else if (std::memcmp(b + 12, "VP8 ", 4) == 0) {  // lossy: key frame's 14-bit size
            width = u16(26) & 0x3fff;
            height = u16(28) & 0x3fff;
        }
    }
    const long double bytes = static_cast<long double>(width) * height * 4 * sizeof(float);
    if (bytes > static_cast<long double>(maxImageBytes()))
        return tooLargeMessage(width, height, 4, bytes);
    return "";
}

/// The OpenImageIO reader for a name's extension, case-insensitively ("hdr" for sky.HDR), or ""
/// when no reader claims it (OIIO's own "extension_list", in the module).
std::string readerForExtension(const std::string& name, const std::string& what) {
    std::string ext = std::filesystem::path(name).extension().string();
    if (ext.empty()) return "";
    return oiioModule(what).readerForExtension(ext.substr(1));
}

/// The one reader that reads data named `name` whose first bytes are `head`: the one its
/// signature names (sniffFormat), else the one its extension names (a TGA has no signature).
/// Never OpenImageIO's fallback of handing a file its first reader cannot open to every other
/// reader: a damaged EXR or HDR fails as what it is ("cannot read sky.exr (openexr data): ..."),
/// at once, instead of being fed to each of OIIO's thirty-odd readers (the RAW reader alone
/// allocates and clears megabytes per try; giflib takes any file that starts "GIF" and
/// allocates the canvas its header claims, 3 GB for a 16-byte file found by fuzz_envmap).
/// Refuses a size the header states beyond maxImageBytes() (preOpenSizeProblem). `what` starts
/// the error message ("cannot read sky.exr").
std::string chooseReader(const uint8_t* head, size_t n, const std::string& name,
                         const std::string& what) {
    std::string format;
    if (const char* sniffed = sniffFormat(head, n)) {
        format = sniffed;
        if (std::string p = preOpenSizeProblem(sniffed, head, n); !p.empty())
            throw Error(what + ": " + p);
    } else {
        format = readerForExtension(name, what);
        if (format.empty())
            throw Error(what +
                        ": not a recognised image format (its first bytes match no "
                        "known signature, and its extension names no reader)");
    }
    return format;
}

/// Reads a file or bytes (q.bytes) with the module's reader for q.format. `what` starts the
/// error message ("cannot read sky.hdr", "cannot decode image tex.png").
Image readWithModule(oiio::ReadRequest q, const std::string& what, Metadata* meta) {
    const oiio::Api& oiio = oiioModule(what);
    q.maxBytes = maxImageBytes();
    q.wantMetadata = meta != nullptr;
    oiio::ReadResult r;
    oiio.read(q, &r);
    if (!r.error.empty())
        throw Error(what + (r.failedToOpen ? " (" + q.format + " data)" : std::string()) + ": " +
                    r.error);
    if (r.tooLarge) detail::checkDecodedSize(what, r.width, r.height, r.channels);
    if (meta) *meta = std::move(r.metadata);
    return std::move(r.image);
}

/// Reads the file with the reader chooseReader picks. `what` starts the error message
/// ("cannot read", "cannot read image").
Image readByContent(const std::string& path, bool straightAlpha, const std::string& what,
                    Metadata* meta) {
    uint8_t head[32];
    size_t n = 0;
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
        n = std::fread(head, 1, sizeof head, f);
        std::fclose(f);
    } else {
        throw Error(what + " " + path + ": " + std::strerror(errno));
    }
    oiio::ReadRequest q;
    q.path = path;
    q.format = chooseReader(head, n, path, what + " " + path);
    q.straightAlpha = straightAlpha;
    return readWithModule(std::move(q), what + " " + path, meta);
}

}  // namespace

uint64_t maxImageBytes() {
    if (const uint64_t set = gMaxImageBytes.load()) return set;
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : UINT64_MAX;
}

void setMaxImageBytes(uint64_t bytes) {
    gMaxImageBytes.store(bytes);
}

// ---- EXR --------------------------------------------------------------------------------------

void writeExr(const std::string& path, const Image& img, const Metadata& meta) {
    const int w = img.width(), h = img.height(), nc = img.numChannels();
    if (w <= 0 || h <= 0 || nc <= 0)
        throw Error("cannot write " + path + ": empty image (" + std::to_string(w) + "x" +
                    std::to_string(h) + ", " + std::to_string(nc) + " channels)");
    if (img.pixels.size() != static_cast<size_t>(w) * h * nc)
        throw Error("cannot write " + path + ": pixel buffer holds " +
                    std::to_string(img.pixels.size()) + " floats, expected " +
                    std::to_string(static_cast<size_t>(w) * h * nc));
    for (size_t i = 0; i < img.channels.size(); ++i) {
        if (img.channels[i].empty())
            throw Error("cannot write " + path + ": channel " + std::to_string(i) + " has no name");
        for (size_t j = 0; j < i; ++j)
            if (img.channels[j] == img.channels[i])
                throw Error("cannot write " + path + ": duplicate channel '" + img.channels[i] +
                            "'");
    }

    // Through OpenEXR itself (exr_io.cpp), into a temporary file renamed into place once the
    // file is complete.
    detail::TempFile tmp(path, ".exr");
    detail::writeExrFile(tmp.path(), path, img, meta);
    tmp.commit();
}

namespace {

Image readImageImpl(const std::string& path, Metadata* meta) {
    if (checkExrFile(path)) return detail::readExrFile(path, "cannot read", meta);
    return readByContent(path, false, "cannot read", meta);
}
}  // namespace

Image readImage(const std::string& path, Metadata* meta) {
    return detail::guardRead("cannot read", path, [&] { return readImageImpl(path, meta); });
}

// ---- PNG --------------------------------------------------------------------------------------

void requirePngSupport() {
    (void)oiioModule("cannot write PNG images");
}

void writePngPreview(const std::string& path, const Image& img, const DisplayOptions& opts) {
    const int ir = img.channelIndex("R"), ig = img.channelIndex("G"), ib = img.channelIndex("B");
    if (ir < 0 || ig < 0 || ib < 0)
        throw Error("cannot write " + path + ": the image has no R, G and B channels");
    const int w = img.width(), h = img.height(), nc = img.numChannels();
    if (w <= 0 || h <= 0) throw Error("cannot write " + path + ": empty image");
    if (img.pixels.size() != static_cast<size_t>(w) * h * nc)
        throw Error("cannot write " + path + ": pixel buffer size does not match the image");

    // The preview is the data window only (a crop's PNG is the crop, not the frame with a
    // border): PNG has no notion of a display window.
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3);
    for (size_t i = 0, n = static_cast<size_t>(w) * h; i < n; ++i) {
        rgb[3 * i + 0] = img.pixels[i * nc + ir];
        rgb[3 * i + 1] = img.pixels[i * nc + ig];
        rgb[3 * i + 2] = img.pixels[i * nc + ib];
    }
    try {
        applyDisplayTransform(rgb, opts);
    } catch (const Error& e) {
        throw Error("cannot write " + path + ": " + e.what());
    }
    writePng8(path, w, h, rgb);
}

void writePngDisplay(const std::string& path, int width, int height,
                     const std::vector<float>& rgb) {
    if (width <= 0 || height <= 0) throw Error("cannot write " + path + ": empty image");
    if (rgb.size() != static_cast<size_t>(width) * height * 3)
        throw Error("cannot write " + path + ": RGB buffer holds " + std::to_string(rgb.size()) +
                    " floats, expected " + std::to_string(static_cast<size_t>(width) * height * 3));
    writePng8(path, width, height, rgb);
}

// ---- Textures ---------------------------------------------------------------------------------

namespace {

/// An image read as a texture: its data window's pixels, all channels, as float.
Picture pictureOf(Image&& img) {
    Picture p;
    p.width = img.width();
    p.height = img.height();
    p.channels = img.numChannels();
    p.data = std::move(img.pixels);
    return p;
}

Picture readPictureImpl(const std::string& path) {
    if (checkExrFile(path))
        return pictureOf(detail::readExrFile(path, "cannot read image", nullptr));
    // Textures keep straight alpha as stored (oiio_module.h, ReadRequest::straightAlpha).
    return pictureOf(readByContent(path, true, "cannot read image", nullptr));
}

Picture decodePictureImpl(const uint8_t* bytes, size_t size, const std::string& nameForErrors) {
    if (!bytes || size == 0) throw Error("cannot decode image " + nameForErrors + ": no data");
    if (isExr(bytes, size)) {
        const std::string problem = exrHeaderProblem(bytes, size);
        if (!problem.empty()) throw Error("cannot decode image " + nameForErrors + ": " + problem);
        return pictureOf(
            detail::decodeExr(bytes, size, nameForErrors, "cannot decode image", nullptr));
    }
    oiio::ReadRequest q;
    q.path = nameForErrors;
    q.bytes = bytes;
    q.size = size;
    q.format = chooseReader(bytes, size, nameForErrors, "cannot decode image " + nameForErrors);
    q.straightAlpha = true;
    return pictureOf(readWithModule(std::move(q), "cannot decode image " + nameForErrors, nullptr));
}
}  // namespace

Picture readPicture(const std::string& path) {
    return detail::guardRead("cannot read image", path, [&] { return readPictureImpl(path); });
}

Picture decodePicture(const uint8_t* bytes, size_t size, const std::string& nameForErrors) {
    return detail::guardRead("cannot decode image", nameForErrors,
                             [&] { return decodePictureImpl(bytes, size, nameForErrors); });
}

}  // namespace mdlc::image
