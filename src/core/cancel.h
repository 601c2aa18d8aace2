#pragma once
// Stopping a run when the user (or a farm's scheduler) asks: SIGINT and SIGTERM.
//
// One process-wide flag, set by an async-signal-safe handler (installCancelHandlers) and polled
// by the long loops: the tile driver per pixel row, every Progress::advance (so any loop that
// reports progress, recon's passes among them), the light tree build and the VPL paths. A poll
// that finds the flag set throws Cancelled, which unwinds the job: TBB cancels the other tasks
// of the loop and rethrows it in the calling thread, each temporary output file is removed by
// its owner's destructor (image/atomic_file.h), and the program exits with 128 + the signal
// (130 for SIGINT, 143 for SIGTERM).
//
// Two backstops make the stop prompt even where nothing polls (reading a scene, Embree's BVH
// build, one very long pixel): a second signal, or kCancelGraceSeconds after the first, removes
// every temporary file still registered (registerTempFile) and _exit()s at once with the same
// status. Files that were already renamed into place are complete, so nothing partial is ever
// left under a final name.

#include <string>

namespace mdlc {

/// Thrown by a poll after a stop was requested. Deliberately not a std::exception: the
/// `catch (const std::exception&)` of code that records a failure and carries on (a frame of a
/// batch) must not swallow it. Catch it by name.
class Cancelled {
  public:
    explicit Cancelled(int signal) : signal_(signal) {}
    int signal() const { return signal_; }
    /// 128 + the signal: the status a shell reports for a process the signal killed.
    int exitStatus() const { return 128 + signal_; }
    /// "interrupted (SIGINT)".
    std::string message() const;

  private:
    int signal_;
};

/// Seconds between the first signal and the forced exit (the second backstop above).
inline constexpr unsigned kCancelGraceSeconds = 1;

/// How the handlers answer the first signal.
enum class CancelMode {
    /// Set the flag, print one line on stderr and arm the grace alarm (SIGALRM); a second
    /// signal exits at once. For commands whose long loops poll (render, report).
    Cooperative,
    /// Remove the registered temporary files and exit at once: for commands with nothing to
    /// finish and no loop that polls (compare, make-sky).
    Immediate,
};

/// Installs the SIGINT and SIGTERM handlers (and SIGALRM's for the grace alarm); calling it
/// again changes the mode.
void installCancelHandlers(CancelMode mode = CancelMode::Cooperative);

/// True once a stop was requested. Cheap (a relaxed atomic load): poll it in inner loops.
bool cancelRequested();
/// The signal that requested the stop, 0 if none.
int cancelSignal();
/// Throws Cancelled when a stop was requested.
void throwIfCancelled();

/// Requests a stop as the signal `sig` would, without a signal and without the forced exit
/// (tests, and a caller that wants to stop a render from another thread).
void requestCancel(int sig);
/// Clears the flag (tests).
void resetCancel();

/// The live temporary files, removed by the forced exit (files first, then any registered empty
/// folder, so a staging folder can be registered too). registerTempFile copies `path`
/// (at most 4095 bytes; a longer one, or more than 256 at once, is not tracked and returns -1)
/// and returns a handle for unregisterTempFile, called once the file is renamed or removed.
/// Thread-safe and lock-free.
int registerTempFile(const std::string& path);
void unregisterTempFile(int handle);

}  // namespace mdlc
