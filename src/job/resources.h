#pragma once
// Refusing a render that cannot fit in memory before it allocates: an estimate of the bytes a
// job needs, by part, against the memory this process may use (core/memory.h).
//
// The estimate counts what grows with the request, not the fixed costs (the program, the scene
// as loaded, Embree's BVH over static geometry):
//   image      window pixels x (R, G, B + AOVs) x 4 B, four times (the render and the
//              writers' copies), plus 24 B a pixel for the preview (measured: 72 B a pixel for
//              R, G, B with --png); recon adds 16 B a pixel (its edge labels and anchor slots)
//   gather     per worker thread, one pixel's gather points (--spp) and the gather tree over
//              them
//   lights     every light point (punctual, --area-samples, --env-samples, --indirect x
//              --indirect-depth VPLs; a moving light once per time instant) and, for the
//              methods that build light trees, the tree nodes and the build's scratch
// Before the scene is loaded the light counts are the options' budgets, the image size the one
// given (a side left to the camera's aspect ratio counts as the other side, 512 when neither is
// given) and moving lights are counted once: a lower bound, so that nothing that could fit is
// refused. renderFrame checks again with the frame's real camera and light points, before the
// light trees and the image are made.

#include <cstdint>
#include <string>
#include <vector>

#include "integrator/method.h"
#include "job/render_job.h"

namespace mdlc::job {

struct MemoryEstimate {
    struct Part {
        std::string what;  ///< "image", "gather points", "light points and trees"
        double bytes = 0;
    };
    std::vector<Part> parts;
    double total() const;
    /// "image 12 GiB + gather points 1.2 MiB + light points and trees 300 GiB".
    std::string describe() const;
};

/// What the estimate needs to know of the frame; unset fields come from the options.
struct FrameSize {
    int width = 0, height = 0;  ///< the camera's image (0: from the options)
    int64_t lightPoints = -1;   ///< the frame's light points (-1: the options' budgets)
};

/// The estimate for the request in `o` with `threads` workers (0: TBB's current limit).
MemoryEstimate estimateMemory(const RenderOptions& o, const integrator::MethodTable& methods,
                              int threads, const FrameSize& frame = {});

/// Throws mdlc::Error "not enough memory for this render: it needs 310 GiB (image ..., ...),
/// this machine has 24 GiB" when the estimate exceeds usableMemoryBytes(). The message names
/// the options that drive the largest part.
void checkMemory(const RenderOptions& o, const integrator::MethodTable& methods, int threads,
                 const FrameSize& frame = {});

}  // namespace mdlc::job
