// The cancellation flag, the signal handlers and the registry of live temporary files
// (core/cancel.h). Everything the handlers touch is a lock-free atomic or a static array, and
// they call only async-signal-safe functions (write, unlink, alarm, _exit).

#include "core/cancel.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

namespace mdlc {

namespace {

std::atomic<int> g_signal{0};  // the signal that asked for the stop; 0: none
std::atomic<int> g_mode{static_cast<int>(CancelMode::Cooperative)};

constexpr int kSlots = 256;
constexpr size_t kPathMax = 4096;
// A slot is free (0), being filled (1) or holds a live temporary file's path (2). The handler
// reads only slots in state 2; the owner frees a slot after its file is renamed or removed.
std::atomic<int> g_slotState[kSlots];
char g_slotPath[kSlots][kPathMax];

static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

void writeStderr(const char* s) {
    // Best effort: nothing can be done about a failed write to stderr in a handler.
    ssize_t n = ::write(2, s, std::strlen(s));
    (void)n;
}

void removeTempFiles() {
    // Files first, then folders (a staging folder, job/report.cpp): rmdir() of a file and
    // unlink() of a folder fail harmlessly, and a folder empties once its files are gone.
    for (int i = 0; i < kSlots; ++i)
        if (g_slotState[i].load(std::memory_order_acquire) == 2) ::unlink(g_slotPath[i]);
    for (int i = 0; i < kSlots; ++i)
        if (g_slotState[i].load(std::memory_order_acquire) == 2) ::rmdir(g_slotPath[i]);
}

[[noreturn]] void forcedExit(int sig) {
    removeTempFiles();
    ::_exit(128 + sig);
}

extern "C" void onSignal(int sig) {
    if (sig == SIGALRM) {  // the grace period after the first signal is over
        const int first = g_signal.load();
        writeStderr("mdlc: still running 1 s after the signal; exiting now\n");
        forcedExit(first ? first : SIGINT);
    }
    int expected = 0;
    if (!g_signal.compare_exchange_strong(expected, sig)) {
        writeStderr("mdlc: second signal; exiting now\n");
        forcedExit(expected);
    }
    if (g_mode.load() == static_cast<int>(CancelMode::Immediate)) forcedExit(sig);
    writeStderr(sig == SIGTERM ? "mdlc: SIGTERM: stopping (send it again to exit at once)\n"
                               : "mdlc: SIGINT: stopping (press Ctrl-C again to exit at once)\n");
    ::alarm(kCancelGraceSeconds);
}

}  // namespace

std::string Cancelled::message() const {
    const char* name = signal_ == SIGINT ? "SIGINT" : signal_ == SIGTERM ? "SIGTERM" : nullptr;
    return std::string("interrupted (") + (name ? name : "signal " + std::to_string(signal_)) + ")";
}

void installCancelHandlers(CancelMode mode) {
    g_mode.store(static_cast<int>(mode));
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    // SA_RESTART: a read or write interrupted by the first signal carries on; the loops that
    // poll the flag stop the run.
    sa.sa_flags = SA_RESTART;
    for (int sig : {SIGINT, SIGTERM, SIGALRM}) ::sigaction(sig, &sa, nullptr);
}

bool cancelRequested() {
    return g_signal.load(std::memory_order_relaxed) != 0;
}

int cancelSignal() {
    return g_signal.load(std::memory_order_relaxed);
}

void throwIfCancelled() {
    const int sig = g_signal.load(std::memory_order_relaxed);
    if (sig != 0) throw Cancelled(sig);
}

void requestCancel(int sig) {
    int expected = 0;
    g_signal.compare_exchange_strong(expected, sig);
}

void resetCancel() {
    g_signal.store(0);
}

int registerTempFile(const std::string& path) {
    if (path.size() >= kPathMax) return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (!g_slotState[i].compare_exchange_strong(expected, 1)) continue;
        std::memcpy(g_slotPath[i], path.c_str(), path.size() + 1);
        g_slotState[i].store(2, std::memory_order_release);
        return i;
    }
    return -1;
}

void unregisterTempFile(int handle) {
    if (handle < 0 || handle >= kSlots) return;
    g_slotState[handle].store(0, std::memory_order_release);
}

}  // namespace mdlc
