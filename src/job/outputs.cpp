#include "job/outputs.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "image/annotate.h"

namespace mdlc::job {

namespace {

void checkWritableTarget(const std::string& path, const char* what) {
    if (path.empty()) return;
    checkWritableFolder(std::filesystem::path(path).parent_path(), what, path);
}

/// Copy of img without the named channel.
image::Image withoutChannel(const image::Image& img, const std::string& name) {
    const int drop = img.channelIndex(name);
    std::vector<std::string> channels;
    for (int c = 0; c < img.numChannels(); ++c)
        if (c != drop) channels.push_back(img.channels[c]);
    image::Image out = image::Image::make(img.displayWindow, img.dataWindow, channels);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0, o = 0; c < img.numChannels(); ++c)
                if (c != drop) out.at(x, y, o++) = img.at(x, y, c);
    return out;
}

/// False-colour map of one channel with a legend from 0 to its maximum.
void writeHeatmap(const std::string& path, const image::Image& img, const std::string& channel) {
    const int c = img.channelIndex(channel);
    std::vector<float> values(static_cast<size_t>(img.width()) * img.height());
    float vmax = 0.f;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            float v = img.at(x, y, c);
            values[static_cast<size_t>(y) * img.width() + x] = v;
            vmax = std::max(vmax, v);
        }
    int h = 0;
    char label[32];
    // Counts (cut sizes, rays) from 0 to at least 1; fractions and radiances (bound,
    // bound_rel) from 0 to their maximum, with three digits.
    bool counts = true;
    for (float v : values) counts = counts && v == std::floor(v);
    const float top = counts ? std::max(vmax, 1.f) : (vmax > 0.f ? vmax : 1.f);
    std::snprintf(label, sizeof label, counts ? "%.0f" : "%.3g", top);
    auto rgb = image::heatmapWithLegend(values, img.width(), img.height(), top, label, "", &h);
    image::writePngDisplay(path, img.width(), h, rgb);
    log::info("heatmap of " + channel + ": 0 (black) to " + label + " (white): " + path);
}

}  // namespace

void checkWritableFolder(const std::filesystem::path& dir, const std::string& what,
                         const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path d = dir.empty() ? fs::path(".") : dir;
    // The error_code overload: a name the system refuses (a component over 255 bytes, found by
    // the cli fuzz target) is an error naming the option, not an escaping filesystem_error.
    std::error_code ec;
    if (!fs::is_directory(d, ec)) {
        const bool missing = !ec || ec == std::errc::no_such_file_or_directory;
        throw Error(what + " " + path + ": folder " + d.string() +
                    (missing ? std::string(" does not exist") : ": " + ec.message()));
    }
    // Tried, not guessed from the mode bits: root writes into read-only folders, and a
    // read-only file system refuses everyone.
    const std::string probe = (d / (".mdlc-probe." + std::to_string(::getpid()))).string();
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        const int err = errno;
        throw Error(what + " " + path + ": cannot write into folder " + d.string() + ": " +
                    std::strerror(err));
    }
    ::close(fd);
    ::unlink(probe.c_str());
}

void checkOutputs(const OutputOptions& o) {
    checkWritableTarget(o.heatmap, "--heatmap");
    checkWritableTarget(o.exr, "-o");
    checkWritableTarget(o.png, "--png");
    checkWritableTarget(o.stats, "--stats");
}

std::vector<std::string> aovsFor(const OutputOptions& o, std::vector<std::string> requested) {
    if (!o.heatmap.empty() &&
        std::find(requested.begin(), requested.end(), o.heatmapChannel) == requested.end())
        requested.push_back(o.heatmapChannel);
    return requested;
}

nlohmann::json writeOutputs(const RenderResult& result, const OutputOptions& o,
                            const std::vector<std::string>& requested,
                            const nlohmann::json& options) {
    // A stop request before a file is started removes the files this call has written: the
    // outputs of one render are all there or none is (each file is whole by itself, written to
    // a temporary file and renamed).
    std::vector<std::string> written;
    auto stopIfCancelled = [&] {
        if (!cancelRequested()) return;
        for (const std::string& f : written) {
            std::error_code ec;
            std::filesystem::remove(f, ec);
        }
        throwIfCancelled();
    };
    stopIfCancelled();
    const image::Image* img = &result.image;
    image::Image trimmed;
    if (!o.heatmap.empty()) {
        writeHeatmap(o.heatmap, *img, o.heatmapChannel);
        written.push_back(o.heatmap);
        if (std::find(requested.begin(), requested.end(), o.heatmapChannel) == requested.end()) {
            trimmed = withoutChannel(*img, o.heatmapChannel);
            img = &trimmed;
        }
    }
    nlohmann::json statsJson = result.stats.toJson();
    statsJson["settings"] = result.settings;
    image::Metadata meta;
    meta["mdlc:scene"] = result.stats.scene;
    meta["mdlc:method"] = result.stats.method;
    meta["mdlc:options"] = options.dump();
    meta["mdlc:stats"] = statsJson.dump();
    meta["Software"] = "mdlc";
    stopIfCancelled();
    image::writeExr(o.exr, *img, meta);
    written.push_back(o.exr);
    if (!o.png.empty()) {
        stopIfCancelled();
        image::writePngPreview(o.png, *img, o.display);
        written.push_back(o.png);
    }
    if (!o.stats.empty()) {
        stopIfCancelled();
        image::writeFileAtomic(o.stats, statsJson.dump(2) + "\n");
    }
    return statsJson;
}

}  // namespace mdlc::job
