#pragma once
// The batch renderer: a range of frames of one scene, in one process.
//
// The scene is loaded once (by the caller). Each frame is posed; the parts of the job::Frame
// are rebuilt only when the nodes that feed them move, compared through the frames' poses
// (FramePoses, at the frame time, the shutter's instants and the Embree steps):
//
//   render scene   any mesh or punctual light node moved, a skinned mesh's joint moved, or
//                  a node's morph weights changed; the static meshes (not animated, not
//                  moving) are then shared with the previous frame, with their Embree
//                  structure, emitters and textures (render::RenderScene::build), so the
//                  rebuild costs what moves
//   camera         the camera's node moved (resolved again every frame; it is cheap)
//   light points   a light or emitter node moved, or (with VPLs, --indirect) any mesh moved
//   light trees    the light points were rebuilt
//
// Each frame's seed is streamSeed(seed, Stream::Frame, F) (pixel samples and the method's
// choices; the light points and light trees keep the run's seed, so they are reused), or the
// run's seed for every frame with seedLock. A frame of the range is bit for bit the frame
// job::render gives for the same options with frame.frame = F and frameSeed = frameSeed(F).
//
// Outputs are written to temporary files and renamed into place; stale temporary files of the
// range's outputs (from a killed run) are removed first. With skipExisting a frame whose EXR
// reads back whole and carries the same mdlc:options is not rendered again. The manifest is
// written after every frame.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "integrator/method.h"
#include "job/manifest.h"
#include "job/outputs.h"
#include "job/render_job.h"
#include "scene/scene_desc.h"

namespace mdlc::job {

struct BatchOptions {
    std::vector<int> frames;                 ///< parseFrames
    OutputOptions out;                       ///< patterns (frames.h); exr required
    std::vector<std::string> requestedAovs;  ///< the AOVs the user asked for in the EXR
    bool seedLock = false;                   ///< every frame uses the run's seed
    bool skipExisting = false;               ///< resume: complete frames are not rendered again
    bool failFast = false;                   ///< stop at the first failed frame
    std::string manifest;                    ///< empty: defaultManifestPath(out.exr)
    std::string contactSheet;                ///< PNG grid of the previews; empty: none
    int contactSheetThumb = 160;             ///< thumbnail width in pixels
    nlohmann::json extraOptions;  ///< merged into every frame's mdlc:options (scene_index)
    std::string host;             ///< recorded in the manifest
};

/// The seed of frame F: streamSeed(seed, Stream::Frame, F), or seed when locked.
uint64_t frameSeed(uint64_t seed, int frame, bool lock);

/// The outputs of one frame (every pattern expanded).
OutputOptions outputsOf(const OutputOptions& patterns, int frame);

/// Checks, before any rendering: no --time or --frame; a range of more than one frame needs a frame
/// field in every output pattern (-o, --png, --stats, --heatmap); every output folder (and the
/// manifest's and contact sheet's) exists and is writable. Throws mdlc::Error naming the option.
void checkBatch(const RenderOptions& o, const BatchOptions& b);

/// The options of frame F as recorded in its EXR (mdlc:options).
nlohmann::json frameOptionsJson(const RenderOptions& o, const BatchOptions& b, int frame,
                                const integrator::MethodTable& methods);

/// What the batch did.
struct BatchResult {
    Manifest manifest;
    int rendered = 0, skipped = 0, failed = 0;
    /// Builds over the range (the first frame counts): render scenes, cameras, light points,
    /// light trees.
    int sceneBuilds = 0, cameraBuilds = 0, lightBuilds = 0, treeBuilds = 0;
    /// Static meshes shared between frames instead of rebuilt, summed over the range.
    long long sharedMeshes = 0;
    double seconds = 0.0;  ///< wall time of the range
};

/// Renders the range. o is the job's options for every frame (o.frame.frame and o.frameSeed
/// are set per frame). Failures of single frames are recorded (and stop the range with
/// failFast); errors in the batch's own setup throw mdlc::Error.
BatchResult renderBatch(const scene::SceneDesc& desc, const RenderOptions& o, const BatchOptions& b,
                        const integrator::MethodTable& methods);

}  // namespace mdlc::job
