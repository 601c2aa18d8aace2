#include "core/log.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "core/error.h"

namespace mdlc::log {
namespace {
std::atomic<bool> gQuiet{false};
std::atomic<int> gWarnings{0};
std::mutex gMutex;
void emit(const char* prefix, const std::string& msg) {
    std::lock_guard<std::mutex> lock(gMutex);
    std::fprintf(stderr, "%s%s\n", prefix, msg.c_str());
}
}  // namespace

void setQuiet(bool q) {
    gQuiet = q;
}
bool quiet() {
    return gQuiet;
}
void error(const std::string& msg) {
    emit("mdlc: error: ", msg);
}
void warn(const std::string& msg) {
    ++gWarnings;
    emit("mdlc: warning: ", msg);
}
void info(const std::string& msg) {
    if (!gQuiet) emit("", msg);
}
int warningCount() {
    return gWarnings;
}

}  // namespace mdlc::log

namespace mdlc {
void checkFailed(const char* expr, const char* file, int line, const std::string& msg) {
    std::fprintf(stderr, "mdlc: internal check failed: %s at %s:%d: %s\n", expr, file, line,
                 msg.c_str());
    std::abort();
}
}  // namespace mdlc
