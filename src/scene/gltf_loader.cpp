// glTF 2.0 -> SceneDesc. The one translation unit that includes tiny_gltf.h (and compiles it).
//
// Division of labour: tinygltf parses the JSON into its Model and fetches the buffers (external
// files, data URIs, the GLB BIN chunk) and checks their sizes. It does *not* check most index
// ranges or any accessor bounds, so every index, offset, stride and count is validated below
// before a byte is read. Images are never decoded by tinygltf (no stb_image here): external
// images are left as URIs (TINYGLTF_NO_EXTERNAL_IMAGE) and the image callback only keeps the raw
// bytes of data-URI images; we decode through mdlc::image once we know whether an image is used
// as colour (sRGB) or data (linear).
//
// When tinygltf refuses a file its messages carry no JSON path, so diagnoseParseFailure()
// re-checks the usual culprits (buffers, data URIs, indices accessors, image views) on the raw
// JSON to report "buffers[0]: ..." instead; otherwise tinygltf's own message is reported.

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "scene/gltf_loader.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "image/image_io.h"
#include "scene/mesh_attributes.h"

namespace mdlc::scene {
namespace {

namespace fs = std::filesystem;

// Accessors without a bufferView are all zeros (plus sparse values) and cost memory without any
// bytes in the file backing them; cap them so a forged count cannot exhaust memory.
constexpr size_t kMaxZeroAccessorElements = size_t(1) << 26;

const std::set<std::string>& supportedExtensions() {
    static const std::set<std::string> s = {"KHR_lights_punctual",
                                            "KHR_materials_emissive_strength"};
    return s;
}

std::string at(const std::string& array, size_t i) {
    return array + "[" + std::to_string(i) + "]";
}

std::string count(size_t n, const std::string& word) {
    return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    // tinygltf accumulates several lines; keep them on one line for "FILE: PATH: message".
    for (char& c : s)
        if (c == '\n') c = ';';
    return s;
}

const char* componentTypeName(int t) {
    switch (t) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
            return "BYTE";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return "UNSIGNED_BYTE";
        case TINYGLTF_COMPONENT_TYPE_SHORT:
            return "SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_INT:
            return "INT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            return "UNSIGNED_INT";
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return "FLOAT";
        case TINYGLTF_COMPONENT_TYPE_DOUBLE:
            return "DOUBLE";
        default:
            return "?";
    }
}

const char* typeName(int t) {
    switch (t) {
        case TINYGLTF_TYPE_SCALAR:
            return "SCALAR";
        case TINYGLTF_TYPE_VEC2:
            return "VEC2";
        case TINYGLTF_TYPE_VEC3:
            return "VEC3";
        case TINYGLTF_TYPE_VEC4:
            return "VEC4";
        case TINYGLTF_TYPE_MAT2:
            return "MAT2";
        case TINYGLTF_TYPE_MAT3:
            return "MAT3";
        case TINYGLTF_TYPE_MAT4:
            return "MAT4";
        default:
            return "?";
    }
}

const char* modeName(int mode) {
    static const char* names[] = {"POINTS",    "LINES",          "LINE_LOOP",   "LINE_STRIP",
                                  "TRIANGLES", "TRIANGLE_STRIP", "TRIANGLE_FAN"};
    return mode >= 0 && mode <= 6 ? names[mode] : "?";
}

/// Size in bytes of one component; 0 for component types glTF 2.0 does not allow (INT, DOUBLE).
int componentSize(int t) {
    switch (t) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;
    }
}

bool readFileBytes(const std::string& path, std::vector<unsigned char>* out, std::string* err) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
        *err = fs::exists(path, ec) ? "not a regular file" : "file not found";
        return false;
    }
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        *err = std::strerror(errno);
        return false;
    }
    f.seekg(0, std::ios::end);
    std::streamoff size = f.tellg();
    f.seekg(0, std::ios::beg);
    if (size < 0) {
        *err = "cannot determine the file size";
        return false;
    }
    out->resize(static_cast<size_t>(size));
    if (size > 0 && !f.read(reinterpret_cast<char*>(out->data()), size)) {
        *err = "read error";
        return false;
    }
    return true;
}

// --- tinygltf callbacks ---------------------------------------------------------------------

bool fsFileExists(const std::string& path, void*) {
    std::error_code ec;
    return fs::is_regular_file(path, ec);
}
std::string fsExpandFilePath(const std::string& path, void*) {
    return path;
}
bool fsReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void*) {
    return readFileBytes(path, out, err);
}

/// Image "decoder" for tinygltf: keeps the still-encoded bytes of data-URI images (as_is) and
/// ignores bufferView images, whose pointer tinygltf computes without bounds checks; we read
/// those bytes ourselves after validating the view.
bool keepEncodedImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
    if (image->bufferView >= 0) return true;
    image->image.assign(bytes, bytes + size);
    image->as_is = true;
    return true;
}

// --- the loader -------------------------------------------------------------------------------

/// Where an accessor's elements are, after validation. data == nullptr: no bufferView (zeros).
struct AccessorLayout {
    const tinygltf::Accessor* acc = nullptr;
    const unsigned char* data = nullptr;
    size_t stride = 0, count = 0;
    int numComponents = 0, componentType = 0, componentBytes = 0;
    bool normalized = false;
};

double readComponent(const unsigned char* p, int type, bool normalized) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            int8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? std::max(v / 127.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
            uint8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? v / 255.0 : v;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(v / 32767.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? v / 65535.0 : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
        default:
            return 0.0;
    }
}

/// An allowed (componentType, normalized) pair for an attribute; FLOAT ignores `normalized`.
struct ComponentRule {
    int componentType;
    bool normalized;
};

class Loader {
  public:
    Loader(std::string path, LoadOptions opts) : file_(std::move(path)), opts_(opts) {
        baseDir_ = fs::path(file_).parent_path().string();
    }

    SceneDesc run() {
        parse();
        checkExtensions(model_.extensionsUsed, model_.extensionsRequired);
        if (!model_.skins.empty())
            warn("skins", "skinning is not supported; skinned meshes are rendered unskinned");
        out_.sourceFile = file_;
        convertMaterials();
        convertMeshes();
        convertCameras();
        convertLights();
        convertNodes();
        convertAnimations();
        chooseScene();
        return std::move(out_);
    }

  private:
    std::string file_, baseDir_;
    LoadOptions opts_;
    std::vector<unsigned char> bytes_;  // the file itself (GLB: also backs the BIN chunk)
    bool isGlb_ = false;
    std::string jsonText_;  // the JSON (GLB: the JSON chunk), for diagnostics
    size_t glbBinSize_ = 0;
    bool glbHasBin_ = false;
    tinygltf::Model model_;
    SceneDesc out_;
    std::map<std::pair<int, bool>, int> imageCache_;  // (glTF image, sRGB) -> out_.images or -1
    std::map<std::pair<int, bool>, std::string> imageErrors_;
    std::vector<bool> materialNeedsTangents_;

    [[noreturn]] void fail(const std::string& jsonPath, const std::string& msg) const {
        throw LoadError(file_, jsonPath, msg);
    }
    void warn(const std::string& jsonPath, const std::string& msg) const {
        log::warn(file_ + ": " + (jsonPath.empty() ? "" : jsonPath + ": ") + msg);
    }

    // --- parsing ---------------------------------------------------------------------------

    void parse() {
        std::string err;
        if (!readFileBytes(file_, &bytes_, &err)) fail("", "cannot read the file: " + err);
        if (bytes_.empty()) fail("", "the file is empty");
        if (bytes_.size() > std::numeric_limits<uint32_t>::max())
            fail("", "files of 4 GiB or more are not supported");
        isGlb_ = bytes_.size() >= 4 && std::memcmp(bytes_.data(), "glTF", 4) == 0;
        if (isGlb_)
            checkGlbLayout();
        else
            jsonText_.assign(bytes_.begin(), bytes_.end());

        tinygltf::TinyGLTF gltf;
        gltf.SetImageLoader(keepEncodedImage, nullptr);
        gltf.SetFsCallbacks(
            {fsFileExists, fsExpandFilePath, fsReadWholeFile, tinygltf::WriteWholeFile, nullptr});
        std::string tinyErr, tinyWarn;
        bool ok;
        if (isGlb_) {
            ok = gltf.LoadBinaryFromMemory(&model_, &tinyErr, &tinyWarn, bytes_.data(),
                                           static_cast<unsigned int>(bytes_.size()), baseDir_);
        } else {
            ok = gltf.LoadASCIIFromString(&model_, &tinyErr, &tinyWarn, jsonText_.data(),
                                          static_cast<unsigned int>(jsonText_.size()), baseDir_);
        }
        if (!ok) diagnoseParseFailure(tinyErr);
        // tinygltf reports some problems without failing (e.g. a primitive without "attributes"
        // is silently dropped, which would shift every later primitive's index).
        if (!tinyErr.empty()) {
            checkRawPrimitiveCounts();
            checkRawAnimationChannels();
            warn("", "tinygltf: " + trim(tinyErr));
        }
        if (!tinyWarn.empty()) warn("", "tinygltf: " + trim(tinyWarn));
    }

    /// Validates the GLB container before tinygltf sees it (tinygltf 2.7 lets the BIN chunk run
    /// 8 bytes past the declared length and does not check the version).
    void checkGlbLayout() {
        auto u32 = [&](size_t off) {
            uint32_t v;
            std::memcpy(&v, bytes_.data() + off, 4);
            return v;  // little-endian hosts only (as is the rest of mdlc)
        };
        const size_t size = bytes_.size();
        if (size < 20) fail("", "invalid GLB: " + std::to_string(size) + " bytes is too short");
        if (u32(4) != 2) fail("", "unsupported GLB container version " + std::to_string(u32(4)));
        const uint64_t length = u32(8);
        if (length > size || length < 20)
            fail("", "invalid GLB: header length " + std::to_string(length) + " but the file has " +
                         std::to_string(size) + " bytes" +
                         (length > size ? " (truncated file?)" : ""));
        const uint64_t jsonLen = u32(12);
        if (u32(16) != 0x4E4F534Au) fail("", "invalid GLB: the first chunk is not JSON");
        if (jsonLen == 0 || 20 + jsonLen > length)
            fail("",
                 "invalid GLB: JSON chunk length " + std::to_string(jsonLen) + " exceeds the file");
        jsonText_.assign(reinterpret_cast<const char*>(bytes_.data() + 20), jsonLen);
        const uint64_t binStart = 20 + jsonLen;
        if (binStart < length) {
            if (binStart + 8 > length) fail("", "invalid GLB: truncated chunk header after JSON");
            const uint64_t binLen = u32(binStart);
            if (binStart + 8 + binLen > length)
                fail("", "invalid GLB: BIN chunk length " + std::to_string(binLen) +
                             " exceeds the file");
            if (u32(binStart + 4) != 0x004E4942u)
                fail("", "invalid GLB: the second chunk is not BIN");
            glbHasBin_ = true;
            glbBinSize_ = binLen;
        }
    }

    /// tinygltf refused the file: find the JSON path of the usual causes, else report its
    /// message as is (malformed JSON lands here).
    [[noreturn]] void diagnoseParseFailure(const std::string& tinyErr) {
        nlohmann::json j = nlohmann::json::parse(jsonText_, nullptr, /*allow_exceptions=*/false);
        if (j.is_discarded()) fail("", "invalid JSON: " + trim(tinyErr));
        if (!j.is_object()) fail("", trim(tinyErr));

        std::vector<std::string> used, required;
        auto strings = [&](const char* key, std::vector<std::string>& v) {
            if (j.contains(key) && j[key].is_array())
                for (auto& e : j[key]) v.push_back(e.is_string() ? e.get<std::string>() : "?");
        };
        strings("extensionsUsed", used);
        strings("extensionsRequired", required);
        checkExtensions({}, required);

        if (j.contains("buffers") && j["buffers"].is_array()) {
            const auto& buffers = j["buffers"];
            for (size_t i = 0; i < buffers.size(); ++i)
                diagnoseBuffer(buffers[i], at("buffers", i));
        }
        if (j.contains("bufferViews") && j["bufferViews"].is_array()) {
            const auto& views = j["bufferViews"];
            for (size_t i = 0; i < views.size(); ++i) {
                const auto& v = views[i];
                const std::string path = at("bufferViews", i);
                if (!v.is_object()) fail(path, "not a JSON object");
                if (!v.contains("buffer") || !v["buffer"].is_number_integer())
                    fail(path + ".buffer", "missing or not an integer");
                if (!v.contains("byteLength") || !v["byteLength"].is_number_unsigned())
                    fail(path + ".byteLength", "missing or not a non-negative integer");
                if (v.contains("byteStride")) {
                    const auto& s = v["byteStride"];
                    if (!s.is_number_unsigned() || s.get<uint64_t>() < 4 ||
                        s.get<uint64_t>() > 252 || s.get<uint64_t>() % 4)
                        fail(path + ".byteStride", "must be a multiple of 4 in [4, 252]");
                }
            }
        }
        auto arrayLen = [&](const char* key) -> size_t {
            return j.contains(key) && j[key].is_array() ? j[key].size() : 0;
        };
        const size_t nAccessors = arrayLen("accessors"), nViews = arrayLen("bufferViews");
        if (j.contains("meshes") && j["meshes"].is_array()) {
            for (size_t m = 0; m < j["meshes"].size(); ++m) {
                const auto& mesh = j["meshes"][m];
                if (!mesh.is_object() || !mesh.contains("primitives")) continue;
                const auto& prims = mesh["primitives"];
                if (!prims.is_array()) continue;
                for (size_t p = 0; p < prims.size(); ++p) {
                    std::string path = at(at("meshes", m) + ".primitives", p);
                    if (!prims[p].is_object() || !prims[p].contains("indices")) continue;
                    const auto& ind = prims[p]["indices"];
                    if (!ind.is_number_integer()) continue;
                    long long a = ind.get<long long>();
                    if (a < 0 || static_cast<size_t>(a) >= nAccessors)
                        fail(path + ".indices", "accessor " + std::to_string(a) +
                                                    " out of range (" +
                                                    count(nAccessors, "accessor") + ")");
                    const auto& acc = j["accessors"][static_cast<size_t>(a)];
                    if (!acc.is_object() || !acc.contains("bufferView") ||
                        !acc["bufferView"].is_number_integer() ||
                        acc["bufferView"].get<long long>() < 0 ||
                        static_cast<size_t>(acc["bufferView"].get<long long>()) >= nViews)
                        fail(at("accessors", static_cast<size_t>(a)) + ".bufferView",
                             "missing or out of range (" + count(nViews, "bufferView") +
                                 "); an indices accessor needs a valid bufferView");
                }
            }
        }
        diagnoseAnimations(j);
        if (j.contains("images") && j["images"].is_array()) {
            for (size_t i = 0; i < j["images"].size(); ++i) {
                const auto& im = j["images"][i];
                std::string path = at("images", i);
                if (!im.is_object()) fail(path, "not a JSON object");
                bool hasView = im.contains("bufferView"), hasUri = im.contains("uri");
                if (hasView == hasUri) fail(path, "needs exactly one of 'uri' and 'bufferView'");
                if (hasView) {
                    const auto& v = im["bufferView"];
                    if (!v.is_number_integer() || v.get<long long>() < 0 ||
                        static_cast<size_t>(v.get<long long>()) >= nViews)
                        fail(path + ".bufferView",
                             "bufferView out of range (" + count(nViews, "bufferView") + ")");
                } else if (im["uri"].is_string() &&
                           im["uri"].get<std::string>().rfind("data:", 0) == 0) {
                    std::vector<unsigned char> data;
                    std::string mime;
                    if (!tinygltf::DecodeDataURI(&data, mime, im["uri"].get<std::string>(), 0,
                                                 false))
                        fail(path + ".uri",
                             "cannot decode the data URI (base64 PNG/JPEG/BMP/GIF "
                             "expected)");
                }
            }
        }
        fail("", trim(tinyErr));
    }

    void diagnoseBuffer(const nlohmann::json& b, const std::string& path) {
        if (!b.is_object()) fail(path, "not a JSON object");
        if (!b.contains("byteLength") || !b["byteLength"].is_number_unsigned())
            fail(path + ".byteLength", "missing or not a non-negative integer");
        const uint64_t byteLength = b["byteLength"].get<uint64_t>();
        if (!b.contains("uri")) {
            if (!isGlb_) fail(path, "no 'uri' (only a GLB's buffer may omit it)");
            if (!glbHasBin_) fail(path, "no 'uri' and the GLB has no BIN chunk");
            if (byteLength > glbBinSize_)
                fail(path, "byteLength " + std::to_string(byteLength) + " exceeds the " +
                               std::to_string(glbBinSize_) + " bytes of the GLB BIN chunk");
            return;
        }
        if (!b["uri"].is_string()) fail(path + ".uri", "not a string");
        const std::string uri = b["uri"].get<std::string>();
        if (uri.rfind("data:", 0) == 0) {
            std::vector<unsigned char> data;
            std::string mime;
            if (!tinygltf::IsDataURI(uri) || !tinygltf::DecodeDataURI(&data, mime, uri, 0, false))
                fail(path + ".uri",
                     "cannot decode the data URI (expected base64 application/octet-stream or "
                     "application/gltf-buffer)");
            if (data.size() != byteLength)
                fail(path, "the data URI holds " + std::to_string(data.size()) +
                               " bytes but byteLength is " + std::to_string(byteLength));
            return;
        }
        std::string decoded = tinygltf::dlib::urldecode(uri);
        std::string full = baseDir_.empty() ? decoded : (fs::path(baseDir_) / decoded).string();
        std::vector<unsigned char> data;
        std::string err;
        if (!readFileBytes(full, &data, &err)) fail(path, "cannot read '" + uri + "': " + err);
        if (data.size() != byteLength)
            fail(path, "'" + uri + "' has " + std::to_string(data.size()) +
                           " bytes but byteLength is " + std::to_string(byteLength) +
                           (data.size() < byteLength ? " (file too short)" : ""));
    }

    /// A primitive that tinygltf dropped shows up as a count mismatch against the raw JSON.
    void checkRawPrimitiveCounts() {
        nlohmann::json j = nlohmann::json::parse(jsonText_, nullptr, false);
        if (!j.is_object() || !j.contains("meshes") || !j["meshes"].is_array()) return;
        const auto& meshes = j["meshes"];
        for (size_t m = 0; m < meshes.size() && m < model_.meshes.size(); ++m) {
            if (!meshes[m].is_object() || !meshes[m].contains("primitives")) continue;
            const auto& prims = meshes[m]["primitives"];
            if (!prims.is_array()) continue;
            for (size_t p = 0; p < prims.size(); ++p) {
                const auto& pr = prims[p];
                if (!pr.is_object() || !pr.contains("attributes") || !pr["attributes"].is_object())
                    fail(at(at("meshes", m) + ".primitives", p) + ".attributes",
                         "missing or not an object");
            }
            if (prims.size() != model_.meshes[m].primitives.size())
                fail(at("meshes", m) + ".primitives", "a primitive is malformed");
        }
    }

    /// tinygltf fails the whole file when an animation sampler lacks input or output.
    void diagnoseAnimations(const nlohmann::json& j) {
        if (!j.contains("animations") || !j["animations"].is_array()) return;
        const auto& anims = j["animations"];
        for (size_t a = 0; a < anims.size(); ++a) {
            const std::string path = at("animations", a);
            if (!anims[a].is_object()) fail(path, "not a JSON object");
            if (!anims[a].contains("samplers") || !anims[a]["samplers"].is_array()) continue;
            const auto& samplers = anims[a]["samplers"];
            for (size_t s = 0; s < samplers.size(); ++s) {
                const std::string sp = at(path + ".samplers", s);
                if (!samplers[s].is_object()) fail(sp, "not a JSON object");
                for (const char* key : {"input", "output"})
                    if (!samplers[s].contains(key) || !samplers[s][key].is_number_integer())
                        fail(sp + "." + key, "missing or not an integer");
            }
        }
    }

    /// tinygltf silently drops an animation channel without an integer "sampler", a
    /// "target.node" or a "target.path" (adding only a message without path), which would shift
    /// later channels' indices. Report the malformed ones, skip (with a warning) those without a
    /// node -- the spec allows that for extension-defined targets -- and remember which file
    /// channel each kept one is (rawChannel_).
    void checkRawAnimationChannels() {
        nlohmann::json j = nlohmann::json::parse(jsonText_, nullptr, false);
        if (!j.is_object() || !j.contains("animations") || !j["animations"].is_array()) return;
        const auto& anims = j["animations"];
        rawChannel_.assign(model_.animations.size(), {});
        for (size_t a = 0; a < anims.size() && a < model_.animations.size(); ++a) {
            if (!anims[a].is_object() || !anims[a].contains("channels")) continue;
            const auto& chans = anims[a]["channels"];
            if (!chans.is_array()) continue;
            std::vector<size_t> kept;
            for (size_t c = 0; c < chans.size(); ++c) {
                const std::string path = at(at("animations", a) + ".channels", c);
                const auto& ch = chans[c];
                if (!ch.is_object()) fail(path, "not a JSON object");
                if (!ch.contains("sampler") || !ch["sampler"].is_number_integer())
                    fail(path + ".sampler", "missing or not an integer");
                if (!ch.contains("target") || !ch["target"].is_object())
                    fail(path + ".target", "missing or not a JSON object");
                const auto& target = ch["target"];
                if (!target.contains("path") || !target["path"].is_string())
                    fail(path + ".target.path", "missing or not a string");
                if (!target.contains("node")) {
                    warn(path + ".target",
                         "no 'node' (extension-defined animation targets are not supported); "
                         "channel ignored");
                    continue;
                }
                if (!target["node"].is_number_integer())
                    fail(path + ".target.node", "not an integer");
                kept.push_back(c);
            }
            if (kept.size() != model_.animations[a].channels.size())
                fail(at("animations", a) + ".channels", "a channel is malformed");
            rawChannel_[a] = std::move(kept);
        }
    }
    std::vector<std::vector<size_t>> rawChannel_;  // [animation][kept channel] -> file index

    void checkExtensions(const std::vector<std::string>& used,
                         const std::vector<std::string>& required) {
        for (size_t i = 0; i < required.size(); ++i)
            if (!supportedExtensions().count(required[i]))
                fail(at("extensionsRequired", i),
                     "extension '" + required[i] +
                         "' is required but not supported (supported: KHR_lights_punctual, "
                         "KHR_materials_emissive_strength)");
        for (size_t i = 0; i < used.size(); ++i)
            if (!supportedExtensions().count(used[i]))
                warn(at("extensionsUsed", i),
                     "extension '" + used[i] + "' is not supported and is ignored");
    }

    // --- buffers and accessors -----------------------------------------------------------

    /// Bytes of a validated bufferView. refPath names the property that holds the index.
    const unsigned char* bufferView(int index, const std::string& refPath, size_t* length) {
        if (index < 0 || static_cast<size_t>(index) >= model_.bufferViews.size())
            fail(refPath, "bufferView " + std::to_string(index) + " out of range (" +
                              count(model_.bufferViews.size(), "bufferView") + ")");
        const auto& bv = model_.bufferViews[index];
        const std::string path = at("bufferViews", index);
        if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= model_.buffers.size())
            fail(path + ".buffer", "buffer " + std::to_string(bv.buffer) + " out of range (" +
                                       count(model_.buffers.size(), "buffer") + ")");
        const auto& data = model_.buffers[bv.buffer].data;
        if (bv.byteLength == 0) fail(path + ".byteLength", "must be at least 1");
        if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
            fail(path, "byteOffset " + std::to_string(bv.byteOffset) + " + byteLength " +
                           std::to_string(bv.byteLength) + " exceeds the " +
                           std::to_string(data.size()) + " bytes of " + at("buffers", bv.buffer));
        if (bv.byteStride != 0 && (bv.byteStride < 4 || bv.byteStride > 252 || bv.byteStride % 4))
            fail(path + ".byteStride",
                 "must be a multiple of 4 in [4, 252], got " + std::to_string(bv.byteStride));
        *length = bv.byteLength;
        return data.data() + bv.byteOffset;
    }

    const tinygltf::Accessor& accessorRef(int index, const std::string& refPath) {
        if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size())
            fail(refPath, "accessor " + std::to_string(index) + " out of range (" +
                              count(model_.accessors.size(), "accessor") + ")");
        return model_.accessors[index];
    }

    /// Validates accessor `index` (type, bounds, sparse storage) and locates its elements.
    AccessorLayout layout(int index, const std::string& refPath) {
        const auto& acc = accessorRef(index, refPath);
        const std::string path = at("accessors", index);
        AccessorLayout L;
        L.acc = &acc;
        L.componentType = acc.componentType;
        L.componentBytes = componentSize(acc.componentType);
        if (L.componentBytes == 0)
            fail(path + ".componentType",
                 "component type " + std::to_string(acc.componentType) + " is not allowed");
        L.numComponents = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(acc.type));
        if (acc.type != TINYGLTF_TYPE_SCALAR && acc.type != TINYGLTF_TYPE_VEC2 &&
            acc.type != TINYGLTF_TYPE_VEC3 && acc.type != TINYGLTF_TYPE_VEC4)
            fail(path + ".type",
                 std::string("type ") + typeName(acc.type) + " is not supported here");
        L.normalized = acc.normalized;
        L.count = acc.count;
        if (acc.count == 0) fail(path + ".count", "must be at least 1");
        const size_t elemBytes = static_cast<size_t>(L.componentBytes) * L.numComponents;
        if (acc.bufferView < 0) {
            if (acc.count > kMaxZeroAccessorElements)
                fail(path + ".count", "count " + std::to_string(acc.count) +
                                          " is too large for an accessor without a bufferView");
        } else {
            size_t viewLen = 0;
            const unsigned char* view = bufferView(acc.bufferView, path + ".bufferView", &viewLen);
            const auto& bv = model_.bufferViews[acc.bufferView];
            L.stride = bv.byteStride ? bv.byteStride : elemBytes;
            if (L.stride < elemBytes)
                fail(path, "element size " + std::to_string(elemBytes) + " exceeds " +
                               at("bufferViews", acc.bufferView) + ".byteStride " +
                               std::to_string(L.stride));
            // Last byte read: byteOffset + (count-1)*stride + elemBytes, computed overflow-free.
            bool fits = acc.byteOffset <= viewLen && elemBytes <= viewLen - acc.byteOffset &&
                        (acc.count - 1) <= (viewLen - acc.byteOffset - elemBytes) / L.stride;
            if (!fits) {
                unsigned __int128 need = static_cast<unsigned __int128>(acc.count - 1) * L.stride +
                                         acc.byteOffset + elemBytes;
                std::string needStr = need > std::numeric_limits<uint64_t>::max()
                                          ? std::string("more than 2^64")
                                          : std::to_string(static_cast<uint64_t>(need));
                fail(path, "byteOffset " + std::to_string(acc.byteOffset) + " + " +
                               std::to_string(acc.count) + " elements of stride " +
                               std::to_string(L.stride) + " need " + needStr + " bytes but " +
                               at("bufferViews", acc.bufferView) + " has " +
                               std::to_string(viewLen));
            }
            L.data = view + acc.byteOffset;
        }
        if (acc.sparse.isSparse) checkSparse(acc, path, elemBytes);
        return L;
    }

    void checkSparse(const tinygltf::Accessor& acc, const std::string& path, size_t elemBytes) {
        const auto& sp = acc.sparse;
        const std::string sPath = path + ".sparse";
        if (sp.count < 1 || static_cast<size_t>(sp.count) > acc.count)
            fail(sPath + ".count", "must be in [1, " + std::to_string(acc.count) + "], got " +
                                       std::to_string(sp.count));
        const int ib = componentSize(sp.indices.componentType);
        if (sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(sPath + ".indices.componentType",
                 "must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
        auto checkRange = [&](int view, int offset, size_t bytesPer, const std::string& p) {
            if (offset < 0) fail(p + ".byteOffset", "must not be negative");
            size_t len = 0;
            bufferView(view, p + ".bufferView", &len);
            uint64_t need = static_cast<uint64_t>(offset) + uint64_t(sp.count) * bytesPer;
            if (need > len)
                fail(p, std::to_string(sp.count) + " entries from byteOffset " +
                            std::to_string(offset) + " need " + std::to_string(need) +
                            " bytes but " + at("bufferViews", view) + " has " +
                            std::to_string(len));
        };
        checkRange(sp.indices.bufferView, sp.indices.byteOffset, ib, sPath + ".indices");
        checkRange(sp.values.bufferView, sp.values.byteOffset, elemBytes, sPath + ".values");
    }

    /// All components of a validated accessor, sparse substitution applied, as T.
    template <class T>
    std::vector<T> decode(const AccessorLayout& L, int index) {
        const size_t nc = L.numComponents;
        std::vector<T> out(L.count * nc, T(0));
        if (L.data) {
            for (size_t e = 0; e < L.count; ++e) {
                const unsigned char* p = L.data + e * L.stride;
                for (size_t c = 0; c < nc; ++c)
                    out[e * nc + c] = static_cast<T>(
                        readComponent(p + c * L.componentBytes, L.componentType, L.normalized));
            }
        }
        if (L.acc->sparse.isSparse) {
            const auto& sp = L.acc->sparse;
            const std::string sPath = at("accessors", index) + ".sparse.indices";
            size_t len = 0;
            const unsigned char* ip =
                bufferView(sp.indices.bufferView, sPath + ".bufferView", &len) +
                sp.indices.byteOffset;
            const unsigned char* vp =
                bufferView(sp.values.bufferView,
                           at("accessors", index) + ".sparse.values.bufferView", &len) +
                sp.values.byteOffset;
            const int ib = componentSize(sp.indices.componentType);
            const size_t elemBytes = nc * L.componentBytes;
            double prev = -1;
            for (int k = 0; k < sp.count; ++k) {
                double idx = readComponent(ip + size_t(k) * ib, sp.indices.componentType, false);
                if (idx >= static_cast<double>(L.count))
                    fail(sPath, "index " + std::to_string(static_cast<uint64_t>(idx)) +
                                    " >= accessor count " + std::to_string(L.count));
                if (idx <= prev) fail(sPath, "indices must be strictly increasing");
                prev = idx;
                const size_t e = static_cast<size_t>(idx);
                for (size_t c = 0; c < nc; ++c)
                    out[e * nc + c] = static_cast<T>(
                        readComponent(vp + size_t(k) * elemBytes + c * L.componentBytes,
                                      L.componentType, L.normalized));
            }
        }
        return out;
    }

    /// Checks that accessor `index` (referenced at path) has `type` and one of the rules'
    /// component types.
    const tinygltf::Accessor& checkAccessorType(int index, const std::string& path, int type,
                                                const std::vector<ComponentRule>& rules,
                                                const std::string& expected) {
        const auto& acc = accessorRef(index, path);
        bool ok = acc.type == type;
        if (ok) {
            ok = false;
            for (const auto& r : rules)
                if (acc.componentType == r.componentType &&
                    (r.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                     acc.normalized == r.normalized))
                    ok = true;
        }
        if (!ok)
            fail(path, "accessor " + std::to_string(index) + " is " +
                           (acc.normalized ? "normalized " : "") +
                           componentTypeName(acc.componentType) + " " + typeName(acc.type) +
                           ", expected " + expected);
        return acc;
    }

    /// Checks an attribute's accessor against the spec's allowed types, then decodes it.
    std::vector<float> readAttribute(int index, const std::string& path, int type,
                                     const std::vector<ComponentRule>& rules,
                                     const std::string& expected, size_t expectedCount) {
        const auto& acc = checkAccessorType(index, path, type, rules, expected);
        if (expectedCount != 0 && acc.count != expectedCount)
            fail(path, "accessor " + std::to_string(index) + " has " + std::to_string(acc.count) +
                           " elements, expected " + std::to_string(expectedCount) +
                           " (the POSITION count)");
        std::vector<float> v = decode<float>(layout(index, path), index);
        const size_t nc = v.size() / acc.count;
        for (size_t i = 0; i < v.size(); ++i)
            if (!std::isfinite(v[i]))
                fail(path, "element " + std::to_string(i / nc) + " of accessor " +
                               std::to_string(index) + " is not finite");
        return v;
    }

    // --- materials and textures ----------------------------------------------------------

    /// Resolves a material's texture reference; an unreadable image drops it with a warning.
    TextureRef textureRef(int texIndex, int texCoord, const std::string& path, bool srgb) {
        TextureRef ref;
        if (texIndex < 0 && texIndex != -1) fail(path + ".index", "must not be negative");
        if (texIndex == -1) return ref;
        if (static_cast<size_t>(texIndex) >= model_.textures.size())
            fail(path + ".index", "texture " + std::to_string(texIndex) + " out of range (" +
                                      count(model_.textures.size(), "texture") + ")");
        const auto& tex = model_.textures[texIndex];
        const std::string tPath = at("textures", texIndex);
        if (tex.sampler >= 0) {
            if (static_cast<size_t>(tex.sampler) >= model_.samplers.size())
                fail(tPath + ".sampler", "sampler " + std::to_string(tex.sampler) +
                                             " out of range (" +
                                             count(model_.samplers.size(), "sampler") + ")");
            const auto& s = model_.samplers[tex.sampler];
            const std::string sPath = at("samplers", tex.sampler);
            ref.wrapS = wrap(s.wrapS, sPath + ".wrapS");
            ref.wrapT = wrap(s.wrapT, sPath + ".wrapT");
            if (s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST)
                ref.filter = Filter::Nearest;
            else if (s.magFilter == TINYGLTF_TEXTURE_FILTER_LINEAR || s.magFilter == -1)
                ref.filter = Filter::Linear;
            else
                fail(sPath + ".magFilter", "invalid value " + std::to_string(s.magFilter));
        } else if (tex.sampler < -1) {
            fail(tPath + ".sampler", "must not be negative");
        }
        if (tex.source < 0) {
            warn(tPath,
                 "no 'source' image (extension-only textures are not supported); "
                 "texture ignored");
            return ref;
        }
        if (static_cast<size_t>(tex.source) >= model_.images.size())
            fail(tPath + ".source", "image " + std::to_string(tex.source) + " out of range (" +
                                        count(model_.images.size(), "image") + ")");
        if (texCoord < 0) fail(path + ".texCoord", "must not be negative");
        if (texCoord != 0)
            warn(path + ".texCoord", "only TEXCOORD_0 is supported; TEXCOORD_0 is used instead");
        ref.texCoord = texCoord;
        ref.image = image(tex.source, srgb, path);
        return ref;
    }

    Wrap wrap(int v, const std::string& path) const {
        switch (v) {
            case TINYGLTF_TEXTURE_WRAP_REPEAT:
                return Wrap::Repeat;
            case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
                return Wrap::ClampToEdge;
            case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
                return Wrap::MirroredRepeat;
            default:
                fail(path, "invalid wrap mode " + std::to_string(v));
        }
    }

    /// Index into out_.images of glTF image `index` decoded for colour (sRGB) or data use, or
    /// -1 (with a warning naming usePath) when it cannot be read or decoded.
    int image(int index, bool srgb, const std::string& usePath) {
        auto key = std::make_pair(index, srgb);
        if (auto it = imageCache_.find(key); it != imageCache_.end()) {
            if (it->second < 0) warn(usePath, imageErrors_[key] + "; texture ignored");
            return it->second;
        }
        const auto& im = model_.images[index];
        const std::string iPath = at("images", index);
        const std::string name = im.uri.empty() || im.as_is ? iPath : im.uri;
        image::Picture pic;
        std::string error;
        try {
            if (im.bufferView >= 0) {
                size_t len = 0;
                const unsigned char* p = bufferView(im.bufferView, iPath + ".bufferView", &len);
                pic = image::decodePicture(p, len, name);
            } else if (im.as_is) {
                pic = image::decodePicture(im.image.data(), im.image.size(), name);
            } else if (im.uri.rfind("data:", 0) == 0) {
                error = "unsupported data URI media type";
            } else {
                std::string decoded = tinygltf::dlib::urldecode(im.uri);
                std::string full =
                    baseDir_.empty() ? decoded : (fs::path(baseDir_) / decoded).string();
                std::error_code ec;
                if (!fs::is_regular_file(full, ec))
                    error = "file not found";
                else
                    pic = image::readPicture(full);
            }
        } catch (const LoadError&) {
            throw;  // a structural problem (bad bufferView), not an unreadable picture
        } catch (const std::exception& e) {
            error = e.what();
        }
        if (error.empty() && (pic.width <= 0 || pic.height <= 0 || pic.channels <= 0 ||
                              pic.data.size() != size_t(pic.width) * pic.height * pic.channels))
            error = "the decoder returned an empty or inconsistent picture";
        if (!error.empty()) {
            std::string msg = "cannot read texture " +
                              (name == iPath ? iPath : "'" + name + "' (" + iPath + ")") + ": " +
                              error;
            imageErrors_[key] = msg;
            imageCache_[key] = -1;
            warn(usePath, msg + "; texture ignored");
            return -1;
        }
        TextureImage ti;
        ti.name = name;
        ti.width = pic.width;
        ti.height = pic.height;
        const size_t n = size_t(pic.width) * pic.height;
        ti.rgba.resize(n * 4);
        const int c = pic.channels;
        for (size_t i = 0; i < n; ++i) {
            const float* s = &pic.data[i * c];
            float r, g, b, a;
            if (c == 1)
                r = g = b = s[0], a = 1.f;
            else if (c == 2)
                r = g = b = s[0], a = s[1];
            else
                r = s[0], g = s[1], b = s[2], a = c >= 4 ? s[3] : 1.f;
            if (srgb) {
                // glTF colour textures are sRGB-encoded; alpha is always linear coverage.
                r = srgbToLinear(r);
                g = srgbToLinear(g);
                b = srgbToLinear(b);
            }
            ti.rgba[i * 4 + 0] = r;
            ti.rgba[i * 4 + 1] = g;
            ti.rgba[i * 4 + 2] = b;
            ti.rgba[i * 4 + 3] = a;
        }
        int outIndex = static_cast<int>(out_.images.size());
        out_.images.push_back(std::move(ti));
        imageCache_[key] = outIndex;
        return outIndex;
    }

    static bool finiteAll(const std::vector<double>& v) {
        for (double d : v)
            if (!std::isfinite(d)) return false;
        return true;
    }

    void convertMaterials() {
        materialNeedsTangents_.assign(model_.materials.size(), false);
        for (size_t i = 0; i < model_.materials.size(); ++i) {
            const auto& m = model_.materials[i];
            const std::string path = at("materials", i);
            const std::string pbr = path + ".pbrMetallicRoughness";
            MaterialDesc d;
            d.name = m.name;
            const auto& bc = m.pbrMetallicRoughness.baseColorFactor;
            if (bc.size() != 4 || !finiteAll(bc))
                fail(pbr + ".baseColorFactor", "expected 4 numbers");
            d.baseColor = Rgb(float(bc[0]), float(bc[1]), float(bc[2]));
            d.baseAlpha = float(bc[3]);
            auto unit = [&](double v, const std::string& p) {
                if (!std::isfinite(v)) fail(p, "not a finite number");
                if (v < 0.0 || v > 1.0) {
                    warn(p, "value " + std::to_string(v) + " outside [0, 1]; clamped");
                    v = std::clamp(v, 0.0, 1.0);
                }
                return float(v);
            };
            d.metallic = unit(m.pbrMetallicRoughness.metallicFactor, pbr + ".metallicFactor");
            d.roughness = unit(m.pbrMetallicRoughness.roughnessFactor, pbr + ".roughnessFactor");
            d.baseColorTexture = textureRef(m.pbrMetallicRoughness.baseColorTexture.index,
                                            m.pbrMetallicRoughness.baseColorTexture.texCoord,
                                            pbr + ".baseColorTexture", true);
            d.metallicRoughnessTexture =
                textureRef(m.pbrMetallicRoughness.metallicRoughnessTexture.index,
                           m.pbrMetallicRoughness.metallicRoughnessTexture.texCoord,
                           pbr + ".metallicRoughnessTexture", false);
            d.normalTexture = textureRef(m.normalTexture.index, m.normalTexture.texCoord,
                                         path + ".normalTexture", false);
            if (!std::isfinite(m.normalTexture.scale))
                fail(path + ".normalTexture.scale", "not a finite number");
            d.normalTexture.scale = float(m.normalTexture.scale);
            materialNeedsTangents_[i] = d.normalTexture.valid();

            const auto& ef = m.emissiveFactor;
            if (ef.size() != 3 || !finiteAll(ef))
                fail(path + ".emissiveFactor", "expected 3 numbers");
            d.emissive = Rgb(float(ef[0]), float(ef[1]), float(ef[2]));
            if (auto it = m.extensions.find("KHR_materials_emissive_strength");
                it != m.extensions.end()) {
                const std::string ePath =
                    path + ".extensions.KHR_materials_emissive_strength.emissiveStrength";
                const auto& ext = it->second;
                if (ext.IsObject() && ext.Has("emissiveStrength")) {
                    const auto& s = ext.Get("emissiveStrength");
                    if (!s.IsNumber()) fail(ePath, "not a number");
                    double strength = s.GetNumberAsDouble();
                    if (!std::isfinite(strength) || strength < 0.0)
                        fail(ePath, "must be a finite number >= 0");
                    d.emissive *= float(strength);
                }
            }
            d.emissiveTexture = textureRef(m.emissiveTexture.index, m.emissiveTexture.texCoord,
                                           path + ".emissiveTexture", true);
            d.doubleSided = m.doubleSided;
            if (m.alphaMode == "OPAQUE" || m.alphaMode.empty()) {
                d.alphaMode = AlphaMode::Opaque;
            } else if (m.alphaMode == "MASK") {
                d.alphaMode = AlphaMode::Mask;
            } else if (m.alphaMode == "BLEND") {
                d.alphaMode = AlphaMode::Blend;
                warn(path + ".alphaMode", "BLEND is not supported; rendered as OPAQUE");
            } else {
                fail(path + ".alphaMode", "invalid value '" + m.alphaMode + "'");
            }
            if (!std::isfinite(m.alphaCutoff) || m.alphaCutoff < 0.0)
                fail(path + ".alphaCutoff", "must be a finite number >= 0");
            d.alphaCutoff = float(m.alphaCutoff);
            out_.materials.push_back(std::move(d));
        }
    }

    // --- meshes --------------------------------------------------------------------------

    void convertMeshes() {
        for (size_t mi = 0; mi < model_.meshes.size(); ++mi) {
            const auto& mesh = model_.meshes[mi];
            MeshDesc md;
            md.name = mesh.name;
            for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
                const std::string path = at(at("meshes", mi) + ".primitives", pi);
                if (auto p = convertPrimitive(mesh.primitives[pi], path))
                    md.primitives.push_back(std::move(*p));
            }
            out_.meshes.push_back(std::move(md));
        }
    }

    std::optional<PrimitiveDesc> convertPrimitive(const tinygltf::Primitive& prim,
                                                  const std::string& path) {
        if (prim.mode < 0 || prim.mode > 6)
            fail(path + ".mode", "invalid primitive mode " + std::to_string(prim.mode));
        if (prim.material < -1 || prim.material >= static_cast<int>(model_.materials.size()))
            fail(path + ".material", "material " + std::to_string(prim.material) +
                                         " out of range (" +
                                         count(model_.materials.size(), "material") + ")");
        // Every attribute must name an existing accessor, even those we do not read.
        for (const auto& [name, acc] : prim.attributes)
            accessorRef(acc, path + ".attributes." + name);
        if (prim.indices != -1) accessorRef(prim.indices, path + ".indices");
        if (prim.mode < TINYGLTF_MODE_TRIANGLES) {
            warn(path, std::string("mode ") + std::to_string(prim.mode) + " (" +
                           modeName(prim.mode) + ") is not supported; primitive skipped");
            return std::nullopt;
        }
        auto attr = [&](const char* name) {
            auto it = prim.attributes.find(name);
            return it == prim.attributes.end() ? -1 : it->second;
        };
        const int posAcc = attr("POSITION");
        if (posAcc < 0) {
            warn(path + ".attributes", "no POSITION; primitive skipped");
            return std::nullopt;
        }
        const ComponentRule kFloat{TINYGLTF_COMPONENT_TYPE_FLOAT, false};
        PrimitiveDesc p;
        p.jsonPath = path;
        p.material = prim.material;
        {
            const std::string aPath = path + ".attributes.POSITION";
            auto v = readAttribute(posAcc, aPath, TINYGLTF_TYPE_VEC3, {kFloat}, "FLOAT VEC3", 0);
            p.positions.resize(v.size() / 3);
            for (size_t i = 0; i < p.positions.size(); ++i)
                p.positions[i] = vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        }
        const size_t nv = p.positions.size();
        if (nv > std::numeric_limits<uint32_t>::max())
            fail(path + ".attributes.POSITION", "too many vertices");
        const int nrmAcc = attr("NORMAL");
        if (nrmAcc >= 0) {
            auto v = readAttribute(nrmAcc, path + ".attributes.NORMAL", TINYGLTF_TYPE_VEC3,
                                   {kFloat}, "FLOAT VEC3", nv);
            p.normals.resize(nv);
            for (size_t i = 0; i < nv; ++i)
                p.normals[i] = vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        }
        if (const int uvAcc = attr("TEXCOORD_0"); uvAcc >= 0) {
            auto v = readAttribute(
                uvAcc, path + ".attributes.TEXCOORD_0", TINYGLTF_TYPE_VEC2,
                {kFloat,
                 {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
                 {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
                "VEC2 of FLOAT, normalized UNSIGNED_BYTE or normalized UNSIGNED_SHORT", nv);
            p.uvs.resize(nv);
            for (size_t i = 0; i < nv; ++i) p.uvs[i] = vec2(v[2 * i], v[2 * i + 1]);
        }
        if (const int tanAcc = attr("TANGENT"); tanAcc >= 0) {
            auto v = readAttribute(tanAcc, path + ".attributes.TANGENT", TINYGLTF_TYPE_VEC4,
                                   {kFloat}, "FLOAT VEC4", nv);
            // Per spec, tangents given without normals are ignored (flat normals replace them).
            if (nrmAcc >= 0) {
                p.tangents.resize(nv);
                for (size_t i = 0; i < nv; ++i)
                    p.tangents[i] = vec4(v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]);
            }
        }

        // Indices: read, range-check, then triangulate strips and fans.
        std::vector<uint32_t> idx;
        const std::string idxPath =
            prim.indices >= 0 ? path + ".indices" : path + ".attributes.POSITION";
        if (prim.indices >= 0) {
            const auto& acc = accessorRef(prim.indices, idxPath);
            if (acc.type != TINYGLTF_TYPE_SCALAR ||
                (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                 acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                 acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
                fail(idxPath, "accessor " + std::to_string(prim.indices) + " is " +
                                  componentTypeName(acc.componentType) + " " + typeName(acc.type) +
                                  ", expected SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or "
                                  "UNSIGNED_INT");
            idx = decode<uint32_t>(layout(prim.indices, idxPath), prim.indices);
            for (uint32_t i : idx)
                if (i >= nv)
                    fail(idxPath,
                         "index " + std::to_string(i) + " >= vertex count " + std::to_string(nv));
        } else {
            idx.resize(nv);
            for (size_t i = 0; i < nv; ++i) idx[i] = static_cast<uint32_t>(i);
        }
        if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP)
            idx = stripToTriangles(idx);
        else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN)
            idx = fanToTriangles(idx);
        else if (idx.size() % 3 != 0)
            fail(idxPath, "count " + std::to_string(idx.size()) +
                              " is not a multiple of 3 (mode TRIANGLES)");
        if (idx.empty()) {
            warn(path, "no triangles; primitive skipped");
            return std::nullopt;
        }
        p.indices = std::move(idx);

        if (p.normals.empty()) {
            makeFlatNormals(p);
        } else {
            // Given normals should be unit length; repair degenerate ones from the geometry.
            std::vector<vec3> smooth;
            for (size_t i = 0; i < p.normals.size(); ++i) {
                float len = glm::length(p.normals[i]);
                if (len > 1e-20f && std::isfinite(len)) {
                    p.normals[i] /= len;
                } else {
                    if (smooth.empty()) smooth = computeSmoothNormals(p.positions, p.indices);
                    p.normals[i] = smooth[i];
                }
            }
        }
        for (auto& t : p.tangents) {
            vec3 xyz(t);
            float len = glm::length(xyz);
            float w = t.w < 0.f ? -1.f : 1.f;
            t = len > 1e-20f ? vec4(xyz / len, w) : vec4(0.f, 0.f, 0.f, w);
        }
        const bool needTangents = p.material >= 0 && materialNeedsTangents_[p.material];
        if (needTangents && p.tangents.empty()) {
            if (p.uvs.empty())
                warn(path, "material " + std::to_string(p.material) +
                               " has a normal texture but the primitive has no TEXCOORD_0; the "
                               "normal texture cannot be applied");
            else
                computeTangents(p);
        }
        // Given tangents that degenerated (zero xyz) get a computed frame instead.
        for (size_t i = 0; i < p.tangents.size(); ++i)
            if (p.tangents[i].x == 0.f && p.tangents[i].y == 0.f && p.tangents[i].z == 0.f)
                p.tangents[i] = vec4(Frame::fromZ(p.normals[i]).t, p.tangents[i].w);
        return p;
    }

    // --- cameras, lights, nodes, scenes --------------------------------------------------

    void convertCameras() {
        for (size_t i = 0; i < model_.cameras.size(); ++i) {
            const auto& c = model_.cameras[i];
            const std::string path = at("cameras", i);
            CameraDesc d;
            d.name = c.name;
            if (c.type == "perspective") {
                const auto& pc = c.perspective;
                const std::string pp = path + ".perspective";
                if (!std::isfinite(pc.yfov) || pc.yfov <= 0.0 || pc.yfov >= kPi)
                    fail(pp + ".yfov", "must be in (0, pi), got " + std::to_string(pc.yfov));
                if (!std::isfinite(pc.znear) || pc.znear <= 0.0)
                    fail(pp + ".znear", "must be > 0, got " + std::to_string(pc.znear));
                if (!std::isfinite(pc.aspectRatio) || pc.aspectRatio < 0.0)
                    fail(pp + ".aspectRatio", "must be > 0");
                PerspectiveCamera p;
                p.yfov = float(pc.yfov);
                p.znear = float(pc.znear);
                if (pc.aspectRatio > 0.0) p.aspectRatio = float(pc.aspectRatio);
                d.projection = p;
            } else {  // tinygltf accepts only "perspective" and "orthographic"
                const auto& oc = c.orthographic;
                const std::string op = path + ".orthographic";
                OrthographicCamera o;
                auto mag = [&](double v, const std::string& p) {
                    if (!std::isfinite(v) || v == 0.0) fail(p, "must be a non-zero number");
                    if (v < 0.0) warn(p, "negative; its absolute value is used");
                    return float(std::abs(v));
                };
                o.xmag = mag(oc.xmag, op + ".xmag");
                o.ymag = mag(oc.ymag, op + ".ymag");
                d.projection = o;
            }
            out_.cameras.push_back(std::move(d));
        }
    }

    void convertLights() {
        for (size_t i = 0; i < model_.lights.size(); ++i) {
            const auto& l = model_.lights[i];
            const std::string path = at("extensions.KHR_lights_punctual.lights", i);
            PunctualLightDesc d;
            d.name = l.name;
            if (l.type == "point")
                d.type = PunctualType::Point;
            else if (l.type == "spot")
                d.type = PunctualType::Spot;
            else if (l.type == "directional")
                d.type = PunctualType::Directional;
            else
                fail(path + ".type", "invalid light type '" + l.type + "'");
            if (!l.color.empty()) {
                if (l.color.size() != 3 || !finiteAll(l.color))
                    fail(path + ".color", "expected 3 numbers");
                d.color = Rgb(float(l.color[0]), float(l.color[1]), float(l.color[2]));
                if (d.color.r < 0.f || d.color.g < 0.f || d.color.b < 0.f)
                    fail(path + ".color", "must not be negative");
            }
            if (!std::isfinite(l.intensity) || l.intensity < 0.0)
                fail(path + ".intensity", "must be a finite number >= 0");
            d.intensity = float(l.intensity);
            if (!std::isfinite(l.range) || l.range < 0.0) fail(path + ".range", "must be > 0");
            // tinygltf stores an absent range as 0, which is not a legal range either.
            if (l.range > 0.0 && d.type != PunctualType::Directional) d.range = float(l.range);
            if (d.type == PunctualType::Spot) {
                const std::string sp = path + ".spot";
                double inner = l.spot.innerConeAngle, outer = l.spot.outerConeAngle;
                if (!std::isfinite(outer) || outer <= 0.0 || outer > kPi / 2 + 1e-6)
                    fail(sp + ".outerConeAngle", "must be in (0, pi/2]");
                if (!std::isfinite(inner) || inner < 0.0)
                    fail(sp + ".innerConeAngle", "must be >= 0");
                if (inner >= outer) {
                    // Exporters write inner == outer for hard-edged spots; keep a tiny falloff
                    // band so the smoothstep between the cones never divides by zero.
                    warn(sp + ".innerConeAngle", "not less than outerConeAngle; clamped");
                    inner = outer * 0.999;
                }
                d.innerConeAngle = float(inner);
                d.outerConeAngle = float(outer);
            }
            out_.lights.push_back(std::move(d));
        }
    }

    void convertNodes() {
        const size_t n = model_.nodes.size();
        std::vector<int> parent(n, -1);
        out_.nodes.resize(n);
        for (size_t i = 0; i < n; ++i) {
            const auto& src = model_.nodes[i];
            const std::string path = at("nodes", i);
            NodeDesc& d = out_.nodes[i];
            d.name = src.name;
            auto index = [&](int v, size_t size, const std::string& p, const char* what) {
                if (v < -1 || v >= static_cast<int>(size))
                    fail(p, std::string(what) + " " + std::to_string(v) + " out of range (" +
                                count(size, what) + ")");
                return v;
            };
            d.mesh = index(src.mesh, model_.meshes.size(), path + ".mesh", "mesh");
            d.camera = index(src.camera, model_.cameras.size(), path + ".camera", "camera");
            if (auto it = src.extensions.find("KHR_lights_punctual"); it != src.extensions.end()) {
                const std::string lp = path + ".extensions.KHR_lights_punctual.light";
                const auto& ext = it->second;
                if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsInt())
                    fail(lp, "missing or not an integer");
                d.light = ext.Get("light").GetNumberAsInt();
                if (d.light < 0) fail(lp, "must not be negative");
                index(d.light, model_.lights.size(), lp, "light");
            }
            for (size_t k = 0; k < src.children.size(); ++k) {
                const int c = src.children[k];
                const std::string cp = at(path + ".children", k);
                if (c < 0 || static_cast<size_t>(c) >= n)
                    fail(cp,
                         "node " + std::to_string(c) + " out of range (" + count(n, "node") + ")");
                if (static_cast<size_t>(c) == i) fail(cp, "a node cannot be its own child");
                if (parent[c] >= 0)
                    fail(cp, "node " + std::to_string(c) + " already has parent " +
                                 at("nodes", parent[c]) + " (a node has at most one parent)");
                parent[c] = static_cast<int>(i);
                d.children.push_back(c);
            }
            convertTransform(src, path, d);
        }
        // With at most one parent per node, the graph has a cycle iff some parent chain loops.
        std::vector<uint8_t> state(n, 0);  // 0 unvisited, 1 on the current chain, 2 known acyclic
        for (size_t i = 0; i < n; ++i) {
            std::vector<size_t> chain;
            int v = static_cast<int>(i);
            while (v >= 0 && state[v] == 0) {
                state[v] = 1;
                chain.push_back(v);
                v = parent[v];
            }
            if (v >= 0 && state[v] == 1)
                fail(at("nodes", v) + ".children",
                     "the node hierarchy has a cycle through " + at("nodes", v));
            for (size_t c : chain) state[c] = 2;
        }
        parent_ = std::move(parent);
    }
    std::vector<int> parent_;

    void convertTransform(const tinygltf::Node& src, const std::string& path, NodeDesc& d) {
        auto check = [&](const std::vector<double>& v, size_t size, const char* name) {
            if (v.empty()) return false;
            if (v.size() != size || !finiteAll(v))
                fail(path + "." + name, "expected " + std::to_string(size) + " finite numbers");
            return true;
        };
        if (check(src.matrix, 16, "matrix")) {
            mat4 m;
            for (int c = 0; c < 4; ++c)  // glTF matrices are column-major, as glm's
                for (int r = 0; r < 4; ++r) m[c][r] = float(src.matrix[c * 4 + r]);
            d.matrix = m;
            return;
        }
        if (check(src.translation, 3, "translation"))
            d.translation = vec3(src.translation[0], src.translation[1], src.translation[2]);
        if (check(src.rotation, 4, "rotation")) {
            glm::quat q(float(src.rotation[3]), float(src.rotation[0]), float(src.rotation[1]),
                        float(src.rotation[2]));  // glTF [x, y, z, w]
            float len = glm::length(q);
            if (!(len > 1e-12f)) fail(path + ".rotation", "zero quaternion");
            d.rotation = q / len;
        }
        if (check(src.scale, 3, "scale")) d.scale = vec3(src.scale[0], src.scale[1], src.scale[2]);
    }

    // --- animations -----------------------------------------------------------------------

    /// What a sampler's output holds, as required by the channels that use it.
    enum class OutputKind { Unused, Vec3, Quat };

    size_t rawChannelIndex(size_t animation, size_t channel) const {
        return animation < rawChannel_.size() && channel < rawChannel_[animation].size()
                   ? rawChannel_[animation][channel]
                   : channel;
    }

    static const char* pathName(AnimPath p) {
        switch (p) {
            case AnimPath::Translation:
                return "translation";
            case AnimPath::Rotation:
                return "rotation";
            default:
                return "scale";
        }
    }

    /// Output accessor rules per spec 3.11: translation and scale FLOAT VEC3; rotation VEC4 of
    /// FLOAT or normalized (UNSIGNED_)BYTE / (UNSIGNED_)SHORT.
    const tinygltf::Accessor& checkOutputType(int accessor, const std::string& outPath,
                                              OutputKind kind, const std::string& why) {
        const std::string suffix = why.empty() ? "" : " " + why;
        if (kind == OutputKind::Vec3)
            return checkAccessorType(accessor, outPath, TINYGLTF_TYPE_VEC3,
                                     {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}},
                                     "FLOAT VEC3" + suffix);
        return checkAccessorType(accessor, outPath, TINYGLTF_TYPE_VEC4,
                                 {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
                                  {TINYGLTF_COMPONENT_TYPE_BYTE, true},
                                  {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
                                  {TINYGLTF_COMPONENT_TYPE_SHORT, true},
                                  {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
                                 "VEC4 of FLOAT or normalized BYTE, UNSIGNED_BYTE, SHORT or "
                                 "UNSIGNED_SHORT" +
                                     suffix);
    }

    void convertAnimations() {
        for (size_t a = 0; a < model_.animations.size(); ++a) {
            const auto& src = model_.animations[a];
            const std::string aPath = at("animations", a);
            AnimationDesc d;
            d.name = src.name;
            const size_t ns = src.samplers.size();
            std::vector<OutputKind> kinds(ns, OutputKind::Unused);
            std::map<std::pair<int, int>, size_t> targets;  // (node, path) -> file channel
            for (size_t c = 0; c < src.channels.size(); ++c) {
                const auto& ch = src.channels[c];
                const size_t rc = rawChannelIndex(a, c);
                const std::string cPath = at(aPath + ".channels", rc);
                if (ch.sampler < 0 || static_cast<size_t>(ch.sampler) >= ns)
                    fail(cPath + ".sampler", "sampler " + std::to_string(ch.sampler) +
                                                 " out of range (" + count(ns, "sampler") + " in " +
                                                 aPath + ")");
                // tinygltf leaves node -1 and path "" when "target" is absent or not an object.
                if (ch.target_node == -1 && ch.target_path.empty())
                    fail(cPath + ".target", "missing or not a JSON object");
                const int node = ch.target_node;
                const size_t nn = out_.nodes.size();
                if (node < 0 || static_cast<size_t>(node) >= nn)
                    fail(cPath + ".target.node", "node " + std::to_string(node) +
                                                     " out of range (" + count(nn, "node") + ")");
                AnimPath path;
                if (ch.target_path == "translation") {
                    path = AnimPath::Translation;
                } else if (ch.target_path == "rotation") {
                    path = AnimPath::Rotation;
                } else if (ch.target_path == "scale") {
                    path = AnimPath::Scale;
                } else if (ch.target_path == "weights") {
                    warn(cPath + ".target.path",
                         "'weights' (morph target animation) is not supported; channel ignored");
                    continue;
                } else {
                    warn(cPath + ".target.path",
                         "unknown path '" + ch.target_path + "'; channel ignored");
                    continue;
                }
                if (out_.nodes[node].matrix)
                    fail(cPath + ".target.node",
                         "node " + std::to_string(node) +
                             " has a matrix; an animated node must use translation, rotation "
                             "and scale instead");
                auto [it, fresh] = targets.emplace(std::make_pair(node, int(path)), rc);
                if (!fresh)
                    fail(cPath + ".target", std::string("the ") + pathName(path) + " of node " +
                                                std::to_string(node) + " is already animated by " +
                                                at(aPath + ".channels", it->second));
                const OutputKind kind =
                    path == AnimPath::Rotation ? OutputKind::Quat : OutputKind::Vec3;
                checkOutputType(src.samplers[ch.sampler].output,
                                at(aPath + ".samplers", ch.sampler) + ".output", kind,
                                std::string("(") + pathName(path) + ", as animated by " +
                                    at("channels", rc) + ")");
                kinds[ch.sampler] = kind;
                d.channels.push_back({ch.sampler, node, path});
            }
            for (size_t s = 0; s < ns; ++s)
                d.samplers.push_back(
                    convertSampler(src.samplers[s], at(aPath + ".samplers", s), kinds[s]));
            for (size_t s = 0; s < ns; ++s) {
                const auto& t = d.samplers[s].times;
                d.start = s == 0 ? t.front() : std::min(d.start, t.front());
                d.end = s == 0 ? t.back() : std::max(d.end, t.back());
            }
            out_.animations.push_back(std::move(d));
        }
    }

    AnimationSampler convertSampler(const tinygltf::AnimationSampler& src, const std::string& sPath,
                                    OutputKind kind) {
        AnimationSampler out;
        if (src.interpolation == "LINEAR")
            out.interp = Interpolation::Linear;
        else if (src.interpolation == "STEP")
            out.interp = Interpolation::Step;
        else if (src.interpolation == "CUBICSPLINE")
            out.interp = Interpolation::CubicSpline;
        else
            fail(sPath + ".interpolation", "invalid value '" + src.interpolation +
                                               "' (expected LINEAR, STEP or CUBICSPLINE)");

        const std::string inPath = sPath + ".input";
        out.times = readAttribute(src.input, inPath, TINYGLTF_TYPE_SCALAR,
                                  {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}}, "FLOAT SCALAR", 0);
        const auto& times = out.times;
        for (size_t k = 0; k < times.size(); ++k) {
            if (times[k] < 0.f)
                fail(inPath, "key time " + std::to_string(k) + " is negative (" +
                                 std::to_string(times[k]) + ")");
            if (k > 0 && !(times[k] > times[k - 1]))
                fail(inPath, "key times must be strictly increasing, but time " +
                                 std::to_string(k) + " (" + std::to_string(times[k]) +
                                 ") <= time " + std::to_string(k - 1) + " (" +
                                 std::to_string(times[k - 1]) + ")");
        }

        const std::string outPath = sPath + ".output";
        if (kind == OutputKind::Unused) {
            accessorRef(src.output, outPath);  // in range even when no channel uses it
            return out;
        }
        const bool cubic = out.interp == Interpolation::CubicSpline;
        const size_t keys = times.size(), per = cubic ? 3 : 1;
        const auto& acc = checkOutputType(src.output, outPath, kind, "");
        if (acc.count != keys * per)
            fail(outPath,
                 "accessor " + std::to_string(src.output) + " has " + count(acc.count, "element") +
                     ", expected " + std::to_string(keys * per) +
                     (cubic ? " (3 per key for CUBICSPLINE: in-tangent, value, "
                              "out-tangent; "
                            : " (one per key; ") +
                     count(keys, "key") + " in accessor " + std::to_string(src.input) + ")");
        const int nc = kind == OutputKind::Quat ? 4 : 3;
        std::vector<float> v = readAttribute(
            src.output, outPath, kind == OutputKind::Quat ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
            {{acc.componentType, acc.normalized}}, "", 0);
        out.values.resize(acc.count);
        for (size_t e = 0; e < acc.count; ++e)
            out.values[e] =
                vec4(v[e * nc], v[e * nc + 1], v[e * nc + 2], nc == 4 ? v[e * nc + 3] : 0.f);
        if (kind == OutputKind::Quat) {
            // Key values (not CUBICSPLINE tangents) must be unit quaternions: normalise them,
            // warning once when some are clearly off (quantised keys are within ~0.01).
            size_t off = 0;
            float worst = 1.f;
            for (size_t k = 0; k < keys; ++k) {
                vec4& q = out.values[k * per + (cubic ? 1 : 0)];
                const float len = glm::length(q);
                if (!(len > 1e-6f))
                    fail(outPath, "rotation key " + std::to_string(k) +
                                      " is a zero quaternion (length " + std::to_string(len) + ")");
                if (std::abs(len - 1.f) > 0.01f) {
                    ++off;
                    if (std::abs(len - 1.f) > std::abs(worst - 1.f)) worst = len;
                }
                q /= len;
            }
            if (off)
                warn(outPath, std::to_string(off) + " of " + count(keys, "rotation key") +
                                  (off == 1 ? " is" : " are") +
                                  " not unit length (furthest: length " + std::to_string(worst) +
                                  "); normalised");
        }
        return out;
    }

    void chooseScene() {
        const size_t ns = model_.scenes.size();
        int s;
        if (opts_.sceneIndex >= 0) {
            if (static_cast<size_t>(opts_.sceneIndex) >= ns)
                fail(at("scenes", opts_.sceneIndex),
                     "scene index " + std::to_string(opts_.sceneIndex) + " out of range (" +
                         count(ns, "scene") + ")");
            s = opts_.sceneIndex;
        } else if (opts_.sceneIndex < -1) {
            fail("", "invalid scene index " + std::to_string(opts_.sceneIndex));
        } else if (model_.defaultScene >= 0) {
            if (static_cast<size_t>(model_.defaultScene) >= ns)
                fail("scene", "scene " + std::to_string(model_.defaultScene) + " out of range (" +
                                  count(ns, "scene") + ")");
            s = model_.defaultScene;
        } else {
            if (ns == 0) fail("scenes", "the file has no scenes; nothing to render");
            s = 0;
        }
        const std::string path = at("scenes", s);
        const auto& roots = model_.scenes[s].nodes;
        std::set<int> seen;
        for (size_t k = 0; k < roots.size(); ++k) {
            const int r = roots[k];
            const std::string rp = at(path + ".nodes", k);
            if (r < 0 || static_cast<size_t>(r) >= model_.nodes.size())
                fail(rp, "node " + std::to_string(r) + " out of range (" +
                             count(model_.nodes.size(), "node") + ")");
            if (parent_[r] >= 0)
                fail(rp, "node " + std::to_string(r) + " is a child of " + at("nodes", parent_[r]) +
                             ", not a root");
            if (!seen.insert(r).second) fail(rp, "node " + std::to_string(r) + " listed twice");
            out_.rootNodes.push_back(r);
        }
        bool hasContent = false;
        for (const auto& inst : flattenNodes(out_)) {
            const NodeDesc& nd = out_.nodes[inst.node];
            if (nd.light >= 0 || (nd.mesh >= 0 && !out_.meshes[nd.mesh].primitives.empty())) {
                hasContent = true;
                break;
            }
        }
        if (!hasContent)
            fail(path, "the scene has no triangle meshes and no lights; nothing to render");
    }
};

}  // namespace

SceneDesc loadGltf(const std::string& path, const LoadOptions& options) {
    try {
        return Loader(path, options).run();
    } catch (const LoadError&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw LoadError(path, "", "out of memory while loading");
    } catch (const std::exception& e) {
        // tinygltf / nlohmann may throw on inputs we did not anticipate; keep the contract.
        throw LoadError(path, "", std::string("cannot load: ") + e.what());
    }
}

}  // namespace mdlc::scene
