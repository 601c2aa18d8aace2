#include "job/frames.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace mdlc::job {

namespace {

constexpr long long kMaxFrame = 100000000;  // keeps every range's size and padding sane
// Frames in one --frames: a feature film at 24 fps is about 150,000; a million keeps parsing and
// the per-frame checks within seconds (a fuzzed '4-1111111' took over 10 s under ASan).
constexpr long long kMaxFrames = 1000000;

bool allDigits(const std::string& s) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

int number(const std::string& s, const std::string& item, const char* what) {
    if (!allDigits(s))
        throw Error("--frames: '" + item + "': " + what + " '" + s +
                    "' is not a frame number (a whole number >= 0)");
    if (s.size() > 9 || std::stoll(s) > kMaxFrame)
        throw Error("--frames: '" + item + "': " + what + " " + s + " is too large");
    return static_cast<int>(std::stoll(s));
}

std::string trim(const std::string& s) {
    size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

}  // namespace

std::vector<int> parseFrames(const std::string& text) {
    if (trim(text).empty()) throw Error("--frames: the range is empty");
    std::vector<int> frames;
    struct Range {
        int first, last, step;
        std::string item;
    };
    std::vector<Range> ranges;
    std::stringstream ss(text);
    std::string raw;
    while (std::getline(ss, raw, ',')) {
        const std::string item = trim(raw);
        if (item.empty()) throw Error("--frames '" + text + "': empty item in the list");
        std::string range = item;
        int step = 1;
        if (size_t colon = item.find(':'); colon != std::string::npos) {
            range = item.substr(0, colon);
            const std::string s = item.substr(colon + 1);
            if (!allDigits(s))
                throw Error("--frames: '" + item + "': the step '" + s +
                            "' is not a whole number >= 1");
            step = number(s, item, "step");
            if (step < 1) throw Error("--frames: '" + item + "': the step must be at least 1");
            if (range.find('-') == std::string::npos)
                throw Error("--frames: '" + item + "': a step needs a range (A-B:STEP)");
        }
        int first = 0, last = 0;
        if (size_t dash = range.find('-'); dash != std::string::npos) {
            const std::string a = range.substr(0, dash), b = range.substr(dash + 1);
            if (a.empty())
                throw Error("--frames: '" + item +
                            "': missing start (negative frames are not "
                            "allowed)");
            if (b.empty()) throw Error("--frames: '" + item + "': missing end of the range");
            first = number(a, item, "start");
            last = number(b, item, "end");
            if (last < first)
                throw Error("--frames: '" + item + "': the end " + std::to_string(last) +
                            " is before the start " + std::to_string(first));
        } else {
            first = last = number(range, item, "frame");
        }
        if ((static_cast<long long>(last) - first) / step + 1 +
                static_cast<long long>(frames.size()) >
            kMaxFrames)
            throw Error("--frames '" + text + "': more than " + std::to_string(kMaxFrames) +
                        " frames (a longer job is several ranges)");
        ranges.push_back({first, last, step, item});
        for (long long f = first; f <= last; f += step) frames.push_back(static_cast<int>(f));
    }
    // A frame given twice: one bit per frame number between the smallest and the largest (at
    // most kMaxFrame bits, 12.5 MB), because a range may hold a million frames (a map of them
    // took seconds under ASan, a fuzz_cli timeout). The error names the first repeat in the
    // order given, and the first two items that give it.
    const auto [lo, hi] = std::minmax_element(frames.begin(), frames.end());
    std::vector<bool> seen(static_cast<size_t>(*hi - *lo) + 1);
    for (const int f : frames) {
        if (!seen[f - *lo]) {
            seen[f - *lo] = true;
            continue;
        }
        std::vector<const std::string*> givers;  // at least two: f was given before
        for (const Range& r : ranges)
            if (f >= r.first && f <= r.last && (f - r.first) % r.step == 0)
                givers.push_back(&r.item);
        throw Error("--frames '" + text + "': frame " + std::to_string(f) + " appears twice (in '" +
                    *givers[0] + "' and '" + *givers[1] + "')");
    }
    return frames;
}

std::string formatFrames(const std::vector<int>& frames) {
    std::string out;
    for (size_t i = 0; i < frames.size();) {
        size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
        if (!out.empty()) out += ',';
        out += std::to_string(frames[i]);
        if (j > i) out += '-' + std::to_string(frames[j]);
        i = j + 1;
    }
    return out;
}

namespace {

/// Calls field(pos, length, width) for each frame field of the pattern, left to right.
template <class F>
void forEachField(const std::string& p, F field) {
    for (size_t i = 0; i < p.size();) {
        if (p[i] == '#') {
            size_t j = i;
            while (j < p.size() && p[j] == '#') ++j;
            field(i, j - i, static_cast<int>(j - i));
            i = j;
        } else if (p[i] == '%') {
            size_t j = i + 1;
            int width = 0;
            if (j < p.size() && p[j] == '0') {
                ++j;
                size_t k = j;
                while (j < p.size() && std::isdigit(static_cast<unsigned char>(p[j]))) ++j;
                if (j == k || j - k > 2) {  // "%0d" or absurd widths: not a field
                    ++i;
                    continue;
                }
                width = std::stoi(p.substr(k, j - k));
            }
            if (j < p.size() && p[j] == 'd') {
                field(i, j + 1 - i, width);
                i = j + 1;
            } else {
                ++i;
            }
        } else {
            ++i;
        }
    }
}

}  // namespace

bool hasFrameField(const std::string& pattern) {
    bool any = false;
    forEachField(pattern, [&](size_t, size_t, int) { any = true; });
    return any;
}

std::string expandPattern(const std::string& pattern, int frame) {
    std::string out;
    size_t at = 0;
    forEachField(pattern, [&](size_t pos, size_t len, int width) {
        out += pattern.substr(at, pos - at);
        char buf[32];
        std::snprintf(buf, sizeof buf, "%0*d", width, frame);
        out += buf;
        at = pos + len;
    });
    return out + pattern.substr(at);
}

std::vector<std::vector<int>> chunkFrames(const std::vector<int>& frames, int size) {
    if (size < 1) throw Error("--chunk must be at least 1");
    std::vector<std::vector<int>> chunks;
    for (size_t i = 0; i < frames.size(); i += static_cast<size_t>(size))
        chunks.emplace_back(frames.begin() + static_cast<long>(i),
                            frames.begin() + static_cast<long>(std::min(frames.size(), i + size)));
    return chunks;
}

}  // namespace mdlc::job
