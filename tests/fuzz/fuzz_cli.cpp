// Fuzz target: the render command's option parsing and checks (app::checkRenderArgs, what
// `mdlc render ARGS` does before it loads the scene) with a fixed scene.
//
// Input: the words after `mdlc render SCENE`, separated by NUL or newline bytes (an empty word
// is kept: "" is a value a shell can pass). The scene is always scenes/cornell_area.gltf of
// this checkout.
//
// Files: the target runs with its working folder in its scratch folder (chdir in
// LLVMFuzzerInitialize), so relative output paths that the checks test or create stay there;
// an input with an absolute path or a ".." in any word is skipped, so that no check touches a
// folder outside it.
//
// The contract checked: checkRenderArgs returns or throws mdlc::Error (CLI11's parse errors
// included: checkRenderArgs turns them into mdlc::Error). Any other exception escapes and
// aborts.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/error.h"
#include "core/log.h"
#include "fuzz_support.h"

using namespace mdlc;

namespace {

/// An absolute path, or a relative one that leaves the folder, anywhere in the word (also as
/// an option's "=VALUE" or a list item).
bool leavesScratchDir(const std::string& w) {
    if (w.find("..") != std::string::npos) return true;
    for (size_t i = 0; i < w.size(); ++i)
        if (w[i] == '/' && (i == 0 || w[i - 1] == '=' || w[i - 1] == ',')) return true;
    return false;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::useOneThread();
    log::setQuiet(true);
    if (chdir(fuzz::scratchDir().c_str()) != 0) {
        std::perror("fuzz_cli: chdir");
        std::abort();
    }
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<std::string> args = {MDLC_SOURCE_DIR "/scenes/cornell_area.gltf"};
    std::string word;
    for (size_t i = 0; i <= size; ++i) {
        if (i == size || data[i] == '\0' || data[i] == '\n') {
            if (i < size || !word.empty()) args.push_back(word);
            word.clear();
        } else {
            word += static_cast<char>(data[i]);
        }
    }
    for (size_t i = 1; i < args.size(); ++i)
        if (leavesScratchDir(args[i])) return 0;
    try {
        app::checkRenderArgs(args);
    } catch (const Error&) {
    }
    return 0;
}
