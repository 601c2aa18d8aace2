#include "job/report.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "image/annotate.h"
#include "job/outputs.h"
#include "job/report_html.h"

namespace mdlc::job {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr const char* kAnchorAov = "anchor";

bool declaresAov(const integrator::MethodInfo& m, const std::string& name) {
    for (const auto& a : m.allAovs())
        if (a.name == name) return true;
    return false;
}

nlohmann::json numberOrNull(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// The request for one method from the shared options: its own options and the AOVs the
/// report draws (cut size, shadow rays, and the anchors when the method declares them).
RenderRequest requestFor(const ReportOptions& o, const integrator::MethodInfo& m, bool withAovs) {
    RenderRequest r = o.job.render;
    r.method = m.name;
    auto it = o.methodOptions.find(m.name);
    r.options = it == o.methodOptions.end() ? integrator::MethodOptions{} : it->second;
    r.gather.seed = o.job.seed;
    r.seed = o.job.seed;
    r.aovs.clear();
    if (withAovs) {
        r.aovs = {"cutsize", "rays"};
        if (declaresAov(m, kAnchorAov)) r.aovs.push_back(kAnchorAov);
    }
    return r;
}

RenderOptions jobFor(const ReportOptions& o, const RenderRequest& r) {
    RenderOptions j = o.job;
    j.render = r;
    return j;
}

/// The values of one channel over the data window, row by row.
std::vector<float> channelValues(const image::Image& img, const std::string& name) {
    const int c = img.channelIndex(name);
    std::vector<float> v(static_cast<size_t>(img.width()) * img.height(), 0.f);
    if (c < 0) return v;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            v[static_cast<size_t>(y) * img.width() + x] = img.at(x, y, c);
    return v;
}

float maxOf(const std::vector<float>& v) {
    float m = 0.f;
    for (float x : v)
        if (std::isfinite(x)) m = std::max(m, x);
    return m;
}

std::string label(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

void writeHeatmapPng(const std::string& path, const std::vector<float>& values, int width,
                     int height, float vmax) {
    int h = 0;
    auto rgb = image::heatmapWithLegend(values, width, height, vmax, label(vmax), "", &h);
    image::writePngDisplay(path, width, h, rgb);
}

/// The image through the display transform, dimmed, with the pixels whose anchor AOV is 1
/// drawn in magenta over it. Returns the share of anchor pixels.
double writeAnchorMask(const std::string& path, const image::Image& img,
                       const image::DisplayOptions& display) {
    const int w = img.width(), h = img.height();
    const int r = img.channelIndex("R"), g = img.channelIndex("G"), b = img.channelIndex("B");
    const int a = img.channelIndex(kAnchorAov);
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
            p[0] = img.at(x, y, r);
            p[1] = img.at(x, y, g);
            p[2] = img.at(x, y, b);
        }
    image::applyDisplayTransform(rgb, display);
    const float mark[3] = {1.f, 0.1f, 0.8f};
    size_t anchors = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
            const bool anchor = img.at(x, y, a) == 1.f;  // 1: an anchor (MethodInfo aovs)
            anchors += anchor;
            for (int k = 0; k < 3; ++k) {
                const float v = std::isfinite(p[k]) ? std::clamp(p[k], 0.f, 1.f) : 0.f;
                p[k] = anchor ? 0.25f * v + 0.75f * mark[k] : 0.4f * v;
            }
        }
    image::writePngDisplay(path, w, h, rgb);
    return w > 0 && h > 0 ? static_cast<double>(anchors) / (static_cast<double>(w) * h) : 0.0;
}

/// A file in the output folder: full path, and the entry's record of its name.
/// The report's files are written into a staging folder inside the output folder,
/// DIR/.mdlc-report.PID.tmp/, and moved into DIR only once every one of them is written: an
/// interrupted or failed report (a signal, a method that throws) leaves DIR as it was, with no
/// partial report under a final name. While they exist, the staging folder and each file in
/// it are registered with core/cancel.h, so the forced exit of a second signal removes them
/// too; otherwise the destructor does.
class StagingFolder {
  public:
    explicit StagingFolder(const std::string& dir)
        : dir_(dir),
          stage_(fs::path(dir) / (".mdlc-report." + std::to_string(::getpid()) + ".tmp")) {
        std::error_code ec;
        fs::remove_all(stage_, ec);  // a leftover of a process that had this pid and was killed
        fs::create_directory(stage_, ec);
        if (ec)
            throw Error("-o " + dir + ": cannot create " + stage_.string() + ": " + ec.message());
        handles_.push_back(registerTempFile(stage_.string()));
    }
    ~StagingFolder() {
        std::error_code ec;
        fs::remove_all(stage_, ec);
        for (int h : handles_) unregisterTempFile(h);
    }
    StagingFolder(const StagingFolder&) = delete;
    StagingFolder& operator=(const StagingFolder&) = delete;

    /// The staging folder itself (the page reads the PNGs it embeds from there).
    std::string folder() const { return stage_.string(); }
    /// Where to write the file `name`; it reaches DIR/name at commit().
    std::string file(const std::string& name) {
        const fs::path p = stage_ / name;
        if (std::find(names_.begin(), names_.end(), name) == names_.end()) {
            names_.push_back(name);
            handles_.push_back(registerTempFile(p.string()));
        }
        return p.string();
    }
    /// Moves every file into DIR (each rename is atomic; report.json and report.html, named
    /// last by the caller, arrive last) and removes the staging folder.
    void commit() {
        for (const std::string& name : names_) {
            std::error_code ec;
            fs::rename(stage_ / name, fs::path(dir_) / name, ec);
            if (ec)
                throw Error("-o " + dir_ + ": cannot move " + name +
                            " into place: " + ec.message());
        }
    }

  private:
    std::string dir_;
    fs::path stage_;
    std::vector<std::string> names_;
    std::vector<int> handles_;
};

std::string fileIn(StagingFolder& st, ReportEntry& e, const std::string& kind,
                   const std::string& name) {
    e.files[kind] = name;
    return st.file(name);
}

double perPixel(uint64_t n, uint64_t pixels) {
    return pixels ? static_cast<double>(n) / static_cast<double>(pixels) : 0.0;
}

void checkFolder(const std::string& dir) {
    if (dir.empty()) throw Error("-o: the output folder is required");
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw Error("-o " + dir + ": exists and is not a folder");
    fs::create_directories(dir, ec);
    if (ec) throw Error("-o " + dir + ": cannot create the output folder: " + ec.message());
    // Whether a file can be made there (permissions, read-only file systems): try it.
    const fs::path probe =
        fs::path(dir) / (".mdlc-report-probe." + std::to_string(::getpid()) + ".tmp");
    {
        std::ofstream f(probe);
        f << "x";
        if (!f.good()) throw Error("-o " + dir + ": the output folder is not writable");
    }
    fs::remove(probe, ec);
}

}  // namespace

nlohmann::json MethodMetrics::toJson() const {
    return {{"time_render_s", timeRender},
            {"time_build_s", timeBuild},
            {"speedup", numberOrNull(speedup)},
            {"shadow_rays_per_pixel", raysPerPixel},
            {"pairs_per_pixel", pairsPerPixel},
            {"rmse", rmse},
            {"rel_mse", relMse},
            {"mean_rel_error", meanRelError},
            {"rel_error_p99", relErrorP99},
            {"fraction_over_threshold", fractionOver}};
}

double speedUp(double referenceSeconds, double seconds) {
    if (!(referenceSeconds > 0) || !(seconds > 0) || !std::isfinite(referenceSeconds) ||
        !std::isfinite(seconds))
        return std::numeric_limits<double>::quiet_NaN();
    return referenceSeconds / seconds;
}

image::CompareOptions compareOptionsOf(const ReportOptions& o) {
    image::CompareOptions c;
    c.relTolerance = o.threshold;
    c.absFloor = o.floor;
    c.relMseEpsilon = o.relMseEpsilon;
    return c;
}

MethodMetrics methodMetrics(const image::Image& test, const RenderStats& stats,
                            const image::Image& reference, double referenceSeconds,
                            const ReportOptions& o) {
    const image::CompareResult c = image::compareImages(test, reference, compareOptionsOf(o));
    MethodMetrics m;
    m.timeRender = stats.timeRender;
    m.timeBuild = stats.timeBuild;
    m.speedup = speedUp(referenceSeconds, stats.timeRender);
    m.raysPerPixel = perPixel(stats.totals.shadowRays, stats.pixels);
    m.pairsPerPixel = perPixel(stats.totals.pairsEvaluated, stats.pixels);
    m.rmse = c.rmse;
    m.relMse = c.relMse;
    m.meanRelError = c.meanRelError;
    m.relErrorP99 = c.relErrorP99;
    m.fractionOver = c.fractionOver();
    return m;
}

nlohmann::json Report::toJson() const {
    auto entry = [](const ReportEntry& e) {
        nlohmann::json j = e.metrics.toJson();
        j["method"] = e.method;
        j["files"] = e.files;
        j["stats"] = e.stats.toJson();
        j["settings"] = e.settings;
        if (e.anchorFraction >= 0) j["anchor_fraction"] = e.anchorFraction;
        return j;
    };
    nlohmann::json j;
    j["scene"] = scene;
    j["width"] = width;
    j["height"] = height;
    j["window"] = {window.x0, window.y0, window.x1, window.y1};
    j["spp"] = spp;
    j["light_points"] = lightPoints;
    j["seed"] = options.job.seed;
    j["threshold"] = options.threshold;
    j["floor"] = options.floor;
    j["rel_mse_epsilon"] = options.relMseEpsilon;
    j["error_map_max"] = options.errorMapMax;
    j["cutsize_map_max"] = cutSizeMax;
    j["rays_map_max"] = raysMax;
    nlohmann::json ref;
    ref["method"] =
        reference.method.empty() ? nlohmann::json(nullptr) : nlohmann::json(reference.method);
    ref["file"] = referenceFile.empty() ? nlohmann::json(nullptr) : nlohmann::json(referenceFile);
    ref["time_render_s"] =
        referenceTimeKnown ? numberOrNull(reference.metrics.timeRender) : nlohmann::json(nullptr);
    ref["shadow_rays_per_pixel"] = reference.metrics.raysPerPixel;
    ref["pairs_per_pixel"] = reference.metrics.pairsPerPixel;
    ref["files"] = reference.files;
    j["reference"] = ref;
    j["methods"] = nlohmann::json::array();
    for (const ReportEntry& e : methods) j["methods"].push_back(entry(e));
    j["flip"] = kFlipNote;
    return j;
}

void checkReport(const ReportOptions& o, const integrator::MethodTable& methods) {
    if (o.methods.empty())
        throw Error("--methods: no method given (available: " + methods.names() + ")");
    std::set<std::string> seen;
    for (const std::string& name : o.methods) {
        if (!methods.find(name))
            throw Error("--methods: unknown method '" + name + "' (available: " + methods.names() +
                        ")");
        if (!seen.insert(name).second) throw Error("--methods: '" + name + "' is given twice");
    }
    for (const auto& [name, opts] : o.methodOptions)
        if (!seen.count(name) && name != o.reference)
            throw Error("report: options for '" + name + "', which is not in --methods");
    const integrator::MethodInfo* ref = methods.find(o.reference);
    if (!ref) {
        std::error_code ec;
        if (o.reference.empty() || !fs::is_regular_file(o.reference, ec))
            throw Error("--reference " + o.reference + ": neither a method (" + methods.names() +
                        ") nor an existing image file");
    }
    if (!(o.threshold > 0) || !std::isfinite(o.threshold))
        throw Error("--threshold must be a positive number");
    if (!(o.errorMapMax > 0) || !std::isfinite(o.errorMapMax))
        throw Error("--error-map-max must be a positive number");
    for (const std::string& name : o.methods)
        checkOptions(jobFor(o, requestFor(o, methods.get(name), true)), methods);
    if (ref) checkOptions(jobFor(o, requestFor(o, *ref, false)), methods);
    checkFolder(o.outDir);
}

void checkReferenceImage(const image::Image& ref, const std::string& file, int width, int height,
                         const image::Window& window) {
    auto size = [](const image::Window& w) {
        return std::to_string(w.width()) + "x" + std::to_string(w.height());
    };
    auto rect = [](const image::Window& w) {
        return "(" + std::to_string(w.x0) + ", " + std::to_string(w.y0) + ") to (" +
               std::to_string(w.x1) + ", " + std::to_string(w.y1) + ")";
    };
    const image::Window frame{0, 0, width, height};
    if (!(ref.displayWindow == frame))
        throw Error("--reference " + file + ": the image is " + size(ref.displayWindow) +
                    " but the render is " + size(frame));
    if (!(ref.dataWindow == window))
        throw Error("--reference " + file + ": its data window " + rect(ref.dataWindow) +
                    " differs from the rendered window " + rect(window));
    for (const char* c : {"R", "G", "B"})
        if (ref.channelIndex(c) < 0) throw Error("--reference " + file + ": has no channel " + c);
}

Report runReport(const scene::SceneDesc& desc, const ReportOptions& o,
                 const integrator::MethodTable& methods) {
    checkReport(o, methods);
    Report rep;
    rep.options = o;
    rep.scene = desc.sourceFile;
    const integrator::MethodInfo* refMethod = methods.find(o.reference);

    // A reference file is read and checked before anything renders.
    image::Image refImage;
    if (!refMethod) {
        image::Metadata meta;
        refImage = image::readImage(o.reference, &meta);
        rep.referenceFile = o.reference;
        auto it = meta.find("mdlc:stats");
        if (it != meta.end()) {
            try {
                const auto s = nlohmann::json::parse(it->second);
                rep.reference.metrics.timeRender = s.at("time_render_s").get<double>();
                rep.referenceTimeKnown = true;
                const auto px = s.at("pixels").get<uint64_t>();
                rep.reference.metrics.raysPerPixel =
                    perPixel(s.at("shadow_rays").get<uint64_t>(), px);
                rep.reference.metrics.pairsPerPixel =
                    perPixel(s.at("pairs_evaluated").get<uint64_t>(), px);
            } catch (const std::exception&) {
            }
        }
    }

    // One frame for every method: the same light points and gather points.
    const auto t0 = Clock::now();
    SceneOptions so = o.job.scene;
    so.lights.seed = o.job.seed;
    Frame frame = buildFrame(desc, poseFrame(desc, o.job.frame), so);
    const double tFrame = secondsSince(t0);
    rep.width = frame.camera.width;
    rep.height = frame.camera.height;
    rep.window = o.job.render.window.value_or(image::Window{0, 0, rep.width, rep.height});
    rep.spp = o.job.render.gather.spp;
    rep.lightPoints = frame.lights->size();
    if (!refMethod) checkReferenceImage(refImage, o.reference, rep.width, rep.height, rep.window);
    log::info("report: " + desc.sourceFile + ", " + std::to_string(rep.window.width()) + "x" +
              std::to_string(rep.window.height()) + " px, " + std::to_string(rep.spp) + " spp, " +
              std::to_string(rep.lightPoints) + " light points; frame built in " + label(tFrame) +
              " s");

    StagingFolder stage(o.outDir);
    const int total = static_cast<int>(o.methods.size()) + (refMethod ? 1 : 0);
    int step = 0;
    auto render = [&](const integrator::MethodInfo& m, bool withAovs, const std::string& what) {
        log::info("report: [" + std::to_string(++step) + "/" + std::to_string(total) +
                  "] rendering " + what);
        const RenderRequest req = requestFor(o, m, withAovs);
        RenderResult r = renderFrame(frame, req, methods);
        r.stats.scene = desc.sourceFile;
        log::info("report: " + m.name + ": " + label(r.stats.timeRender) + " s render");
        return std::make_pair(std::move(r), req);
    };
    auto writeImage = [&](ReportEntry& e, const RenderResult& r, const RenderRequest& req,
                          const std::string& stem) {
        OutputOptions out;
        out.exr = fileIn(stage, e, "exr", stem + ".exr");
        out.png = fileIn(stage, e, "image", stem + ".png");
        out.display = o.display;
        writeOutputs(r, out, req.aovs, optionsJson(jobFor(o, req), methods));
    };

    double refSeconds = std::numeric_limits<double>::quiet_NaN();
    if (refMethod) {
        auto [r, req] = render(*refMethod, false, "the reference, " + refMethod->name);
        ReportEntry& e = rep.reference;
        e.method = refMethod->name;
        e.stats = r.stats;
        e.settings = r.settings;
        e.metrics.timeRender = r.stats.timeRender;
        e.metrics.timeBuild = r.stats.timeBuild;
        e.metrics.speedup = 1.0;
        e.metrics.raysPerPixel = perPixel(r.stats.totals.shadowRays, r.stats.pixels);
        e.metrics.pairsPerPixel = perPixel(r.stats.totals.pairsEvaluated, r.stats.pixels);
        writeImage(e, r, req, "reference");
        refImage = std::move(r.image);
        rep.referenceTimeKnown = true;
    } else {
        image::writePngPreview(fileIn(stage, rep.reference, "image", "reference.png"), refImage,
                               o.display);
    }
    if (rep.referenceTimeKnown) refSeconds = rep.reference.metrics.timeRender;

    std::vector<image::Image> images;
    for (const std::string& name : o.methods) {
        const integrator::MethodInfo& m = methods.get(name);
        auto [r, req] = render(m, true, name);
        ReportEntry e;
        e.method = name;
        e.stats = r.stats;
        e.settings = r.settings;
        e.metrics = methodMetrics(r.image, r.stats, refImage, refSeconds, o);
        writeImage(e, r, req, name);
        rep.cutSizeMax = std::max(rep.cutSizeMax, maxOf(channelValues(r.image, "cutsize")));
        rep.raysMax = std::max(rep.raysMax, maxOf(channelValues(r.image, "rays")));
        rep.methods.push_back(std::move(e));
        images.push_back(std::move(r.image));
    }

    // The heatmaps, on scales shared by the methods so that they can be compared by eye.
    rep.cutSizeMax = std::max(rep.cutSizeMax, 1.f);
    rep.raysMax = std::max(rep.raysMax, 1.f);
    for (size_t i = 0; i < images.size(); ++i) {
        ReportEntry& e = rep.methods[i];
        const image::Image& img = images[i];
        const int w = img.width(), h = img.height();
        const image::CompareResult c = image::compareImages(img, refImage, compareOptionsOf(o));
        writeHeatmapPng(fileIn(stage, e, "error", e.method + "-error.png"), c.relErrorMap, w, h,
                        o.errorMapMax);
        writeHeatmapPng(fileIn(stage, e, "cutsize", e.method + "-cutsize.png"),
                        channelValues(img, "cutsize"), w, h, rep.cutSizeMax);
        writeHeatmapPng(fileIn(stage, e, "rays", e.method + "-rays.png"),
                        channelValues(img, "rays"), w, h, rep.raysMax);
        if (img.channelIndex(kAnchorAov) >= 0)
            e.anchorFraction = writeAnchorMask(fileIn(stage, e, "anchor", e.method + "-anchor.png"),
                                               img, o.display);
    }

    image::writeFileAtomic(stage.file("report.json"), rep.toJson().dump(2) + "\n");
    image::writeFileAtomic(stage.file("report.html"), reportHtml(rep, stage.folder()));
    // A stop requested while the last images were written (after every render's own polling)
    // still leaves the folder as it was: nothing is moved into place.
    throwIfCancelled();
    stage.commit();
    const std::string html = (fs::path(o.outDir) / "report.html").string();
    const std::string json = (fs::path(o.outDir) / "report.json").string();
    log::info("report: wrote " + html + " and " + json);
    return rep;
}

}  // namespace mdlc::job
