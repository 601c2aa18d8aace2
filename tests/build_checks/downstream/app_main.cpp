// A downstream program over the installed mdlc::app (and through it mdlc::recon, mdlc::md,
// mdlc::core): renders a glTF file with every method of the factory table through the render
// job, and prints the number of methods and each image's mean.
// Usage: mdlc_downstream_app SCENE.gltf
#include <cstdio>
#include <exception>

#include "app/integrators.h"
#include "job/render_job.h"
#include "scene/gltf_loader.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s SCENE.gltf\n", argv[0]);
        return 2;
    }
    try {
        const mdlc::scene::SceneDesc desc = mdlc::scene::loadGltf(argv[1]);
        const auto& table = mdlc::app::methodTable();
        for (const auto& m : table.all()) {
            mdlc::job::RenderOptions o;
            o.scene.camera.width = 8;
            o.scene.camera.height = 6;
            o.scene.lights.areaSamples = 8;
            o.render.method = m.name;
            o.render.progress = false;
            const mdlc::job::RenderResult r = mdlc::job::render(desc, o, table);
            double sum = 0;
            for (float v : r.image.pixels) sum += v;
            std::printf("%s: mean %.4g\n", m.name.c_str(), sum / r.image.pixels.size());
        }
        std::printf("mdlc::app: %zu integrators\n", table.all().size());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mdlc_downstream_app: %s\n", e.what());
        return 1;
    }
    return 0;
}
