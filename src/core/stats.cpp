#include "core/stats.h"

#include <cstdio>

namespace mdlc {

nlohmann::json RenderStats::toJson() const {
    nlohmann::json j;
    j["scene"] = scene;
    j["method"] = method;
    j["width"] = width;
    j["height"] = height;
    j["crop"] = {cropX0, cropY0, cropX1, cropY1};
    j["pixels"] = pixels;
    j["spp"] = spp;
    j["light_points"] = lightPoints;
    j["gather_points"] = totals.gatherPoints;
    j["pairs_total"] = pairsTotal();
    j["pairs_evaluated"] = totals.pairsEvaluated;
    j["shadow_rays"] = totals.shadowRays;
    j["avg_cut_size"] = avgCutSize();
    j["non_finite_nodes"] = totals.nonFinite;
    j["unbounded_nodes"] = totals.unbounded;
    j["culled_nodes"] = totals.culled;
    j["shadow_rays_per_pixel"] =
        pixels ? static_cast<double>(totals.shadowRays) / static_cast<double>(pixels) : 0.0;
    for (size_t i = 0; i < methodCounterNames.size() && i < totals.method.size(); ++i)
        j["counters"][methodCounterNames[i]] = totals.method[i];
    j["time_load_s"] = timeLoad;
    j["time_build_s"] = timeBuild;
    j["time_render_s"] = timeRender;
    j["time_deform_s"] = timeDeform;
    j["deformed_meshes"] = deformedMeshes;
    j["deformations"] = deformations;
    j["time_total_s"] = timeTotal;
    j["threads"] = threads;
    j["seed"] = seed;
    return j;
}

std::string RenderStats::summary() const {
    char buf[1024];
    double px = pixels ? static_cast<double>(pixels) : 1.0;
    std::snprintf(buf, sizeof buf,
                  "%s: %dx%d (%llu px rendered), %d spp, %llu light points, %d threads\n"
                  "  time: load %.2fs, build %.2fs, render %.2fs, total %.2fs\n"
                  "  shadow rays %llu (%.1f/px), pairs evaluated %llu (%.1f/px) of %llu, "
                  "avg cut %.1f",
                  method.c_str(), width, height, static_cast<unsigned long long>(pixels), spp,
                  static_cast<unsigned long long>(lightPoints), threads, timeLoad, timeBuild,
                  timeRender, timeTotal, static_cast<unsigned long long>(totals.shadowRays),
                  static_cast<double>(totals.shadowRays) / px,
                  static_cast<unsigned long long>(totals.pairsEvaluated),
                  static_cast<double>(totals.pairsEvaluated) / px,
                  static_cast<unsigned long long>(pairsTotal()), avgCutSize());
    std::string out = buf;
    if (totals.nonFinite > 0)
        out += "\n  warning: " + std::to_string(totals.nonFinite) +
               " cut nodes had a NaN bound or a non-finite estimate (refined, or dropped)";
    return out;
}

}  // namespace mdlc
