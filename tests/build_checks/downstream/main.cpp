// A downstream program over the installed mdlc::core: loads a glTF file, prints its mesh count.
// Usage: mdlc_downstream SCENE.gltf
#include <cstdio>
#include <exception>

#include "core/color.h"
#include "core/version.h"
#include "scene/gltf_loader.h"

#ifdef MDLC_SOURCE_DIR
#error "MDLC_SOURCE_DIR is mdlc's build-tree definition; the installed mdlc::core must not set it"
#endif

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s SCENE.gltf\n", argv[0]);
        return 2;
    }
    try {
        const mdlc::scene::SceneDesc scene = mdlc::scene::loadGltf(argv[1]);
        const mdlc::Rgb grey(0.5f);
        std::printf("mdlc %s (%s): %s: %zu meshes (grey luminance %.2f)\n", mdlc::kVersion,
                    mdlc::kGitCommit, argv[1], scene.meshes.size(), grey.luminance());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mdlc_downstream: %s\n", e.what());
        return 1;
    }
    return 0;
}
