#include "fuzz_support.h"

#include "image/image_io.h"

#include <tbb/global_control.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

namespace mdlc::fuzz {

namespace fs = std::filesystem;

namespace {

std::string makeScratchDir() {
    std::string parent = "/dev/shm";
    std::error_code ec;
    if (!fs::is_directory(parent, ec) || access(parent.c_str(), W_OK) != 0) {
        const char* tmp = std::getenv("TMPDIR");
        parent = tmp && *tmp ? tmp : "/tmp";
    }
    std::string tmpl = parent + "/mdlc-fuzz.XXXXXX";
    if (!mkdtemp(tmpl.data())) {
        std::perror(("mdlc fuzz: mkdtemp " + tmpl).c_str());
        std::abort();
    }
    return tmpl;
}

// Removes the scratch folder at exit (libFuzzer exits through exit() when a campaign ends).
struct ScratchDir {
    std::string path = makeScratchDir();
    ~ScratchDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

}  // namespace

const std::string& scratchDir() {
    static ScratchDir dir;
    return dir.path;
}

std::string writeScratchFile(const std::string& name, const uint8_t* data, size_t size) {
    const std::string path = scratchDir() + "/" + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
        std::perror(("mdlc fuzz: cannot write " + path).c_str());
        std::abort();
    }
    return path;
}

void useOneThread() {
    static tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
}

void initFileTarget() {
    useOneThread();
    scratchDir();
    image::setMaxImageBytes(kMaxImageBytes);
}

}  // namespace mdlc::fuzz
