// EXR through OpenEXR (exr_io.h). The only file in the project that includes OpenEXR.

#include "image/exr_io.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string_view>

#include "core/error.h"

namespace mdlc::image::detail {
namespace {

/// What read errors call the decoder (guardRead), as OpenImageIO's messages did.
constexpr const char* kExrSource = " (openexr data)";

// OpenImageIO's names for the EXR standard attributes that mdlc's metadata may carry (its
// exrinput/exroutput translate them; files written before mdlc read EXR itself use them).
constexpr std::array<std::pair<const char*, const char*>, 3> kStandardNames = {{
    {"capDate", "DateTime"},
    {"comments", "ImageDescription"},
    {"owner", "Copyright"},
}};

std::string exrNameOf(const std::string& key) {
    for (const auto& [exr, ours] : kStandardNames)
        if (key == ours) return exr;
    return key;
}
std::string keyOfExrName(const std::string& name) {
    for (const auto& [exr, ours] : kStandardNames)
        if (name == exr) return ours;
    return name;
}

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) ==
                      std::tolower(static_cast<unsigned char>(y));
           });
}

/// An OpenEXR input stream over bytes in memory (decodePicture's embedded textures).
class MemoryIStream : public Imf::IStream {
  public:
    MemoryIStream(const uint8_t* data, size_t size, const std::string& name)
        : Imf::IStream(name.c_str()), data_(data), size_(size) {}
    bool read(char c[], int n) override {
        if (n < 0 || static_cast<size_t>(n) > size_ - pos_)
            throw std::runtime_error("unexpected end of file");
        std::memcpy(c, data_ + pos_, static_cast<size_t>(n));
        pos_ += static_cast<size_t>(n);
        return pos_ < size_;
    }
    uint64_t tellg() override { return pos_; }
    void seekg(uint64_t pos) override { pos_ = std::min<uint64_t>(pos, size_); }

  private:
    const uint8_t* data_;
    size_t size_;
    size_t pos_ = 0;
};

/// The order OpenImageIO reads EXR channels in, as a permutation of `names` (OpenEXR's order,
/// sorted by name): position k of the result is the index in `names` of the k-th channel read.
std::vector<int> orderExrChannels(const std::vector<std::string>& names) {
    // Per layer (the name up to its last '.'), a channel's rank among the reserved names, then
    // its name: OpenImageIO's order, so "R", "G", "B" come first as mdlc's images expect. A
    // layer holding X and also Y or Z (a position or a normal) ranks X, Y, Z together.
    static const char* const kUsual[] = {"R",    "Red",  "G",  "Green", "B",     "Blue", "Y",
                                         "real", "imag", "A",  "Alpha", "AR",    "RA",   "AG",
                                         "GA",   "AB",   "BA", "Z",     "Depth", "Zback"};
    static const char* const kXyz[] = {"R",  "Red", "G",    "Green", "B",  "Blue",  "X",
                                       "Y",  "Z",   "real", "imag",  "A",  "Alpha", "AR",
                                       "RA", "AG",  "GA",   "AB",    "BA", "Depth", "Zback"};
    struct Entry {
        std::string layer, suffix;
        int rank, index;
    };
    std::vector<Entry> e;
    for (int i = 0; i < static_cast<int>(names.size()); ++i) {
        const size_t dot = names[i].find_last_of('.');
        if (dot == std::string::npos)
            e.push_back({"", names[i], 0, i});
        else
            e.push_back({names[i].substr(0, dot + 1), names[i].substr(dot + 1), 0, i});
    }
    std::map<std::string, bool> xyzLayer;
    for (const Entry& a : e) {
        bool x = false, yz = false;
        for (const Entry& b : e) {
            if (b.layer != a.layer) continue;
            x |= iequals(b.suffix, "X");
            yz |= iequals(b.suffix, "Y") || iequals(b.suffix, "Z");
        }
        xyzLayer[a.layer] = x && yz;
    }
    for (Entry& a : e) {
        const bool xyz = xyzLayer[a.layer];
        const char* const* list = xyz ? kXyz : kUsual;
        const int n = xyz ? int(std::size(kXyz)) : int(std::size(kUsual));
        a.rank = 10000;
        for (int k = 0; k < n; ++k)
            if (iequals(a.suffix, list[k])) {
                a.rank = k;
                break;
            }
    }
    std::stable_sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) {
        if (a.layer != b.layer) return a.layer < b.layer;
        if (a.rank != b.rank) return a.rank < b.rank;
        return a.suffix < b.suffix;
    });
    std::vector<int> order;
    for (const Entry& a : e) order.push_back(a.index);
    return order;
}

Image readStream(Imf::IStream& stream, const std::string& name, const std::string& what,
                 Metadata* meta) {
    auto fail = [&](const std::string& why) { return Error(what + " " + name + ": " + why); };
    Imf::MultiPartInputFile file(stream);
    if (file.parts() < 1) throw fail("no image in the file");
    const Imf::Header& header = file.header(0);
    if (header.hasType() && Imf::isDeepData(header.type()))
        throw fail("deep EXR images are not supported");
    const Imath::Box2i dw = header.dataWindow(), disp = header.displayWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0) throw fail("empty data window");

    std::vector<std::string> names;
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
        names.emplace_back(c.name());
        if (c.channel().xSampling != 1 || c.channel().ySampling != 1)
            throw fail("subsampled channels are not supported (channel \"" + names.back() +
                       "\" has sampling " + std::to_string(c.channel().xSampling) + "," +
                       std::to_string(c.channel().ySampling) + ")");
    }
    if (names.empty()) throw fail("no channels");

    Image img;
    img.dataWindow = {dw.min.x, dw.min.y, dw.max.x + 1, dw.max.y + 1};
    img.displayWindow = {disp.min.x, disp.min.y, disp.max.x + 1, disp.max.y + 1};
    for (int k : orderExrChannels(names)) img.channels.push_back(names[k]);
    const int nc = img.numChannels();
    checkDecodedSize(what + " " + name, w, h, nc);
    img.pixels.assign(static_cast<size_t>(w) * h * nc, 0.f);

    {
        Imf::InputPart in(file, 0);
        // One float slice per channel into the interleaved buffer; OpenEXR converts half and
        // uint to float. The base pointer is where pixel (0, 0) of the data's coordinates
        // would be (OpenEXR addresses slices by absolute pixel position).
        Imf::FrameBuffer fb;
        const size_t xStride = sizeof(float) * nc, yStride = xStride * static_cast<size_t>(w);
        char* base = reinterpret_cast<char*>(img.pixels.data()) -
                     static_cast<ptrdiff_t>(dw.min.x) * static_cast<ptrdiff_t>(xStride) -
                     static_cast<ptrdiff_t>(dw.min.y) * static_cast<ptrdiff_t>(yStride);
        for (int c = 0; c < nc; ++c)
            fb.insert(img.channels[c],
                      Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xStride, yStride));
        in.setFrameBuffer(fb);
        in.readPixels(dw.min.y, dw.max.y);
    }

    if (meta) {
        meta->clear();
        // String attributes only: what writeExrFile stores, and what round-trips exactly.
        for (auto a = header.begin(); a != header.end(); ++a) {
            const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a.attribute());
            if (!s) continue;
            const std::string key = keyOfExrName(a.name());
            if (key == "DateTime" && s->value().empty()) continue;
            (*meta)[key] = s->value();
        }
    }
    return img;
}

}  // namespace

void writeExrFile(const std::string& file, const std::string& dest, const Image& img,
                  const Metadata& meta) {
    auto fail = [&](const std::string& why) { return Error("cannot write " + dest + ": " + why); };
    const Window& dw = img.dataWindow;
    const Window& disp = img.displayWindow;
    const int nc = img.numChannels();
    try {
        Imf::Header header(Imath::Box2i({disp.x0, disp.y0}, {disp.x1 - 1, disp.y1 - 1}),
                           Imath::Box2i({dw.x0, dw.y0}, {dw.x1 - 1, dw.y1 - 1}));
        // Lossless, so float data round-trip bit for bit.
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const std::string& c : img.channels)
            header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        // No capture date unless one is given: identical renders make byte-identical files.
        for (const auto& [key, value] : meta)
            if (!(key == "DateTime" && value.empty()))
                header.insert(exrNameOf(key), Imf::StringAttribute(value));

        std::ofstream os(file, std::ios::binary | std::ios::trunc);
        if (!os) throw fail(std::string("cannot create ") + file + ": " + std::strerror(errno));
        {
            Imf::StdOFStream stream(os, file.c_str());
            Imf::OutputFile out(stream, header);
            Imf::FrameBuffer fb;
            const size_t xStride = sizeof(float) * nc,
                         yStride = xStride * static_cast<size_t>(img.width());
            const char* base = reinterpret_cast<const char*>(img.pixels.data()) -
                               static_cast<ptrdiff_t>(dw.x0) * static_cast<ptrdiff_t>(xStride) -
                               static_cast<ptrdiff_t>(dw.y0) * static_cast<ptrdiff_t>(yStride);
            for (int c = 0; c < nc; ++c)
                fb.insert(img.channels[c],
                          Imf::Slice(Imf::FLOAT, const_cast<char*>(base + c * sizeof(float)),
                                     xStride, yStride));
            out.setFrameBuffer(fb);
            out.writePixels(img.height());
            // The destructor writes the line-offset table (and swallows its errors: the
            // stream's state below is what tells).
        }
        os.flush();
        if (!os) throw fail("write error");
        os.close();
        if (!os) throw fail("write error on close");
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw fail(e.what());
    }
}

Image readExrFile(const std::string& path, const std::string& what, Metadata* meta) {
    return guardRead(
        what, path,
        [&] {
            std::ifstream is(path, std::ios::binary);
            if (!is) throw Error(what + " " + path + ": " + std::strerror(errno));
            Imf::StdIFStream stream(is, path.c_str());
            return readStream(stream, path, what, meta);
        },
        kExrSource);
}

Image decodeExr(const uint8_t* bytes, size_t size, const std::string& name, const std::string& what,
                Metadata* meta) {
    return guardRead(
        what, name,
        [&] {
            MemoryIStream stream(bytes, size, name);
            return readStream(stream, name, what, meta);
        },
        kExrSource);
}

}  // namespace mdlc::image::detail
