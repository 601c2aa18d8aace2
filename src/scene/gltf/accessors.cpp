// glTF loader, buffers and accessors: every bufferView and accessor is validated (index,
// type, bounds, stride, sparse storage) before a byte of it is read, then decoded.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "scene/gltf/loader_internal.h"

namespace mdlc::scene::gltf_detail {
namespace {

// Accessors without a bufferView are all zeros (plus sparse values) and cost memory without any
// bytes in the file backing them; cap them so a forged count cannot exhaust memory.
constexpr size_t kMaxZeroAccessorElements = size_t(1) << 26;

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

}  // namespace

/// Bytes of a validated bufferView. refPath names the property that holds the index.
const unsigned char* Loader::bufferView(int index, const std::string& refPath, size_t* length) {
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

const tinygltf::Accessor& Loader::accessorRef(int index, const std::string& refPath) {
    if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size())
        fail(refPath, "accessor " + std::to_string(index) + " out of range (" +
                          count(model_.accessors.size(), "accessor") + ")");
    return model_.accessors[index];
}

/// Validates accessor `index` (type, bounds, sparse storage) and locates its elements.
AccessorLayout Loader::layout(int index, const std::string& refPath) {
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
        acc.type != TINYGLTF_TYPE_VEC3 && acc.type != TINYGLTF_TYPE_VEC4 &&
        !(acc.type == TINYGLTF_TYPE_MAT4 &&
          acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT))  // MAT4: no column padding
        fail(path + ".type", std::string("type ") + typeName(acc.type) + " is not supported here");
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
                           at("bufferViews", acc.bufferView) + " has " + std::to_string(viewLen));
        }
        L.data = view + acc.byteOffset;
    }
    if (acc.sparse.isSparse) checkSparse(acc, path, elemBytes);
    return L;
}

void Loader::checkSparse(const tinygltf::Accessor& acc, const std::string& path, size_t elemBytes) {
    const auto& sp = acc.sparse;
    const std::string sPath = path + ".sparse";
    if (sp.count < 1 || static_cast<size_t>(sp.count) > acc.count)
        fail(sPath + ".count",
             "must be in [1, " + std::to_string(acc.count) + "], got " + std::to_string(sp.count));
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
                        std::to_string(offset) + " need " + std::to_string(need) + " bytes but " +
                        at("bufferViews", view) + " has " + std::to_string(len));
    };
    checkRange(sp.indices.bufferView, sp.indices.byteOffset, ib, sPath + ".indices");
    checkRange(sp.values.bufferView, sp.values.byteOffset, elemBytes, sPath + ".values");
}

/// All components of a validated accessor, sparse substitution applied, as T.
template <class T>
std::vector<T> Loader::decode(const AccessorLayout& L, int index) {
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
            bufferView(sp.indices.bufferView, sPath + ".bufferView", &len) + sp.indices.byteOffset;
        const unsigned char* vp =
            bufferView(sp.values.bufferView, at("accessors", index) + ".sparse.values.bufferView",
                       &len) +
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
                out[e * nc + c] =
                    static_cast<T>(readComponent(vp + size_t(k) * elemBytes + c * L.componentBytes,
                                                 L.componentType, L.normalized));
        }
    }
    return out;
}

/// Checks that accessor `index` (referenced at path) has `type` and one of the rules'
/// component types.
const tinygltf::Accessor& Loader::checkAccessorType(int index, const std::string& path, int type,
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
std::vector<float> Loader::readAttribute(int index, const std::string& path, int type,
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

template std::vector<float> Loader::decode<float>(const AccessorLayout&, int);
template std::vector<uint32_t> Loader::decode<uint32_t>(const AccessorLayout&, int);

}  // namespace mdlc::scene::gltf_detail
