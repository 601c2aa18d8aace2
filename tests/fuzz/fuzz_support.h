#pragma once
// What the fuzz targets share: a private scratch folder for the files a target hands to the
// code under test (which reads paths, not bytes), and the one-thread setting.
//
// Each target defines LLVMFuzzerInitialize and LLVMFuzzerTestOneInput. The same source is
// linked with libFuzzer (fuzz_<name>, MDLC_FUZZ=ON) or with replay_main.cpp (fuzz_<name>_replay,
// every build), so a target may not use anything of libFuzzer's.

#include <cstddef>
#include <cstdint>
#include <string>

namespace mdlc::fuzz {

/// A fresh, empty folder of this process (under /dev/shm when it exists, to keep per-input
/// writes off the disk; else $TMPDIR or /tmp), removed at exit. Created on the first call.
const std::string& scratchDir();

/// Writes bytes to scratchDir()/name (replacing it) and returns the file's path; aborts when
/// the write fails (the harness, not the code under test, would be broken).
std::string writeScratchFile(const std::string& name, const uint8_t* data, size_t size);

/// Runs TBB (and so the loader, Embree's BVH builds and the light code) on one thread: a fuzz
/// campaign gets its speed from many processes, and one thread keeps each execution
/// reproducible.
void useOneThread();

/// The images a target reads (textures, environment maps) may hold at most this many bytes of
/// float pixels: headers claiming more are refused (image/image_io.h), which keeps every
/// execution within libFuzzer's memory limit and fast.
inline constexpr uint64_t kMaxImageBytes = 4ull << 20;

/// The setup of a target that reads files with images: one thread, the scratch folder made,
/// and the image limit above. For LLVMFuzzerInitialize.
void initFileTarget();

}  // namespace mdlc::fuzz
