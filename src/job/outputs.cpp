#include "job/outputs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/log.h"
#include "image/annotate.h"

namespace mdlc::job {

namespace {

void checkWritableTarget(const std::string& path, const char* what) {
    if (path.empty()) return;
    auto dir = std::filesystem::path(path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw Error(std::string(what) + " " + path + ": directory " + dir.string() +
                    " does not exist");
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

void checkOutputs(const OutputOptions& o) {
    checkWritableTarget(o.heatmap, "--heatmap");
    checkWritableTarget(o.exr, "-o");
    checkWritableTarget(o.png, "--png");
    checkWritableTarget(o.stats, "--stats");
}

std::vector<std::string> aovsFor(const OutputOptions& o, std::vector<std::string> requested) {
    if (!o.heatmap.empty() && std::find(requested.begin(), requested.end(),
                                        o.heatmapChannel) == requested.end())
        requested.push_back(o.heatmapChannel);
    return requested;
}

nlohmann::json writeOutputs(const RenderResult& result, const OutputOptions& o,
                            const std::vector<std::string>& requested,
                            const nlohmann::json& options) {
    const image::Image* img = &result.image;
    image::Image trimmed;
    if (!o.heatmap.empty()) {
        writeHeatmap(o.heatmap, *img, o.heatmapChannel);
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
    image::writeExr(o.exr, *img, meta);
    if (!o.png.empty()) image::writePngPreview(o.png, *img, o.display);
    if (!o.stats.empty()) image::writeFileAtomic(o.stats, statsJson.dump(2) + "\n");
    return statsJson;
}

}  // namespace mdlc::job
