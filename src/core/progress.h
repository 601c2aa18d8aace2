#pragma once
// Progress on stderr for long work: done fraction, rate and time left. On a terminal one line
// is rewritten in place (at most ~4 times a second); otherwise (logs, CI) a line is printed
// every 10%. Thread-safe: advance() may be called from worker threads.

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace mdlc {

/// A duration for humans: "m:ss", or "h:mm:ss" from an hour; "--:--" when unknown (negative,
/// NaN or absurdly long).
std::string formatDuration(double seconds);

/// Seconds of the steady clock since t.
double secondsSince(std::chrono::steady_clock::time_point t);

class Progress {
  public:
    /// total units of work (e.g. pixels); unit names them in the rate ("px/s").
    Progress(std::string label, uint64_t total, std::string unit, bool enabled);
    ~Progress();
    /// Counts n more units done. Throws Cancelled (core/cancel.h) once a stop was requested, so
    /// that every loop reporting progress is also a loop that stops.
    void advance(uint64_t n);
    /// Prints the final line (100%, elapsed time). Idempotent.
    void finish();
    /// Text put before the label of every progress line from now on (the batch renderer's
    /// position in its frame range: frames done and left, time per frame, time left); empty
    /// by default.
    static void setContext(std::string context);

  private:
    void print(uint64_t done, bool final);
    std::string label_, unit_;
    uint64_t total_;
    bool enabled_, tty_;
    std::atomic<uint64_t> done_{0};
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_;
    int lastDecile_ = 0;
    bool finished_ = false;
    std::mutex mutex_;
};

}  // namespace mdlc
