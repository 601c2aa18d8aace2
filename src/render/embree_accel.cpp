#include "render/embree_accel.h"

#include <embree3/rtcore.h>

#include <mutex>
#include <string>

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

/// Marks geometry id `id` in `opaque` (ids whose triangles block every ray crossing them: no
/// alpha test, one time step).
void markOpaque(std::vector<uint8_t>& opaque, uint32_t id, bool isOpaque) {
    if (opaque.size() <= id) opaque.resize(id + 1u, 0);
    opaque[id] = isOpaque ? 1 : 0;
}

/// The corners of triangle primId of geometry geomId of `scene` (a static mesh: time step 0).
std::array<vec3, 3> triangleOf(RTCScene scene, uint32_t geomId, uint32_t primId) {
    RTCGeometry g = rtcGetGeometry(scene, geomId);
    const auto* v =
        static_cast<const float*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_VERTEX, 0));
    const auto* idx =
        static_cast<const uint32_t*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_INDEX, 0));
    std::array<vec3, 3> t;
    for (int k = 0; k < 3; ++k) {
        const uint32_t i = idx[3 * primId + static_cast<uint32_t>(k)];
        t[static_cast<size_t>(k)] = vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    }
    return t;
}

}  // namespace

struct EmbreeMeshSet::Impl {
    std::shared_ptr<detail::EmbreeDevice> device = detail::EmbreeDevice::get();
    RTCScene scene = newScene(device->device);
    std::vector<uint8_t> opaque;                         // by geometry id: markOpaque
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

std::optional<std::array<vec3, 3>> EmbreeAccel::opaqueBlocker(const Ray& ray) const {
    const RTCRayHit rh = closestHit(impl_->scene, ray);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    RTCScene scene = impl_->scene;
    const std::vector<uint8_t>* opaque = &impl_->opaque;
    if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {  // a mesh of an instanced set
        scene = nullptr;
        for (size_t i = 0; i < impl_->sets.size(); ++i)
            if (impl_->setInstanceIds[i] == rh.hit.instID[0]) {
                scene = impl_->sets[i]->impl_->scene;
                opaque = &impl_->sets[i]->impl_->opaque;
            }
        if (!scene) return std::nullopt;
    }
    if (rh.hit.geomID >= opaque->size() || !(*opaque)[rh.hit.geomID]) return std::nullopt;
    return triangleOf(scene, rh.hit.geomID, rh.hit.primID);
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
