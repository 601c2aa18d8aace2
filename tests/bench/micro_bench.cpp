// Micro-benchmarks (Google Benchmark) of what a cut spends its time on: the bound kernels, and
// whole cuts against brute force on the same frame, as ns per pair (#12: a cut node should cost
// about what a brute-force pair costs). One thread (tbb::global_control), so the figures are
// per core.
//
//   build/tests/micro_bench                              # all, about half a minute
//   build/tests/micro_bench --benchmark_filter=Render    # the cut-against-brute ratios only
//
// ctest runs it as micro_bench_smoke with a few iterations of each (label unit), so that it
// keeps building and running; its figures belong in docs/benchmarks.md, never in assertions.
//
// Counters: `time_per_pair` is CPU time over pairs evaluated (a cut node is one pair; a
// brute-force pair is one gather point × light point, with its shadow ray), `pairs_per_px`
// the pairs per pixel. The bound kernels report the time per call (items_per_second: calls).

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "app/integrators.h"
#include "core/math.h"
#include "gather/gather_point.h"
#include "gather/pixel_gather.h"
#include "integrator/cut_heap.h"
#include "integrator/cut_options.h"
#include "integrator/lightcut_kernel.h"
#include "integrator/lightcuts.h"
#include "job/frame.h"
#include "job/render_job.h"
#include "light/bounds.h"
#include "light/light_tree.h"
#include "mdlc/pair_bounds.h"
#include "render/brdf.h"
#include "scene/gltf_loader.h"

namespace mdlc {
namespace {

constexpr int kInputs = 4096;  // inputs cycled through by each kernel benchmark

struct Rand {
    std::mt19937 g{12345};
    float uni(float a = 0.f, float b = 1.f) {
        return std::uniform_real_distribution<float>(a, b)(g);
    }
    vec3 unitVec() {
        const float z = uni(-1.f, 1.f), phi = uni(0.f, 2.f * kPi);
        const float r = std::sqrt(std::max(0.f, 1.f - z * z));
        return vec3(r * std::cos(phi), r * std::sin(phi), z);
    }
    Bounds3 box(float distance, float size) {
        const vec3 c = unitVec() * distance;
        const vec3 h = vec3(uni(), uni(), uni()) * size;
        return Bounds3(c - h, c + h);
    }
};

gather::GatherPoint randomGatherPoint(Rand& r) {
    gather::GatherPoint gp;
    gp.surface = true;
    gp.ns = gp.ng = r.unitVec();
    vec3 wo = r.unitVec();
    if (glm::dot(wo, gp.ns) < 0.05f) wo = glm::normalize(wo + 2.f * gp.ns);
    gp.wo = wo;
    gp.brdf = makeBrdfParams(Rgb(r.uni(), r.uni(), r.uni()), r.uni() < 0.5f ? 0.f : 1.f,
                             r.uni(0.05f, 1.f));
    return gp;
}

/// The timed loop of a kernel benchmark: call(i) for i cycling through the kInputs inputs.
template <class Call>
void cycleInputs(benchmark::State& state, Call call) {
    size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(call(i));
        i = (i + 1) % kInputs;
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_CosUpperBound(benchmark::State& state) {
    Rand r;
    std::vector<Bounds3> boxes;
    std::vector<Frame> frames;
    for (int i = 0; i < kInputs; ++i) {
        boxes.push_back(r.box(r.uni(0.5f, 10.f), r.uni(0.01f, 2.f)));
        frames.push_back(Frame::fromZ(r.unitVec()));
    }
    cycleInputs(state, [&](size_t i) { return light::cosUpperBound(boxes[i], frames[i]); });
}
BENCHMARK(BM_CosUpperBound);

void BM_ConeWiden(benchmark::State& state) {
    Rand r;
    std::vector<float> c, b, s;
    for (int i = 0; i < kInputs; ++i) {
        c.push_back(r.uni(-1.f, 1.f));
        b.push_back(r.uni(-1.f, 1.f));
        s.push_back(light::coneSine(b.back()));
    }
    cycleInputs(state, [&](size_t i) { return light::coneWiden(c[i], b[i], s[i]); });
}
BENCHMARK(BM_ConeWiden);

void BM_MaterialUpperBound(benchmark::State& state) {
    Rand r;
    std::vector<light::ShadingBoundFrame> frames;
    std::vector<Bounds3> boxes;
    for (int i = 0; i < kInputs; ++i) {
        frames.push_back(light::makeShadingBoundFrame(randomGatherPoint(r)));
        boxes.push_back(r.box(r.uni(0.5f, 10.f), r.uni(0.01f, 2.f)));
    }
    cycleInputs(state, [&](size_t i) { return light::materialUpperBound(frames[i], boxes[i]); });
}
BENCHMARK(BM_MaterialUpperBound);

void BM_MakeShadingBoundFrame(benchmark::State& state) {
    Rand r;
    std::vector<gather::GatherPoint> gps;
    for (int i = 0; i < kInputs; ++i) gps.push_back(randomGatherPoint(r));
    cycleInputs(state, [&](size_t i) { return light::makeShadingBoundFrame(gps[i]); });
}
BENCHMARK(BM_MakeShadingBoundFrame);

// The cut's bookkeeping alone (integrator::CutHeap, as the lightcut kernel uses it): cuts of 500
// refinements, each a stop test, a pop and its two children added, with keys that shrink down
// the tree as bounds do (a child's key 0.3-0.7 of its parent's). No bound, no evaluation: what
// the heap costs a refinement, against BM_RefinementFloor's work.
void BM_CutHeapRefinement(benchmark::State& state) {
    struct Entry {
        float key;
        Rgb est;
        Rgb resp;
        int32_t node;
        light::LightType type;
        integrator::Visibility vis;
        const light::LightSet* set;
        float rho;
    };
    constexpr int kRefinements = 500;
    Rand r;
    std::vector<float> ratios(4096);
    for (float& x : ratios) x = r.uni(0.3f, 0.7f);
    integrator::CutStop stop;
    stop.rule = integrator::StopRule::Variance;
    stop.maxCut = kRefinements + 1;
    stop.threshold = 0.f;  // refine to the cap
    integrator::CutHeap<Entry> heap;
    size_t i = 0;
    for (auto _ : state) {
        heap.clear();
        heap.add({1.f, Rgb(0.5f), Rgb(0.5f), 0, light::LightType::Omni,
                  integrator::Visibility::Visible, nullptr, 0.25f});
        while (!heap.done(stop)) {
            const Entry e = heap.pop();
            for (int k = 0; k < 2; ++k) {
                const float key = e.key * ratios[i++ & 4095];
                heap.add({key, e.est * 0.5f, e.resp, e.node * 2 + k, e.type, e.vis, e.set, e.rho});
            }
        }
        benchmark::DoNotOptimize(heap.estimate());
    }
    state.SetItemsProcessed(state.iterations() * kRefinements);
}
BENCHMARK(BM_CutHeapRefinement);

// ---------------------------------------------------------------------------------------------
// Whole cuts against brute force, on frames of the repository's scenes.

struct Case {
    const char* scene;  // in scenes/
    const char* method;
    int width, height, spp;
    float shutter;  // motion blur (frame intervals); 0: none
};

// The frame of a scene, built once per (scene, size, shutter) and shared by the methods, so
// that every method renders the same light points and gather points.
job::Frame& frameOf(const Case& c) {
    static std::map<std::string, std::unique_ptr<job::Frame>> frames;
    const std::string key = std::string(c.scene) + "/" + std::to_string(c.width) + "x" +
                            std::to_string(c.height) + "/" + std::to_string(c.shutter);
    auto& f = frames[key];
    if (!f) {
        const scene::SceneDesc desc = scene::loadGltf(std::string(MDLC_SCENES_DIR) + "/" + c.scene);
        job::FrameTime t;
        t.shutter = c.shutter;
        job::SceneOptions so;
        so.camera.width = c.width;
        so.camera.height = c.height;
        f = std::make_unique<job::Frame>(job::buildFrame(desc, job::poseFrame(desc, t), so));
    }
    return *f;
}

void BM_Render(benchmark::State& state, Case c) {
    job::Frame& frame = frameOf(c);
    job::RenderRequest req;
    req.method = c.method;
    req.gather.spp = c.spp;
    req.progress = false;
    uint64_t pairs = 0, pixels = 0;
    // The light trees are built by the first render (outside the timed loop).
    (void)job::renderFrame(frame, req, app::methodTable());
    for (auto _ : state) {
        const job::RenderResult r = job::renderFrame(frame, req, app::methodTable());
        pairs += r.stats.totals.pairsEvaluated;
        pixels += r.stats.pixels;
    }
    // CPU seconds per pair, printed with an SI prefix ("81.5n" is 81.5 ns).
    state.counters["time_per_pair"] = benchmark::Counter(
        static_cast<double>(pairs), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["pairs_per_px"] =
        benchmark::Counter(pixels ? static_cast<double>(pairs) / pixels : 0.0);
}

// The floor of a lightcut refinement: the work that no cut with these bounds can skip, replayed
// on the refinements that the frame's real cuts (the method's defaults) made, in their order
// (LightcutRecord::refined). A refinement bounds its two children (clusterUpperBound; a leaf is
// exact) and evaluates the representative of the child that did not inherit its parent's (one
// evaluation and at most one shadow ray: a brute-force pair's work). This loop does that and
// nothing else: no heap, no stop test, no entries, no culling. Its time per refinement over a
// brute-force pair's time (BM_Render, same frame) is the least a cut node can cost with these
// bounds in the order a cut visits its nodes; `bounds_ns` is the part of it the bounds take (the
// same loop without the evaluations, best of five passes in the set-up). `_sorted` replays each
// gather point's refinements in the order of the nodes in memory instead: what the coherence of
// brute force's sequential walk over the lights is worth.
void BM_RefinementFloor(benchmark::State& state, Case c, bool sorted) {
    job::Frame& frame = frameOf(c);
    job::RenderRequest req;
    req.method = "lightcuts";
    req.gather.spp = c.spp;
    req.progress = false;
    (void)job::renderFrame(frame, req, app::methodTable());  // builds the light trees
    const light::InstantLightSets& sets = *frame.lightTrees;
    const render::EmbreeAccel& accel = frame.scene->accel();
    // The method's own defaults, as BM_Render's lightcuts renders them.
    const integrator::CutStop stop = integrator::cutStop(
        app::methodTable().get("lightcuts").resolve({}), integrator::kLightcutsPixelFraction);
    integrator::LightcutKernel kernel(accel, sets, stop);

    struct Step {
        uint32_t gp;
        const light::LightSet* set;
        light::LightType type;
        int32_t node;
    };
    std::vector<gather::GatherPoint> gps, pixel;
    std::vector<light::ShadingBoundFrame> frames;
    std::vector<Step> steps;
    PixelCounters counters;
    integrator::LightcutRecord record;
    for (int py = 0; py < frame.camera.height; ++py)
        for (int px = 0; px < frame.camera.width; ++px) {
            gather::makeGatherPoints(*frame.scene, frame.camera, req.gather, px, py, pixel);
            for (const gather::GatherPoint& gp : pixel) {
                if (!gp.surface) continue;
                (void)kernel.cut(gp, counters, &record);
                const auto g = static_cast<uint32_t>(gps.size());
                gps.push_back(gp);
                frames.push_back(light::makeShadingBoundFrame(gp));
                const size_t first = steps.size();
                for (const integrator::LightcutRecord::Refined& r : record.refined)
                    steps.push_back({g, r.set, r.type, r.node});
                // sorted: each gather point's refinements in the order of the nodes in memory
                // instead of the cut's order (by bound): what coherence is worth.
                if (sorted)
                    std::sort(steps.begin() + static_cast<std::ptrdiff_t>(first), steps.end(),
                              [](const Step& a, const Step& b) {
                                  return std::tie(a.set, a.type, a.node) <
                                         std::tie(b.set, b.type, b.node);
                              });
            }
        }
    const auto bounds = [&](const Step& s) {
        const light::LightTree& t = s.set->forest.tree(s.type);
        const light::LightNode& n = t.nodes[s.node];
        float k = 0.f;
        for (const int32_t ch : {n.left, n.right})
            if (!t.nodes[ch].isLeaf())
                k += light::clusterUpperBound(frames[s.gp], t.nodes[ch], s.type).luminance();
        return k;
    };
    const auto evaluation = [&](const Step& s, PixelCounters& pc) {
        const light::LightTree& t = s.set->forest.tree(s.type);
        const light::LightNode& n = t.nodes[s.node];
        const int32_t fresh = t.nodes[n.left].rep == n.rep ? n.right : n.left;
        return integrator::evalVisibleResponse(gps[s.gp], *s.set->points, s.type,
                                               t.nodes[fresh].rep, accel, pc)
            .luminance();
    };
    // The bounds alone, best of five passes (reported as bounds_ns).
    double boundsNs = 1e300;
    for (int pass = 0; pass < 5; ++pass) {
        const auto t0 = std::chrono::steady_clock::now();
        float sum = 0.f;
        for (const Step& s : steps) sum += bounds(s);
        benchmark::DoNotOptimize(sum);
        const std::chrono::duration<double, std::nano> dt = std::chrono::steady_clock::now() - t0;
        boundsNs = std::min(boundsNs, dt.count() / static_cast<double>(steps.size()));
    }
    uint64_t done = 0;
    for (auto _ : state) {
        PixelCounters pc;
        float sum = 0.f;
        for (const Step& s : steps) sum += bounds(s) + evaluation(s, pc);
        benchmark::DoNotOptimize(sum);
        done += steps.size();
    }
    state.counters["time_per_refinement"] = benchmark::Counter(
        static_cast<double>(done), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["bounds_ns"] = benchmark::Counter(boundsNs);
    state.counters["refinements_per_px"] = benchmark::Counter(
        static_cast<double>(steps.size()) / (frame.camera.width * frame.camera.height));
}

// many_lights: 2,000 point and spot lights over a floor with spheres and boxes.
BENCHMARK_CAPTURE(BM_Render, many_lights_brute, Case{"many_lights.gltf", "brute", 24, 16, 1, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, many_lights_lightcuts,
                  Case{"many_lights.gltf", "lightcuts", 24, 16, 1, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RefinementFloor, many_lights_lightcuts,
                  Case{"many_lights.gltf", "lightcuts", 24, 16, 1, 0}, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RefinementFloor, many_lights_lightcuts_sorted,
                  Case{"many_lights.gltf", "lightcuts", 24, 16, 1, 0}, true)
    ->Unit(benchmark::kMillisecond);
// roulette: the spinning wheel under 2,000 static lights, 16 gather points per pixel with motion
// blur (half a frame of shutter at 24 fps, the default 8 instants).
BENCHMARK_CAPTURE(BM_Render, roulette_brute, Case{"roulette.gltf", "brute", 16, 12, 16, 0.5f})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, roulette_mdlc, Case{"roulette.gltf", "mdlc", 16, 12, 16, 0.5f})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mdlc

int main(int argc, char** argv) {
    tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
