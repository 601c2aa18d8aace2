#include "render/embree_accel.h"

#include <embree3/rtcore.h>

#include <mutex>
#include <string>
#include <unordered_map>

#include "core/error.h"
#include "core/log.h"

namespace mdlc::render {

namespace {

void deviceError(void*, RTCError code, const char* str) {
    log::error(std::string("embree: error ") + std::to_string(static_cast<int>(code)) + ": " +
               (str ? str : ""));
}

/// Filter callback shared by intersect and occluded: rejects hits the alpha test calls holes.
void alphaFilter(const RTCFilterFunctionNArguments* args) {
    const auto* test = static_cast<const AlphaTest*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        uint32_t prim = RTCHitN_primID(args->hit, args->N, i);
        float u = RTCHitN_u(args->hit, args->N, i);
        float v = RTCHitN_v(args->hit, args->N, i);
        if (!(*test)(prim, u, v)) args->valid[i] = 0;
    }
}

RTCRay toRtc(const Ray& r) {
    RTCRay x;
    x.org_x = r.org.x;
    x.org_y = r.org.y;
    x.org_z = r.org.z;
    x.dir_x = r.dir.x;
    x.dir_y = r.dir.y;
    x.dir_z = r.dir.z;
    x.tnear = r.tnear;
    x.tfar = r.tfar;
    x.time = r.time;
    x.mask = 0xFFFFFFFFu;
    x.id = 0;
    x.flags = 0;
    return x;
}

}  // namespace

/// One Embree device for the process: scenes can include one another (EmbreeMeshSet) only
/// within a device, and creating a device per scene costs start-up time for every frame.
struct detail::EmbreeDevice {
    RTCDevice device = nullptr;
    EmbreeDevice() {
        device = rtcNewDevice(nullptr);
        if (!device)
            throw Error("embree: cannot create device (error " +
                        std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
        rtcSetDeviceErrorFunction(device, deviceError, nullptr);
    }
    ~EmbreeDevice() { rtcReleaseDevice(device); }

    /// The live device, or a new one when none is alive (it dies with its last scene).
    static std::shared_ptr<EmbreeDevice> get() {
        static std::mutex mutex;
        static std::weak_ptr<EmbreeDevice> live;
        std::lock_guard<std::mutex> lock(mutex);
        std::shared_ptr<EmbreeDevice> d = live.lock();
        if (!d) live = d = std::make_shared<EmbreeDevice>();
        return d;
    }
};

namespace {

/// A new scene with the flags every mdlc scene uses.
RTCScene newScene(RTCDevice device) {
    RTCScene scene = rtcNewScene(device);
    // Robust mode: watertight traversal, so shadow rays cannot leak through shared edges.
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    return scene;
}

/// Attaches a triangle mesh with one vertex array per time step under `id`; alpha (kept alive
/// by the caller) filters its hits.
void attachMesh(RTCDevice device, RTCScene scene, uint32_t id,
                const std::vector<std::span<const vec3>>& positionsPerStep,
                std::span<const uint32_t> indices, const AlphaTest* alpha) {
    MDLC_CHECK(!positionsPerStep.empty(), "mesh without vertices");
    MDLC_CHECK(indices.size() % 3 == 0, "index count not a multiple of 3");
    const size_t nv = positionsPerStep[0].size();
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const auto steps = static_cast<unsigned>(positionsPerStep.size());
    rtcSetGeometryTimeStepCount(geom, steps);
    for (unsigned s = 0; s < steps; ++s) {
        MDLC_CHECK(positionsPerStep[s].size() == nv, "time steps differ in vertex count");
        // Embree may read 16 bytes from the last float3; it allocates the padding itself when
        // we let it own the buffer (rtcSetNewGeometryBuffer).
        auto* dst = static_cast<float*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, s, RTC_FORMAT_FLOAT3, sizeof(float) * 3, nv));
        for (size_t i = 0; i < nv; ++i) {
            dst[3 * i + 0] = positionsPerStep[s][i].x;
            dst[3 * i + 1] = positionsPerStep[s][i].y;
            dst[3 * i + 2] = positionsPerStep[s][i].z;
        }
    }
    auto* idx = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                sizeof(uint32_t) * 3, indices.size() / 3));
    for (size_t i = 0; i < indices.size(); ++i) idx[i] = indices[i];
    if (alpha) {
        rtcSetGeometryUserData(geom, const_cast<AlphaTest*>(alpha));
        rtcSetGeometryIntersectFilterFunction(geom, alphaFilter);
        rtcSetGeometryOccludedFilterFunction(geom, alphaFilter);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene, geom, id);
    rtcReleaseGeometry(geom);
}

/// Keeps an alpha test at a stable address (Embree's user data) in `tests`; null when unset.
const AlphaTest* keepAlpha(std::vector<std::unique_ptr<AlphaTest>>& tests, AlphaTest alpha) {
    if (!alpha) return nullptr;
    tests.push_back(std::make_unique<AlphaTest>(std::move(alpha)));
    return tests.back().get();
}

void keepQuads(std::vector<std::vector<uint64_t>>& quads, uint32_t id, std::span<const vec3> pos,
               std::span<const uint32_t> idx);

/// Marks geometry id `id` in `opaque` (ids whose triangles block every ray crossing them: no
/// alpha test, one time step).
void markOpaque(std::vector<uint8_t>& opaque, uint32_t id, bool isOpaque) {
    if (opaque.size() <= id) opaque.resize(id + 1u, 0);
    opaque[id] = isOpaque ? 1 : 0;
}

/// Per triangle of an opaque mesh, the neighbour (sharing an edge's two vertices) it makes a
/// convex flat quad with: (vertex << 2) | k, the neighbour's vertex across the triangle's edge
/// k (from corner k to corner k + 1), or kNoQuad. Occlusion culling proves a cluster blocked
/// behind one convex polygon, so a flat quad (a wall, a floor, a box's face, the usual two
/// triangles of a glTF plane) proves what neither of its triangles can alone. Cost: about
/// 0.3 µs a triangle at build (0.2 s for a floor of 720k triangles, whose glTF load takes 0.75 s),
/// 8 bytes a triangle kept.
constexpr uint64_t kNoQuad = ~uint64_t(0);

std::vector<uint64_t> quadPartners(std::span<const vec3> pos, std::span<const uint32_t> idx) {
    // Neighbours by shared vertex indices: the two triangles of a flat quad share their normals
    // and texture coordinates, so exporters keep their diagonal's vertices shared (a hash of
    // positions would also join seams, at 0.4 µs a triangle in all).
    const size_t nt = idx.size() / 3;
    // Edge (by its vertices) -> the triangles on it; a third one makes it non-manifold (-2).
    std::unordered_map<uint64_t, std::pair<int64_t, int64_t>> edges;
    edges.reserve(idx.size());
    auto edgeKey = [](uint32_t a, uint32_t b) {
        return (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    };
    for (size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) {
            auto [it, fresh] = edges.emplace(edgeKey(idx[3 * t + k], idx[3 * t + (k + 1) % 3]),
                                             std::pair<int64_t, int64_t>(int64_t(t), -1));
            if (!fresh) it->second.second = it->second.second == -1 ? int64_t(t) : -2;
        }
    std::vector<uint64_t> out(nt, kNoQuad);
    using d3 = glm::dvec3;
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t* c = &idx[3 * t];
        const d3 p0(pos[c[0]]), p1(pos[c[1]]), p2(pos[c[2]]);
        d3 n = glm::cross(p1 - p0, p2 - p0);
        const double len = glm::length(n);
        if (!(len > 0.0)) continue;
        n /= len;
        double best = 0.0;
        for (int k = 0; k < 3; ++k) {
            const auto& on = edges.at(edgeKey(c[k], c[(k + 1) % 3]));
            if (on.second < 0) continue;  // a border or non-manifold edge
            const int64_t u = on.first == int64_t(t) ? on.second : on.first;
            const uint32_t* cu = &idx[3 * static_cast<size_t>(u)];
            // The neighbour's corner off the shared edge.
            int far = -1;
            for (int j = 0; j < 3; ++j)
                if (cu[j] != c[k] && cu[j] != c[(k + 1) % 3]) far = j;
            if (far < 0) continue;
            const d3 a(pos[c[k]]), b(pos[c[(k + 1) % 3]]), o(pos[c[(k + 2) % 3]]), q(pos[cu[far]]);
            const double edge = glm::length(b - a);
            if (!(edge > best)) continue;
            // Flat (to 1e-4 of the edge: the culling test allows for what is left, math.h) and
            // convex: q and o strictly on opposite sides of the edge, a and b of the diagonal o-q.
            if (std::abs(glm::dot(n, q - a)) > 1e-4 * edge) continue;
            if (!(glm::dot(glm::cross(b - a, q - a), n) < 0.0)) continue;
            if (!(glm::dot(glm::cross(q - o, a - o), n) * glm::dot(glm::cross(q - o, b - o), n) <
                  0.0))
                continue;
            best = edge;
            out[t] = (uint64_t(cu[far]) << 2) | uint64_t(k);
        }
    }
    return out;
}

void keepQuads(std::vector<std::vector<uint64_t>>& quads, uint32_t id, std::span<const vec3> pos,
               std::span<const uint32_t> idx) {
    if (quads.size() <= id) quads.resize(id + 1u);
    quads[id] = quadPartners(pos, idx);
}

/// The blocker of triangle primId of geometry geomId of `scene` (a static mesh: time step 0):
/// its quad when `quads` names one (quadPartners), else the triangle.
BlockerPolygon blockerOf(RTCScene scene, uint32_t geomId, uint32_t primId,
                         const std::vector<uint64_t>& quads) {
    RTCGeometry g = rtcGetGeometry(scene, geomId);
    const auto* v =
        static_cast<const float*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_VERTEX, 0));
    const auto* idx =
        static_cast<const uint32_t*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_INDEX, 0));
    auto at = [&](uint32_t i) { return vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]); };
    BlockerPolygon b;
    const uint32_t* c = &idx[3 * primId];
    const uint64_t q = primId < quads.size() ? quads[primId] : kNoQuad;
    if (q == kNoQuad) {
        for (int k = 0; k < 3; ++k) b.v[k] = at(c[k]);
        b.count = 3;
        return b;
    }
    // Edge k from corner k to k + 1, the neighbour's corner across it: (c_k, q, c_k+1, c_k+2)
    // is counter-clockwise, with the neighbour as (v0, v1, v2) and the triangle as (v0, v2, v3).
    const int k = static_cast<int>(q & 3u);
    b.v[0] = at(c[k]);
    b.v[1] = at(static_cast<uint32_t>(q >> 2));
    b.v[2] = at(c[(k + 1) % 3]);
    b.v[3] = at(c[(k + 2) % 3]);
    b.count = 4;
    return b;
}

}  // namespace

struct EmbreeMeshSet::Impl {
    std::shared_ptr<detail::EmbreeDevice> device = detail::EmbreeDevice::get();
    RTCScene scene = newScene(device->device);
    std::vector<uint8_t> opaque;                         // by geometry id: markOpaque
    std::vector<std::vector<uint64_t>> quads;            // by geometry id: quadPartners
    std::vector<std::unique_ptr<AlphaTest>> alphaTests;  // stable addresses for user data
    size_t count = 0;
    bool committed = false;
};

EmbreeMeshSet::EmbreeMeshSet() : impl_(std::make_unique<Impl>()) {}

EmbreeMeshSet::~EmbreeMeshSet() {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
}

void EmbreeMeshSet::addMesh(uint32_t id, std::span<const vec3> positions,
                            std::span<const uint32_t> indices, AlphaTest alpha) {
    MDLC_CHECK(!impl_->committed, "addMesh after commit");
    markOpaque(impl_->opaque, id, !alpha);
    if (!alpha) keepQuads(impl_->quads, id, positions, indices);
    attachMesh(impl_->device->device, impl_->scene, id, {positions}, indices,
               keepAlpha(impl_->alphaTests, std::move(alpha)));
    ++impl_->count;
}

void EmbreeMeshSet::commit() {
    rtcCommitScene(impl_->scene);
    impl_->committed = true;
}

size_t EmbreeMeshSet::size() const {
    return impl_->count;
}

struct EmbreeAccel::Impl {
    std::shared_ptr<detail::EmbreeDevice> device = detail::EmbreeDevice::get();
    RTCScene scene = newScene(device->device);
    std::vector<std::unique_ptr<AlphaTest>> alphaTests;      // stable addresses for user data
    std::vector<std::shared_ptr<const EmbreeMeshSet>> sets;  // instanced: kept alive
    std::vector<uint32_t> setInstanceIds;                    // sets[i]'s instance id
    std::vector<uint8_t> opaque;                             // by geometry id: markOpaque
    std::vector<std::vector<uint64_t>> quads;                // by geometry id: quadPartners
    bool committed = false;
};

EmbreeAccel::EmbreeAccel() : impl_(std::make_unique<Impl>()) {}

EmbreeAccel::~EmbreeAccel() {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
}

void EmbreeAccel::addMesh(uint32_t id, const std::vector<std::span<const vec3>>& positionsPerStep,
                          std::span<const uint32_t> indices, AlphaTest alpha) {
    MDLC_CHECK(!impl_->committed, "addMesh after commit");
    markOpaque(impl_->opaque, id, !alpha && positionsPerStep.size() == 1);
    if (!alpha && positionsPerStep.size() == 1)
        keepQuads(impl_->quads, id, positionsPerStep[0], indices);
    attachMesh(impl_->device->device, impl_->scene, id, positionsPerStep, indices,
               keepAlpha(impl_->alphaTests, std::move(alpha)));
}

void EmbreeAccel::addMeshSet(std::shared_ptr<const EmbreeMeshSet> set, uint32_t instanceId) {
    MDLC_CHECK(!impl_->committed, "addMeshSet after commit");
    MDLC_CHECK(set && set->impl_->committed, "addMeshSet: the set is not committed");
    MDLC_CHECK(set->impl_->device == impl_->device, "addMeshSet: the set has another device");
    RTCGeometry inst = rtcNewGeometry(impl_->device->device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, set->impl_->scene);
    rtcSetGeometryTimeStepCount(inst, 1);
    // The identity: a set's meshes are in world space already. Embree transforms the ray by it,
    // which in floating point is exact (x·1 + y·0 + z·0 + 0 = x), so hits are unchanged.
    const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcCommitGeometry(inst);
    rtcAttachGeometryByID(impl_->scene, inst, instanceId);
    rtcReleaseGeometry(inst);
    impl_->sets.push_back(std::move(set));
    impl_->setInstanceIds.push_back(instanceId);
}

namespace {
/// The closest hit along `ray` in `scene` (geomID RTC_INVALID_GEOMETRY_ID: none).
RTCRayHit closestHit(RTCScene scene, const Ray& ray) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray = toRtc(ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    return rh;
}
}  // namespace

void EmbreeAccel::commit() {
    rtcCommitScene(impl_->scene);
    impl_->committed = true;
}

std::optional<Hit> EmbreeAccel::intersect(const Ray& ray) const {
    const RTCRayHit rh = closestHit(impl_->scene, ray);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    Hit h;
    h.t = rh.ray.tfar;
    h.u = rh.hit.u;
    h.v = rh.hit.v;
    h.geomId = rh.hit.geomID;
    h.primId = rh.hit.primID;
    h.ng = vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    return h;
}

std::optional<BlockerPolygon> EmbreeAccel::opaqueBlocker(const Ray& ray) const {
    const RTCRayHit rh = closestHit(impl_->scene, ray);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    RTCScene scene = impl_->scene;
    const std::vector<uint8_t>* opaque = &impl_->opaque;
    const std::vector<std::vector<uint64_t>>* quads = &impl_->quads;
    if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {  // a mesh of an instanced set
        scene = nullptr;
        for (size_t i = 0; i < impl_->sets.size(); ++i)
            if (impl_->setInstanceIds[i] == rh.hit.instID[0]) {
                scene = impl_->sets[i]->impl_->scene;
                opaque = &impl_->sets[i]->impl_->opaque;
                quads = &impl_->sets[i]->impl_->quads;
            }
        if (!scene) return std::nullopt;
    }
    if (rh.hit.geomID >= opaque->size() || !(*opaque)[rh.hit.geomID]) return std::nullopt;
    static const std::vector<uint64_t> none;
    return blockerOf(scene, rh.hit.geomID, rh.hit.primID,
                     rh.hit.geomID < quads->size() ? (*quads)[rh.hit.geomID] : none);
}

bool EmbreeAccel::occluded(const Ray& ray) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r = toRtc(ray);
    rtcOccluded1(impl_->scene, &ctx, &r);
    return r.tfar < 0.f;  // Embree sets tfar = -inf on a hit
}

Bounds3 EmbreeAccel::bounds() const {
    RTCBounds b;
    rtcGetSceneBounds(impl_->scene, &b);
    if (b.lower_x > b.upper_x) return {};
    return Bounds3(vec3(b.lower_x, b.lower_y, b.lower_z), vec3(b.upper_x, b.upper_y, b.upper_z));
}

namespace {
/// Offset scale: the hit point's rounding error grows with |p| (Embree computes t in float), so
/// a fixed relative epsilon with an absolute floor keeps the origin on the correct side.
float offsetScale(const vec3& p) {
    float m = std::max(std::max(std::abs(p.x), std::abs(p.y)), std::abs(p.z));
    return 1e-4f * std::max(1.f, m);
}
}  // namespace

vec3 offsetRayOrigin(const vec3& p, const vec3& ng, const vec3& dir) {
    float len = glm::length(ng);
    if (!(len > 0.f)) return p;
    vec3 n = ng / len;
    float side = glm::dot(n, dir) >= 0.f ? 1.f : -1.f;
    return p + n * (side * offsetScale(p));
}

Ray shadowRayTo(const vec3& p, const vec3& ng, const vec3& target, float time) {
    Ray r;
    r.org = offsetRayOrigin(p, ng, target - p);
    r.dir = target - r.org;
    float len = glm::length(r.dir);
    r.tnear = 0.f;
    // Stop short of the target by the same epsilon, so an emitter's own surface is not a hit.
    r.tfar = len > 0.f ? std::max(0.f, 1.f - offsetScale(target) / len) : 0.f;
    r.time = time;
    return r;
}

Ray shadowRayToward(const vec3& p, const vec3& ng, const vec3& dir, float time) {
    Ray r;
    r.org = offsetRayOrigin(p, ng, dir);
    r.dir = dir;
    r.tnear = 0.f;
    r.tfar = kInf;
    r.time = time;
    return r;
}

}  // namespace mdlc::render
