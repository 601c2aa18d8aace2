#pragma once
// Shared helpers for the test executables: scratch directories and running the mdlc program.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

/// Non-fatal check that `text` contains `part`, printing both on failure.
#define EXPECT_CONTAINS(text, part)                                         \
    do {                                                                    \
        const std::string text_ = (text), part_ = (part);                   \
        EXPECT_NE(text_.find(part_), std::string::npos)                     \
            << "  text: " << text_ << "\n  expected to contain: " << part_; \
    } while (0)

namespace mdlc::test {

/// A fresh directory under the system temp dir, removed (recursively) on destruction.
class TempDir {
  public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::string file(const std::string& name) const { return (path_ / name).string(); }

  private:
    std::filesystem::path path_;
};

struct RunResult {
    int exitCode = -1;  ///< the program's exit status; 128+N if killed by signal N
    std::string out, err;
};

/// Starts the built mdlc program with args (no shell): its stdin is /dev/null, its stdout and
/// stderr are outFd and errFd (-1: /dev/null). Returns the child's pid; the caller closes its
/// own copies of the descriptors and reaps the child.
int spawnMdlc(const std::vector<std::string>& args, int outFd, int errFd);

/// Runs the built mdlc program with args (no shell), capturing stdout and stderr.
/// Kills it and reports exitCode = -2 if it runs longer than timeoutSeconds.
RunResult runMdlc(const std::vector<std::string>& args, int timeoutSeconds = 120);

/// The message of the mdlc::Error f throws, or "<no mdlc::Error thrown>".
std::string errorMessage(const std::function<void()>& f);

/// Writes text to a file (creating parent directories).
void writeText(const std::string& path, const std::string& text);

/// Path of the project's scenes/ folder and of tests/data (the Khronos samples the tests read,
/// with their licences: tests/data/gltf-samples/README.md).
std::string scenesDir();
std::string testDataDir();

}  // namespace mdlc::test
