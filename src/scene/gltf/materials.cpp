// glTF loader, materials and textures: material factors and texture references, samplers, and
// images decoded through mdlc::image as colour (sRGB -> linear) or data (linear).

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "image/image_io.h"
#include "scene/gltf/loader_internal.h"

namespace mdlc::scene::gltf_detail {

namespace fs = std::filesystem;

// --- materials and textures ------------------------------------------------------------------

/// Resolves a material's texture reference; an unreadable image drops it with a warning.
TextureRef Loader::textureRef(int texIndex, int texCoord, const std::string& path, bool srgb) {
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
            fail(tPath + ".sampler", "sampler " + std::to_string(tex.sampler) + " out of range (" +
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

Wrap Loader::wrap(int v, const std::string& path) const {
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
int Loader::image(int index, bool srgb, const std::string& usePath) {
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
            std::string full = uriToPath(im.uri);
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
                          (name == iPath ? iPath : "'" + name + "' (" + iPath + ")") + ": " + error;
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

/// Every texture, sampler and image of the file, used or not: indices in range and enum values
/// valid (an invalid wrap or magnification filter is an error, as it would be read; minFilter is
/// not used, so an invalid one warns), plus the image rules that only warn.
void Loader::checkTexturesAndImages() {
    for (size_t i = 0; i < model_.textures.size(); ++i) {
        const auto& t = model_.textures[i];
        const std::string path = at("textures", i);
        if (t.source >= 0 && static_cast<size_t>(t.source) >= model_.images.size())
            fail(path + ".source", "image " + std::to_string(t.source) + " out of range (" +
                                       count(model_.images.size(), "image") + ")");
        if (t.sampler >= 0 && static_cast<size_t>(t.sampler) >= model_.samplers.size())
            fail(path + ".sampler", "sampler " + std::to_string(t.sampler) + " out of range (" +
                                        count(model_.samplers.size(), "sampler") + ")");
    }
    for (size_t i = 0; i < model_.samplers.size(); ++i) {
        const auto& s = model_.samplers[i];
        const std::string path = at("samplers", i);
        wrap(s.wrapS, path + ".wrapS");
        wrap(s.wrapT, path + ".wrapT");
        if (s.magFilter != -1 && s.magFilter != TINYGLTF_TEXTURE_FILTER_NEAREST &&
            s.magFilter != TINYGLTF_TEXTURE_FILTER_LINEAR)
            fail(path + ".magFilter",
                 "invalid value " + std::to_string(s.magFilter) + " (expected 9728 or 9729)");
        const bool minOk = s.minFilter == -1 ||
                           (s.minFilter >= TINYGLTF_TEXTURE_FILTER_NEAREST &&
                            s.minFilter <= TINYGLTF_TEXTURE_FILTER_LINEAR) ||
                           (s.minFilter >= TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST &&
                            s.minFilter <= TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR);
        if (!minOk)
            warn(path + ".minFilter", "invalid value " + std::to_string(s.minFilter) +
                                          " (expected 9728, 9729 or 9984..9987); minification "
                                          "uses the magnification filter anyway");
    }
    for (size_t i = 0; i < model_.images.size(); ++i) {
        const auto& im = model_.images[i];
        const std::string path = at("images", i);
        if (im.bufferView >= 0) {
            size_t len = 0;
            bufferView(im.bufferView, path + ".bufferView", &len);
            if (model_.bufferViews[im.bufferView].byteStride != 0)
                warn(at("bufferViews", im.bufferView) + ".byteStride",
                     "a bufferView holding an image (" + path +
                         ") must not have a byteStride; ignored");
        }
        if (!im.mimeType.empty() && im.mimeType != "image/png" && im.mimeType != "image/jpeg")
            warn(path + ".mimeType", "'" + im.mimeType +
                                         "' is not image/png or image/jpeg; the image is "
                                         "decoded by its content");
    }
}

bool Loader::finiteAll(const std::vector<double>& v) {
    for (double d : v)
        if (!std::isfinite(d)) return false;
    return true;
}

void Loader::convertMaterials() {
    materialNeedsTangents_.assign(model_.materials.size(), false);
    for (size_t i = 0; i < model_.materials.size(); ++i) {
        const auto& m = model_.materials[i];
        const std::string path = at("materials", i);
        const std::string pbr = path + ".pbrMetallicRoughness";
        MaterialDesc d;
        d.name = m.name;
        const auto& bc = m.pbrMetallicRoughness.baseColorFactor;
        if (bc.size() != 4 || !finiteAll(bc)) fail(pbr + ".baseColorFactor", "expected 4 numbers");
        auto unit = [&](double v, const std::string& p) {
            if (!std::isfinite(v)) fail(p, "not a finite number");
            if (v < 0.0 || v > 1.0) {
                warn(p, "value " + std::to_string(v) + " outside [0, 1]; clamped");
                v = std::clamp(v, 0.0, 1.0);
            }
            return float(v);
        };
        // Factors outside [0, 1] (schema) would reflect or emit more than the model allows, or
        // negative light; clamped as the spec's range says (emission beyond 1 is what
        // KHR_materials_emissive_strength is for).
        d.baseColor = Rgb(unit(bc[0], at(pbr + ".baseColorFactor", 0)),
                          unit(bc[1], at(pbr + ".baseColorFactor", 1)),
                          unit(bc[2], at(pbr + ".baseColorFactor", 2)));
        d.baseAlpha = unit(bc[3], at(pbr + ".baseColorFactor", 3));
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
        // occlusionTexture is not used, but its reference must still be valid.
        if (const int occ = m.occlusionTexture.index;
            occ < -1 || (occ >= 0 && static_cast<size_t>(occ) >= model_.textures.size()))
            fail(path + ".occlusionTexture.index",
                 "texture " + std::to_string(occ) + " out of range (" +
                     count(model_.textures.size(), "texture") + ")");

        const auto& ef = m.emissiveFactor;
        if (ef.size() != 3 || !finiteAll(ef)) fail(path + ".emissiveFactor", "expected 3 numbers");
        d.emissive = Rgb(unit(ef[0], at(path + ".emissiveFactor", 0)),
                         unit(ef[1], at(path + ".emissiveFactor", 1)),
                         unit(ef[2], at(path + ".emissiveFactor", 2)));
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

}  // namespace mdlc::scene::gltf_detail
