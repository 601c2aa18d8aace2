#include "job/report_frames.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/log.h"
#include "image/image_io.h"
#include "job/frames.h"
#include "job/report_html.h"

namespace mdlc::job {

std::string frameFolder(int f) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "frame_%04d", f);
    return buf;
}

namespace {

/// The metrics a summary row averages, by their JSON key.
const char* const kColumns[] = {"time_render_s",   "speedup",       "shadow_rays_per_pixel",
                                "pairs_per_pixel", "rmse",          "rel_mse",
                                "mean_rel_error",  "rel_error_p99", "fraction_over_threshold"};

}  // namespace

nlohmann::json FramesReport::toJson() const {
    nlohmann::json j;
    j["frames"] = frames;
    j["rows"] = nlohmann::json::array();
    if (reports.empty()) return j;
    // Per method: the frames' metrics, their mean, and the frame where relMSE is largest.
    nlohmann::json summary = nlohmann::json::object();
    for (size_t m = 0; m < reports.front().methods.size(); ++m) {
        const std::string name = reports.front().methods[m].method;
        std::map<std::string, double> sum;
        std::map<std::string, int> count;
        int worst = -1;
        double worstRelMse = -1;
        for (size_t i = 0; i < reports.size(); ++i) {
            const nlohmann::json mj = reports[i].methods[m].metrics.toJson();
            nlohmann::json row = {{"frame", frames[i]},
                                  {"method", name},
                                  {"page", frameFolder(frames[i]) + "/report.html"}};
            for (const char* c : kColumns) {
                row[c] = mj.value(c, nlohmann::json());
                if (mj.contains(c) && mj[c].is_number() && std::isfinite(mj[c].get<double>())) {
                    sum[c] += mj[c].get<double>();
                    ++count[c];
                }
            }
            j["rows"].push_back(row);
            const double e = reports[i].methods[m].metrics.relMse;
            if (e > worstRelMse) worstRelMse = e, worst = frames[i];
        }
        nlohmann::json s;
        for (const char* c : kColumns)
            s["mean"][c] = count[c] ? nlohmann::json(sum[c] / count[c]) : nlohmann::json();
        s["worst_frame"] = worst;
        s["worst_rel_mse"] = worstRelMse;
        summary[name] = s;
    }
    j["summary"] = summary;
    j["flip"] = kFlipNote;
    return j;
}

FramesReport runFramesReport(const scene::SceneDesc& desc, const ReportOptions& o,
                             const std::vector<int>& frames,
                             const integrator::MethodTable& methods) {
    if (frames.empty()) throw Error("--frames: no frame to report");
    checkReport(o, methods);
    if (o.job.frame.time) throw Error("--frames and --time exclude each other");
    FramesReport r;
    r.frames = frames;
    for (size_t i = 0; i < frames.size(); ++i) {
        ReportOptions fo = o;
        fo.job.frame.frame = static_cast<float>(frames[i]);
        fo.outDir = (std::filesystem::path(o.outDir) / frameFolder(frames[i])).string();
        log::info("report: frame " + std::to_string(frames[i]) + " (" + std::to_string(i + 1) +
                  " of " + std::to_string(frames.size()) + ")");
        r.reports.push_back(runReport(desc, fo, methods));
    }
    const std::filesystem::path dir(o.outDir);
    image::writeFileAtomic((dir / "report.json").string(), r.toJson().dump(2) + "\n");
    image::writeFileAtomic((dir / "report.html").string(), framesReportHtml(r));
    log::info("report: wrote " + (dir / "report.html").string() + " and report.json (" +
              std::to_string(frames.size()) + " frames)");
    return r;
}

std::string framesReportHtml(const FramesReport& r) {
    const nlohmann::json j = r.toJson();
    auto num = [](const nlohmann::json& v, const char* fmt) {
        if (!v.is_number()) return std::string("–");
        char buf[64];
        std::snprintf(buf, sizeof buf, fmt, v.get<double>());
        return std::string(buf);
    };
    auto cells = [&](const nlohmann::json& m) {
        return "<td>" + num(m["time_render_s"], "%.3f s") + "</td><td>" +
               num(m["speedup"], "%.1f×") + "</td><td>" + num(m["shadow_rays_per_pixel"], "%.1f") +
               "</td><td>" + num(m["pairs_per_pixel"], "%.1f") + "</td><td>" +
               num(m["rmse"], "%.3g") + "</td><td>" + num(m["rel_mse"], "%.3g") + "</td><td>" +
               num(m["mean_rel_error"], "%.3g") + "</td><td>" + num(m["rel_error_p99"], "%.3g") +
               "</td><td>" +
               num(m["fraction_over_threshold"].is_number()
                       ? nlohmann::json(100.0 * m["fraction_over_threshold"].get<double>())
                       : nlohmann::json(),
                   "%.2f%%") +
               "</td>";
    };
    std::string h =
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>mdlc report: frames " +
        htmlEscape(formatFrames(r.frames)) +
        "</title><style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:3px "
        "8px;text-align:right;white-space:nowrap}th{background:#eee}"
        "tr.summary td{font-weight:bold;background:#f6f6f6}</style></head><body>";
    h += "<h1>mdlc report, " + std::to_string(r.frames.size()) + " frames</h1>";
    if (!r.reports.empty())
        h += "<p>" + htmlEscape(r.reports.front().scene) + ", " +
             std::to_string(r.reports.front().width) + "×" +
             std::to_string(r.reports.front().height) + ", " +
             std::to_string(r.reports.front().spp) +
             " spp. Each frame's row links to its own "
             "page (images, heatmaps). " +
             htmlEscape(kFlipNote) + "</p>";
    h += "<table><tr><th>frame</th><th>method</th><th>render time</th><th>speed-up</th>"
         "<th>shadow rays/px</th><th>pairs/px</th><th>RMSE</th><th>relMSE</th>"
         "<th>mean rel. error</th><th>99% within</th><th>over threshold</th></tr>";
    for (const auto& row : j["rows"])
        h += "<tr><td><a href=\"" + htmlEscape(row["page"].get<std::string>()) + "\">" +
             std::to_string(row["frame"].get<int>()) + "</a></td><td>" +
             htmlEscape(row["method"].get<std::string>()) + "</td>" + cells(row) + "</tr>";
    if (j.contains("summary"))
        for (const auto& [name, s] : j["summary"].items())
            h += "<tr class=\"summary\"><td>mean (worst: frame " +
                 std::to_string(s["worst_frame"].get<int>()) + ")</td><td>" + htmlEscape(name) +
                 "</td>" + cells(s["mean"]) + "</tr>";
    h += "</table></body></html>\n";
    return h;
}

}  // namespace mdlc::job
