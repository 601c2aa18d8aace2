#pragma once
// Errors at the program's boundaries (loading, options, image I/O) are exceptions that carry
// where they happened. Hot per-sample code never throws; it uses MDLC_CHECK for invariants.

#include <stdexcept>
#include <string>

namespace mdlc {

/// Any user-facing failure: the message is complete and printed as is by the CLI.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// A scene that cannot be loaded. what() reads "FILE: JSON.PATH: message", for example
/// "box.gltf: meshes[2].primitives[0].attributes.NORMAL: accessor 17 has 12 elements, expected 36".
class LoadError : public Error {
  public:
    LoadError(const std::string& file, const std::string& jsonPath, const std::string& message)
        : Error(file + ": " + (jsonPath.empty() ? std::string() : jsonPath + ": ") + message),
          file_(file),
          jsonPath_(jsonPath) {}
    const std::string& file() const { return file_; }
    const std::string& jsonPath() const { return jsonPath_; }

  private:
    std::string file_, jsonPath_;
};

[[noreturn]] void checkFailed(const char* expr, const char* file, int line, const std::string& msg);

}  // namespace mdlc

/// Invariant check that stays on in release builds; prints the expression and a message.
#define MDLC_CHECK(cond, msg)                                               \
    do {                                                                    \
        if (!(cond)) ::mdlc::checkFailed(#cond, __FILE__, __LINE__, (msg)); \
    } while (0)
