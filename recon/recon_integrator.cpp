#include "recon/recon_integrator.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/fork_join.h"
#include "core/progress.h"
#include "integrator/cut_options.h"
#include "integrator/occlusion.h"
#include "integrator/render_driver.h"
#include "mdlc/mdlc_integrator.h"
#include "recon/anchors.h"

namespace mdlc::recon {

namespace {

/// A block of the grid: corners at window-relative pixels (x0, y0) .. (x1, y1), inclusive.
struct Block {
    int x0, y0, x1, y1;
    int level;  ///< 0 on the coarse grid, +1 per split
};

/// Per-thread scratch.
struct Scratch {
    std::vector<gather::GatherPoint> gps;
    md::ProductCutRecord record;
    std::unique_ptr<md::ProductCutKernel> kernel;
    std::vector<std::pair<light::LightType, int32_t>> stack;
    std::vector<md::ProductCutKernel::LightRef> start;
    CollectScratch collect;
    Bounds3 block;  ///< the surface gather points of the pixel and of its four anchors
};

/// Renders anchors and reconstructs pixels for one render.
class Reconstructor {
  public:
    Reconstructor(const integrator::RenderContext& ctx, const ReconSettings& s)
        : ctx_(ctx), s_(s), sets_(ctx.trees()), scratch_([this] {
              Scratch sc;
              sc.kernel =
                  std::make_unique<md::ProductCutKernel>(ctx_.scene.accel(), sets_, s_.mdlc);
              return sc;
          }) {
        // The boxes the moving meshes sweep over the shutter (Embree interpolates linearly
        // between their steps, so the steps' box holds every pose), padded for float error in
        // the shadow rays' origins.
        const float pad = 1e-3f * std::max(ctx.scene.bounds().diagonal(), 1e-3f);
        for (size_t i = 0; i < ctx.scene.meshCount(); ++i) {
            const render::MeshInstance& m = ctx.scene.mesh(i);
            if (!m.moving()) continue;
            Bounds3 b;
            for (const auto& step : m.stepPositions)
                for (const vec3& p : step) b.grow(p);
            for (const vec3& p : m.positions) b.grow(p);
            b.lo -= vec3(pad);
            b.hi += vec3(pad);
            movingBoxes_.push_back(b);
        }
        sceneMoves_ = !movingBoxes_.empty();
        reach_ = integrator::occlusionReach(ctx.scene.accel());
    }

    /// The anchor at display pixel (px, py): its full MDLC cut, kept.
    Anchor anchor(int px, int py) {
        Scratch& sc = scratch_.local();
        Anchor a;
        gather::makeGatherPoints(ctx_.scene, ctx_.camera, ctx_.gather, px, py, sc.gps);
        Rgb emitted(0.f);
        for (const auto& gp : sc.gps) emitted += gp.emission * gp.strength;
        a.counters.gatherPoints = sc.gps.size();
        a.color = emitted;
        a.color += sc.kernel->cut(sc.gps, emitted, ctx_.seed, px, py, a.counters, &sc.record);
        a.surface = summarise(sc.gps, ctx_.scene);
        for (const auto& gp : sc.gps)
            if (gp.surface) {
                a.instants.push_back(gp.instant);
                a.box.grow(gp.position);
            }
        std::sort(a.instants.begin(), a.instants.end());
        a.instants.erase(std::unique(a.instants.begin(), a.instants.end()), a.instants.end());
        collectNodes(sc.record, sc.kernel->gatherTree(), sc.gps, sets_, a, sc.collect);
        a.counters.method[kAnchorPixels] = 1;
        a.counters.method[kAnchorRays] = a.counters.shadowRays;
        sc.record.pairs.clear();
        sc.record.pairs.shrink_to_fit();
        return a;
    }

    /// True when the block's corner anchors disagree (the criteria of recon_integrator.h).
    bool disagree(const Anchor* c[4]) const {
        const float cosMax = std::cos(s_.normalAngle);
        float dmin = kInf, dmax = 0.f;
        for (int i = 0; i < 4; ++i) {
            const SurfaceSummary& a = c[i]->surface;
            if (a.moving || a.mixed) return true;
            for (int j = 0; j < i; ++j) {
                const SurfaceSummary& b = c[j]->surface;
                // The background at one corner but not at another.
                if ((a.surface < 0.999f) != (b.surface < 0.999f)) return true;
                if (a.surface == 0.f || b.surface == 0.f) continue;
                if (a.mesh != b.mesh || a.material != b.material) return true;
                if (glm::dot(a.normal, b.normal) < cosMax) return true;
            }
            if (a.surface > 0.f) {
                dmin = std::min(dmin, a.depth);
                dmax = std::max(dmax, a.depth);
            }
        }
        if (dmax > 0.f && dmax > (1.f + s_.depthRatio) * dmin) return true;
        // Visibility: the share of an anchor's light in nodes of its cut that another anchor
        // sees blocked all over (a shadow edge crosses the block).
        for (int i = 0; i < 4; ++i) {
            for (int j = 0; j < 4; ++j) {
                if (i == j) continue;
                float share = 0.f;
                for (const AnchorNode& n : c[i]->nodes) {
                    if (!(n.flags & AnchorNode::kAtCut) || !(n.flags & AnchorNode::kVisible))
                        continue;
                    const AnchorNode* o = c[j]->find(n.key);
                    // Below j's cut, n is blocked there when a dark node of j holds it (one
                    // j's cut culled as blocked, integrator/occlusion.h).
                    const light::LightType type = keyType(n.key);
                    if (o ? o->dark() && (o->flags & AnchorNode::kBlocked)
                          : c[j]->darkOver(type, sets_.staticSet().forest.tree(type),
                                           keyNode(n.key)))
                        share += n.irr.luminance();
                }
                if (share > s_.visibility * c[i]->total) return true;
            }
        }
        return false;
    }

    /// A reconstructed pixel of a block with corner anchors c and bilinear weights w.
    integrator::PixelResult reconstruct(int px, int py, const Anchor* c[4], const float w[4],
                                        int level, bool nearEdge) {
        Scratch& sc = scratch_.local();
        integrator::PixelResult r;
        gather::makeGatherPoints(ctx_.scene, ctx_.camera, ctx_.gather, px, py, sc.gps);
        Rgb emitted(0.f);
        for (const auto& gp : sc.gps) emitted += gp.emission * gp.strength;
        r.counters.gatherPoints = sc.gps.size();
        r.counters.method[kReconstructedPixels] = 1;
        r.values[0] = static_cast<float>(2 + level);
        if (nearEdge || ownGeometry(sc.gps, c) || (!s_.interpolate && !s_.skip)) {
            // Full MDLC: exactly what the mdlc method computes for this pixel.
            r.color = emitted;
            r.color += sc.kernel->cut(sc.gps, emitted, ctx_.seed, px, py, r.counters);
        } else {
            Rgb interpolated(0.f);
            uint64_t nodesKept = 0;
            // One mean direction per interpolated node carries a diffuse or rough lobe, not a
            // glossy one: a glossy pixel's highlight moves within a light cluster.
            bool rough = true;
            for (const auto& gp : sc.gps)
                if (gp.surface && gp.brdf.roughness < s_.minRoughness) rough = false;
            // The block's gather points: the interpolation's curvature test measures the block
            // by them, and at an instant some anchor did not see, only nodes whose shadow rays
            // no moving mesh can cross from them keep the anchors' values (unseenInstant).
            sc.block = Bounds3();
            for (const auto& gp : sc.gps)
                if (gp.surface) sc.block.grow(gp.position);
            for (int i = 0; i < 4; ++i) sc.block.grow(c[i]->box);
            const bool unseen = unseenInstant(sc.gps, c);
            walk(sc, c, w, rough && s_.interpolate, unseen ? &sc.block : nullptr, &interpolated,
                 &nodesKept, r.counters);
            const Rgb known = emitted + interpolated;
            r.color = known;
            r.color += sc.kernel->cutFrom(sc.gps, known, ctx_.seed, px, py, sc.start, r.counters);
            r.counters.cutSize += nodesKept;
        }
        r.counters.method[kReconstructedRays] = r.counters.shadowRays;
        return r;
    }

  private:
    /// True when the pixel's own gather points see what its anchors cannot speak for: a mesh
    /// none of them hit, a normal away from theirs, or moving geometry.
    bool ownGeometry(const std::vector<gather::GatherPoint>& gps, const Anchor* c[4]) const {
        const SurfaceSummary p = summarise(gps, ctx_.scene);
        if (p.moving || p.mixed) return true;
        // The background at some of its gather points but not at its anchors', or the reverse.
        for (int i = 0; i < 4; ++i)
            if ((p.surface < 0.999f) != (c[i]->surface.surface < 0.999f)) return true;
        if (p.surface == 0.f) return false;
        const float cosMax = std::cos(s_.normalAngle);
        bool meshSeen = false;
        for (int i = 0; i < 4; ++i) {
            const SurfaceSummary& a = c[i]->surface;
            if (a.surface == 0.f) continue;
            meshSeen = meshSeen || a.mesh == p.mesh;
            if (glm::dot(a.normal, p.normal) < cosMax) return true;
        }
        return !meshSeen;
    }

    /// True when geometry moves during the shutter and one of the pixel's surface gather
    /// points is at an instant that not all four anchors saw. Moving shadows may then differ
    /// from the anchors' at that instant, so the walk keeps an anchor value only for a node
    /// whose shadow rays, from anywhere in the block to anywhere in the node, no moving mesh's
    /// swept box can meet (segmentsMeetBox): its visibility, static light and static receivers
    /// are the same at every instant (docs/recon.md, "Time").
    bool unseenInstant(const std::vector<gather::GatherPoint>& gps, const Anchor* c[4]) const {
        if (!sceneMoves_) return false;
        for (const auto& gp : gps)
            if (gp.surface && !(c[0]->saw(gp.instant) && c[1]->saw(gp.instant) &&
                                c[2]->saw(gp.instant) && c[3]->saw(gp.instant)))
                return true;
        return false;
    }

    /// True when a shadow ray from a point of `paths` to a light of node `node` (for
    /// directional lights: toward its directions, as far as the scene reaches) can meet a
    /// moving mesh.
    bool movingMeshMayCross(const Bounds3& paths, light::LightType type,
                            const light::LightNode& node) const {
        const Bounds3 to = integrator::shadowTargets(paths, type, node, reach_);
        for (const Bounds3& m : movingBoxes_)
            if (segmentsMeetBox(paths, to, m)) return true;
        return false;
    }

    /// Σ_j S_j f_r(wo_j, ω̂) (n_j · ω̄) over the pixel's surface gather points: its own
    /// material, re-applied to an interpolated illumination whose directions have the mean ω̄
    /// (|ω̄| ≤ 1, ω̂ = ω̄ / |ω̄|). The cosine is taken against ω̄ itself: the mean of the
    /// cosines of the node's directions, exactly (a cosine is linear in ω). cos θ at ω̂ would
    /// overestimate it by 1/|ω̄| for a node whose directions spread: +6% on whole blocks of
    /// many_lights' rough floor at 512 px, where the corners agreed (docs/recon.md).
    static Rgb material(const std::vector<gather::GatherPoint>& gps, const vec3& mean) {
        const float len = glm::length(mean);
        if (!(len > 0.f)) return Rgb(0.f);
        const vec3 omega = mean / len;
        Rgb m(0.f);
        for (const auto& gp : gps) {
            if (!gp.surface || glm::dot(gp.ng, omega) <= 0.f) continue;
            const float cs = glm::dot(gp.ns, mean);
            if (cs <= 0.f) continue;
            m += evalBrdf(gp.brdf, gp.ns, gp.wo, omega) * (cs * gp.strength);
        }
        return m;
    }

    /// The top-down walk over the static trees: adds interpolated nodes to *interp, leaves in
    /// sc.start the nodes the pixel's own product cut starts from.
    /// paths: when set, the box of the block's gather points at an instant not all anchors
    /// saw (unseenInstant): a node a moving mesh may shadow from there is never skipped or
    /// interpolated, but refined, or evaluated at a leaf or an anchor's cut.
    void walk(Scratch& sc, const Anchor* c[4], const float w[4], bool interpolate,
              const Bounds3* paths, Rgb* interp, uint64_t* kept, PixelCounters& counters) {
        sc.start.clear();
        sc.stack.clear();
        const light::LightSet& statics = sets_.staticSet();
        for (int t = light::kNumLightTypes - 1; t >= 0; --t) {
            const auto type = static_cast<light::LightType>(t);
            const int32_t root = statics.forest.tree(type).root;
            if (root >= 0) sc.stack.push_back({type, root});
        }
        float minTotal = kInf;
        for (int i = 0; i < 4; ++i) minTotal = std::min(minTotal, c[i]->total);
        const float tol = s_.smooth * s_.mdlc.stop.threshold * minTotal;
        while (!sc.stack.empty()) {
            const auto [type, ni] = sc.stack.back();
            sc.stack.pop_back();
            const light::LightNode& node = statics.forest.tree(type).nodes[ni];
            const uint32_t key = nodeKey(type, ni);
            const AnchorNode* d[4];
            bool held = true, dark = true, visible = true, atCut = false;
            Rgb hi(0.f), lo(kInf);
            for (int i = 0; i < 4; ++i) {
                d[i] = c[i]->find(key);
                if (!d[i]) {
                    held = false;
                    break;
                }
                dark = dark && d[i]->dark();
                visible = visible && d[i]->allVisible();
                atCut = atCut || (d[i]->flags & AnchorNode::kAtCut);
                hi = Rgb(std::max(hi.r, d[i]->irr.r), std::max(hi.g, d[i]->irr.g),
                         std::max(hi.b, d[i]->irr.b));
                lo = Rgb(std::min(lo.r, d[i]->irr.r), std::min(lo.g, d[i]->irr.g),
                         std::min(lo.b, d[i]->irr.b));
            }
            if (!held) {  // the anchors know nothing of it: MDLC below it
                sc.start.push_back({type, ni});
                ++counters.method[kNodesEvaluated];
                continue;
            }
            if (paths && movingMeshMayCross(*paths, type, node)) {
                // The anchors saw it at other instants than some of the pixel's.
                if (node.isLeaf() || atCut) {
                    sc.start.push_back({type, ni});
                    ++counters.method[kNodesEvaluated];
                } else {
                    ++counters.method[kNodesRefined];
                    sc.stack.push_back({type, node.right});
                    sc.stack.push_back({type, node.left});
                }
                continue;
            }
            if (s_.skip && dark) {
                ++counters.method[kNodesSkipped];
                ++*kept;
                continue;
            }
            if (interpolate && visible && (hi - lo).luminance() <= tol &&
                interpolationError(sc.block, type, node.box, hi.luminance()) <= tol) {
                // Ẽ bilinear in the anchors' illumination. The direction: the anchors' mean
                // directions weighted by it, normalised (the anchors see the node from
                // different places: their means diverge, which is parallax, not spread at the
                // pixel), times the interpolated spread |ω̄| of the node's directions at each
                // anchor (1 when they all coincide).
                Rgb e(0.f);
                vec3 dir(0.f);
                float wsum = 0.f, spread = 0.f;
                for (int i = 0; i < 4; ++i) {
                    e += d[i]->irr * w[i];
                    const float wi = w[i] * d[i]->irr.luminance();
                    dir += d[i]->dir * wi;
                    spread += glm::length(d[i]->dir) * wi;
                    wsum += wi;
                }
                const float len = glm::length(dir);
                if (wsum > 0.f && len > 0.f) {
                    *interp += material(sc.gps, dir * (spread / (wsum * len))) * e;
                    ++counters.method[kNodesInterpolated];
                    ++*kept;
                    continue;
                }
            }
            if (node.isLeaf() || atCut || hi.luminance() <= tol) {
                sc.start.push_back({type, ni});
                ++counters.method[kNodesEvaluated];
                continue;
            }
            ++counters.method[kNodesRefined];
            sc.stack.push_back({type, node.right});
            sc.stack.push_back({type, node.left});
        }
    }

    const integrator::RenderContext& ctx_;
    const ReconSettings& s_;
    const light::InstantLightSets& sets_;
    tbb::enumerable_thread_specific<Scratch> scratch_;
    bool sceneMoves_ = false;
    std::vector<Bounds3> movingBoxes_;  ///< what each moving mesh sweeps over the shutter
    float reach_ = 1.f;                 ///< past the scene's extent (directional lights' paths)
};

}  // namespace

image::Image ReconIntegrator::render(const integrator::RenderContext& ctx,
                                     const integrator::RenderTarget& target,
                                     PixelCounters* totals) const {
    image::Image img = integrator::makeTargetImage(ctx, target);
    const image::Window& win = target.window;
    const int W = win.width(), H = win.height();
    const size_t numPixels = static_cast<size_t>(W) * H;
    // The black floor (integrator/black_level.h), probed with MDLC: anchors and fills share it.
    PixelCounters probeCounters;
    ReconSettings withFloor = s_;
    withFloor.mdlc = md::withBlackFloor(s_.mdlc, ctx, &probeCounters);
    floor_ = withFloor.mdlc.stop.floor;
    Reconstructor rec(ctx, withFloor);
    Progress progress("render", numPixels, "px", target.progress);

    // What each pixel's centre sees (mesh and material, or the background), one camera ray a
    // pixel: a pixel next to one that sees something else is on a silhouette or a material
    // edge, and is rendered with full MDLC whatever its block's corners say.
    std::vector<uint64_t> label(static_cast<size_t>(W + 2) * (H + 2));
    ForkJoin labelFj;
    tbb::parallel_for(0, H + 2, labelFj.body([&](int y) {
        for (int x = 0; x < W + 2; ++x) {
            const render::Ray ray = ctx.camera.generateRay(
                vec2(float(win.x0 + x - 1) + 0.5f, float(win.y0 + y - 1) + 0.5f), vec2(0.5f), 0.f);
            const gather::GatherPoint gp = gather::traceGatherPoint(ctx.scene, ray);
            label[static_cast<size_t>(y) * (W + 2) + x] =
                gp.surface ? (uint64_t{gp.mesh} << 32 | static_cast<uint32_t>(gp.material))
                           : ~uint64_t{0};
        }
    }));
    labelFj.join();
    auto nearEdge = [&](int x, int y) {  // window-relative
        const uint64_t l = label[static_cast<size_t>(y + 1) * (W + 2) + x + 1];
        for (int dy = 0; dy <= 2; ++dy)
            for (int dx = 0; dx <= 2; ++dx)
                if (label[static_cast<size_t>(y + dy) * (W + 2) + x + dx] != l) return true;
        return false;
    };

    // Anchors by window pixel. Only two bands of blocks hold anchors at a time: a band's
    // anchors above its last line are released once its pixels are filled.
    std::vector<std::unique_ptr<Anchor>> anchorAt(numPixels);
    PixelCounters sum;  // integer sums: the same in any order
    sum += probeCounters;
    auto store = [&](int x, int y, const integrator::PixelResult& r) {
        integrator::storePixel(img, target, win.x0 + x, win.y0 + y, r);
    };
    // Renders the anchors at the given window pixels (sorted, none rendered yet) in parallel;
    // each lands in its own slot, so the order of completion does not matter.
    auto addAnchors = [&](const std::vector<int32_t>& pixels) {
        ForkJoin fj;
        tbb::parallel_for(size_t{0}, pixels.size(), fj.body([&](size_t i) {
            const int x = pixels[i] % W, y = pixels[i] / W;
            auto a = std::make_unique<Anchor>(rec.anchor(win.x0 + x, win.y0 + y));
            integrator::PixelResult r;
            r.color = a->color;
            r.counters = a->counters;
            r.values[0] = 1.f;
            store(x, y, r);
            anchorAt[static_cast<size_t>(pixels[i])] = std::move(a);
            progress.advance(1);
        }));
        fj.join();
        for (int32_t p : pixels) sum += anchorAt[static_cast<size_t>(p)]->counters;
    };
    auto at = [&](int x, int y) { return anchorAt[static_cast<size_t>(y) * W + x].get(); };

    if (W < 2 || H < 2) {
        std::vector<int32_t> all(numPixels);
        for (size_t i = 0; i < numPixels; ++i) all[i] = static_cast<int32_t>(i);
        addAnchors(all);
    } else {
        // The coarse grid: corners every `spacing` pixels, and at the window's last row and
        // column.
        auto lines = [&](int n) {
            std::vector<int> v;
            for (int i = 0; i < n - 1; i += s_.spacing) v.push_back(i);
            v.push_back(n - 1);
            return v;
        };
        const std::vector<int> xs = lines(W), ys = lines(H);
        for (size_t band = 0; band + 1 < ys.size(); ++band) {
            std::vector<Block> blocks, leaves;
            for (size_t i = 0; i + 1 < xs.size(); ++i)
                blocks.push_back({xs[i], ys[band], xs[i + 1], ys[band + 1], 0});
            // Level by level: render the corners that are missing, then split the blocks whose
            // corners disagree.
            while (!blocks.empty()) {
                std::vector<int32_t> missing;
                for (const Block& b : blocks)
                    for (int p :
                         {b.y0 * W + b.x0, b.y0 * W + b.x1, b.y1 * W + b.x0, b.y1 * W + b.x1})
                        if (!anchorAt[static_cast<size_t>(p)]) missing.push_back(p);
                std::sort(missing.begin(), missing.end());
                missing.erase(std::unique(missing.begin(), missing.end()), missing.end());
                addAnchors(missing);
                std::vector<Block> next;
                for (const Block& b : blocks) {
                    const Anchor* c[4] = {at(b.x0, b.y0), at(b.x1, b.y0), at(b.x0, b.y1),
                                          at(b.x1, b.y1)};
                    const bool splittable = b.x1 - b.x0 > 1 || b.y1 - b.y0 > 1;
                    if (!splittable || !rec.disagree(c)) {
                        leaves.push_back(b);
                        continue;
                    }
                    const int mx = b.x1 - b.x0 > 1 ? (b.x0 + b.x1) / 2 : -1;
                    const int my = b.y1 - b.y0 > 1 ? (b.y0 + b.y1) / 2 : -1;
                    for (int sy = 0; sy < (my >= 0 ? 2 : 1); ++sy)
                        for (int sx = 0; sx < (mx >= 0 ? 2 : 1); ++sx) {
                            Block q = b;
                            q.level = b.level + 1;
                            if (mx >= 0) (sx == 0 ? q.x1 : q.x0) = mx;
                            if (my >= 0) (sy == 0 ? q.y1 : q.y0) = my;
                            next.push_back(q);
                        }
                }
                blocks = std::move(next);
            }
            // The band's pixels that are not anchors, each in one leaf block: [x0, x1) ×
            // [y0, y1), with the window's last column and row closed.
            struct Fill {
                int x, y;
                const Block* b;
            };
            std::vector<Fill> fills;
            for (const Block& b : leaves)
                for (int y = b.y0; y < b.y1 + (b.y1 == H - 1 ? 1 : 0); ++y)
                    for (int x = b.x0; x < b.x1 + (b.x1 == W - 1 ? 1 : 0); ++x)
                        if (!at(x, y)) fills.push_back({x, y, &b});
            std::vector<PixelCounters> counters(fills.size());
            ForkJoin fj;
            tbb::parallel_for(size_t{0}, fills.size(), fj.body([&](size_t i) {
                const Fill& f = fills[i];
                const Block& b = *f.b;
                const Anchor* c[4] = {at(b.x0, b.y0), at(b.x1, b.y0), at(b.x0, b.y1),
                                      at(b.x1, b.y1)};
                const float u = static_cast<float>(f.x - b.x0) / static_cast<float>(b.x1 - b.x0);
                const float v = static_cast<float>(f.y - b.y0) / static_cast<float>(b.y1 - b.y0);
                const float w[4] = {(1 - u) * (1 - v), u * (1 - v), (1 - u) * v, u * v};
                const integrator::PixelResult r =
                    rec.reconstruct(win.x0 + f.x, win.y0 + f.y, c, w, b.level, nearEdge(f.x, f.y));
                store(f.x, f.y, r);
                counters[i] = r.counters;
                progress.advance(1);
            }));
            fj.join();
            for (const PixelCounters& c : counters) sum += c;
            // Anchors above the band's last line serve no later band.
            for (size_t p = 0; p < static_cast<size_t>(ys[band + 1]) * W; ++p) anchorAt[p].reset();
        }
    }
    progress.finish();
    *totals += sum;
    last_ = sum;
    return img;
}

std::unique_ptr<integrator::PixelWorker> ReconIntegrator::makeWorker(
    const integrator::RenderContext& ctx) const {
    // Pixel by pixel, reconstruction cuts have no neighbours: every pixel is an anchor.
    return md::MdlcIntegrator(s_.mdlc).makeWorker(ctx);
}

nlohmann::json ReconIntegrator::settings() const {
    integrator::CutStop stop = s_.mdlc.stop;
    stop.floor = floor_;
    nlohmann::json j = integrator::cutSettings(stop);
    j["recon_spacing"] = s_.spacing;
    j["recon_normal_angle_deg"] = s_.normalAngle * 180.0 / static_cast<double>(kPi);
    j["recon_depth_ratio"] = s_.depthRatio;
    j["recon_visibility"] = s_.visibility;
    j["recon_smooth"] = s_.smooth;
    j["recon_min_roughness"] = s_.minRoughness;
    j["recon_interpolate"] = s_.interpolate;
    j["recon_skip"] = s_.skip;
    return j;
}

std::vector<std::string> ReconIntegrator::summaryLines() const {
    const auto& m = last_.method;
    const double anchors = static_cast<double>(m[kAnchorPixels]);
    const double filled = static_cast<double>(m[kReconstructedPixels]);
    const double all = std::max(1.0, anchors + filled);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "  recon: %.0f anchors (%.1f%% of %.0f px, spacing %d); shadow rays/px: "
                  "anchors %.1f, reconstructed %.1f; nodes skipped %llu, interpolated %llu, "
                  "evaluated %llu, refined %llu",
                  anchors, 100.0 * anchors / all, all, s_.spacing,
                  anchors > 0 ? static_cast<double>(m[kAnchorRays]) / anchors : 0.0,
                  filled > 0 ? static_cast<double>(m[kReconstructedRays]) / filled : 0.0,
                  static_cast<unsigned long long>(m[kNodesSkipped]),
                  static_cast<unsigned long long>(m[kNodesInterpolated]),
                  static_cast<unsigned long long>(m[kNodesEvaluated]),
                  static_cast<unsigned long long>(m[kNodesRefined]));
    integrator::CutStop stop = s_.mdlc.stop;
    stop.floor = floor_;
    return {integrator::cutSummaryLine(stop), buf};
}

integrator::MethodInfo reconMethod() {
    using integrator::OptionSpec;
    integrator::MethodInfo m;
    m.name = "recon";
    m.description =
        "Reconstruction cuts over MDLC: full cuts at anchor pixels of a refined grid, the pixels "
        "between them reconstructed from their anchors' cuts";
    m.options = integrator::cutOptions(md::kMdlcMaxCut, "per pixel", true);
    OptionSpec spacing = OptionSpec::integer(
        "recon-spacing", "reconstruction cuts: pixels between anchors of the coarse grid", 8, 2,
        1024);
    spacing.powerOfTwo = true;
    m.options.push_back(spacing);
    m.options.push_back(
        OptionSpec::real("recon-normal-angle",
                         "reconstruction cuts: split a block whose anchors' normals differ "
                         "by more than this, degrees",
                         30.0, 0.0, 180.0));
    m.options.push_back(
        OptionSpec::real("recon-depth-ratio",
                         "reconstruction cuts: split a block whose anchors' depths differ by "
                         "more than this fraction",
                         0.2, 0.0, 100.0));
    m.options.push_back(
        OptionSpec::real("recon-visibility",
                         "reconstruction cuts: split a block when this share of an anchor's "
                         "light is blocked at another anchor",
                         0.1, 0.0, 1.0));
    m.options.push_back(
        OptionSpec::real("recon-smooth",
                         "reconstruction cuts: a node is interpolated when its anchors differ by "
                         "at most this fraction of threshold x their total",
                         0.04, 0.0, 1.0));
    m.options.push_back(OptionSpec::real(
        "recon-min-roughness",
        "reconstruction cuts: interpolate only in pixels whose gather points are all at least "
        "this rough (glossy highlights move within a light cluster)",
        0.5, 0.0, 1.0));
    m.options.push_back(OptionSpec::choice("recon-interpolate",
                                           "reconstruction cuts: interpolate smooth nodes (off: "
                                           "a test hook)",
                                           "on", {"on", "off"}));
    m.options.push_back(OptionSpec::choice("recon-skip",
                                           "reconstruction cuts: skip nodes dark at every anchor "
                                           "(off: a test hook)",
                                           "on", {"on", "off"}));
    m.counters = {
        {"anchor_pixels", "pixels rendered with a full MDLC cut on the anchor grid"},
        {"reconstructed_pixels", "pixels reconstructed from their block's anchors"},
        {"anchor_rays", "shadow rays of the anchor pixels"},
        {"reconstructed_rays", "shadow rays of the reconstructed pixels"},
        {"nodes_skipped", "light nodes dark at every anchor, skipped"},
        {"nodes_interpolated", "light nodes interpolated from the anchors, no ray"},
        {"nodes_evaluated", "light nodes left to the pixel's own product cut"},
        {"nodes_refined", "light nodes refined by the reconstruction walk"},
    };
    m.aovs = {{"anchor",
               "1 on anchor pixels; elsewhere 2 + the subdivision level of the pixel's block",
               [](const integrator::PixelResult& r) { return r.values[0]; }}};
    m.needs.lightTrees = true;
    m.make = [](const integrator::MethodOptions& o) {
        ReconSettings s;
        s.mdlc = md::MdlcSettings{integrator::cutStop(o, md::kMdlcPixelFraction)};
        s.spacing = static_cast<int>(o.integer("recon-spacing"));
        s.normalAngle =
            static_cast<float>(o.real("recon-normal-angle") * static_cast<double>(kPi) / 180.0);
        s.depthRatio = static_cast<float>(o.real("recon-depth-ratio"));
        s.visibility = static_cast<float>(o.real("recon-visibility"));
        s.smooth = static_cast<float>(o.real("recon-smooth"));
        s.minRoughness = static_cast<float>(o.real("recon-min-roughness"));
        s.interpolate = o.word("recon-interpolate") == "on";
        s.skip = o.word("recon-skip") == "on";
        return std::make_unique<ReconIntegrator>(s);
    };
    return m;
}

}  // namespace mdlc::recon
