#include "support/desc_builder.h"

#include "core/sampling.h"

#include <glm/gtc/matrix_transform.hpp>
#include <stdexcept>

#include "app/integrators.h"
#include "job/render_job.h"
#include "scene/animation.h"

namespace mdlc::test {

int addMaterial(scene::SceneDesc& d, Rgb base, float metallic, float roughness, Rgb emissive,
                bool doubleSided) {
    scene::MaterialDesc m;
    m.baseColor = base;
    m.metallic = metallic;
    m.roughness = roughness;
    m.emissive = emissive;
    m.doubleSided = doubleSided;
    d.materials.push_back(m);
    return static_cast<int>(d.materials.size()) - 1;
}

namespace {
int addNode(scene::SceneDesc& d, scene::NodeDesc n) {
    d.nodes.push_back(std::move(n));
    int idx = static_cast<int>(d.nodes.size()) - 1;
    d.rootNodes.push_back(idx);
    return idx;
}
int addMesh(scene::SceneDesc& d, scene::PrimitiveDesc prim) {
    scene::MeshDesc m;
    prim.jsonPath = "meshes[" + std::to_string(d.meshes.size()) + "].primitives[0]";
    m.primitives.push_back(std::move(prim));
    d.meshes.push_back(std::move(m));
    return static_cast<int>(d.meshes.size()) - 1;
}
}  // namespace

int addQuad(scene::SceneDesc& d, float hx, float hy, int material, vec3 t, glm::quat r) {
    scene::PrimitiveDesc p;
    p.positions = {{-hx, -hy, 0.f}, {hx, -hy, 0.f}, {hx, hy, 0.f}, {-hx, hy, 0.f}};
    p.normals.assign(4, vec3(0.f, 0.f, 1.f));
    p.uvs = {{0.f, 1.f}, {1.f, 1.f}, {1.f, 0.f}, {0.f, 0.f}};
    p.indices = {0, 1, 2, 0, 2, 3};
    p.material = material;
    scene::NodeDesc n;
    n.mesh = addMesh(d, std::move(p));
    n.translation = t;
    n.rotation = r;
    return addNode(d, std::move(n));
}

int addBox(scene::SceneDesc& d, vec3 size, int material, vec3 t) {
    scene::PrimitiveDesc p;
    // Six faces, four vertices each, counter-clockwise seen from outside.
    const vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const vec3& n : normals) {
        vec3 u = std::abs(n.x) > 0.5f ? vec3(0, 1, 0) : vec3(1, 0, 0);
        vec3 v = glm::cross(n, u);
        uint32_t base = static_cast<uint32_t>(p.positions.size());
        const vec2 c[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (const auto& q : c) {
            p.positions.push_back(0.5f * (n + q.x * u + q.y * v) * size);
            p.normals.push_back(n);
        }
        p.indices.insert(p.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
    p.material = material;
    scene::NodeDesc n;
    n.mesh = addMesh(d, std::move(p));
    n.translation = t;
    return addNode(d, std::move(n));
}

namespace {
/// Rotation taking -Z to dir.
glm::quat lookRotation(vec3 dir, vec3 up) {
    dir = glm::normalize(dir);
    if (std::abs(glm::dot(dir, glm::normalize(up))) > 0.999f) up = vec3(1.f, 0.f, 0.f);
    vec3 z = -dir;
    vec3 x = glm::normalize(glm::cross(up, z));
    vec3 y = glm::cross(z, x);
    return glm::quat_cast(glm::mat3(x, y, z));
}
}  // namespace

int addLight(scene::SceneDesc& d, scene::PunctualLightDesc light, vec3 p, vec3 dir) {
    d.lights.push_back(light);
    scene::NodeDesc n;
    n.light = static_cast<int>(d.lights.size()) - 1;
    n.translation = p;
    n.rotation = lookRotation(dir, vec3(0.f, 1.f, 0.f));
    return addNode(d, std::move(n));
}

int addCamera(scene::SceneDesc& d, scene::CameraDesc cam, vec3 eye, vec3 target, vec3 up) {
    d.cameras.push_back(cam);
    scene::NodeDesc n;
    n.camera = static_cast<int>(d.cameras.size()) - 1;
    n.translation = eye;
    n.rotation = lookRotation(target - eye, up);
    return addNode(d, std::move(n));
}

int addPerspectiveCamera(scene::SceneDesc& d, float yfov, vec3 eye, vec3 target) {
    scene::CameraDesc cam;
    scene::PerspectiveCamera p;
    p.yfov = yfov;
    cam.projection = p;
    return addCamera(d, cam, eye, target);
}

scene::SceneDesc manyLightTestScene(const ManyLightSceneOptions& o) {
    scene::SceneDesc d;
    int floorM = addMaterial(d, Rgb(0.6f, 0.6f, 0.55f), 0.f, 0.8f);
    int metal = addMaterial(d, Rgb(0.9f, 0.7f, 0.4f), 1.f, o.roughness);
    int plastic = addMaterial(d, Rgb(0.2f, 0.4f, 0.8f), 0.f, o.roughness);
    addQuad(d, 3.f, 3.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    if (o.backWallAndSpot)
        addQuad(d, 3.f, 2.f, addMaterial(d, Rgb(0.7f), 0.f, 1.f), vec3(0.f, 2.f, -2.f));
    addBox(d, vec3(0.8f), metal, vec3(-0.7f, 0.4f, 0.f));
    addBox(d, vec3(0.6f, 1.2f, 0.6f), plastic, vec3(0.8f, 0.6f, -0.5f));
    int em = addMaterial(d, Rgb(0.f), 0.f, 1.f, Rgb(6.f, 5.f, 4.f));
    addQuad(d, 0.4f, 0.4f, em, vec3(0.f, 2.5f, 0.f), glm::angleAxis(kPi / 2, vec3(1, 0, 0)));
    Rng rng(11);
    for (int i = 0; i < o.points; ++i) {
        scene::PunctualLightDesc l;
        l.color = Rgb(0.3f + rng.uniform(), 0.3f + rng.uniform(), 0.3f + rng.uniform());
        if (o.greyLights) l.color = Rgb(0.8f);
        l.intensity = 0.02f + 0.05f * rng.uniform();
        addLight(d, l,
                 vec3(6.f * rng.uniform() - 3.f, 1.5f + 1.5f * rng.uniform(),
                      3.5f * rng.uniform() - 1.5f));
    }
    if (o.backWallAndSpot) {
        scene::PunctualLightDesc spot;
        spot.type = scene::PunctualType::Spot;
        spot.intensity = 4.f;
        spot.innerConeAngle = 0.2f;
        spot.outerConeAngle = 0.4f;
        addLight(d, spot, vec3(1.5f, 2.5f, 1.f), vec3(-0.5f, -1.f, -0.4f));
    }
    scene::PunctualLightDesc sun;
    sun.type = scene::PunctualType::Directional;
    sun.intensity = 0.5f;
    addLight(d, sun, vec3(0.f, 5.f, 0.f), vec3(0.3f, -1.f, -0.5f));
    addPerspectiveCamera(d, 0.9f, vec3(0.f, 1.6f, 4.f), vec3(0.f, 0.6f, 0.f));
    return d;
}

/// A floor, a box sliding along +X by 1.5 between t = 0 and t = 1 (LINEAR), a box spinning
/// about +Y (a quarter turn), static point lights and a static camera.
scene::SceneDesc movingScene() {
    scene::SceneDesc d;
    int floorM = addMaterial(d, Rgb(0.6f), 0.f, 0.8f);
    int red = addMaterial(d, Rgb(0.8f, 0.2f, 0.1f), 0.f, 0.5f);
    int metal = addMaterial(d, Rgb(0.9f, 0.8f, 0.5f), 1.f, 0.3f);
    addQuad(d, 3.f, 3.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    int slider = addBox(d, vec3(0.5f), red, vec3(-0.8f, 0.25f, 0.f));
    int spinner = addBox(d, vec3(0.6f, 0.9f, 0.3f), metal, vec3(0.6f, 0.45f, -0.6f));
    scene::AnimationDesc anim;
    anim.name = "move";
    scene::AnimationSampler slide;
    slide.times = {0.f, 1.f};
    slide.values = {vec4(-0.8f, 0.25f, 0.f, 0.f), vec4(0.7f, 0.25f, 0.f, 0.f)};
    scene::AnimationSampler spin;
    spin.times = {0.f, 1.f};
    glm::quat q0(1.f, 0.f, 0.f, 0.f), q1 = glm::angleAxis(kPi / 2, vec3(0.f, 1.f, 0.f));
    spin.values = {vec4(q0.x, q0.y, q0.z, q0.w), vec4(q1.x, q1.y, q1.z, q1.w)};
    anim.samplers = {slide, spin};
    anim.channels = {{0, slider, scene::AnimPath::Translation},
                     {1, spinner, scene::AnimPath::Rotation}};
    anim.end = 1.f;
    d.animations.push_back(anim);
    Rng rng(5);
    for (int i = 0; i < 60; ++i) {
        scene::PunctualLightDesc l;
        l.intensity = 0.1f + 0.2f * rng.uniform();
        addLight(d, l,
                 vec3(4.f * rng.uniform() - 2.f, 1.5f + rng.uniform(), 3.f * rng.uniform() - 1.5f));
    }
    addPerspectiveCamera(d, 0.8f, vec3(0.f, 1.8f, 3.5f), vec3(0.f, 0.3f, 0.f));
    return d;
}

/// movingScene() plus a point light flying over the floor and an emissive panel sliding above
/// it (both animated by translation).
scene::SceneDesc movingLightsScene() {
    scene::SceneDesc d = movingScene();
    scene::PunctualLightDesc l;
    l.intensity = 3.f;
    l.color = Rgb(1.f, 0.6f, 0.3f);
    int lightNode = addLight(d, l, vec3(-1.f, 0.8f, 0.5f));
    int em = addMaterial(d, Rgb(0.f), 0.f, 1.f, Rgb(4.f, 4.f, 5.f));
    int panel =
        addQuad(d, 0.2f, 0.2f, em, vec3(0.5f, 1.2f, 0.f), glm::angleAxis(kPi / 2, vec3(1, 0, 0)));
    scene::AnimationDesc anim;
    anim.name = "lights";
    scene::AnimationSampler fly, slide;
    fly.times = slide.times = {0.f, 1.f};
    fly.values = {vec4(-1.f, 0.8f, 0.5f, 0.f), vec4(1.f, 0.6f, 0.2f, 0.f)};
    slide.values = {vec4(0.5f, 1.2f, 0.f, 0.f), vec4(-0.5f, 1.2f, -0.3f, 0.f)};
    anim.samplers = {fly, slide};
    anim.channels = {{0, lightNode, scene::AnimPath::Translation},
                     {1, panel, scene::AnimPath::Translation}};
    anim.end = 1.f;
    d.animations.push_back(anim);
    return d;
}

Prepared prepare(scene::SceneDesc desc, int width, int height, int spp, int areaSamples,
                 uint64_t seed) {
    light::LightPointOptions lo;
    lo.areaSamples = areaSamples;
    lo.seed = seed;
    return prepare(std::move(desc), width, height, spp, lo);
}

Prepared prepare(scene::SceneDesc desc, int width, int height, int spp,
                 const light::LightPointOptions& lo, const std::vector<float>& instantTimes,
                 const std::vector<float>& stepTimes, std::unique_ptr<render::Environment> env) {
    Prepared p;
    p.desc = std::make_unique<scene::SceneDesc>(std::move(desc));
    if (p.desc->sourceFile.empty()) p.desc->sourceFile = "(in-memory)";
    // The tests' poses: the description's own at the frame time, the animations at the
    // instants and steps they give.
    job::FramePoses poses;
    poses.frame = scene::flattenNodes(*p.desc);
    for (float t : instantTimes) poses.instants.push_back(scene::flattenNodesAt(*p.desc, t));
    for (float t : stepTimes) poses.steps.push_back(scene::flattenNodesAt(*p.desc, t));
    job::SceneOptions so;
    so.camera.width = width;
    so.camera.height = height;
    so.lights = lo;
    job::Frame f = job::buildFrame(*p.desc, poses, so, std::move(env));
    p.scene = f.scene;
    p.camera = f.camera;
    p.lights = *f.lights;
    p.gather.spp = spp;
    p.gather.seed = lo.seed;
    return p;
}

integrator::MethodOptions exhaustiveOptions() {
    return {{"threshold", 0.0}, {"max-cut", int64_t{0}}};
}

image::Image renderWith(const Prepared& p, const std::string& method,
                        const integrator::MethodOptions& opts, PixelCounters* totals,
                        image::Window window, std::optional<uint64_t> treeSeed,
                        const std::vector<std::string>& aovs) {
    job::Frame f;
    f.scene = p.scene;
    f.camera = p.camera;
    // The test's light points, not copied: an alias that owns nothing (p outlives the render).
    f.lights = std::shared_ptr<const light::LightPoints>(std::shared_ptr<void>(), &p.lights);
    job::RenderRequest r;
    r.method = method;
    r.gather = p.gather;
    r.seed = treeSeed.value_or(p.gather.seed);
    if (window.width() > 0) r.window = window;
    r.progress = false;
    r.aovs = aovs;
    // Options that the method does not declare (a cut option for brute force) do nothing for
    // it, as on the command line.
    const integrator::MethodInfo& m = app::methodTable().get(method);
    integrator::MethodOptions own;
    for (const auto& [name, v] : opts.values())
        if (m.option(name)) own.set(name, v);
    r.options = own;
    job::RenderResult res = job::renderFrame(f, r, app::methodTable());
    if (totals) *totals += res.stats.totals;
    return std::move(res.image);
}

image::CompareResult compareExhaustive(const Prepared& p, const std::string& method,
                                       const image::Image& ref, PixelCounters* totals) {
    return image::compareImages(renderWith(p, method, exhaustiveOptions(), totals), ref,
                                {1e-4, 1e-7});
}

SeedConvergence rmseOverSeeds(const Prepared& p, const std::string& method, const image::Image& ref,
                              int K, uint64_t firstSeed, const integrator::MethodOptions& opts) {
    SeedConvergence r;
    image::Image sum;
    for (int k = 0; k < K; ++k) {
        image::Image img = renderWith(p, method, opts, nullptr, {}, firstSeed + k);
        r.singleRmse += image::compareImages(img, ref, {0.02, 1e-3}).rmse / K;
        if (k == 0)
            sum = img;
        else
            for (size_t i = 0; i < sum.pixels.size(); ++i) sum.pixels[i] += img.pixels[i];
    }
    for (auto& v : sum.pixels) v /= static_cast<float>(K);
    r.meanRmse = image::compareImages(sum, ref, {0.02, 1e-3}).rmse;
    return r;
}

}  // namespace mdlc::test
