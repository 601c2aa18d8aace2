#include "job/batch.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/sampling.h"
#include "image/annotate.h"
#include "image/image_io.h"
#include "job/frames.h"

namespace mdlc::job {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

/// The non-empty outputs of o with their option names.
std::vector<std::pair<const char*, std::string>> outputList(const OutputOptions& o) {
    std::vector<std::pair<const char*, std::string>> out;
    if (!o.exr.empty()) out.push_back({"-o", o.exr});
    if (!o.png.empty()) out.push_back({"--png", o.png});
    if (!o.stats.empty()) out.push_back({"--stats", o.stats});
    if (!o.heatmap.empty()) out.push_back({"--heatmap", o.heatmap});
    return out;
}

/// Removes the temporary files a killed writer left for the destinations `names` in `dir`
/// (".NAME.PID.N.tmp..." from image/atomic_file.h) whose process is gone.
void removeStaleTemporaries(const fs::path& dir, const std::set<std::string>& names) {
    std::error_code ec;
    const fs::path d = dir.empty() ? fs::path(".") : dir;
    for (const auto& entry : fs::directory_iterator(d, ec)) {
        const std::string f = entry.path().filename().string();
        if (f.size() < 2 || f[0] != '.' || f.find(".tmp") == std::string::npos) continue;
        for (const std::string& name : names) {
            const std::string prefix = "." + name + ".";
            if (f.compare(0, prefix.size(), prefix) != 0) continue;
            const std::string rest = f.substr(prefix.size());
            const size_t dot = rest.find('.');
            if (dot == std::string::npos) continue;
            const std::string pidText = rest.substr(0, dot);
            if (pidText.empty() || !std::all_of(pidText.begin(), pidText.end(),
                                                [](char c) { return std::isdigit(c); }))
                continue;
            const long pid = std::stol(pidText);
            if (pid == ::getpid()) continue;
            if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive
            fs::remove(entry.path(), ec);
            if (!ec) log::info("removed stale temporary file " + entry.path().string());
            break;
        }
    }
}

/// Why the frame must be rendered again, or "" when its outputs are there and complete.
/// img receives the EXR when it reads back.
std::string whyIncomplete(const OutputOptions& fo, const nlohmann::json& expected,
                          image::Image* img) {
    if (!fs::exists(fo.exr)) return "missing";
    image::Metadata meta;
    try {
        *img = image::readImage(fo.exr, &meta);
    } catch (const std::exception& e) {
        return std::string("it does not read back whole (") + e.what() + ")";
    }
    auto it = meta.find("mdlc:options");
    if (it == meta.end()) return "it has no mdlc:options header";
    nlohmann::json had;
    try {
        had = nlohmann::json::parse(it->second);
    } catch (const std::exception&) {
        return "its mdlc:options header is malformed";
    }
    if (had != expected) {
        std::string diff;
        for (const auto& [k, v] : expected.items()) {
            const bool same = had.contains(k) && had[k] == v;
            if (same) continue;
            if (!diff.empty()) diff += ", ";
            diff += k + " " + v.dump() + " (the file has " +
                    (had.contains(k) ? had[k].dump() : std::string("none")) + ")";
            if (diff.size() > 300) break;
        }
        for (const auto& [k, v] : had.items())
            if (!expected.contains(k))
                diff += (diff.empty() ? "" : ", ") + k + " (not an option now)";
        return "it was written with other options: " + diff;
    }
    if (!fo.png.empty() && !fs::exists(fo.png)) return "its PNG preview " + fo.png + " is missing";
    if (!fo.stats.empty() && !fs::exists(fo.stats))
        return "its statistics " + fo.stats + " are missing";
    if (!fo.heatmap.empty() && !fs::exists(fo.heatmap))
        return "its heatmap " + fo.heatmap + " is missing";
    return "";
}

/// What the nodes in `nodes` look like over every pose of the frame (frame time, instants,
/// steps): their world matrices and their morph weights, for comparing what moved between two
/// frames.
struct NodePoses {
    std::vector<mat4> worlds;
    std::vector<float> weights;
    bool operator==(const NodePoses&) const = default;
};

NodePoses posesOf(const FramePoses& p, const std::vector<bool>& nodes) {
    NodePoses out;
    auto add = [&](const std::vector<scene::NodeInstance>& v) {
        for (const auto& n : v)
            if (n.node >= 0 && static_cast<size_t>(n.node) < nodes.size() && nodes[n.node]) {
                out.worlds.push_back(n.world);
                out.weights.insert(out.weights.end(), n.weights.begin(), n.weights.end());
                // A separator, so that weights moving between nodes cannot compare equal.
                out.weights.push_back(-1e30f);
            }
    };
    add(p.frame);
    for (const auto& v : p.instants) add(v);
    for (const auto& v : p.steps) add(v);
    return out;
}

/// The nodes that feed each part of a Frame.
struct Feeds {
    std::vector<bool> scene, camera, lights;
};

Feeds feedsOf(const scene::SceneDesc& desc, const SceneOptions& so) {
    Feeds f;
    const size_t n = desc.nodes.size();
    f.scene.assign(n, false);
    f.camera.assign(n, false);
    f.lights.assign(n, false);
    for (size_t i = 0; i < n; ++i) {
        const scene::NodeDesc& node = desc.nodes[i];
        const bool mesh = node.mesh >= 0 && static_cast<size_t>(node.mesh) < desc.meshes.size();
        f.scene[i] = f.scene[i] || mesh || node.light >= 0;
        f.camera[i] = node.camera >= 0;
        bool emits = false;
        if (mesh)
            for (const auto& prim : desc.meshes[node.mesh].primitives)
                if (prim.material >= 0 &&
                    static_cast<size_t>(prim.material) < desc.materials.size() &&
                    !desc.materials[prim.material].emissive.isBlack())
                    emits = true;
        // VPLs are traced through every mesh: any mesh that moves changes them.
        const bool feedsLights = node.light >= 0 || emits || (mesh && so.lights.indirect > 0);
        f.lights[i] = f.lights[i] || feedsLights;
        // A skinned mesh's vertices follow its joints, whose nodes may move while the mesh's
        // own node stays put (its transform does not apply to skinned vertices).
        if (mesh && node.skin >= 0 && static_cast<size_t>(node.skin) < desc.skins.size())
            for (int j : desc.skins[node.skin].joints)
                if (j >= 0 && static_cast<size_t>(j) < n) {
                    f.scene[j] = true;
                    if (feedsLights) f.lights[j] = true;
                }
    }
    return f;
}

/// A thumbnail of the image's R, G, B through the display transform: width tw, RGB floats.
std::vector<float> thumbnail(const image::Image& img, int tw, int* th,
                             const image::DisplayOptions& display) {
    const int w = img.width(), h = img.height();
    tw = std::max(1, std::min(tw, w));
    *th = std::max(1, static_cast<int>(std::lround(double(h) * tw / w)));
    const int cr = img.channelIndex("R"), cg = img.channelIndex("G"), cb = img.channelIndex("B");
    std::vector<float> rgb(static_cast<size_t>(tw) * *th * 3, 0.f);
    for (int y = 0; y < *th; ++y)
        for (int x = 0; x < tw; ++x) {
            const int x0 = x * w / tw, x1 = std::max(x0 + 1, (x + 1) * w / tw);
            const int y0 = y * h / *th, y1 = std::max(y0 + 1, (y + 1) * h / *th);
            double s[3] = {0, 0, 0};
            for (int yy = y0; yy < y1; ++yy)
                for (int xx = x0; xx < x1; ++xx) {
                    s[0] += cr >= 0 ? img.at(xx, yy, cr) : 0.f;
                    s[1] += cg >= 0 ? img.at(xx, yy, cg) : 0.f;
                    s[2] += cb >= 0 ? img.at(xx, yy, cb) : 0.f;
                }
            const double k = 1.0 / ((x1 - x0) * (y1 - y0));
            for (int c = 0; c < 3; ++c)
                rgb[(static_cast<size_t>(y) * tw + x) * 3 + c] = static_cast<float>(s[c] * k);
        }
    image::applyDisplayTransform(rgb, display);
    return rgb;
}

struct Thumb {
    int frame = 0, width = 0, height = 0;
    std::vector<float> rgb;
};

void writeContactSheet(const std::string& path, const std::vector<Thumb>& thumbs) {
    if (thumbs.empty()) return;
    const int n = static_cast<int>(thumbs.size());
    const int cols = static_cast<int>(std::ceil(std::sqrt(double(n))));
    const int rows = (n + cols - 1) / cols;
    int cw = 0, ch = 0;
    for (const Thumb& t : thumbs) {
        cw = std::max(cw, t.width);
        ch = std::max(ch, t.height);
    }
    constexpr int kPad = 4, kScale = 2, kLabel = 5 * kScale + 2 * kPad;
    const int W = cols * (cw + kPad) + kPad, H = rows * (ch + kLabel) + kPad;
    std::vector<float> sheet(static_cast<size_t>(W) * H * 3, 0.12f);
    const float white[3] = {1.f, 1.f, 1.f};
    for (int i = 0; i < n; ++i) {
        const Thumb& t = thumbs[i];
        const int ox = kPad + (i % cols) * (cw + kPad), oy = kPad + (i / cols) * (ch + kLabel);
        for (int y = 0; y < t.height; ++y)
            for (int x = 0; x < t.width; ++x)
                for (int c = 0; c < 3; ++c)
                    sheet[(static_cast<size_t>(oy + y) * W + ox + x) * 3 + c] =
                        t.rgb[(static_cast<size_t>(y) * t.width + x) * 3 + c];
        image::drawText(sheet, W, H, ox, oy + t.height + kPad, std::to_string(t.frame), kScale,
                        white);
    }
    image::writePngDisplay(path, W, H, sheet);
}

}  // namespace

uint64_t frameSeed(uint64_t seed, int frame, bool lock) {
    if (lock) return seed;
    return streamSeed(seed, static_cast<uint64_t>(Stream::Frame), static_cast<uint64_t>(frame));
}

OutputOptions outputsOf(const OutputOptions& p, int frame) {
    OutputOptions o = p;
    o.exr = expandPattern(p.exr, frame);
    if (!p.png.empty()) o.png = expandPattern(p.png, frame);
    if (!p.stats.empty()) o.stats = expandPattern(p.stats, frame);
    if (!p.heatmap.empty()) o.heatmap = expandPattern(p.heatmap, frame);
    return o;
}

void checkBatch(const RenderOptions& o, const BatchOptions& b) {
    if (o.frame.time || o.frame.frame)
        throw Error("--frames excludes --time and --frame (each frame's time is F / --fps)");
    if (b.frames.empty()) throw Error("--frames: no frames to render");
    if (b.out.exr.empty()) throw Error("-o: the output pattern is required");
    if (b.frames.size() > 1)
        for (const auto& [what, pattern] : outputList(b.out))
            if (!hasFrameField(pattern))
                throw Error(std::string(what) + " " + pattern + ": a range of " +
                            std::to_string(b.frames.size()) +
                            " frames needs a frame field in the name ('####' or '%04d'), or "
                            "every frame would overwrite the last");
    // Each output's folder: one check when the folder's name has no frame field (the usual
    // case, and O(1) for any range), else one per distinct folder the frames name.
    for (const auto& [what, pattern] : outputList(b.out)) {
        const fs::path dirPattern = fs::path(pattern).parent_path();
        if (!hasFrameField(dirPattern.string())) {
            checkWritableFolder(dirPattern, what, expandPattern(pattern, b.frames.front()));
            continue;
        }
        std::set<std::string> checked;
        for (int f : b.frames) {
            const std::string path = expandPattern(pattern, f);
            const fs::path dir = fs::path(path).parent_path();
            if (checked.insert(dir.string()).second) checkWritableFolder(dir, what, path);
        }
    }
    const std::string manifest = b.manifest.empty() ? defaultManifestPath(b.out.exr) : b.manifest;
    checkWritableFolder(fs::path(manifest).parent_path(), "--manifest", manifest);
    if (!b.contactSheet.empty())
        checkWritableFolder(fs::path(b.contactSheet).parent_path(), "--contact-sheet",
                            b.contactSheet);
}

nlohmann::json frameOptionsJson(const RenderOptions& o, const BatchOptions& b, int frame,
                                const integrator::MethodTable& methods) {
    RenderOptions fo = o;
    fo.frame.time.reset();
    fo.frame.frame = static_cast<float>(frame);
    fo.frameSeed = frameSeed(o.seed, frame, b.seedLock);
    nlohmann::json j = optionsJson(fo, methods);
    if (b.extraOptions.is_object())
        for (const auto& [k, v] : b.extraOptions.items()) j[k] = v;
    return j;
}

BatchResult renderBatch(const scene::SceneDesc& desc, const RenderOptions& o, const BatchOptions& b,
                        const integrator::MethodTable& methods) {
    const auto tStart = Clock::now();
    checkOptions(o, methods);
    checkBatch(o, b);

    BatchResult result;
    Manifest& man = result.manifest;
    const std::string manifestPath =
        b.manifest.empty() ? defaultManifestPath(b.out.exr) : b.manifest;
    man.scene = desc.sourceFile;
    man.frames = formatFrames(b.frames);
    man.output = b.out.exr;
    man.host = b.host;
    man.started = nowSeconds();
    if (man.host.empty()) {
        char name[256] = {0};
        ::gethostname(name, sizeof name - 1);
        man.host = name;
        if (const char* job = std::getenv("SLURM_ARRAY_JOB_ID"))
            man.host +=
                std::string(" (Slurm job ") + job + " task " +
                (std::getenv("SLURM_ARRAY_TASK_ID") ? std::getenv("SLURM_ARRAY_TASK_ID") : "?") +
                ")";
    }
    {
        RenderOptions base = o;
        man.options = optionsJson(base, methods);
        man.options.erase("frame");
        man.options["seed_lock"] = b.seedLock;
        if (b.extraOptions.is_object())
            for (const auto& [k, v] : b.extraOptions.items()) man.options[k] = v;
    }
    for (int f : b.frames) {
        FrameRecord r;
        r.frame = f;
        r.output = outputsOf(b.out, f).exr;
        r.seed = frameSeed(o.seed, f, b.seedLock);
        man.records.push_back(r);
    }

    // Stale temporary files of this range's outputs, from a killed run.
    {
        std::map<fs::path, std::set<std::string>> byDir;
        for (int f : b.frames)
            for (const auto& [what, path] : outputList(outputsOf(b.out, f)))
                byDir[fs::path(path).parent_path()].insert(fs::path(path).filename().string());
        byDir[fs::path(manifestPath).parent_path()].insert(
            fs::path(manifestPath).filename().string());
        if (!b.contactSheet.empty())
            byDir[fs::path(b.contactSheet).parent_path()].insert(
                fs::path(b.contactSheet).filename().string());
        for (const auto& [dir, names] : byDir) removeStaleTemporaries(dir, names);
    }
    man.write(manifestPath);

    SceneOptions so = o.scene;
    so.lights.seed = o.seed;
    const Feeds feeds = feedsOf(desc, so);
    Frame frame;
    FramePoses last;
    bool have = false;
    std::vector<Thumb> thumbs;
    const int total = static_cast<int>(b.frames.size());
    double renderedSeconds = 0.0;

    for (int i = 0; i < total; ++i) {
        FrameRecord& rec = man.records[i];
        const int F = rec.frame;
        const auto t0 = Clock::now();
        const OutputOptions fo = outputsOf(b.out, F);
        const nlohmann::json options = frameOptionsJson(o, b, F, methods);
        const int done = result.rendered + result.skipped + result.failed;
        const double perFrame = result.rendered ? renderedSeconds / result.rendered : -1.0;
        if (b.skipExisting) {
            image::Image img;
            const std::string why = whyIncomplete(fo, options, &img);
            if (why.empty()) {
                rec.status = "skipped";
                ++result.skipped;
                log::info("frame " + std::to_string(F) + ": " + fo.exr +
                          " is complete; not rendered again");
                if (!b.contactSheet.empty()) {
                    Thumb t;
                    t.frame = F;
                    t.rgb = thumbnail(img, b.contactSheetThumb, &t.height, b.out.display);
                    t.width = std::max(1, std::min(b.contactSheetThumb, img.width()));
                    thumbs.push_back(std::move(t));
                }
                man.write(manifestPath);
                continue;
            }
            if (why != "missing") {
                rec.message = "rendered again: " + why;
                log::warn("frame " + std::to_string(F) + ": rendering " + fo.exr +
                          " again: " + why);
            }
        }
        {
            char ctx[256];
            const int left = total - done;
            std::snprintf(ctx, sizeof ctx,
                          "[frame %d: %d/%d, %d done, %d left, %s/frame, %s left] ", F, done + 1,
                          total, done, left,
                          perFrame >= 0 ? formatDuration(perFrame).c_str() : "--:--",
                          perFrame >= 0 ? formatDuration(perFrame * left).c_str() : "--:--");
            Progress::setContext(ctx);
        }
        try {
            throwIfCancelled();
            RenderOptions ro = o;
            ro.frame.frame = static_cast<float>(F);
            ro.frameSeed = frameSeed(o.seed, F, b.seedLock);
            const FramePoses poses = poseFrame(desc, ro.frame);
            const bool sceneMoved =
                !have || posesOf(poses, feeds.scene) != posesOf(last, feeds.scene);
            const bool cameraMoved =
                !have || sceneMoved || posesOf(poses, feeds.camera) != posesOf(last, feeds.camera);
            const bool lightsMoved =
                !have || posesOf(poses, feeds.lights) != posesOf(last, feeds.lights);
            rec.rebuilt.clear();
            rec.sharedMeshes = 0;
            if (sceneMoved) {
                frame.scene = buildRenderScene(desc, poses, so, nullptr, frame.scene.get());
                result.sharedMeshes += frame.scene->sharedMeshes();
                rec.sharedMeshes = frame.scene->sharedMeshes();
                rec.rebuilt.push_back("scene");
                ++result.sceneBuilds;
            }
            frame.camera = buildCamera(desc, poses, *frame.scene, so);
            if (cameraMoved) {
                rec.rebuilt.push_back("camera");
                ++result.cameraBuilds;
            }
            if (lightsMoved) {
                frame.lights = buildLightPoints(*frame.scene, so);
                frame.lightTrees.reset();
                rec.rebuilt.push_back("light_points");
                ++result.lightBuilds;
            }
            last = poses;
            have = true;
            const double tBuild = secondsSince(t0);
            const auto* treesBefore = frame.lightTrees.get();
            RenderResult r = renderFrame(frame, requestFor(ro), methods);
            if (frame.lightTrees.get() != treesBefore) {
                rec.rebuilt.push_back("light_trees");
                ++result.treeBuilds;
            }
            r.stats.timeBuild += tBuild;
            if (sceneMoved) {  // the deformation this frame computed (none when reused)
                r.stats.timeDeform = frame.scene->deformSeconds();
                r.stats.deformedMeshes = frame.scene->deformedMeshes();
                r.stats.deformations = frame.scene->deformations();
            }
            r.stats.scene = desc.sourceFile;
            r.stats.timeTotal = secondsSince(t0);
            OutputOptions noStats = fo;
            noStats.stats.clear();
            nlohmann::json stats = writeOutputs(r, noStats, b.requestedAovs, options);
            std::vector<std::string> reused;
            for (const char* part : {"scene", "camera", "light_points", "light_trees"})
                if (std::find(rec.rebuilt.begin(), rec.rebuilt.end(), part) == rec.rebuilt.end())
                    reused.push_back(part);
            stats["batch"] = {{"frame", F},
                              {"frame_seed", ro.frameSeed.value()},
                              {"rebuilt", rec.rebuilt},
                              {"shared_meshes", rec.sharedMeshes},
                              {"reused", reused}};
            if (!fo.stats.empty()) image::writeFileAtomic(fo.stats, stats.dump(2) + "\n");
            rec.status = "done";
            rec.rays = r.stats.totals.shadowRays;
            rec.seconds = secondsSince(t0);
            renderedSeconds += rec.seconds;
            ++result.rendered;
            if (!b.contactSheet.empty()) {
                Thumb t;
                t.frame = F;
                t.rgb = thumbnail(r.image, b.contactSheetThumb, &t.height, b.out.display);
                t.width = std::max(1, std::min(b.contactSheetThumb, r.image.width()));
                thumbs.push_back(std::move(t));
            }
            std::string rebuilt;
            for (const auto& s : rec.rebuilt) {
                rebuilt += (rebuilt.empty() ? "" : ", ") + s;
                if (s == "scene" && rec.sharedMeshes > 0)
                    rebuilt += " (" + std::to_string(rec.sharedMeshes) + " static meshes shared)";
            }
            char line[256];
            std::snprintf(line, sizeof line,
                          "frame %d (%d/%d) done in %.2f s, %llu rays; rebuilt: %s", F, done + 1,
                          total, rec.seconds, static_cast<unsigned long long>(rec.rays),
                          rebuilt.empty() ? "nothing" : rebuilt.c_str());
            log::info(line);
        } catch (const Cancelled& c) {
            // The frame stays pending (a resumed run renders it); its outputs were not written
            // (writeOutputs removes a partial set). The manifest records the frames finished.
            rec.status = "pending";
            rec.message = c.message();
            rec.seconds = secondsSince(t0);
            Progress::setContext("");
            man.write(manifestPath);
            log::info("manifest: " + manifestPath + " (" + std::to_string(result.rendered) +
                      " frames rendered before the stop)");
            throw;
        } catch (const std::exception& e) {
            rec.status = "failed";
            rec.message = e.what();
            rec.seconds = secondsSince(t0);
            ++result.failed;
            log::error("frame " + std::to_string(F) + " failed: " + e.what());
            // The next frame builds everything afresh.
            have = false;
            frame = Frame{};
        }
        man.write(manifestPath);
        if (rec.status == "failed" && b.failFast) {
            log::error("--fail-fast: stopping after frame " + std::to_string(F));
            break;
        }
    }
    Progress::setContext("");
    if (!b.contactSheet.empty()) writeContactSheet(b.contactSheet, thumbs);
    result.seconds = secondsSince(tStart);
    const Manifest::Summary s = man.summary();
    char line[256];
    std::snprintf(line, sizeof line,
                  "%d frames: %d rendered, %d skipped (complete), %d failed, %d not reached; "
                  "%.2f s, %.2f s/frame rendered; built %d scenes, %d light point sets, %d light "
                  "trees",
                  total, s.done, s.skipped, s.failed, s.pending, result.seconds,
                  s.done ? s.seconds / s.done : 0.0, result.sceneBuilds, result.lightBuilds,
                  result.treeBuilds);
    log::info(line);
    log::info("manifest: " + manifestPath);
    return result;
}

}  // namespace mdlc::job
