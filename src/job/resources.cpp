#include "job/resources.h"

#include <tbb/global_control.h>

#include <algorithm>

#include "core/error.h"
#include "core/memory.h"
#include "gather/gather_point.h"
#include "light/light_points.h"
#include "light/light_tree.h"

namespace mdlc::job {

namespace {

// A gather tree node (mdlc/gather_tree.h, a layer above this one, so not sizeof'd here): a box,
// three direction cones with their frames and the members' material bounds, ~300 B. A tree over
// N points has 2N - 1 nodes, and the build keeps an index and a position per point.
constexpr double kGatherNodeBytes = 320;
constexpr double kGatherIndexBytes = 16;

// A light tree over N lights: 2N - 1 nodes (light::LightNode), a leaf position and a descent
// range per node, and the build's scratch (clusters, the k-d tree, the per-instant split),
// ~200 B a light. Measured: cornell_area at 64 x 64 with --area-samples 1000000 peaks at
// 552 MB resident against 140 MB with 256: ~410 B a light point, all told.
constexpr double kTreeScratchBytes = 200;
constexpr double kTreeIndexBytes = 12;

// Recon: an edge label per pixel (8 B) and an anchor slot per pixel (8 B).
constexpr double kReconBytesPerPixel = 16;

}  // namespace

double MemoryEstimate::total() const {
    double t = 0;
    for (const Part& p : parts) t += p.bytes;
    return t;
}

std::string MemoryEstimate::describe() const {
    std::string s;
    for (const Part& p : parts)
        if (p.bytes > 0) s += (s.empty() ? "" : " + ") + p.what + " " + formatBytes(p.bytes);
    return s;
}

MemoryEstimate estimateMemory(const RenderOptions& o, const integrator::MethodTable& methods,
                              int threads, const FrameSize& frame) {
    const integrator::MethodInfo& m = methods.get(o.render.method);
    const render::CameraOptions& c = o.scene.camera;
    double w = frame.width > 0 ? frame.width : c.width;
    double h = frame.height > 0 ? frame.height : c.height;
    if (w <= 0 && h <= 0) w = h = 512;
    if (w <= 0) w = h;
    if (h <= 0) h = w;
    double pixels = w * h;
    if (o.render.window)
        pixels = std::min(pixels, static_cast<double>(o.render.window->width()) *
                                      static_cast<double>(o.render.window->height()));
    const double channels = 3.0 + static_cast<double>(o.render.aovs.size());

    MemoryEstimate e;
    // The render's float channels and the copies the writers make of them (the EXR writer's
    // buffer, the preview's display transform and its 8-bit image through OpenImageIO).
    // Measured: brute force at 2048 x 2048 with --png peaks ~300 MB above a tiny render's
    // resident size, 72 B a pixel for R, G, B.
    double image = pixels * (channels * 4.0 * 4.0 + 24.0);
    if (m.name == "recon") image += pixels * kReconBytesPerPixel;
    e.parts.push_back({"image", image});

    const double workers = threads > 0 ? threads
                                       : static_cast<double>(tbb::global_control::active_value(
                                             tbb::global_control::max_allowed_parallelism));
    const double spp = o.render.gather.spp;
    e.parts.push_back({"gather points", workers * spp *
                                            (sizeof(gather::GatherPoint) + 2.0 * kGatherNodeBytes +
                                             kGatherIndexBytes)});

    const light::LightPointOptions& l = o.scene.lights;
    double lights = frame.lightPoints >= 0
                        ? static_cast<double>(frame.lightPoints)
                        : static_cast<double>(l.areaSamples) +
                              (o.scene.env.file.empty() ? 0.0 : double(l.envSamples)) +
                              static_cast<double>(l.indirect) * l.indirectDepth;
    double perLight = sizeof(light::OrientedLight);
    if (m.needs.lightTrees)
        perLight += 2.0 * (sizeof(light::LightNode) + kTreeIndexBytes) + kTreeScratchBytes;
    e.parts.push_back(
        {m.needs.lightTrees ? "light points and trees" : "light points", lights * perLight});
    return e;
}

void checkMemory(const RenderOptions& o, const integrator::MethodTable& methods, int threads,
                 const FrameSize& frame) {
    const MemoryEstimate e = estimateMemory(o, methods, threads, frame);
    std::string source;
    const double usable = static_cast<double>(usableMemoryBytes(&source));
    if (usable <= 0 || e.total() <= usable) return;
    // The part that drives the request, and the options behind it.
    const MemoryEstimate::Part* big = &e.parts.front();
    for (const auto& p : e.parts)
        if (p.bytes > big->bytes) big = &p;
    const std::string options = big->what == "image"           ? "--width, --height, --aov"
                                : big->what == "gather points" ? "--spp, --threads"
                                                               : "--area-samples, --env-samples, "
                                                                 "--indirect, --indirect-depth";
    throw Error("not enough memory for this render: it needs " + formatBytes(e.total()) + " (" +
                e.describe() + "), " + source + " " + formatBytes(usable) + "; lower " + options);
}

}  // namespace mdlc::job
