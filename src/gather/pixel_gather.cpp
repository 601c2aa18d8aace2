#include "gather/pixel_gather.h"

#include "core/error.h"
#include "core/sampling.h"

namespace mdlc::gather {

PixelFilter parseFilter(const std::string& name) {
    if (name == "box") return PixelFilter::Box;
    if (name == "gaussian") return PixelFilter::Gaussian;
    throw Error("unknown pixel filter '" + name + "' (expected box or gaussian)");
}

const char* filterName(PixelFilter f) {
    return f == PixelFilter::Gaussian ? "gaussian" : "box";
}

namespace {
float gaussian1D(float x, float sigma, float radius) {
    auto g = [sigma](float v) { return std::exp(-v * v / (2.f * sigma * sigma)); };
    return std::max(0.f, g(x) - g(radius));
}
}  // namespace

GatherPoint traceGatherPoint(const render::RenderScene& scene, const render::Ray& ray) {
    GatherPoint gp;
    gp.time = ray.time;
    gp.instant = static_cast<uint16_t>(scene.instantOf(ray.time));
    gp.wo = -glm::normalize(ray.dir);
    if (auto hit = scene.accel().intersect(ray)) {
        render::SurfacePoint sp = scene.surfaceAt(ray, *hit);
        gp.surface = true;
        gp.position = sp.position;
        gp.ng = sp.ng;
        gp.ns = sp.ns;
        gp.wo = sp.wo;
        gp.brdf = sp.brdf;
        gp.emission = sp.emission;
        gp.mesh = hit->geomId;
        gp.material = scene.mesh(hit->geomId).material;
        gp.depth = hit->t * glm::length(ray.dir);
    } else if (const render::Environment* env = scene.environment()) {
        // A ray that escapes sees the environment (black without one).
        gp.emission = env->radiance(ray.dir);
    }
    return gp;
}

void makeGatherPoints(const render::RenderScene& scene, const render::Camera& camera,
                      const GatherOptions& opts, int px, int py, std::vector<GatherPoint>& out) {
    out.clear();
    const auto n = static_cast<uint32_t>(std::max(1, opts.spp));
    const uint64_t h = streamSeed(opts.seed, static_cast<uint64_t>(Stream::Pixel),
                                  static_cast<uint64_t>(px), static_cast<uint64_t>(py));
    const auto filmPattern = static_cast<uint32_t>(h);
    const auto lensPattern = static_cast<uint32_t>(h >> 32);
    const auto timePattern = static_cast<uint32_t>(mix64(h));
    float weightSum = 0.f;
    for (uint32_t s = 0; s < n; ++s) {
        vec2 u = cmj2D(s, n, filmPattern);
        vec2 film;
        float w = 1.f;
        if (opts.filter == PixelFilter::Box) {
            film = vec2(static_cast<float>(px), static_cast<float>(py)) + u;
        } else {
            vec2 off = (2.f * u - vec2(1.f)) * opts.filterRadius;
            film = vec2(static_cast<float>(px) + 0.5f, static_cast<float>(py) + 0.5f) + off;
            w = gaussian1D(off.x, opts.filterSigma, opts.filterRadius) *
                gaussian1D(off.y, opts.filterSigma, opts.filterRadius);
        }
        vec2 lens = cmj2D(s, n, lensPattern);
        // Shutter: the stratified time sample picks one of the scene's time instants; the ray
        // (and its shadow rays) carry that instant's time.
        const int K = scene.instants();
        const int instant =
            std::min(K - 1, static_cast<int>(stratified1D(s, n, timePattern) * float(K)));
        const float time = scene.rayTime(instant);
        render::Ray ray = camera.generateRay(film, lens, time);
        GatherPoint gp = traceGatherPoint(scene, ray);
        gp.strength = w;
        gp.instant = static_cast<uint16_t>(instant);
        weightSum += w;
        out.push_back(gp);
    }
    const float norm = weightSum > 0.f ? 1.f / weightSum : 0.f;
    for (auto& gp : out) gp.strength *= norm;
}

}  // namespace mdlc::gather
