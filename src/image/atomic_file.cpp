// Temporary-file-then-rename writes (see atomic_file.h) and writeFileAtomic.

#include "image/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "core/cancel.h"
#include "core/error.h"
#include "image/image_io.h"

namespace mdlc::image {
namespace detail {

namespace {
// Distinguishes temporary files of concurrent writers in the same process (the PID separates
// processes), so two threads writing the same destination never share a temporary file.
std::atomic<unsigned> g_tempCounter{0};

std::string errnoMessage(int err) {
    return std::error_code(err, std::generic_category()).message();
}
}  // namespace

TempFile::TempFile(const std::string& dest, const std::string& ext) : dest_(dest) {
    namespace fs = std::filesystem;
    fs::path p(dest);
    fs::path dir = p.parent_path();
    // Appended piecewise: GCC 12 emits a false -Wrestrict for `"." + std::string(...)`.
    std::string name(".");
    name += p.filename().string();
    name += '.';
    name += std::to_string(::getpid());
    name += '.';
    name += std::to_string(g_tempCounter.fetch_add(1));
    name += ".tmp";
    name += ext;
    tmp_ = (dir.empty() ? fs::path(name) : dir / name).string();
    // Tracked so that a forced exit on a signal removes it (core/cancel.h).
    tempHandle_ = registerTempFile(tmp_);
}

TempFile::~TempFile() {
    if (!committed_) {
        std::error_code ec;
        std::filesystem::remove(tmp_, ec);  // may not exist if the write failed early
    }
    unregisterTempFile(tempHandle_);
}

void TempFile::commit() {
    // Flush the data before the rename: otherwise a crash shortly after the rename can leave a
    // destination that exists but is empty (the rename reached the disk before the data).
    int fd = ::open(tmp_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        int err = errno;
        throw Error("cannot write " + dest_ + ": temporary file " + tmp_ +
                    " vanished: " + errnoMessage(err));
    }
    if (::fsync(fd) != 0) {
        int err = errno;
        ::close(fd);
        throw Error("cannot write " + dest_ + ": fsync failed: " + errnoMessage(err));
    }
    ::close(fd);
    std::error_code ec;
    std::filesystem::rename(tmp_, dest_, ec);
    if (ec)
        throw Error("cannot write " + dest_ + ": rename from " + tmp_ + " failed: " + ec.message());
    committed_ = true;
    unregisterTempFile(tempHandle_);
    tempHandle_ = -1;
}

}  // namespace detail

void writeFileAtomic(const std::string& path, const std::string& contents) {
    detail::TempFile tmp(path, ".tmp");
    // O_EXCL: the name is unique to this process and call; an existing file means a stale
    // leftover or a collision, and overwriting someone else's file is never right.
    int fd = ::open(tmp.path().c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
        int err = errno;
        throw Error("cannot write " + path + ": " + detail::errnoMessage(err));
    }
    const char* p = contents.data();
    size_t left = contents.size();
    while (left > 0) {
        ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            int err = errno;
            ::close(fd);
            throw Error("cannot write " + path + ": " + detail::errnoMessage(err));
        }
        p += n;
        left -= static_cast<size_t>(n);
    }
    if (::close(fd) != 0) {
        int err = errno;
        throw Error("cannot write " + path + ": " + detail::errnoMessage(err));
    }
    tmp.commit();
}

}  // namespace mdlc::image
