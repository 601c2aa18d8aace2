#pragma once
// The comparison report's page: one self-contained HTML file (every image embedded as a
// base64 PNG data URI) with the images side by side and the table of numbers.

#include <string>

namespace mdlc::job {

struct Report;

/// Why the page has no FLIP column; also written into report.json under "flip".
inline constexpr const char* kFlipNote =
    "FLIP is not reported: it is not implemented here faithfully to NVIDIA's published "
    "definition and checked against NVIDIA's own implementation, so no FLIP number is given.";

/// RFC 4648 base64 (standard alphabet, '=' padding) of bytes.
std::string base64(const std::string& bytes);

/// Text with &, <, >, " and ' escaped for HTML.
std::string htmlEscape(const std::string& text);

/// The page of a report whose files are in `folder` (the PNGs it names are read
/// and embedded). Throws mdlc::Error naming a file that cannot be read.
std::string reportHtml(const Report& report, const std::string& folder);

}  // namespace mdlc::job
