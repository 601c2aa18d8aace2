#include "light/light_points.h"

#include "core/sampling.h"
#include "light/environment_lights.h"
#include "light/vpl.h"
#include "render/render_scene.h"

namespace mdlc::light {

namespace {

void addPunctual(const render::PunctualLight& pl, LightPoints& out) {
    const uint16_t instant = pl.instant < 0 ? kAllInstants : static_cast<uint16_t>(pl.instant);
    switch (pl.type) {
        case scene::PunctualType::Point: {
            OmniLight o;
            o.position = pl.position;
            o.intensity = pl.intensity;
            o.range = pl.range;
            o.instant = instant;
            out.omni.push_back(o);
            break;
        }
        case scene::PunctualType::Spot: {
            OrientedLight o;
            o.position = pl.position;
            o.direction = pl.direction;
            o.intensity = pl.intensity;
            o.range = pl.range;
            o.profile = Profile::Spot;
            // KHR_lights_punctual's recommended smooth falloff between the cones.
            o.spotScale = 1.f / std::max(0.001f, pl.cosInner - pl.cosOuter);
            o.spotOffset = -pl.cosOuter * o.spotScale;
            o.instant = instant;
            out.oriented.push_back(o);
            break;
        }
        case scene::PunctualType::Directional: {
            DirectionalLight d;
            d.direction = pl.direction;
            d.irradiance = pl.intensity;
            d.instant = instant;
            out.directional.push_back(d);
            break;
        }
    }
}

/// Emissive triangles -> oriented light points (defined below).
void addAreaLights(const render::RenderScene& scene, const LightPointOptions& opts,
                   LightPoints& out);

}  // namespace

LightPoints makeLightPoints(const render::RenderScene& scene, const LightPointOptions& opts) {
    LightPoints out;
    for (const auto& pl : scene.punctualLights()) addPunctual(pl, out);
    addAreaLights(scene, opts, out);
    if (scene.environment() && opts.envSamples > 0)
        makeEnvironmentLights(*scene.environment(), opts.envSamples, out.directional);
    // Indirect light last: the VPLs are traced from all the direct light points above.
    if (opts.indirect > 0) addVirtualPointLights(scene, opts, out);
    return out;
}

namespace {
void addAreaLights(const render::RenderScene& scene, const LightPointOptions& opts,
                   LightPoints& out) {
    const auto& tris = scene.emissiveTriangles();
    if (tris.empty() || opts.areaSamples <= 0) return;
    double total = 0.0;
    for (const auto& t : tris) total += t.power.luminance();
    if (!(total > 0.0)) return;

    // Systematic sampling along the cumulative power: sample m sits at (u0 + m) / N · Φ.
    // Triangle k receives the samples falling in its interval; its expected count is
    // e_k = N·Φ_k/Φ, and every sample carries Φ/N, so E[power from k] = Φ_k exactly.
    const auto n = static_cast<uint32_t>(opts.areaSamples);
    Rng rng(streamSeed(opts.seed, static_cast<uint64_t>(Stream::AreaLights)));
    const double u0 = rng.uniform();
    double cumBefore = 0.0;
    uint32_t next = 0;  // index m of the next systematic sample
    for (size_t k = 0; k < tris.size() && next < n; ++k) {
        const auto& tri = tris[k];
        double e = tri.power.luminance() / total * n;  // expected count
        // The last triangle closes the interval at N, so rounding never drops a sample.
        double cumAfter = k + 1 == tris.size() ? n + 1.0 : cumBefore + e;
        uint32_t first = next;
        while (next < n && u0 + next < cumAfter) ++next;
        uint32_t count = next - first;
        cumBefore = cumAfter;
        if (count == 0) continue;
        const auto& mesh = scene.mesh(tri.mesh);
        const bool twoSided = scene.materials()[mesh.material].doubleSided;
        // Intensity of one sample of a Lambertian emitter: its flux is π·I (per side), and it
        // must carry Φ_side/e_k = π·Le·A/e_k, hence I = Le(x)·A/e_k.
        const float share = static_cast<float>(tri.area / e);
        const auto pattern = static_cast<uint32_t>(streamSeed(opts.seed, 0xA5EA, k));
        for (uint32_t j = 0; j < count; ++j) {
            vec2 b = squareToTriangle(cmj2D(j, count, pattern));
            vec3 p, nrm;
            scene.pointOn(tri.mesh, tri.prim, b.x, b.y, &p, &nrm, tri.instant);
            Rgb le = scene.emissionAt(tri.mesh, tri.prim, b.x, b.y);
            if (le.isBlack()) continue;
            OrientedLight o;
            o.position = p;
            o.direction = nrm;
            o.intensity = le * share;
            o.profile = Profile::Cosine;
            o.instant = tri.instant < 0 ? kAllInstants : static_cast<uint16_t>(tri.instant);
            out.oriented.push_back(o);
            if (twoSided) {
                o.direction = -nrm;
                out.oriented.push_back(o);
            }
        }
    }
}

}  // namespace

}  // namespace mdlc::light
