// Fuzz target: the glTF / GLB loader, then the stages that turn its SceneDesc into a frame.
//
// Input: the bytes of one .gltf or .glb file (the loader tells them apart by content). They are
// written to an otherwise empty scratch folder and loaded from there, so external URIs (buffers,
// images) resolve against that folder and find nothing but the input itself; data: URIs and the
// GLB BIN chunk work as usual.
//
// The contract checked: scene::loadGltf either returns a SceneDesc or throws mdlc::LoadError
// (gltf_loader.h); the frame stages (job::poseFrame, job::buildFrame: the Embree scene, the
// camera, the light points) either succeed or throw mdlc::Error. Any other exception escapes
// and aborts; crashes, leaks and undefined behaviour are the sanitizers' to report.

#include <cstddef>
#include <cstdint>

#include "core/error.h"
#include "fuzz_support.h"
#include "job/frame.h"
#include "scene/gltf_loader.h"

using namespace mdlc;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::initFileTarget();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = fuzz::writeScratchFile("input.gltf", data, size);
    scene::SceneDesc desc;
    try {
        desc = scene::loadGltf(path);
    } catch (const LoadError&) {
        return 0;  // the clean refusal
    }
    try {
        const job::FramePoses poses = job::poseFrame(desc, job::FrameTime{});
        job::SceneOptions opts;
        // Small light budgets: the light code's paths are the same, the executions faster.
        opts.lights.areaSamples = 16;
        opts.lights.envSamples = 0;
        job::buildFrame(desc, poses, opts);
    } catch (const Error&) {
    }
    return 0;
}
