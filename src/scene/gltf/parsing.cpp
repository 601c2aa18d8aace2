// glTF loader, parsing: reading the file, validating the GLB container, running tinygltf with
// our file and image callbacks, and, when tinygltf refuses or silently drops something,
// re-checking the raw JSON to report a JSON path.
//
// When tinygltf refuses a file its messages carry no JSON path, so diagnoseParseFailure()
// re-checks the usual culprits (buffers, data URIs, indices accessors, image views) on the raw
// JSON to report "buffers[0]: ..." instead; otherwise tinygltf's own message is reported.

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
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
    checkRawDocument();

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
    // Warnings only: the bytes are still read exactly as declared (GLB_EXTRA_DATA, and below a
    // duplicate BIN chunk).
    if (length < size)
        warn("", "GLB header length " + std::to_string(length) + " but the file has " +
                     std::to_string(size) + " bytes; the bytes after the GLB are ignored");
    if (binStart < length) {
        if (binStart + 8 > length) fail("", "invalid GLB: truncated chunk header after JSON");
        const uint64_t binLen = u32(binStart);
        if (binStart + 8 + binLen > length)
            fail("",
                 "invalid GLB: BIN chunk length " + std::to_string(binLen) + " exceeds the file");
        if (u32(binStart + 4) != 0x004E4942u) fail("", "invalid GLB: the second chunk is not BIN");
        glbHasBin_ = true;
        glbBinSize_ = binLen;
        if (binLen % 4)  // tinygltf cannot read such a file either
            fail("", "invalid GLB: BIN chunk length " + std::to_string(binLen) +
                         " is not a multiple of 4");
        const uint64_t next = binStart + 8 + ((binLen + 3) & ~uint64_t(3));
        if (next + 8 <= length && u32(next + 4) == 0x004E4942u)
            warn("", "GLB has a second BIN chunk; only the first is used");
    }
}

// --- rules checked on the raw JSON ------------------------------------------------------------
//
// tinygltf loses what these rules need (an absent property and its default look the same; an
// index of -1 reads as "absent"), or refuses the file with a message that names no JSON path.
// So they are checked on the document itself, before tinygltf parses it. Malformed JSON is left
// to tinygltf, whose parser message is reported as is.

namespace {

/// "path.key" (or "key" at the root).
std::string member(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
}

/// Properties that hold one index into a top-level array, and those that hold an array of
/// indices (spec 5.x: glTFid is an integer >= 0).
/// Each maps to the kind of element it indexes, for the message.
const std::map<std::string, std::string>& indexKeys() {
    static const std::map<std::string, std::string> m = {{"bufferView", "bufferView"},
                                                         {"buffer", "buffer"},
                                                         {"mesh", "mesh"},
                                                         {"camera", "camera"},
                                                         {"skin", "skin"},
                                                         {"material", "material"},
                                                         {"indices", "accessor"},
                                                         {"sampler", "sampler"},
                                                         {"source", "image"},
                                                         {"input", "accessor"},
                                                         {"output", "accessor"},
                                                         {"node", "node"},
                                                         {"index", "texture"},
                                                         {"inverseBindMatrices", "accessor"},
                                                         {"skeleton", "node"},
                                                         {"scene", "scene"}};
    return m;
}
const std::set<std::string>& indexArrayKeys() {  // all of node indices
    static const std::set<std::string> s = {"children", "nodes", "joints"};
    return s;
}

/// Integer-valued properties that are not indices. tinygltf drops an optional one written as
/// a float (byteOffset 12.0 would read from offset 0), so any float is refused.
const std::set<std::string>& integerKeys() {
    static const std::set<std::string> s = {
        "byteOffset", "byteLength", "byteStride", "count", "componentType", "mode",
        "magFilter",  "minFilter",  "wrapS",      "wrapT", "texCoord"};
    return s;
}

std::string badIndex(const std::string& kind, const nlohmann::json& v) {
    if (!v.is_number()) return "not an integer (" + v.dump() + ")";
    if (v.is_number_float())
        return kind + " index written as a number with a fraction or exponent (" + v.dump() +
               "); glTF indices are integers";
    return kind + " " + v.dump() + " out of range (an index is an integer >= 0)";
}

/// "MAJOR.MINOR" as the spec's asset.version pattern ^[0-9]+\.[0-9]+$; false otherwise.
bool parseVersion(const std::string& v, long* major, long* minor) {
    const size_t dot = v.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == v.size() || dot > 9 ||
        v.size() - dot - 1 > 9)
        return false;
    for (size_t i = 0; i < v.size(); ++i)
        if (i != dot && (v[i] < '0' || v[i] > '9')) return false;
    *major = std::stol(v.substr(0, dot));
    *minor = std::stol(v.substr(dot + 1));
    return true;
}

}  // namespace

/// Gives tinygltf `text` instead of the file's JSON (integers written as 1.0 rewritten, see
/// checkRawIndices). A GLB is rebuilt around it with its BIN chunk (and anything after) as is.
void Loader::replaceJson(std::string text) {
    if (isGlb_) {
        while (text.size() % 4) text.push_back(' ');  // chunks stay 4-byte aligned
        uint32_t oldJsonLen;
        std::memcpy(&oldJsonLen, bytes_.data() + 12, 4);
        std::vector<unsigned char> glb(bytes_.begin(), bytes_.begin() + 20);
        glb.insert(glb.end(), text.begin(), text.end());
        glb.insert(glb.end(), bytes_.begin() + 20 + oldJsonLen, bytes_.end());
        const uint32_t jsonLen = static_cast<uint32_t>(text.size());
        uint32_t length;
        std::memcpy(&length, bytes_.data() + 8, 4);
        length = static_cast<uint32_t>(length - oldJsonLen + jsonLen);
        std::memcpy(glb.data() + 8, &length, 4);
        std::memcpy(glb.data() + 12, &jsonLen, 4);
        bytes_ = std::move(glb);
    }
    jsonText_ = std::move(text);
}

void Loader::checkRawDocument() {
    nlohmann::json j = nlohmann::json::parse(jsonText_, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) return;  // tinygltf reports it
    checkAsset(j);
    // An unsupported required extension may change what any other property means (compressed
    // or fallback-only buffers), so it is reported before the rules below.
    if (j.contains("extensionsRequired") && j["extensionsRequired"].is_array()) {
        std::vector<std::string> required;
        for (const auto& e : j["extensionsRequired"])
            required.push_back(e.is_string() ? e.get<std::string>() : e.dump());
        checkExtensions({}, required);
    }
    checkRequiredProperties(j);
    std::map<std::string, std::string> extensionUses;  // extension -> first JSON path using it
    size_t fixed = 0;
    checkRawIndices(j, "", extensionUses, &fixed);
    if (fixed) replaceJson(j.dump());
    std::set<std::string> declared;
    if (j.contains("extensionsUsed") && j["extensionsUsed"].is_array())
        for (const auto& e : j["extensionsUsed"])
            if (e.is_string()) declared.insert(e.get<std::string>());
    for (const auto& [name, path] : extensionUses)
        if (!declared.count(name))
            warn(path, "extension '" + name + "' is used but not listed in extensionsUsed");
    if (j.contains("extensionsRequired") && j["extensionsRequired"].is_array()) {
        const auto& req = j["extensionsRequired"];
        for (size_t i = 0; i < req.size(); ++i)
            if (req[i].is_string() && !declared.count(req[i].get<std::string>()))
                warn(at("extensionsRequired", i),
                     "'" + req[i].get<std::string>() + "' is not listed in extensionsUsed");
    }
    checkRawValues(j);
}

/// asset.version must be 2.x (a 3.0 file may change anything, so it is refused); a minor
/// version above 0 is read as 2.0 with a warning (minor versions are backwards compatible);
/// asset.minVersion above 2.0 names features this loader cannot have.
void Loader::checkAsset(const nlohmann::json& j) {
    if (!j.contains("asset") || !j["asset"].is_object())
        fail("asset", "missing or not a JSON object (a glTF 2.0 file needs asset.version)");
    const auto& a = j["asset"];
    if (!a.contains("version") || !a["version"].is_string())
        fail("asset.version", "missing or not a string (expected \"2.0\")");
    const std::string v = a["version"].get<std::string>();
    long major = 0, minor = 0;
    if (!parseVersion(v, &major, &minor))
        fail("asset.version", "'" + v + "' is not a version of the form MAJOR.MINOR");
    if (major != 2)
        fail("asset.version", "glTF version " + v + " is not supported (this loader reads 2.0)");
    if (minor != 0)
        warn("asset.version", "glTF " + v +
                                  " is read as 2.0 (newer minor versions are "
                                  "backwards compatible)");
    if (a.contains("minVersion")) {
        if (!a["minVersion"].is_string()) fail("asset.minVersion", "not a string");
        const std::string mv = a["minVersion"].get<std::string>();
        long mmaj = 0, mmin = 0;
        if (!parseVersion(mv, &mmaj, &mmin))
            fail("asset.minVersion", "'" + mv + "' is not a version of the form MAJOR.MINOR");
        if (mmaj != 2 || mmin != 0)
            fail("asset.minVersion",
                 "the file requires glTF " + mv + " but this loader reads glTF 2.0 only");
        if (mmaj > major || (mmaj == major && mmin > minor))
            fail("asset.minVersion", "minVersion " + mv + " is greater than version " + v);
    }
}

/// The schema's required properties, so that their absence gets a path (tinygltf refuses most
/// of these files with a message naming no element, and drops some elements silently).
void Loader::checkRequiredProperties(const nlohmann::json& j) {
    auto object = [&](const nlohmann::json& o, const std::string& path) {
        if (!o.is_object()) fail(path, "not a JSON object");
    };
    auto need = [&](const nlohmann::json& o, const std::string& path,
                    std::initializer_list<const char*> keys) {
        object(o, path);
        for (const char* k : keys)
            if (!o.contains(k)) fail(member(path, k), "required property missing");
    };
    auto each = [&](const char* key,
                    const std::function<void(const nlohmann::json&, const std::string&)>& f) {
        if (!j.contains(key)) return;
        if (!j[key].is_array()) fail(key, "not an array");
        for (size_t i = 0; i < j[key].size(); ++i) f(j[key][i], at(key, i));
    };
    auto textureInfo = [&](const nlohmann::json& o, const std::string& path, const char* key) {
        if (o.is_object() && o.contains(key)) need(o[key], member(path, key), {"index"});
    };
    each("accessors", [&](const nlohmann::json& a, const std::string& p) {
        need(a, p, {"componentType", "count", "type"});
        static const std::set<std::string> types = {"SCALAR", "VEC2", "VEC3", "VEC4",
                                                    "MAT2",   "MAT3", "MAT4"};
        if (!a["type"].is_string() || !types.count(a["type"].get<std::string>()))
            fail(p + ".type", "invalid value " + a["type"].dump() +
                                  " (expected SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4)");
        if (a.contains("sparse")) {
            const std::string sp = p + ".sparse";
            need(a["sparse"], sp, {"count", "indices", "values"});
            need(a["sparse"]["indices"], sp + ".indices", {"bufferView", "componentType"});
            need(a["sparse"]["values"], sp + ".values", {"bufferView"});
        }
    });
    each("animations", [&](const nlohmann::json& a, const std::string& p) {
        need(a, p, {"channels", "samplers"});
    });
    each("buffers", [&](const nlohmann::json& b, const std::string& p) {
        need(b, p, {"byteLength"});
        // tinygltf also decodes text/plain and image/* data URIs as buffers; the bytes are
        // the same, but the spec allows only these two media types.
        if (b.contains("uri") && b["uri"].is_string()) {
            const std::string uri = b["uri"].get<std::string>();
            if (uri.rfind("data:", 0) == 0 && uri.rfind("data:application/octet-stream;", 0) != 0 &&
                uri.rfind("data:application/gltf-buffer;", 0) != 0)
                warn(p + ".uri",
                     "a buffer's data URI must be application/octet-stream or "
                     "application/gltf-buffer; '" +
                         uri.substr(0, std::min<size_t>(uri.find(';'), 60)) + "' read as bytes");
        }
        // Only buffers[0] of a GLB may use the BIN chunk (spec 4.4.3.3); tinygltf would give
        // any buffer without a uri the same bytes.
        if (isGlb_ && !b.contains("uri") && p != "buffers[0]")
            fail(p, "no 'uri' (only buffers[0] of a GLB may refer to the BIN chunk)");
    });
    each("bufferViews", [&](const nlohmann::json& v, const std::string& p) {
        need(v, p, {"buffer", "byteLength"});
        // tinygltf turns an invalid target into "none"; it is only a GPU hint.
        if (v.contains("target") && v["target"] != 34962 && v["target"] != 34963)
            warn(p + ".target",
                 "invalid value " + v["target"].dump() + " (expected 34962 or 34963); ignored");
    });
    each("cameras", [&](const nlohmann::json& c, const std::string& p) {
        need(c, p, {"type"});
        const auto& t = c["type"];
        if (t == "perspective" || t == "orthographic") {
            const std::string key = t.get<std::string>();
            if (!c.contains(key)) fail(p + "." + key, "required for a camera of type " + key);
            if (t == "perspective")
                need(c[key], p + "." + key, {"yfov", "znear"});
            else
                need(c[key], p + "." + key, {"xmag", "ymag", "zfar", "znear"});
        } else {
            fail(p + ".type",
                 "invalid value " + t.dump() + " (expected \"perspective\" or \"orthographic\")");
        }
        if (c.contains("perspective") && c.contains("orthographic"))
            fail(p, "has both 'perspective' and 'orthographic'");
    });
    each("images", [&](const nlohmann::json& im, const std::string& p) {
        object(im, p);
        const bool hasView = im.contains("bufferView"), hasUri = im.contains("uri");
        if (hasView == hasUri) fail(p, "needs exactly one of 'uri' and 'bufferView'");
        if (hasView && !im.contains("mimeType"))
            warn(p, "'bufferView' without 'mimeType'; the format is recognised by content");
    });
    each("materials", [&](const nlohmann::json& m, const std::string& p) {
        object(m, p);
        if (m.contains("pbrMetallicRoughness")) {
            const auto& pbr = m["pbrMetallicRoughness"];
            const std::string pp = p + ".pbrMetallicRoughness";
            object(pbr, pp);
            textureInfo(pbr, pp, "baseColorTexture");
            textureInfo(pbr, pp, "metallicRoughnessTexture");
        }
        for (const char* k : {"normalTexture", "occlusionTexture", "emissiveTexture"})
            textureInfo(m, p, k);
    });
    each("meshes", [&](const nlohmann::json& m, const std::string& p) {
        need(m, p, {"primitives"});
        if (!m["primitives"].is_array() || m["primitives"].empty())
            fail(p + ".primitives", "must be a non-empty array");
    });
    each("nodes", [&](const nlohmann::json& n, const std::string& p) { object(n, p); });
    each("samplers", [&](const nlohmann::json& s, const std::string& p) { object(s, p); });
    each("scenes", [&](const nlohmann::json& s, const std::string& p) { object(s, p); });
    each("skins", [&](const nlohmann::json& s, const std::string& p) { need(s, p, {"joints"}); });
    each("textures", [&](const nlohmann::json& t, const std::string& p) { object(t, p); });
    if (j.contains("extensions") && j["extensions"].is_object() &&
        j["extensions"].contains("KHR_lights_punctual")) {
        const auto& ext = j["extensions"]["KHR_lights_punctual"];
        const std::string ep = "extensions.KHR_lights_punctual";
        need(ext, ep, {"lights"});
        if (!ext["lights"].is_array()) fail(ep + ".lights", "not an array");
        for (size_t i = 0; i < ext["lights"].size(); ++i)
            need(ext["lights"][i], at(ep + ".lights", i), {"type"});
    }
}

/// Every index property anywhere in the document (outside "extras" and extension objects, whose
/// contents this loader does not know) must be a non-negative integer: tinygltf reads -1 as
/// "absent" and drops any float (even 1.0, INTEGER_WRITTEN_AS_FLOAT), either of which would
/// silently change the scene (a node whose "mesh": 1.0 would render nothing).
/// Also collects where each extension is used, to compare with extensionsUsed.
void Loader::checkRawIndices(nlohmann::json& v, const std::string& path,
                             std::map<std::string, std::string>& extensionUses, size_t* fixed) {
    auto isIndex = [](const nlohmann::json& x) {
        if (x.is_number_unsigned()) return true;
        if (x.is_number_integer()) return x.get<long long>() >= 0;
        return false;
    };
    // JSON Schema 2020-12 (glTF 2.0.1's schemas) counts 1.0 as an integer, but tinygltf drops
    // an integer property written that way without a word ("mesh": 1.0 would render nothing,
    // "byteOffset": 12.0 would read from offset 0). Such values are rewritten as integers for
    // tinygltf; one with a fraction stays a float and is refused below.
    auto integral = [&](nlohmann::json& x) {
        if (!x.is_number_float()) return;
        const double d = x.get<double>();
        if (!(std::abs(d) < 9007199254740992.0) || d != std::floor(d)) return;
        if (d < 0)
            x = static_cast<long long>(d);
        else
            x = static_cast<unsigned long long>(d);
        ++*fixed;
    };
    if (v.is_array()) {
        for (size_t i = 0; i < v.size(); ++i)
            if (v[i].is_structured()) checkRawIndices(v[i], at(path, i), extensionUses, fixed);
        return;
    }
    if (!v.is_object()) return;
    for (auto it = v.begin(); it != v.end(); ++it) {
        const std::string& key = it.key();
        const std::string p = member(path, key);
        auto& x = it.value();
        if (key == "extras") continue;
        if (key == "extensions") {
            if (x.is_object())
                for (auto e = x.begin(); e != x.end(); ++e)
                    extensionUses.emplace(e.key(), member(p, e.key()));
            continue;
        }
        const bool indexArray = indexArrayKeys().count(key) && x.is_array();
        const bool indexMaps =
            (key == "attributes" && x.is_object()) || (key == "targets" && x.is_array());
        if (integerKeys().count(key) || key == "target" || indexKeys().count(key)) integral(x);
        if (indexArray)
            for (auto& e : x) integral(e);
        if (indexMaps) {
            if (x.is_object())
                for (auto& e : x) integral(e);
            else
                for (auto& t : x)
                    if (t.is_object())
                        for (auto& e : t) integral(e);
        }
        if (integerKeys().count(key) && x.is_number_float())
            fail(p, x.dump() + " is not an integer (written with a fraction or exponent)");
        if (key == "target" && x.is_number_float())  // bufferView.target (a channel's is an object)
            fail(p, x.dump() + " is not an integer (written with a fraction or exponent)");
        if (auto k = indexKeys().find(key); k != indexKeys().end() && !x.is_structured()) {
            if (!isIndex(x)) fail(p, badIndex(k->second, x));
        } else if (indexArray) {
            for (size_t i = 0; i < x.size(); ++i)
                if (!x[i].is_structured() && !isIndex(x[i])) fail(at(p, i), badIndex("node", x[i]));
            for (size_t i = 0; i < x.size(); ++i)
                if (x[i].is_structured()) checkRawIndices(x[i], at(p, i), extensionUses, fixed);
        } else if (indexMaps) {
            // A primitive's attributes and its morph targets map names to accessor indices.
            auto check = [&](const nlohmann::json& map, const std::string& mp) {
                if (!map.is_object()) return;
                for (auto a = map.begin(); a != map.end(); ++a)
                    if (!isIndex(a.value()))
                        fail(member(mp, a.key()), badIndex("accessor", a.value()));
            };
            if (x.is_object())
                check(x, p);
            else
                for (size_t t = 0; t < x.size(); ++t) check(x[t], at(p, t));
        } else if (x.is_structured()) {
            checkRawIndices(x, p, extensionUses, fixed);
        }
    }
}

/// Values whose absence tinygltf stores as a default that is itself invalid when written
/// explicitly (range 0, aspectRatio 0, zfar 0), camera clip planes, and matrix vs TRS.
void Loader::checkRawValues(const nlohmann::json& j) {
    auto number = [&](const nlohmann::json& o, const char* key, const std::string& path,
                      double* out) {
        if (!o.is_object() || !o.contains(key)) return false;
        if (!o[key].is_number()) fail(member(path, key), "not a number");
        *out = o[key].get<double>();
        return true;
    };
    if (j.contains("cameras") && j["cameras"].is_array()) {
        for (size_t i = 0; i < j["cameras"].size(); ++i) {
            const auto& c = j["cameras"][i];
            const std::string path = at("cameras", i);
            double znear = 0, zfar = 0, aspect = 0;
            if (c.contains("perspective")) {
                const auto& pc = c["perspective"];
                const std::string pp = path + ".perspective";
                number(pc, "znear", pp, &znear);
                if (number(pc, "aspectRatio", pp, &aspect) && !(aspect > 0.0))
                    fail(pp + ".aspectRatio", "must be > 0, got " + pc["aspectRatio"].dump());
                // The renderer ignores zfar (infinite projection), but zfar <= znear clips
                // everything: the file cannot mean what any renderer would draw.
                if (number(pc, "zfar", pp, &zfar) && !(zfar > znear))
                    fail(pp + ".zfar", "must be greater than znear (" + pc["znear"].dump() +
                                           "), got " + pc["zfar"].dump());
            } else if (c.contains("orthographic")) {
                const auto& oc = c["orthographic"];
                const std::string op = path + ".orthographic";
                if (number(oc, "znear", op, &znear) && !(znear >= 0.0))
                    fail(op + ".znear", "must be >= 0, got " + oc["znear"].dump());
                if (number(oc, "zfar", op, &zfar) && !(zfar > znear))
                    fail(op + ".zfar", "must be greater than znear (" + oc["znear"].dump() +
                                           "), got " + oc["zfar"].dump());
            }
        }
    }
    // A matrix excludes TRS (spec 3.5.3): with both, which transform the file means is
    // unknown. tinygltf drops the TRS properties of a node with a matrix, so this is checked
    // here.
    if (j.contains("nodes") && j["nodes"].is_array())
        for (size_t i = 0; i < j["nodes"].size(); ++i) {
            const auto& n = j["nodes"][i];
            if (!n.is_object() || !n.contains("matrix")) continue;
            for (const char* k : {"translation", "rotation", "scale"})
                if (n.contains(k))
                    fail(at("nodes", i) + "." + k,
                         "the node also has a matrix (a node has either a matrix or TRS)");
        }
    if (j.contains("extensions") && j["extensions"].is_object() &&
        j["extensions"].contains("KHR_lights_punctual")) {
        const auto& lights = j["extensions"]["KHR_lights_punctual"]["lights"];
        for (size_t i = 0; i < lights.size(); ++i) {
            const std::string path = at("extensions.KHR_lights_punctual.lights", i);
            double range = 0;
            if (number(lights[i], "range", path, &range) && !(range > 0.0))
                fail(path + ".range", "must be > 0, got " + lights[i]["range"].dump());
        }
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
