#include "job/report_html.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "job/report.h"

namespace mdlc::job {

namespace {

std::string readFile(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error("report: cannot read " + path);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::string fmt(const char* format, double v) {
    if (std::isinf(v)) return v > 0 ? "&infin;" : "&minus;&infin;";
    if (std::isnan(v)) return "&mdash;";
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

/// An <img> of a PNG in the folder, embedded as a data URI, with its caption.
std::string figure(const std::string& dir, const std::string& file, const std::string& caption) {
    const std::string data = base64(readFile((std::filesystem::path(dir) / file).string()));
    return "<figure><img alt=\"" + htmlEscape(file) + "\" src=\"data:image/png;base64," + data +
           "\"><figcaption>" + caption + "</figcaption></figure>";
}

const char* kStyle = R"(
body { font-family: system-ui, sans-serif; margin: 16px 24px; color: #222; background: #fafafa; }
h1 { font-size: 20px; margin: 0 0 4px; }
p.meta { margin: 0 0 12px; color: #555; font-size: 13px; }
table { border-collapse: collapse; font-size: 13px; margin-bottom: 16px; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
th { background: #eee; } td:first-child, th:first-child { text-align: left; }
tr.ref td { color: #555; background: #f0f0f0; }
.grid { display: grid; gap: 8px; align-items: start; margin-bottom: 8px; }
.rowname { font-weight: bold; font-size: 13px; align-self: center; }
figure { margin: 0; } img { width: 100%; image-rendering: pixelated; display: block; }
figcaption { font-size: 11px; color: #555; }
.notes { font-size: 12px; color: #444; max-width: 1100px; }
)";

}  // namespace

std::string base64(const std::string& bytes) {
    static const char* kAlphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) |
                           (static_cast<uint8_t>(bytes[i + 1]) << 8) |
                           static_cast<uint8_t>(bytes[i + 2]);
        for (int k = 18; k >= 0; k -= 6) out += kAlphabet[(v >> k) & 63];
    }
    if (i + 1 == bytes.size()) {
        const uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == bytes.size()) {
        const uint32_t v =
            (static_cast<uint8_t>(bytes[i]) << 16) | (static_cast<uint8_t>(bytes[i + 1]) << 8);
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += kAlphabet[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

std::string htmlEscape(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&#39;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string reportHtml(const Report& r, const std::string& folder) {
    const ReportOptions& o = r.options;
    const std::string& dir = folder;
    const std::string refName =
        r.reference.method.empty() ? htmlEscape(r.referenceFile) : htmlEscape(r.reference.method);
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      << "<title>mdlc report: " << htmlEscape(r.scene) << "</title><style>" << kStyle
      << "</style></head><body>\n";
    h << "<h1>mdlc report: " << htmlEscape(r.scene) << "</h1>\n";
    h << "<p class=\"meta\">" << r.window.width() << "&times;" << r.window.height() << " px";
    if (!(r.window == image::Window{0, 0, r.width, r.height}))
        h << " (crop of " << r.width << "&times;" << r.height << ")";
    h << ", " << r.spp << " spp, " << r.lightPoints << " light points, seed " << o.job.seed
      << "; every method rendered from one frame (the same light points and gather points). "
      << "Reference: " << refName << ". Threshold " << fmt("%g", o.threshold) << ", floor "
      << fmt("%g", o.floor) << ", relMSE &epsilon; " << fmt("%g", o.relMseEpsilon) << ".</p>\n";

    // The table.
    h << "<table>\n<tr><th>method</th><th>render time (s)</th><th>speed-up</th>"
      << "<th>shadow rays / pixel</th><th>pairs / pixel</th><th>RMSE</th><th>relMSE</th>"
      << "<th>mean rel. error</th><th>p99 rel. error</th><th>pixels over threshold</th></tr>\n";
    {
        const MethodMetrics& m = r.reference.metrics;
        h << "<tr class=\"ref\"><td>" << refName << " (reference)</td><td>"
          << (r.referenceTimeKnown ? fmt("%.3f", m.timeRender) : "&mdash;") << "</td><td>"
          << (r.reference.method.empty() ? "&mdash;" : "1&times;") << "</td><td>"
          << fmt("%.1f", m.raysPerPixel) << "</td><td>" << fmt("%.1f", m.pairsPerPixel)
          << "</td><td>0</td><td>0</td><td>0</td><td>0</td><td>0%</td></tr>\n";
    }
    for (const ReportEntry& e : r.methods) {
        const MethodMetrics& m = e.metrics;
        h << "<tr><td>" << htmlEscape(e.method) << "</td><td>" << fmt("%.3f", m.timeRender)
          << "</td><td>" << fmt("%.1f&times;", m.speedup) << "</td><td>"
          << fmt("%.1f", m.raysPerPixel) << "</td><td>" << fmt("%.1f", m.pairsPerPixel)
          << "</td><td>" << fmt("%.4g", m.rmse) << "</td><td>" << fmt("%.4g", m.relMse)
          << "</td><td>" << fmt("%.4g", m.meanRelError) << "</td><td>" << fmt("%.4g", m.relErrorP99)
          << "</td><td>" << fmt("%.2f%%", 100.0 * m.fractionOver) << "</td></tr>\n";
    }
    h << "</table>\n";

    // The images: one row per method, the reference first.
    bool anchors = false;
    for (const ReportEntry& e : r.methods) anchors = anchors || e.files.count("anchor");
    const int columns = anchors ? 5 : 4;
    h << "<div class=\"grid\" style=\"grid-template-columns: 90px repeat(" << columns
      << ", 1fr)\">\n";
    h << "<div class=\"rowname\">" << refName << "<br>(reference)</div>"
      << figure(dir, r.reference.files.at("image"), "reference image");
    for (int c = 1; c < columns; ++c) h << "<div></div>";
    h << "\n";
    for (const ReportEntry& e : r.methods) {
        const std::string n = htmlEscape(e.method);
        h << "<div class=\"rowname\">" << n << "</div>"
          << figure(dir, e.files.at("image"), n + " image")
          << figure(dir, e.files.at("error"),
                    "relative error vs the reference, 0 to " + fmt("%g", o.errorMapMax))
          << figure(dir, e.files.at("cutsize"),
                    "cut size per pixel, 0 to " + fmt("%g", r.cutSizeMax))
          << figure(dir, e.files.at("rays"), "shadow rays per pixel, 0 to " + fmt("%g", r.raysMax));
        if (e.files.count("anchor"))
            h << figure(dir, e.files.at("anchor"),
                        "anchor pixels (magenta), " + fmt("%.1f%%", 100.0 * e.anchorFraction) +
                            " of the image");
        else if (anchors)
            h << "<div></div>";
        h << "\n";
    }
    h << "</div>\n";

    h << "<div class=\"notes\"><p><b>Metrics</b> (R, G, B against the reference; "
         "docs/report.md). Render time excludes building the light trees; speed-up is the "
         "reference's render time over the method's. Shadow rays and pairs evaluated are per "
         "rendered pixel. RMSE: root mean square error over pixels and channels. relMSE: the "
         "mean over pixels and channels of (v &minus; r)&sup2; / (r&sup2; + &epsilon;). Mean "
         "relative error: the mean, over pixels with a channel above the floor, of the worst "
         "channel's |v &minus; r| / max(|r|, floor). p99: the smallest relative tolerance 99% "
         "of the pixels are within (a pixel whose error is within the floor needs none). "
         "Pixels over threshold: the share of pixels with a channel whose error exceeds both "
         "threshold &middot; |r| and the floor.</p><p>"
      << kFlipNote << "</p></div>\n";
    h << "</body></html>\n";
    return h.str();
}

}  // namespace mdlc::job
