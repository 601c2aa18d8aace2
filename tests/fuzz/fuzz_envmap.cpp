// Fuzz target: the environment-map reader (render::Environment::load, through
// image::readImage and OpenImageIO) and the median cut that makes its lights.
//
// Input: the bytes of one image file. It is written to the scratch folder as input.exr when it
// starts with OpenEXR's magic number and as input.hdr otherwise, since OIIO picks its reader
// by the extension first (then tries the others on failure).
//
// The contract checked: Environment::load returns a map or throws mdlc::Error; the median cut
// of a loaded map succeeds. Any other exception escapes and aborts.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "fuzz_support.h"
#include "light/environment_lights.h"
#include "render/environment.h"

using namespace mdlc;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    fuzz::initFileTarget();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const bool exr = size >= 4 && std::memcmp(data, "\x76\x2f\x31\x01", 4) == 0;
    render::EnvironmentOptions opts;
    opts.file = fuzz::writeScratchFile(exr ? "input.exr" : "input.hdr", data, size);
    std::unique_ptr<render::Environment> env;
    try {
        env = render::Environment::load(opts);
    } catch (const Error&) {
        return 0;  // the clean refusal
    }
    std::vector<light::DirectionalLight> lights;
    light::makeEnvironmentLights(*env, 64, lights);
    return 0;
}
