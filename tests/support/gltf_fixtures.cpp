#include "support/gltf_fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "core/error.h"
#include "scene/gltf_loader.h"

namespace mdlc::test {

using Json = nlohmann::json;

FixturePrimitive makeQuad(const vec3& center, const vec3& u, const vec3& v, int material) {
    FixturePrimitive p;
    p.positions = {center - u - v, center + u - v, center + u + v, center - u + v};
    vec3 n = glm::normalize(glm::cross(u, v));
    p.normals = {n, n, n, n};
    p.uvs = {{0.f, 1.f}, {1.f, 1.f}, {1.f, 0.f}, {0.f, 0.f}};
    p.indices = {0, 1, 2, 0, 2, 3};
    p.material = material;
    return p;
}

FixturePrimitive makeBox(const vec3& c, const vec3& h, int material) {
    const vec3 X(h.x, 0, 0), Y(0, h.y, 0), Z(0, 0, h.z);
    // (face centre offset, u, v) with cross(u, v) pointing outwards.
    const vec3 faces[6][3] = {{X, -Z, Y}, {-X, Z, Y}, {Y, X, -Z},
                              {-Y, X, Z}, {Z, X, Y},  {-Z, -X, Y}};
    FixturePrimitive box;
    box.material = material;
    for (const auto& f : faces) {
        FixturePrimitive q = makeQuad(c + f[0], f[1], f[2]);
        uint32_t base = static_cast<uint32_t>(box.positions.size());
        box.positions.insert(box.positions.end(), q.positions.begin(), q.positions.end());
        box.normals.insert(box.normals.end(), q.normals.begin(), q.normals.end());
        box.uvs.insert(box.uvs.end(), q.uvs.begin(), q.uvs.end());
        for (uint32_t i : q.indices) box.indices.push_back(base + i);
    }
    return box;
}

FixturePrimitive makeTriangle(const vec3& a, const vec3& b, const vec3& c, int material) {
    FixturePrimitive p;
    p.positions = {a, b, c};
    vec3 n = glm::normalize(glm::cross(b - a, c - a));
    p.normals = {n, n, n};
    p.uvs = {{0.f, 0.f}, {1.f, 0.f}, {0.f, 1.f}};
    p.material = material;
    return p;
}

GltfBuilder::GltfBuilder() {
    doc_["asset"] = {{"version", "2.0"}, {"generator", "mdlc test fixtures"}};
}

int GltfBuilder::push(const char* array, Json value) {
    Json& a = doc_[array];
    if (!a.is_array()) a = Json::array();
    a.push_back(std::move(value));
    return static_cast<int>(a.size()) - 1;
}

int GltfBuilder::addBufferView(const void* data, size_t byteLength, int byteStride) {
    while (bin_.size() % 4) bin_.push_back(0);
    size_t offset = bin_.size();
    const auto* p = static_cast<const uint8_t*>(data);
    bin_.insert(bin_.end(), p, p + byteLength);
    Json bv = {{"buffer", 0}, {"byteLength", byteLength}};
    if (offset) bv["byteOffset"] = offset;
    if (byteStride) bv["byteStride"] = byteStride;
    return push("bufferViews", std::move(bv));
}

int GltfBuilder::addAccessor(int bufferView, int componentType, size_t count,
                             const std::string& type, size_t byteOffset, bool normalized) {
    Json a = {{"bufferView", bufferView},
              {"componentType", componentType},
              {"count", count},
              {"type", type}};
    if (byteOffset) a["byteOffset"] = byteOffset;
    if (normalized) a["normalized"] = true;
    return push("accessors", std::move(a));
}

int GltfBuilder::addAccessor(const std::vector<float>& s) {
    return addAccessor(addBufferView(s), gl::kFloat, s.size(), "SCALAR");
}
int GltfBuilder::addAccessor(const std::vector<vec2>& v) {
    return addAccessor(addBufferView(v), gl::kFloat, v.size(), "VEC2");
}
int GltfBuilder::addAccessor(const std::vector<vec3>& v) {
    int a = addAccessor(addBufferView(v), gl::kFloat, v.size(), "VEC3");
    if (!v.empty()) {
        vec3 lo = v[0], hi = v[0];
        for (const vec3& p : v) lo = glm::min(lo, p), hi = glm::max(hi, p);
        doc_["accessors"][a]["min"] = {lo.x, lo.y, lo.z};
        doc_["accessors"][a]["max"] = {hi.x, hi.y, hi.z};
    }
    return a;
}
int GltfBuilder::addAccessor(const std::vector<vec4>& v) {
    return addAccessor(addBufferView(v), gl::kFloat, v.size(), "VEC4");
}

int GltfBuilder::addIndexAccessor(const std::vector<uint32_t>& idx, int componentType) {
    int view;
    if (componentType == gl::kUnsignedByte) {
        std::vector<uint8_t> v(idx.begin(), idx.end());
        view = addBufferView(v);
    } else if (componentType == gl::kUnsignedShort) {
        std::vector<uint16_t> v(idx.begin(), idx.end());
        view = addBufferView(v);
    } else {
        view = addBufferView(idx);
    }
    return addAccessor(view, componentType, idx.size(), "SCALAR");
}

namespace {
/// Normalized-integer quantisation of x in [0, 1] (glTF's unsigned normalisation).
template <class T>
T quantiseUnsigned(float x) {
    constexpr float kMax = static_cast<float>(std::numeric_limits<T>::max());
    return static_cast<T>(std::lround(std::clamp(x, 0.f, 1.f) * kMax));
}
}  // namespace

int GltfBuilder::addMesh(const std::vector<FixturePrimitive>& prims, const std::string& name,
                         const std::vector<float>& weights) {
    Json mesh = {{"primitives", Json::array()}};
    if (!name.empty()) mesh["name"] = name;
    if (!weights.empty()) mesh["weights"] = weights;
    for (const auto& p : prims) {
        Json jp = {{"attributes", Json::object()}};
        if (!p.positions.empty()) jp["attributes"]["POSITION"] = addAccessor(p.positions);
        if (!p.normals.empty()) jp["attributes"]["NORMAL"] = addAccessor(p.normals);
        if (!p.uvs.empty()) jp["attributes"]["TEXCOORD_0"] = addAccessor(p.uvs);
        if (!p.tangents.empty()) jp["attributes"]["TANGENT"] = addAccessor(p.tangents);
        if (!p.indices.empty()) jp["indices"] = addIndexAccessor(p.indices, p.indexComponentType);
        if (p.material >= 0) jp["material"] = p.material;
        if (p.mode != gl::kTriangles) jp["mode"] = p.mode;
        for (size_t n = 0; n < p.joints.size(); ++n) {
            const std::string set = std::to_string(n);
            // Components as 1- or 2-byte little-endian integers.
            auto pack = [](const auto& elems, int componentType, auto&& value) {
                std::vector<uint8_t> bytes;
                for (const auto& e : elems)
                    for (int c = 0; c < 4; ++c) {
                        const uint32_t v = value(e[c]);
                        bytes.push_back(static_cast<uint8_t>(v & 0xff));
                        if (componentType != gl::kUnsignedByte)
                            bytes.push_back(static_cast<uint8_t>(v >> 8));
                    }
                return bytes;
            };
            jp["attributes"]["JOINTS_" + set] =
                addAccessor(addBufferView(pack(p.joints[n], p.jointComponentType,
                                               [](uint32_t j) { return j; })),
                            p.jointComponentType, p.joints[n].size(), "VEC4");
            if (n >= p.weights.size()) continue;
            const auto& w = p.weights[n];
            if (p.weightComponentType == gl::kFloat) {
                jp["attributes"]["WEIGHTS_" + set] = addAccessor(w);
                continue;
            }
            const bool bytes = p.weightComponentType == gl::kUnsignedByte;
            const auto wb = pack(w, p.weightComponentType, [bytes](float x) -> uint32_t {
                return bytes ? quantiseUnsigned<uint8_t>(x) : quantiseUnsigned<uint16_t>(x);
            });
            jp["attributes"]["WEIGHTS_" + set] =
                addAccessor(addBufferView(wb), p.weightComponentType, w.size(), "VEC4", 0, true);
        }
        if (!p.targets.empty()) {
            jp["targets"] = Json::array();
            for (const auto& t : p.targets) {
                Json jt = Json::object();
                if (!t.positions.empty()) jt["POSITION"] = addAccessor(t.positions);
                if (!t.normals.empty()) jt["NORMAL"] = addAccessor(t.normals);
                if (!t.tangents.empty()) jt["TANGENT"] = addAccessor(t.tangents);
                jp["targets"].push_back(std::move(jt));
            }
        }
        mesh["primitives"].push_back(std::move(jp));
    }
    return push("meshes", std::move(mesh));
}

int GltfBuilder::addMaterial(const FixtureMaterial& m) {
    Json j = Json::object();
    if (!m.name.empty()) j["name"] = m.name;
    Json pbr = {{"baseColorFactor", {m.baseColor.x, m.baseColor.y, m.baseColor.z, m.baseColor.w}},
                {"metallicFactor", m.metallic},
                {"roughnessFactor", m.roughness}};
    if (m.baseColorTexture >= 0) pbr["baseColorTexture"] = {{"index", m.baseColorTexture}};
    if (m.metallicRoughnessTexture >= 0)
        pbr["metallicRoughnessTexture"] = {{"index", m.metallicRoughnessTexture}};
    j["pbrMetallicRoughness"] = std::move(pbr);
    if (m.normalTexture >= 0)
        j["normalTexture"] = {{"index", m.normalTexture}, {"scale", m.normalScale}};
    if (m.emissive != vec3(0.f)) j["emissiveFactor"] = {m.emissive.x, m.emissive.y, m.emissive.z};
    if (m.emissiveTexture >= 0) j["emissiveTexture"] = {{"index", m.emissiveTexture}};
    if (m.emissiveStrength) {
        j["extensions"]["KHR_materials_emissive_strength"] = {
            {"emissiveStrength", *m.emissiveStrength}};
        useExtension("KHR_materials_emissive_strength");
    }
    if (m.doubleSided) j["doubleSided"] = true;
    if (!m.alphaMode.empty()) j["alphaMode"] = m.alphaMode;
    if (m.alphaCutoff) j["alphaCutoff"] = *m.alphaCutoff;
    return push("materials", std::move(j));
}

int GltfBuilder::addImageUri(const std::string& uri) {
    return push("images", {{"uri", uri}});
}

int GltfBuilder::addImageBytes(const std::vector<uint8_t>& encoded, const std::string& mime) {
    int view = addBufferView(encoded);
    return push("images", {{"bufferView", view}, {"mimeType", mime}});
}

int GltfBuilder::addImageDataUri(const std::vector<uint8_t>& encoded, const std::string& mime) {
    return push("images", {{"uri", "data:" + mime + ";base64," +
                                       base64Encode(encoded.data(), encoded.size())}});
}

int GltfBuilder::addSampler(int magFilter, int minFilter, int wrapS, int wrapT) {
    Json s = {{"wrapS", wrapS}, {"wrapT", wrapT}};
    if (magFilter >= 0) s["magFilter"] = magFilter;
    if (minFilter >= 0) s["minFilter"] = minFilter;
    return push("samplers", std::move(s));
}

int GltfBuilder::addTexture(int image, int sampler) {
    Json t = {{"source", image}};
    if (sampler >= 0) t["sampler"] = sampler;
    return push("textures", std::move(t));
}

int GltfBuilder::addPerspectiveCamera(float yfov, std::optional<float> aspect, float znear,
                                      std::optional<float> zfar) {
    Json p = {{"yfov", yfov}, {"znear", znear}};
    if (aspect) p["aspectRatio"] = *aspect;
    if (zfar) p["zfar"] = *zfar;
    return push("cameras", {{"type", "perspective"}, {"perspective", std::move(p)}});
}

int GltfBuilder::addOrthographicCamera(float xmag, float ymag, float znear, float zfar) {
    return push("cameras", {{"type", "orthographic"},
                            {"orthographic",
                             {{"xmag", xmag}, {"ymag", ymag}, {"znear", znear}, {"zfar", zfar}}}});
}

void GltfBuilder::addLightsExtension() {
    useExtension("KHR_lights_punctual");
    Json& ext = doc_["extensions"]["KHR_lights_punctual"];
    if (!ext.contains("lights")) ext["lights"] = Json::array();
}

namespace {
Json lightJson(const char* type, const Rgb& c, float intensity, const std::string& name) {
    Json l = {{"type", type}, {"color", {c.r, c.g, c.b}}, {"intensity", intensity}};
    if (!name.empty()) l["name"] = name;
    return l;
}
}  // namespace

int GltfBuilder::addPointLight(const Rgb& c, float intensity, std::optional<float> range,
                               const std::string& name) {
    addLightsExtension();
    Json l = lightJson("point", c, intensity, name);
    if (range) l["range"] = *range;
    auto& lights = doc_["extensions"]["KHR_lights_punctual"]["lights"];
    lights.push_back(std::move(l));
    return static_cast<int>(lights.size()) - 1;
}

int GltfBuilder::addSpotLight(const Rgb& c, float intensity, float inner, float outer,
                              std::optional<float> range, const std::string& name) {
    addLightsExtension();
    Json l = lightJson("spot", c, intensity, name);
    l["spot"] = {{"innerConeAngle", inner}, {"outerConeAngle", outer}};
    if (range) l["range"] = *range;
    auto& lights = doc_["extensions"]["KHR_lights_punctual"]["lights"];
    lights.push_back(std::move(l));
    return static_cast<int>(lights.size()) - 1;
}

int GltfBuilder::addDirectionalLight(const Rgb& c, float intensity, const std::string& name) {
    addLightsExtension();
    auto& lights = doc_["extensions"]["KHR_lights_punctual"]["lights"];
    lights.push_back(lightJson("directional", c, intensity, name));
    return static_cast<int>(lights.size()) - 1;
}

int GltfBuilder::addNode(const FixtureNode& n) {
    Json j = Json::object();
    if (!n.name.empty()) j["name"] = n.name;
    if (n.mesh >= 0) j["mesh"] = n.mesh;
    if (n.camera >= 0) j["camera"] = n.camera;
    if (n.light >= 0) j["extensions"]["KHR_lights_punctual"] = {{"light", n.light}};
    if (!n.children.empty()) j["children"] = n.children;
    if (n.matrix) {
        Json m = Json::array();
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m.push_back((*n.matrix)[c][r]);
        j["matrix"] = std::move(m);
    }
    if (n.translation) j["translation"] = {n.translation->x, n.translation->y, n.translation->z};
    if (n.rotation) j["rotation"] = {n.rotation->x, n.rotation->y, n.rotation->z, n.rotation->w};
    if (n.scale) j["scale"] = {n.scale->x, n.scale->y, n.scale->z};
    if (n.skin >= 0) j["skin"] = n.skin;
    if (!n.weights.empty()) j["weights"] = n.weights;
    return push("nodes", std::move(j));
}

int GltfBuilder::addSkin(const FixtureSkin& skin) {
    Json j = {{"joints", skin.joints}};
    if (!skin.inverseBindMatrices.empty()) {
        std::vector<float> m;
        for (const mat4& x : skin.inverseBindMatrices)
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) m.push_back(x[c][r]);
        j["inverseBindMatrices"] =
            addAccessor(addBufferView(m), gl::kFloat, skin.inverseBindMatrices.size(), "MAT4");
    }
    if (skin.skeleton >= 0) j["skeleton"] = skin.skeleton;
    return push("skins", std::move(j));
}

void GltfBuilder::addChild(int parent, int child) {
    Json& c = doc_["nodes"][parent]["children"];
    if (!c.is_array()) c = Json::array();
    c.push_back(child);
}

int GltfBuilder::addScene(const std::vector<int>& roots, const std::string& name) {
    Json s = {{"nodes", roots}};
    if (!name.empty()) s["name"] = name;
    return push("scenes", std::move(s));
}

void GltfBuilder::setDefaultScene(int scene) {
    doc_["scene"] = scene;
}

void GltfBuilder::useExtension(const std::string& name, bool required) {
    auto add = [&](const char* key) {
        Json& a = doc_[key];
        if (!a.is_array()) a = Json::array();
        if (std::find(a.begin(), a.end(), name) == a.end()) a.push_back(name);
    };
    add("extensionsUsed");
    if (required) add("extensionsRequired");
}

FixtureAnimSampler vec3Keys(const std::vector<float>& times, const std::vector<vec3>& values,
                            const std::string& interpolation) {
    FixtureAnimSampler s;
    s.times = times;
    for (const vec3& v : values) s.values.push_back(vec4(v, 0.f));
    s.interpolation = interpolation;
    s.outputType = "VEC3";
    return s;
}

FixtureAnimSampler quatKeys(const std::vector<float>& times, const std::vector<glm::quat>& values,
                            const std::string& interpolation) {
    FixtureAnimSampler s;
    s.times = times;
    for (const glm::quat& q : values) s.values.push_back(vec4(q.x, q.y, q.z, q.w));
    s.interpolation = interpolation;
    s.outputType = "VEC4";
    return s;
}

int GltfBuilder::addAnimation(const FixtureAnimation& a) {
    Json anim = Json::object();
    if (!a.name.empty()) anim["name"] = a.name;
    anim["samplers"] = Json::array();
    anim["channels"] = Json::array();
    for (const FixtureAnimSampler& s : a.samplers) {
        const int input = addAccessor(s.times);
        const bool finite =
            std::all_of(s.times.begin(), s.times.end(), [](float t) { return std::isfinite(t); });
        if (!s.times.empty() && finite) {  // JSON has no NaN; leave min/max out then
            auto [lo, hi] = std::minmax_element(s.times.begin(), s.times.end());
            doc_["accessors"][input]["min"] = {*lo};
            doc_["accessors"][input]["max"] = {*hi};
        }
        const int nc = s.outputType == "SCALAR" ? 1
                       : s.outputType == "VEC2" ? 2
                       : s.outputType == "VEC3" ? 3
                                                : 4;
        std::vector<uint8_t> bytes;
        auto put = [&](const void* p, size_t n) {
            const auto* b = static_cast<const uint8_t*>(p);
            bytes.insert(bytes.end(), b, b + n);
        };
        for (const vec4& v : s.values)
            for (int c = 0; c < nc; ++c) {
                const float x = v[c];
                switch (s.outputComponentType) {
                    case gl::kByte: {
                        int8_t q = static_cast<int8_t>(std::lround(std::clamp(x, -1.f, 1.f) * 127));
                        put(&q, 1);
                        break;
                    }
                    case gl::kUnsignedByte: {
                        uint8_t q =
                            static_cast<uint8_t>(std::lround(std::clamp(x, 0.f, 1.f) * 255));
                        put(&q, 1);
                        break;
                    }
                    case gl::kShort: {
                        int16_t q =
                            static_cast<int16_t>(std::lround(std::clamp(x, -1.f, 1.f) * 32767));
                        put(&q, 2);
                        break;
                    }
                    case gl::kUnsignedShort: {
                        uint16_t q =
                            static_cast<uint16_t>(std::lround(std::clamp(x, 0.f, 1.f) * 65535));
                        put(&q, 2);
                        break;
                    }
                    default:
                        put(&x, 4);
                }
            }
        // Elements of normalized integer VEC4s are 4-byte aligned already; VEC3 of BYTE/SHORT
        // would need padding, which fixtures for those (invalid) cases do not care about.
        const int view = addBufferView(bytes.data(), bytes.size());
        const bool normalized = s.outputComponentType != gl::kFloat;
        const int output =
            addAccessor(view, s.outputComponentType, s.values.size(), s.outputType, 0, normalized);
        Json js = {{"input", input}, {"output", output}};
        if (!s.interpolation.empty()) js["interpolation"] = s.interpolation;
        anim["samplers"].push_back(std::move(js));
    }
    for (const FixtureChannel& c : a.channels)
        anim["channels"].push_back(
            {{"sampler", c.sampler}, {"target", {{"node", c.node}, {"path", c.path}}}});
    return push("animations", std::move(anim));
}

Json GltfBuilder::finalJson(Buffers mode, const std::string& binUri, const Edit& edit) const {
    Json d = doc_;
    if (!bin_.empty()) {
        Json b = {{"byteLength", bin_.size()}};
        if (mode == Buffers::DataUri)
            b["uri"] =
                "data:application/octet-stream;base64," + base64Encode(bin_.data(), bin_.size());
        else if (!binUri.empty())
            b["uri"] = binUri;
        d["buffers"] = Json::array({b});
    }
    if (!d.contains("scenes")) {
        std::vector<bool> isChild(d.contains("nodes") ? d["nodes"].size() : 0, false);
        for (const auto& n : d.value("nodes", Json::array()))
            for (const auto& c : n.value("children", Json::array()))
                if (c.is_number_integer() && c.get<int>() >= 0 &&
                    static_cast<size_t>(c.get<int>()) < isChild.size())
                    isChild[c.get<int>()] = true;
        std::vector<int> roots;
        for (size_t i = 0; i < isChild.size(); ++i)
            if (!isChild[i]) roots.push_back(static_cast<int>(i));
        d["scenes"] = Json::array({{{"nodes", roots}}});
        if (!d.contains("scene")) d["scene"] = 0;
    }
    if (edit) edit(d);
    return d;
}

std::string GltfBuilder::writeGltf(const std::string& path, Buffers mode, const Edit& edit) const {
    namespace fs = std::filesystem;
    std::string binName = fs::path(path).stem().string() + ".bin";
    Json d = finalJson(mode, binName, edit);
    if (mode == Buffers::ExternalBin && !bin_.empty())
        writeBytes((fs::path(path).parent_path() / binName).string(), bin_);
    std::string text = d.dump(1);
    writeBytes(path, std::vector<uint8_t>(text.begin(), text.end()));
    return path;
}

std::string GltfBuilder::writeGlb(const std::string& path, const Edit& edit) const {
    Json d = finalJson(Buffers::ExternalBin, "", edit);
    std::string text = d.dump();
    while (text.size() % 4) text.push_back(' ');
    std::vector<uint8_t> binChunk = bin_;
    while (binChunk.size() % 4) binChunk.push_back(0);
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
    };
    uint32_t total = 12 + 8 + static_cast<uint32_t>(text.size()) +
                     (binChunk.empty() ? 0 : 8 + static_cast<uint32_t>(binChunk.size()));
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    u32(2);
    u32(total);
    u32(static_cast<uint32_t>(text.size()));
    u32(0x4E4F534Au);  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    if (!binChunk.empty()) {
        u32(static_cast<uint32_t>(binChunk.size()));
        u32(0x004E4942u);  // "BIN\0"
        out.insert(out.end(), binChunk.begin(), binChunk.end());
    }
    writeBytes(path, out);
    return path;
}

GltfBuilder quadScene() {
    GltfBuilder b;
    FixtureMaterial m;
    m.name = "grey";
    m.baseColor = vec4(0.5f, 0.5f, 0.5f, 1.f);
    m.metallic = 0.f;
    m.roughness = 0.5f;
    int mat = b.addMaterial(m);
    int mesh = b.addMesh(makeQuad(vec3(0.f), vec3(1, 0, 0), vec3(0, 1, 0), mat), "quad");
    int cam = b.addPerspectiveCamera(0.8f);
    int light = b.addPointLight(Rgb(1.f), 10.f);
    b.addNode({.name = "quad", .mesh = mesh});
    b.addNode({.name = "camera", .camera = cam, .translation = vec3(0, 0, 3)});
    b.addNode({.name = "light", .light = light, .translation = vec3(0, 0, 2)});
    return b;
}

namespace {
void truncateFile(const std::string& path, size_t removeBytes) {
    auto bytes = readBytes(path);
    bytes.resize(bytes.size() > removeBytes ? bytes.size() - removeBytes : 0);
    writeBytes(path, bytes);
}
}  // namespace

std::vector<BadFixture> writeBadFixtures(const std::string& dir) {
    namespace fs = std::filesystem;
    std::vector<BadFixture> out;
    auto file = [&](const std::string& name, const char* ext = ".gltf") {
        return (fs::path(dir) / (name + ext)).string();
    };
    // A quadScene() variant written as NAME.gltf with an edit of the final JSON.
    auto edited = [&](const std::string& name, const std::string& expect,
                      const GltfBuilder::Edit& edit) {
        out.push_back({name,
                       quadScene().writeGltf(file(name), GltfBuilder::Buffers::ExternalBin, edit),
                       expect});
    };

    {
        std::string path = file("malformed_json");
        std::string text = R"({"asset": {"version": "2.0"}, "nodes": [ {"mesh": 0}, )";
        writeBytes(path, std::vector<uint8_t>(text.begin(), text.end()));
        out.push_back({"malformed_json", path, "invalid JSON"});
    }
    {
        std::string path = quadScene().writeGltf(file("missing_bin"));
        fs::remove(file("missing_bin", ".bin"));
        out.push_back({"missing_bin", path, "buffers[0]: "});
    }
    {
        std::string path = quadScene().writeGltf(file("short_bin"));
        truncateFile(file("short_bin", ".bin"), 8);
        out.push_back({"short_bin", path, "buffers[0]: "});
    }
    {
        std::string path = quadScene().writeGltf(
            file("data_uri_length"), GltfBuilder::Buffers::DataUri, [](Json& d) {
                d["buffers"][0]["byteLength"] = d["buffers"][0]["byteLength"].get<int>() + 4;
            });
        out.push_back({"data_uri_length", path, "buffers[0]: "});
    }
    {
        std::string path = quadScene().writeGlb(file("glb_short_bin", ".glb"), [](Json& d) {
            d["buffers"][0]["byteLength"] = d["buffers"][0]["byteLength"].get<int>() + 100;
        });
        out.push_back({"glb_short_bin", path, "buffers[0]: "});
    }
    {
        std::string path = quadScene().writeGlb(file("glb_truncated", ".glb"));
        truncateFile(path, 40);
        out.push_back({"glb_truncated", path, "invalid GLB"});
    }
    edited("buffer_view_range",
           "bufferViews[1]: ", [](Json& d) { d["bufferViews"][1]["byteLength"] = 4000; });
    edited("byte_stride",
           "bufferViews[0].byteStride: ", [](Json& d) { d["bufferViews"][0]["byteStride"] = 2; });
    edited("accessor_range", "accessors[3]: ", [](Json& d) { d["accessors"][3]["count"] = 600; });
    edited("accessor_view_range",
           "accessors[2].bufferView: ", [](Json& d) { d["accessors"][2]["bufferView"] = 17; });
    edited("position_component_type", "meshes[0].primitives[0].attributes.POSITION: ", [](Json& d) {
        d["accessors"][0]["componentType"] = 5123;
    });
    edited("position_type", "meshes[0].primitives[0].attributes.POSITION: ", [](Json& d) {
        d["accessors"][0]["type"] = "VEC2";
    });
    edited("uv_not_normalized", "meshes[0].primitives[0].attributes.TEXCOORD_0: ", [](Json& d) {
        d["accessors"][2]["componentType"] = 5121;  // UNSIGNED_BYTE without normalized
        d["accessors"][2]["count"] = 4;
    });
    edited("normal_count", "meshes[0].primitives[0].attributes.NORMAL: ", [](Json& d) {
        d["accessors"][1]["count"] = 3;
    });
    edited("position_accessor_index", "meshes[0].primitives[0].attributes.POSITION: ", [](Json& d) {
        d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 44;
    });
    edited("indices_accessor_index", "meshes[0].primitives[0].indices: ", [](Json& d) {
        d["meshes"][0]["primitives"][0]["indices"] = 44;
    });
    edited("indices_count",
           "meshes[0].primitives[0].indices: ", [](Json& d) { d["accessors"][3]["count"] = 5; });
    edited("primitive_mode", "meshes[0].primitives[0].mode: ", [](Json& d) {
        d["meshes"][0]["primitives"][0]["mode"] = 9;
    });
    {
        // A quad whose indices reach past its 4 vertices.
        FixturePrimitive q = makeQuad(vec3(0.f), vec3(1, 0, 0), vec3(0, 1, 0));
        q.indices = {0, 1, 2, 0, 2, 7};
        GltfBuilder c;
        c.addMesh(q);
        c.addPointLight(Rgb(1.f), 1.f);
        c.addNode({.mesh = 0});
        c.addNode({.light = 0});
        out.push_back({"index_range", c.writeGltf(file("index_range")),
                       "meshes[0].primitives[0].indices: index 7 >= vertex count 4"});
    }
    for (const char* kind : {"nan", "inf"}) {
        FixturePrimitive q = makeQuad(vec3(0.f), vec3(1, 0, 0), vec3(0, 1, 0));
        q.positions[2].y = std::string(kind) == "nan" ? std::nanf("") : INFINITY;
        GltfBuilder c;
        c.addMesh(q);
        c.addNode({.mesh = 0});
        std::string name = std::string(kind) + "_position";
        out.push_back({name,
                       c.writeGltf(file(name), GltfBuilder::Buffers::ExternalBin,
                                   [](Json& d) {
                                       d["accessors"][0].erase("min");
                                       d["accessors"][0].erase("max");
                                   }),
                       "meshes[0].primitives[0].attributes.POSITION: "});
    }
    {
        GltfBuilder b;
        int view = b.addBufferView(std::vector<vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
        int pos = b.addAccessor(view, gl::kFloat, 3, "VEC3");
        std::vector<uint8_t> sparseIdx = {5};  // >= count 3
        std::vector<vec3> sparseVal = {{2, 2, 2}};
        int iv = b.addBufferView(sparseIdx), vv = b.addBufferView(sparseVal);
        b.json()["accessors"][pos]["sparse"] = {
            {"count", 1},
            {"indices", {{"bufferView", iv}, {"componentType", gl::kUnsignedByte}}},
            {"values", {{"bufferView", vv}}}};
        Json prim = {{"attributes", {{"POSITION", pos}}}};
        Json mesh;
        mesh["primitives"] = Json::array({prim});
        b.json()["meshes"] = Json::array({mesh});
        b.addNode({.mesh = 0});
        out.push_back({"sparse_index", b.writeGltf(file("sparse_index")), "accessors[0].sparse"});
    }
    {
        GltfBuilder b = quadScene();
        b.useExtension("KHR_draco_mesh_compression", true);
        out.push_back({"required_extension", b.writeGltf(file("required_extension")),
                       "extensionsRequired[0]: "});
    }
    {
        GltfBuilder b;
        int cam = b.addPerspectiveCamera(0.8f);
        b.addNode({.camera = cam});
        out.push_back({"empty_scene", b.writeGltf(file("empty_scene")), "scenes[0]: "});
    }
    edited("default_scene_range", "scene: ", [](Json& d) { d["scene"] = 3; });
    edited("root_range",
           "scenes[0].nodes[3]: ", [](Json& d) { d["scenes"][0]["nodes"].push_back(42); });
    edited("child_range",
           "nodes[0].children[0]: ", [](Json& d) { d["nodes"][0]["children"] = {9}; });
    edited("mesh_range", "nodes[0].mesh: ", [](Json& d) { d["nodes"][0]["mesh"] = 5; });
    edited("material_range", "meshes[0].primitives[0].material: ", [](Json& d) {
        d["meshes"][0]["primitives"][0]["material"] = 4;
    });
    edited("camera_range", "nodes[1].camera: ", [](Json& d) { d["nodes"][1]["camera"] = 3; });
    edited("light_range", "nodes[2].extensions.KHR_lights_punctual.light: ", [](Json& d) {
        d["nodes"][2]["extensions"]["KHR_lights_punctual"]["light"] = 2;
    });
    edited("texture_range",
           "materials[0].pbrMetallicRoughness.baseColorTexture.index: ", [](Json& d) {
               d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 3}};
           });
    edited("node_cycle", "cycle", [](Json& d) {
        d["nodes"][0]["children"] = {1};
        d["nodes"][1]["children"] = {0};
    });
    edited("two_parents", "at most one parent", [](Json& d) {
        d["nodes"][1]["children"] = {0};
        d["nodes"][2]["children"] = {0};
        d["scenes"][0]["nodes"] = {1, 2};
    });
    return out;
}

std::string base64Encode(const uint8_t* data, size_t size) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((size + 2) / 3 * 4);
    for (size_t i = 0; i < size; i += 3) {
        uint32_t v = uint32_t(data[i]) << 16;
        if (i + 1 < size) v |= uint32_t(data[i + 1]) << 8;
        if (i + 2 < size) v |= data[i + 2];
        out.push_back(k[(v >> 18) & 63]);
        out.push_back(k[(v >> 12) & 63]);
        out.push_back(i + 1 < size ? k[(v >> 6) & 63] : '=');
        out.push_back(i + 2 < size ? k[v & 63] : '=');
    }
    return out;
}

std::vector<uint8_t> readBytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("cannot read " + path);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
    auto parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    if (!f) throw std::runtime_error("cannot write " + path);
}

std::string loadGltfError(const std::string& path) {
    try {
        scene::loadGltf(path);
    } catch (const LoadError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a LoadError for " << path;
    return "";
}

}  // namespace mdlc::test
