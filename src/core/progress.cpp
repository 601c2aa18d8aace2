#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

#include "core/cancel.h"

namespace mdlc {

std::string formatDuration(double s) {
    if (!(s >= 0.0) || s > 1e7) return "--:--";
    auto t = static_cast<long long>(s + 0.5);
    char buf[32];
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%lld:%02lld", t / 60, t % 60);
    return buf;
}

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

namespace {
std::mutex g_contextMutex;
std::string g_context;

std::string context() {
    std::lock_guard<std::mutex> lock(g_contextMutex);
    return g_context;
}
}  // namespace

void Progress::setContext(std::string c) {
    std::lock_guard<std::mutex> lock(g_contextMutex);
    g_context = std::move(c);
}

Progress::Progress(std::string label, uint64_t total, std::string unit, bool enabled)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      enabled_(enabled),
      tty_(isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() {
    finish();
}

void Progress::advance(uint64_t n) {
    throwIfCancelled();
    uint64_t done = done_.fetch_add(n) + n;
    if (!enabled_) return;
    auto now = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock() || finished_) return;
    if (tty_) {
        if (now - last_ < std::chrono::milliseconds(250)) return;
    } else {
        int decile = total_ ? static_cast<int>(10 * done / total_) : 10;
        if (decile <= lastDecile_) return;
        lastDecile_ = decile;
    }
    last_ = now;
    print(done, false);
}

void Progress::print(uint64_t done, bool final) {
    double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double frac = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    double left = rate > 0 ? static_cast<double>(total_ - std::min(done, total_)) / rate : -1.0;
    char buf[512];
    const std::string label = context() + label_;
    if (final && done < total_)  // finished early: the run was stopped (core/cancel.h)
        std::snprintf(buf, sizeof buf, "%s stopped at %.1f%% after %s", label.c_str(), 100.0 * frac,
                      formatDuration(elapsed).c_str());
    else if (final)
        std::snprintf(buf, sizeof buf, "%s 100.0%%  %.0f %s/s  done in %s", label.c_str(), rate,
                      unit_.c_str(), formatDuration(elapsed).c_str());
    else
        std::snprintf(buf, sizeof buf, "%s %5.1f%%  %.0f %s/s  %s left", label.c_str(),
                      100.0 * frac, rate, unit_.c_str(), formatDuration(left).c_str());
    if (tty_)
        std::fprintf(stderr, "\r%s\033[K%s", buf, final ? "\n" : "");
    else
        std::fprintf(stderr, "%s\n", buf);
    std::fflush(stderr);
}

void Progress::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    finished_ = true;
    if (enabled_) print(done_.load(), true);
}

}  // namespace mdlc
