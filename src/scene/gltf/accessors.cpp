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

/// Bytes of one element, with the column padding of MAT2/MAT3 of 1- or 2-byte components (spec
/// 3.6.2.4: every matrix column starts on a 4-byte boundary).
size_t elementSize(int type, int componentBytes) {
    const size_t c = static_cast<size_t>(componentBytes);
    switch (type) {
        case TINYGLTF_TYPE_MAT2:
            return 2 * ((2 * c + 3) & ~size_t(3));
        case TINYGLTF_TYPE_MAT3:
            return 3 * ((3 * c + 3) & ~size_t(3));
        default: {
            const int n = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(type));
            return n > 0 ? c * static_cast<size_t>(n) : 0;
        }
    }
}

}  // namespace

/// Every bufferView and accessor of the file, used or not, against its buffer and view (so a
/// scene whose declared data exceed the file is refused even where it is never read), plus the
/// rules that only warn: alignment, a stride beyond the view, normalized floats. O(number of
/// views and accessors); the per-element checks are done once, where an accessor is decoded.
void Loader::checkBuffersAndAccessors() {
    for (size_t i = 0; i < model_.bufferViews.size(); ++i) {
        const std::string path = at("bufferViews", i);
        size_t len = 0;
        bufferView(static_cast<int>(i), path, &len);
        const auto& bv = model_.bufferViews[i];
        if (bv.byteStride > bv.byteLength)
            warn(path + ".byteStride", "byteStride " + std::to_string(bv.byteStride) +
                                           " is greater than byteLength " +
                                           std::to_string(bv.byteLength));
    }
    for (size_t i = 0; i < model_.accessors.size(); ++i) {
        const auto& acc = model_.accessors[i];
        const std::string path = at("accessors", i);
        const int cb = componentSize(acc.componentType);
        if (cb == 0)
            fail(path + ".componentType", "invalid value " + std::to_string(acc.componentType) +
                                              " (expected 5120, 5121, 5122, 5123, 5125 or 5126)");
        const size_t elem = elementSize(acc.type, cb);
        if (elem == 0) fail(path + ".type", "invalid accessor type");
        if (acc.count == 0) fail(path + ".count", "must be at least 1");
        if (acc.normalized && (acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                               acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
            warn(path + ".normalized", std::string("only (UNSIGNED_)BYTE and (UNSIGNED_)SHORT "
                                                   "accessors can be normalized; ignored for ") +
                                           componentTypeName(acc.componentType));
        if (acc.bufferView < 0) {
            if (acc.byteOffset != 0)
                warn(path + ".byteOffset", "byteOffset without a bufferView; ignored");
            if (acc.count > kMaxZeroAccessorElements)
                fail(path + ".count", "count " + std::to_string(acc.count) +
                                          " is too large for an accessor without a bufferView");
        } else {
            size_t viewLen = 0;
            bufferView(acc.bufferView, path + ".bufferView", &viewLen);
            const auto& bv = model_.bufferViews[acc.bufferView];
            const size_t stride = bv.byteStride ? bv.byteStride : elem;
            if (stride < elem)
                fail(path, "element size " + std::to_string(elem) + " exceeds " +
                               at("bufferViews", acc.bufferView) + ".byteStride " +
                               std::to_string(stride));
            const bool fits = acc.byteOffset <= viewLen && elem <= viewLen - acc.byteOffset &&
                              (acc.count - 1) <= (viewLen - acc.byteOffset - elem) / stride;
            if (!fits) {
                const unsigned __int128 need =
                    static_cast<unsigned __int128>(acc.count - 1) * stride + acc.byteOffset + elem;
                fail(path, "byteOffset " + std::to_string(acc.byteOffset) + " + " +
                               std::to_string(acc.count) + " elements of stride " +
                               std::to_string(stride) + " need " +
                               (need > std::numeric_limits<uint64_t>::max()
                                    ? std::string("more than 2^64")
                                    : std::to_string(static_cast<uint64_t>(need))) +
                               " bytes but " + at("bufferViews", acc.bufferView) + " has " +
                               std::to_string(viewLen));
            }
            // Misaligned data read correctly here (memcpy) but not by a GPU.
            if (acc.byteOffset % cb || (bv.byteOffset + acc.byteOffset) % cb)
                warn(path + ".byteOffset",
                     "the data (byteOffset " + std::to_string(acc.byteOffset) + " in " +
                         at("bufferViews", acc.bufferView) + " at byteOffset " +
                         std::to_string(bv.byteOffset) + ") is not aligned to its " +
                         std::to_string(cb) + "-byte components");
        }
        if (acc.sparse.isSparse) checkSparse(acc, path, elem);
    }
}

/// Spec 3.6.2.4: only vertex attributes may have a byteStride; indices, animation keys,
/// inverse bind matrices (and images) are tightly packed, and other readers read them so. A
/// stride equal to the element size changes nothing (warning); any other would make this
/// loader read different data than the file means (error).
void Loader::checkUnstrided(int accessor, const std::string& refPath, const std::string& use) {
    const auto& acc = accessorRef(accessor, refPath);
    if (acc.bufferView < 0 || static_cast<size_t>(acc.bufferView) >= model_.bufferViews.size())
        return;  // layout() reports the bufferView
    const auto& bv = model_.bufferViews[acc.bufferView];
    if (bv.byteStride == 0) return;
    const size_t elem = elementSize(acc.type, componentSize(acc.componentType));
    const std::string msg = "byteStride " + std::to_string(bv.byteStride) + " on a bufferView of " +
                            use + " (" + refPath + ", accessor " + std::to_string(accessor) +
                            "); only vertex attributes may be strided";
    if (bv.byteStride == elem)
        warn(at("bufferViews", acc.bufferView) + ".byteStride", msg);
    else
        fail(at("bufferViews", acc.bufferView) + ".byteStride", msg);
}

/// accessor.min / max against the decoded values (spec: they must bound every element). This
/// loader does not use them, so a mismatch is a warning; the tolerance absorbs exporters that
/// print the bounds with fewer digits than the float32 values have.
void Loader::checkBounds(const tinygltf::Accessor& acc, int index, const std::vector<float>& v,
                         const std::string& path) {
    if (!boundsChecked_.insert(index).second) return;  // once per accessor
    const size_t nc = v.size() / acc.count;
    auto tol = [](double b) { return 1e-4 * (1.0 + std::abs(b)); };
    size_t outside = 0;
    for (size_t c = 0; c < nc; ++c) {
        const bool hasMin = acc.minValues.size() == nc, hasMax = acc.maxValues.size() == nc;
        if (!hasMin && !hasMax) break;
        for (size_t e = 0; e < acc.count; ++e) {
            const double x = v[e * nc + c];
            if ((hasMin && x < acc.minValues[c] - tol(acc.minValues[c])) ||
                (hasMax && x > acc.maxValues[c] + tol(acc.maxValues[c])))
                ++outside;
        }
    }
    if (outside)
        warn(at("accessors", index), std::to_string(outside) +
                                         " components lie outside the accessor's declared min/max "
                                         "(read through " +
                                         path + "); the bounds are not used");
}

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
    checkBounds(acc, index, v, path);
    return v;
}

template std::vector<float> Loader::decode<float>(const AccessorLayout&, int);
template std::vector<uint32_t> Loader::decode<uint32_t>(const AccessorLayout&, int);

}  // namespace mdlc::scene::gltf_detail
