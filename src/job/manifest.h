#pragma once
// The batch renderer's run manifest: the options, each frame's status, time, shadow rays and
// output path, and the failures with their messages. Written atomically (temporary file, then
// rename) after every frame, so a killed run leaves the manifest of the frames it finished.
// `mdlc farm status` merges the manifests of a job array's tasks (mergeManifests).

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mdlc::job {

struct FrameRecord {
    int frame = 0;
    /// "pending" (not reached), "done" (rendered by this run), "skipped" (complete from an
    /// earlier run, --skip-existing), "failed" (message says why).
    std::string status = "pending";
    std::string output;                ///< the EXR
    double seconds = 0.0;              ///< wall time of the frame (build, render, write)
    uint64_t rays = 0;                 ///< shadow rays
    uint64_t seed = 0;                 ///< the frame's seed (pixel samples, the method's choices)
    std::vector<std::string> rebuilt;  ///< what was built for this frame (scene, camera, ...)
    /// Static meshes the rebuilt scene shared with the previous frame instead of building them
    /// (render::RenderScene::sharedMeshes).
    int sharedMeshes = 0;
    std::string message;  ///< why it failed, or why it was rendered again

    bool complete() const { return status == "done" || status == "skipped"; }
};

struct Manifest {
    std::string scene;
    std::string frames;      ///< the range (formatFrames)
    std::string output;      ///< the EXR pattern
    nlohmann::json options;  ///< the options of the range (without the frame and its seed)
    std::vector<FrameRecord> records;     ///< one per frame, in the range's order
    std::string host;                     ///< where it ran (and the Slurm task, when there is one)
    double started = 0.0, updated = 0.0;  ///< wall clock (seconds since 1970) of the run

    struct Summary {
        int done = 0, skipped = 0, failed = 0, pending = 0;
        double seconds = 0.0;  ///< over the frames rendered by this run
        uint64_t rays = 0;
    };
    Summary summary() const;

    nlohmann::json toJson() const;
    static Manifest fromJson(const nlohmann::json& j);
    /// Atomic write. Throws mdlc::Error naming the path.
    void write(const std::string& path) const;
    /// Throws mdlc::Error naming the path for an unreadable or malformed manifest.
    static Manifest read(const std::string& path);
};

/// The wall clock in seconds since 1970.
double nowSeconds();

/// The default manifest next to the outputs: the EXR pattern without its frame field and
/// extension, plus ".manifest.json" ("out/shot.####.exr" -> "out/shot.manifest.json").
std::string defaultManifestPath(const std::string& exrPattern);

/// One record per expected frame, from the manifests of several runs (a job array's tasks, or
/// a run and its resumption): complete if any run completed it, else failed if any run failed
/// it (with the last message), else pending (missing). Frames no manifest mentions are
/// pending, with the output expanded from `exrPattern`.
Manifest mergeManifests(const std::vector<Manifest>& runs, const std::vector<int>& expected,
                        const std::string& exrPattern);

}  // namespace mdlc::job
