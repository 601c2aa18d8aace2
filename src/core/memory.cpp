#include "core/memory.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace mdlc {

namespace {

/// The number in the first line of `path`, or 0 when it is missing or not a number ("max").
uint64_t readLimit(const char* path) {
    std::ifstream f(path);
    std::string line;
    if (!f || !std::getline(f, line) || line.empty()) return 0;
    uint64_t v = 0;
    for (char c : line) {
        if (c < '0' || c > '9') return 0;
        v = v * 10 + static_cast<uint64_t>(c - '0');
    }
    return v;
}

}  // namespace

uint64_t usableMemoryBytes(std::string* source) {
    // MDLC_MEMORY_LIMIT: a limit the user (or a farm's job script) sets, in bytes or with a
    // K, M, G or T suffix (binary units).
    if (const char* env = std::getenv("MDLC_MEMORY_LIMIT")) {
        char* end = nullptr;
        const double v = std::strtod(env, &end);
        double scale = 1;
        if (end && *end) {
            switch (*end) {
                case 'K':
                case 'k':
                    scale = 1024.0;
                    break;
                case 'M':
                case 'm':
                    scale = 1024.0 * 1024;
                    break;
                case 'G':
                case 'g':
                    scale = 1024.0 * 1024 * 1024;
                    break;
                case 'T':
                case 't':
                    scale = 1024.0 * 1024 * 1024 * 1024;
                    break;
                default:
                    scale = 0;
            }
        }
        if (end != env && v > 0 && scale > 0 && v * scale < 1.8e19) {
            if (source) *source = "MDLC_MEMORY_LIMIT is";
            return static_cast<uint64_t>(v * scale);
        }
    }
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    uint64_t bytes = pages > 0 && page > 0 ? static_cast<uint64_t>(pages) * page : 0;
    if (source) *source = "this machine has";
    // The process's own cgroup is mounted at /sys/fs/cgroup in a container; on a host the limit
    // of a service's cgroup is under its path, which is not looked for.
    uint64_t limit = readLimit("/sys/fs/cgroup/memory.max");
    if (limit == 0) limit = readLimit("/sys/fs/cgroup/memory/memory.limit_in_bytes");
    if (limit > 0 && (bytes == 0 || limit < bytes)) {
        bytes = limit;
        if (source) *source = "the cgroup's limit is";
    }
    return bytes;
}

std::string formatBytes(double bytes) {
    static const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int u = 0;
    while (bytes >= 1000.0 && u < 6) {  // "0.98 GiB", not "1008 MiB"
        bytes /= 1024.0;
        ++u;
    }
    char b[32];
    if (u == 0 || bytes >= 10.0)
        std::snprintf(b, sizeof b, "%.0f %s", bytes, units[u]);
    else
        std::snprintf(b, sizeof b, "%.1f %s", bytes, units[u]);
    return b;
}

}  // namespace mdlc
