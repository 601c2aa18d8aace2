#include "light/vpl.h"

#include <limits>
#include <string>

#include <tbb/parallel_for.h>

#include "core/cancel.h"
#include "core/fork_join.h"
#include "core/log.h"
#include "core/sampling.h"
#include "render/render_scene.h"

namespace mdlc::light {

namespace {

enum class SourceKind : uint8_t { Omni, Cosine, Spot, Directional };

/// One direct light point as a source of light paths.
struct Source {
    SourceKind kind;
    uint32_t index;  ///< into the type's array of `lights`
    Rgb power;       ///< emitted flux Φ_k (range window ignored)
    float weight;    ///< luminance of power: the CDF's measure
};

/// Restriction of the spot profile P(c) = clamp(c·s + o, 0, 1)² to the cosines c in [-1, 1]:
/// a quadratic ramp on [a, b] (P from (a·s + o)² to (b·s + o)²) then P = 1 on [b1, 1].
struct SpotShape {
    float s = 1.f, o = 0.f;
    float a = 1.f, b = 1.f;                             ///< ramp interval
    float rampMass = 0.f;                               ///< ∫_a^b P dc
    float flatLo = 1.f;                                 ///< start of the P = 1 interval (1 = empty)
    float flatMass = 0.f;                               ///< 1 − flatLo
    float mass() const { return rampMass + flatMass; }  ///< ∫_{-1}^{1} P dc
};

SpotShape spotShape(const OrientedLight& l) {
    SpotShape sh;
    sh.s = l.spotScale;
    sh.o = l.spotOffset;
    if (!(sh.s > 0.f)) return sh;                             // degenerate: no emission
    const float c0 = -sh.o / sh.s, c1 = (1.f - sh.o) / sh.s;  // P = 0 at c0, P = 1 at c1
    sh.a = std::clamp(c0, -1.f, 1.f);
    sh.b = std::clamp(c1, -1.f, 1.f);
    const double xa = sh.a * sh.s + sh.o, xb = sh.b * sh.s + sh.o;
    sh.rampMass = static_cast<float>((xb * xb * xb - xa * xa * xa) / (3.0 * sh.s));
    sh.flatLo = sh.b;
    sh.flatMass = 1.f - sh.b;
    return sh;
}

/// Cosine c ∈ [-1, 1] distributed ∝ P(c) (u uniform in [0, 1)).
float sampleSpotCosine(const SpotShape& sh, float u) {
    const float pRamp = sh.rampMass / sh.mass();
    if (u < pRamp) {
        u /= pRamp;
        // x = c·s + o has density ∝ x² on [xa, xb]: x³ is uniform.
        const float xa = sh.a * sh.s + sh.o, xb = sh.b * sh.s + sh.o;
        const float x3 = xa * xa * xa + u * (xb * xb * xb - xa * xa * xa);
        return std::clamp((std::cbrt(x3) - sh.o) / sh.s, sh.a, sh.b);
    }
    u = (u - pRamp) / std::max(1e-30f, 1.f - pRamp);
    return std::min(1.f, sh.flatLo + std::min(u, 1.f) * sh.flatMass);
}

/// Unit vector at polar cosine c (about axis) and azimuth 2π·v.
vec3 aroundAxis(const vec3& axis, float c, float v) {
    const float sn = std::sqrt(std::max(0.f, 1.f - c * c));
    const float phi = 2.f * kPi * v;
    return Frame::fromZ(axis).toWorld(vec3(sn * std::cos(phi), sn * std::sin(phi), c));
}

/// Diffuse albedo of the glTF model at normal incidence of the Fresnel term: ρ_d =
/// (1 − metallic)·(1 − F0)·baseColor (F0 = 0.04; the angular (1 − F) variation is ignored).
Rgb diffuseAlbedo(const BrdfParams& b) {
    return b.baseColor * ((1.f - b.metallic) * (1.f - kDielectricF0));
}

}  // namespace

void addVirtualPointLights(const render::RenderScene& scene, const LightPointOptions& opts,
                           LightPoints& lights) {
    if (opts.indirect <= 0 || opts.indirectDepth <= 0) return;

    // ---- Sources: every direct light point, with its emitted flux. --------------------------
    std::vector<Source> sources;
    for (uint32_t i = 0; i < lights.omni.size(); ++i)
        sources.push_back({SourceKind::Omni, i, lights.omni[i].intensity * (4.f * kPi), 0.f});
    std::vector<SpotShape> spotShapes(lights.oriented.size());
    for (uint32_t i = 0; i < lights.oriented.size(); ++i) {
        const OrientedLight& l = lights.oriented[i];
        if (l.clampDist2 > 0.f) continue;  // already a VPL: not an emitter
        if (l.profile == Profile::Cosine) {
            sources.push_back({SourceKind::Cosine, i, l.intensity * kPi, 0.f});
        } else {
            spotShapes[i] = spotShape(l);
            // Φ = I ∫ P dω = 2π I ∫_{-1}^{1} P(c) dc
            sources.push_back(
                {SourceKind::Spot, i, l.intensity * (2.f * kPi * spotShapes[i].mass()), 0.f});
        }
    }
    const Bounds3& box = scene.bounds();
    const vec3 center = box.center();
    const float radius = 0.5f * box.diagonal();  // bounding sphere of the box
    const float diskArea = kPi * radius * radius;
    for (uint32_t i = 0; i < lights.directional.size(); ++i)
        sources.push_back(
            {SourceKind::Directional, i, lights.directional[i].irradiance * diskArea, 0.f});
    // Sources without power never get a path (the CDF's last interval absorbs rounding, and a
    // path there would carry Φ_k/0).
    double total = 0.0;
    for (auto& s : sources) {
        s.weight = s.power.isFinite() ? std::max(0.f, s.power.luminance()) : 0.f;
        total += s.weight;
    }
    std::erase_if(sources, [](const Source& s) { return !(s.weight > 0.f); });
    if (!(total > 0.0)) {
        log::info("indirect: no emitted power, no virtual point lights");
        return;
    }

    // ---- Path starts: systematic sampling along the cumulative power (as addAreaLights). ------
    // Path m sits at (u0 + m)/N · Φ; source k receives the e_k = N·Φ_k/Φ (expected) paths that
    // fall in its interval, each carrying Φ_k/e_k, so the expected flux from k is Φ_k exactly.
    const auto n = static_cast<uint32_t>(opts.indirect);
    struct PathStart {
        uint32_t source, j, count;  ///< j-th of the count paths of its source
    };
    std::vector<PathStart> starts;
    starts.reserve(n);
    {
        Rng rng(
            streamSeed(opts.seed, static_cast<uint64_t>(Stream::Indirect), 0xC0F, 0xFFFFFFFFull));
        const double u0 = rng.uniform();
        double cumBefore = 0.0;
        uint32_t next = 0;
        for (uint32_t k = 0; k < sources.size() && next < n; ++k) {
            const double e = sources[k].weight / total * n;
            const double cumAfter = k + 1 == sources.size() ? n + 1.0 : cumBefore + e;
            const uint32_t first = next;
            while (next < n && u0 + next < cumAfter) ++next;
            cumBefore = cumAfter;
            for (uint32_t j = first; j < next; ++j) starts.push_back({k, j - first, next - first});
        }
    }

    // A clamp of 0 (--indirect-clamp 0) still flags the VPLs (clampDist2 > 0): the smallest
    // normal float, which clamps nothing.
    const float clampDist2 =
        std::max(std::numeric_limits<float>::min(),
                 opts.indirectClamp * box.diagonal() * opts.indirectClamp * box.diagonal());
    const int depth = opts.indirectDepth;
    const auto& accel = scene.accel();

    // ---- Trace: path m appends its (at most `depth`) VPLs to out. ----------------------------
    auto tracePath = [&](uint32_t m, std::vector<OrientedLight>& out) {
        const PathStart& ps = starts[m];
        const Source& src = sources[ps.source];
        const double e = src.weight / total * n;  // expected paths of this source
        Rgb power = src.power * static_cast<float>(1.0 / e);
        // Stratified over the paths of one source (2D: direction, or disk position).
        const auto pattern = static_cast<uint32_t>(
            streamSeed(opts.seed, static_cast<uint64_t>(Stream::Indirect), ps.source, 1));
        const vec2 u = cmj2D(ps.j, ps.count, pattern);
        Rng rng(streamSeed(opts.seed, static_cast<uint64_t>(Stream::Indirect), m));

        render::Ray ray;
        float range = 0.f;  // glTF range window, applied at the first hit
        switch (src.kind) {
            case SourceKind::Omni: {
                const OmniLight& l = lights.omni[src.index];
                ray.org = l.position;
                ray.dir = aroundAxis(vec3(0.f, 0.f, 1.f), 1.f - 2.f * u.x, u.y);
                range = l.range;
                break;
            }
            case SourceKind::Cosine: {
                const OrientedLight& l = lights.oriented[src.index];
                ray.dir = aroundAxis(l.direction, std::sqrt(1.f - u.x), u.y);
                // Area samples lie on their emitter: start off its surface.
                ray.org = render::offsetRayOrigin(l.position, l.direction, l.direction);
                range = l.range;
                break;
            }
            case SourceKind::Spot: {
                const OrientedLight& l = lights.oriented[src.index];
                ray.org = l.position;
                ray.dir =
                    aroundAxis(l.direction, sampleSpotCosine(spotShapes[src.index], u.x), u.y);
                range = l.range;
                break;
            }
            case SourceKind::Directional: {
                const DirectionalLight& l = lights.directional[src.index];
                // A point on the bounding disk perpendicular to the direction, upstream of
                // the scene: every ray that can reach the scene crosses the disk.
                const Frame f = Frame::fromZ(l.direction);
                const float r = radius * std::sqrt(u.x), phi = 2.f * kPi * u.y;
                ray.org = center - l.direction * (1.01f * radius + 1e-3f) +
                          f.t * (r * std::cos(phi)) + f.b * (r * std::sin(phi));
                ray.dir = l.direction;
                break;
            }
        }
        ray.tnear = 0.f;
        ray.tfar = kInf;
        // A moving light's copy at instant k leaves VPLs of instant k, traced in that pose;
        // static lights leave static VPLs, traced at shutter open.
        uint16_t instant = kAllInstants;
        switch (src.kind) {
            case SourceKind::Omni:
                instant = lights.omni[src.index].instant;
                break;
            case SourceKind::Cosine:
            case SourceKind::Spot:
                instant = lights.oriented[src.index].instant;
                break;
            case SourceKind::Directional:
                instant = lights.directional[src.index].instant;
                break;
        }
        ray.time = instant == kAllInstants ? 0.f : scene.rayTime(instant);

        for (int bounce = 0; bounce < depth; ++bounce) {
            const auto hit = accel.intersect(ray);
            if (!hit) break;
            const render::SurfacePoint sp = scene.surfaceAt(ray, *hit);
            if (bounce == 0 && range > 0.f) {
                const float d = hit->t * glm::length(ray.dir);
                power *= rangeWindow(d * d, range);
                if (power.isBlack()) break;
            }
            const Rgb rho = diffuseAlbedo(sp.brdf);
            if (rho.isBlack()) break;  // nothing reflects diffusely: the path ends here
            // The VPL: the path's flux, reflected diffusely, re-emitted as a cosine light of
            // intensity Φ·ρ/π (its flux is π·I = Φ·ρ) from the side the path arrived on.
            OrientedLight v;
            v.position = render::offsetRayOrigin(sp.position, sp.ng, sp.ng);
            v.direction = sp.ns;
            v.intensity = power * rho * kInvPi;
            v.profile = Profile::Cosine;
            v.clampDist2 = clampDist2;
            v.instant = instant;
            out.push_back(v);
            power *= rho;
            if (bounce + 1 == depth) break;
            // Next bounce: cosine-distributed about the shading normal; the weight
            // f·cos/pdf = (ρ/π)·cos/(cos/π) = ρ was applied above.
            const float ux = rng.uniform(), uy = rng.uniform();
            const vec3 wi = aroundAxis(sp.ns, std::sqrt(1.f - ux), uy);
            if (glm::dot(wi, sp.ng) <= 0.f)
                break;  // below the geometric surface (shading
                        // normal tilted): the path is lost
            ray.org = render::offsetRayOrigin(sp.position, sp.ng, wi);
            ray.dir = wi;
            ray.tnear = 0.f;
            ray.tfar = kInf;
        }
    };
    // Fixed chunks of consecutive paths, each with its own output, concatenated in chunk order:
    // the result is the same for any thread count or scheduling.
    constexpr uint32_t kChunk = 256;
    const auto numPaths = static_cast<uint32_t>(starts.size());
    const uint32_t numChunks = (numPaths + kChunk - 1) / kChunk;
    std::vector<std::vector<OrientedLight>> chunks(numChunks);
    ForkJoin fj;
    tbb::parallel_for(uint32_t(0), numChunks, fj.body([&](uint32_t c) {
        throwIfCancelled();  // a chunk is 256 paths
        auto& out = chunks[c];
        out.reserve(kChunk);
        const uint32_t end = std::min(numPaths, (c + 1) * kChunk);
        for (uint32_t m = c * kChunk; m < end; ++m) tracePath(m, out);
    }));
    fj.join();
    size_t total_made = 0;
    for (const auto& ch : chunks) total_made += ch.size();
    lights.oriented.reserve(lights.oriented.size() + total_made);
    for (const auto& ch : chunks)
        lights.oriented.insert(lights.oriented.end(), ch.begin(), ch.end());

    log::info("indirect: " + std::to_string(starts.size()) + " light paths (depth " +
              std::to_string(depth) + ") -> " + std::to_string(total_made) +
              " virtual point lights, clamp distance " +
              std::to_string(opts.indirectClamp * box.diagonal()));
}

}  // namespace mdlc::light
