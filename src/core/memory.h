#pragma once
// How much memory this process may use, and byte counts for messages.

#include <cstdint>
#include <string>

namespace mdlc {

/// The memory this process can use: $MDLC_MEMORY_LIMIT when set (bytes, or with a K, M, G or T
/// suffix: 8G), else the machine's physical memory (sysconf), or the cgroup's limit when one is
/// set and smaller (cgroup v2 memory.max, else v1 memory.limit_in_bytes).
/// `source`, when given, receives where the figure came from ("this machine", "the cgroup
/// limit").
uint64_t usableMemoryBytes(std::string* source = nullptr);

/// "310 GiB", "1.5 GiB", "640 MiB", "12 KiB", "100 B": two significant figures at most.
std::string formatBytes(double bytes);

}  // namespace mdlc
