// glTF loader, parsing: reading the file, validating the GLB container, running tinygltf with
// our file and image callbacks, and, when tinygltf refuses or silently drops something,
// re-checking the raw JSON to report a JSON path.
//
// When tinygltf refuses a file its messages carry no JSON path, so diagnoseParseFailure()
// re-checks the usual culprits (buffers, data URIs, indices accessors, image views) on the raw
// JSON to report "buffers[0]: ..." instead; otherwise tinygltf's own message is reported.

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "scene/gltf/loader_internal.h"

namespace mdlc::scene::gltf_detail {
namespace {

namespace fs = std::filesystem;

const std::set<std::string>& supportedExtensions() {
    static const std::set<std::string> s = {"KHR_lights_punctual",
                                            "KHR_materials_emissive_strength"};
    return s;
}

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    // tinygltf accumulates several lines; keep them on one line for "FILE: PATH: message".
    for (char& c : s)
        if (c == '\n') c = ';';
    return s;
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

}  // namespace

// --- parsing ---------------------------------------------------------------------------------

void Loader::parse() {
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
void Loader::checkGlbLayout() {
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
                     std::to_string(size) + " bytes" + (length > size ? " (truncated file?)" : ""));
    const uint64_t jsonLen = u32(12);
    if (u32(16) != 0x4E4F534Au) fail("", "invalid GLB: the first chunk is not JSON");
    if (jsonLen == 0 || 20 + jsonLen > length)
        fail("", "invalid GLB: JSON chunk length " + std::to_string(jsonLen) + " exceeds the file");
    jsonText_.assign(reinterpret_cast<const char*>(bytes_.data() + 20), jsonLen);
    const uint64_t binStart = 20 + jsonLen;
    if (binStart < length) {
        if (binStart + 8 > length) fail("", "invalid GLB: truncated chunk header after JSON");
        const uint64_t binLen = u32(binStart);
        if (binStart + 8 + binLen > length)
            fail("",
                 "invalid GLB: BIN chunk length " + std::to_string(binLen) + " exceeds the file");
        if (u32(binStart + 4) != 0x004E4942u) fail("", "invalid GLB: the second chunk is not BIN");
        glbHasBin_ = true;
        glbBinSize_ = binLen;
    }
}

/// tinygltf refused the file: find the JSON path of the usual causes, else report its
/// message as is (malformed JSON lands here).
[[noreturn]] void Loader::diagnoseParseFailure(const std::string& tinyErr) {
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
        for (size_t i = 0; i < buffers.size(); ++i) diagnoseBuffer(buffers[i], at("buffers", i));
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
                if (!s.is_number_unsigned() || s.get<uint64_t>() < 4 || s.get<uint64_t>() > 252 ||
                    s.get<uint64_t>() % 4)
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
                    fail(path + ".indices", "accessor " + std::to_string(a) + " out of range (" +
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
                if (!tinygltf::DecodeDataURI(&data, mime, im["uri"].get<std::string>(), 0, false))
                    fail(path + ".uri",
                         "cannot decode the data URI (base64 PNG/JPEG/BMP/GIF "
                         "expected)");
            }
        }
    }
    fail("", trim(tinyErr));
}

void Loader::diagnoseBuffer(const nlohmann::json& b, const std::string& path) {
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
    std::string full = uriToPath(uri);
    std::vector<unsigned char> data;
    std::string err;
    if (!readFileBytes(full, &data, &err)) fail(path, "cannot read '" + uri + "': " + err);
    if (data.size() != byteLength)
        fail(path, "'" + uri + "' has " + std::to_string(data.size()) +
                       " bytes but byteLength is " + std::to_string(byteLength) +
                       (data.size() < byteLength ? " (file too short)" : ""));
}

/// A primitive that tinygltf dropped shows up as a count mismatch against the raw JSON.
void Loader::checkRawPrimitiveCounts() {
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
void Loader::diagnoseAnimations(const nlohmann::json& j) {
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
void Loader::checkRawAnimationChannels() {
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
            if (!target["node"].is_number_integer()) fail(path + ".target.node", "not an integer");
            kept.push_back(c);
        }
        if (kept.size() != model_.animations[a].channels.size())
            fail(at("animations", a) + ".channels", "a channel is malformed");
        rawChannel_[a] = std::move(kept);
    }
}

void Loader::checkExtensions(const std::vector<std::string>& used,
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

}  // namespace mdlc::scene::gltf_detail
