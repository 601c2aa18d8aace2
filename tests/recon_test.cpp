// Reconstruction cuts (recon/recon_integrator.h) against full MDLC and brute force over the same
// light points and gather points:
//  - with interpolation and skipping switched off, every pixel equals full MDLC, bit for bit,
//    on a scene with antialiasing and motion blur (anchors and fills go through the same
//    product cut);
//  - no interpolation across a discontinuity: every pixel within one pixel of a shadow edge, a
//    silhouette against the background or a material edge gets its own shadow rays or is an
//    anchor, and is as accurate there as MDLC;
//  - at the defaults, static and motion-blurred, recon's relMSE against brute force is at most
//    twice MDLC's, and so is the relative error that 99% of its pixels are within;
//  - identical images for 1 and 2 threads; bad spacings are refused with the option named.

#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <cmath>
#include <set>

#include "app/integrators.h"
#include "core/sampling.h"
#include "image/compare.h"
#include "job/render_job.h"
#include "recon/anchors.h"
#include "recon/recon_integrator.h"
#include "support/desc_builder.h"
#include "support/test_support.h"

using namespace mdlc;

namespace {

/// relMSE over pixels and channels: (t − r)² / (r² + ε²), ε = 1e-3 (compare.h's floor).
double relMse(const image::Image& t, const image::Image& r) {
    double sum = 0;
    int n = 0;
    for (int y = 0; y < r.height(); ++y)
        for (int x = 0; x < r.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const double a = t.at(x, y, c), b = r.at(x, y, c);
                sum += (a - b) * (a - b) / (b * b + 1e-6);
                ++n;
            }
    return sum / n;
}

double p99(const image::Image& t, const image::Image& r) {
    return image::compareImages(t, r, {0.02, 1e-3}).relErrorP99;
}

/// True when every channel of pixel (x, y) is within 2% of the reference (floor 1e-3).
bool pixelWithin(const image::Image& img, const image::Image& ref, int x, int y) {
    for (int c = 0; c < 3; ++c) {
        const float t = img.at(x, y, c), r = ref.at(x, y, c);
        if (std::abs(t - r) > 0.02f * std::abs(r) + 1e-3f) return false;
    }
    return true;
}

/// The AOV channel c of pixel (x, y).
float aov(const image::Image& img, const char* name, int x, int y) {
    return img.at(x, y, img.channelIndex(name));
}

/// A lit floor under a box that casts a hard shadow from one bright spot light, a second
/// material on half of the floor (a material edge), a small box floating against the black
/// background (a silhouette), and dim fill lights.
scene::SceneDesc edgeScene() {
    scene::SceneDesc d;
    const int grey = test::addMaterial(d, Rgb(0.6f), 0.f, 0.8f);
    const int blue = test::addMaterial(d, Rgb(0.1f, 0.2f, 0.7f), 0.f, 0.4f);
    const int red = test::addMaterial(d, Rgb(0.8f, 0.2f, 0.1f), 0.f, 0.6f);
    const glm::quat down = glm::angleAxis(-kPi / 2, vec3(1, 0, 0));
    test::addQuad(d, 1.5f, 3.f, grey, vec3(-1.5f, 0.f, 0.f), down);
    test::addQuad(d, 1.5f, 3.f, blue, vec3(1.5f, 0.f, 0.f), down);
    test::addBox(d, vec3(0.6f), red, vec3(-0.3f, 0.6f, 0.2f));
    test::addBox(d, vec3(0.3f), red, vec3(1.2f, 1.6f, -0.5f));
    scene::PunctualLightDesc spot;
    spot.type = scene::PunctualType::Spot;
    spot.intensity = 6.f;
    spot.outerConeAngle = 0.9f;
    spot.innerConeAngle = 0.8f;
    test::addLight(d, spot, vec3(-0.6f, 3.f, 0.6f), vec3(0.1f, -1.f, -0.1f));
    Rng rng(3);
    for (int i = 0; i < 300; ++i) {
        scene::PunctualLightDesc l;
        l.intensity = 0.01f + 0.02f * rng.uniform();
        test::addLight(
            d, l, vec3(5.f * rng.uniform() - 2.5f, 2.f + rng.uniform(), 4.f * rng.uniform() - 2.f));
    }
    test::addPerspectiveCamera(d, 0.8f, vec3(0.f, 2.2f, 3.6f), vec3(0.f, 0.3f, 0.f));
    return d;
}

}  // namespace

TEST(Recon, WithoutInterpolationAndSkippingEqualsMdlc) {
    const std::vector<float> times = {0.f, 0.25f, 0.5f, 0.75f, 1.f};
    light::LightPointOptions lo;
    lo.seed = 4;
    auto p = test::prepare(test::movingLightsScene(), 24, 18, 8, lo, times);
    integrator::MethodOptions off = {{"recon-interpolate", std::string("off")},
                                     {"recon-skip", std::string("off")},
                                     {"recon-spacing", int64_t{4}}};
    PixelCounters cr;
    const image::Image r = test::renderWith(p, "recon", off, &cr);
    const image::Image m = test::renderWith(p, "mdlc");
    ASSERT_EQ(r.pixels.size() / r.channels.size(), m.pixels.size() / m.channels.size());
    for (int y = 0; y < m.height(); ++y)
        for (int x = 0; x < m.width(); ++x)
            for (int c = 0; c < 3; ++c) ASSERT_EQ(r.at(x, y, c), m.at(x, y, c)) << x << "," << y;
    // Both kinds of pixels were there.
    EXPECT_GT(cr.method[0], 0u);
    EXPECT_GT(cr.method[1], 0u);
    EXPECT_EQ(cr.method[0] + cr.method[1], 24u * 18u);
}

TEST(Recon, NoInterpolationAcrossADiscontinuity) {
    auto p = test::prepare(edgeScene(), 64, 48, 4, 16, 7);
    const image::Image ref = test::renderWith(p, "brute");
    image::Image rec, md;
    {
        // The AOVs come with the image when the request names them: through the job.
        job::Frame f;
        f.scene = p.scene;
        f.camera = p.camera;
        f.lights = std::shared_ptr<const light::LightPoints>(std::shared_ptr<void>(), &p.lights);
        job::RenderRequest req;
        req.gather = p.gather;
        req.seed = p.gather.seed;
        req.progress = false;
        req.method = "recon";
        req.aovs = {"anchor", "rays"};
        rec = job::renderFrame(f, req, app::methodTable()).image;
        req.method = "mdlc";
        req.aovs = {};
        md = job::renderFrame(f, req, app::methodTable()).image;
    }
    // The edges, from the geometry: per pixel, what its gather points hit (the background, a
    // material) and whether they see the spot light; a pixel is on an edge when its own gather
    // points disagree, or a neighbour's label differs from its own.
    const int W = ref.width(), H = ref.height();
    const vec3 spotPos(-0.6f, 3.f, 0.6f);
    std::vector<int> label(static_cast<size_t>(W) * H);
    std::vector<char> edge(static_cast<size_t>(W) * H, 0);
    std::vector<gather::GatherPoint> gps;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            gather::makeGatherPoints(*p.scene, p.camera, p.gather, x, y, gps);
            std::set<int> seen;
            for (const auto& gp : gps) {
                int l = -1;
                if (gp.surface) {
                    const bool lit = !p.scene->accel().occluded(
                        render::shadowRayTo(gp.position, gp.ng, spotPos, gp.time));
                    l = gp.material * 2 + (lit ? 1 : 0);
                }
                seen.insert(l);
            }
            label[static_cast<size_t>(y) * W + x] = seen.size() == 1 ? *seen.begin() : -2;
            if (seen.size() > 1) edge[static_cast<size_t>(y) * W + x] = 1;
        }
    int edges = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (auto [dx, dy] : {std::pair{1, 0}, {0, 1}}) {
                if (x + dx >= W || y + dy >= H) continue;
                if (label[y * W + x] != label[(y + dy) * W + x + dx]) {
                    edge[static_cast<size_t>(y) * W + x] = edge[(y + dy) * W + x + dx] = 1;
                    ++edges;
                }
            }
    ASSERT_GT(edges, 50);
    int near = 0, ownRays = 0, recWithin = 0, mdWithin = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            bool isNear = false;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int u = x + dx, v = y + dy;
                    if (u >= 0 && v >= 0 && u < W && v < H && edge[v * W + u]) isNear = true;
                }
            if (!isNear) continue;
            ++near;
            // A pixel whose gather points all see the background has nothing to shade (its value
            // is the background, exactly); every other one must trace its own rays.
            const bool background = label[static_cast<size_t>(y) * W + x] == -1;
            const bool ok =
                background || aov(rec, "anchor", x, y) == 1.f || aov(rec, "rays", x, y) > 0.f;
            ownRays += ok;
            EXPECT_TRUE(ok) << "pixel " << x << "," << y << " (label "
                            << label[static_cast<size_t>(y) * W + x]
                            << ") interpolated across an edge";
            recWithin += pixelWithin(rec, ref, x, y);
            mdWithin += pixelWithin(md, ref, x, y);
        }
    std::printf(
        "  %d pixels near an edge: %d with their own rays or anchors; within 2%%: recon "
        "%d, mdlc %d\n",
        near, ownRays, recWithin, mdWithin);
    // Within the MDLC tolerance there: no more pixels off than MDLC has, give or take 1%.
    EXPECT_GE(recWithin, mdWithin - std::max(1, near / 100));
}

namespace {
/// A floor under a tight cluster of point lights, and a slab that is far away for most of the
/// shutter and hovers between them only at the last instant: its shadow falls on the floor at
/// that instant alone.
/// moving: false for the same scene with the slab parked far away all the time.
scene::SceneDesc lastInstantShadowScene(bool moving = true) {
    scene::SceneDesc d;
    const int grey = test::addMaterial(d, Rgb(0.6f), 0.f, 0.8f);
    const int red = test::addMaterial(d, Rgb(0.8f, 0.2f, 0.1f), 0.f, 0.6f);
    test::addQuad(d, 3.f, 3.f, grey, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    const vec3 far(40.f, 0.8f, 0.f), near(0.f, 0.8f, 0.f);
    const int slab = test::addBox(d, vec3(0.9f, 0.05f, 0.9f), red, far);
    scene::AnimationDesc anim;
    anim.name = "arrive";
    scene::AnimationSampler move;
    move.times = {0.f, 0.9f, 1.f};
    move.values = {vec4(far, 0.f), vec4(far, 0.f), vec4(near, 0.f)};
    anim.samplers = {move};
    anim.channels = {{0, slab, scene::AnimPath::Translation}};
    anim.end = 1.f;
    if (moving) d.animations.push_back(anim);
    Rng rng(11);
    for (int i = 0; i < 200; ++i) {
        scene::PunctualLightDesc l;
        l.intensity = 0.02f + 0.03f * rng.uniform();
        test::addLight(d, l,
                       vec3(0.4f * rng.uniform() - 0.2f, 2.5f + 0.2f * rng.uniform(),
                            0.4f * rng.uniform() - 0.2f));
    }
    test::addPerspectiveCamera(d, 0.9f, vec3(0.f, 2.f, 2.6f), vec3(0.f, 0.f, 0.f));
    return d;
}
}  // namespace

TEST(Recon, NoInterpolationAcrossInstantsTheAnchorsNeverSaw) {
    // 4 gather points per pixel over 8 instants: no anchor sees every instant, and the slab
    // shadows the floor at the last instant only. A pixel with a gather point there must not
    // take illumination from anchors that did not all see that instant (an anchor that saw it
    // outside the shadow does not speak for it either: with the rule "some anchor saw it",
    // 7 of these 85 pixels were off by 6-8%). It is as accurate as MDLC where the shadow falls,
    // and the blocks no longer split for time (24.5% anchors, where the rule "every anchor
    // sees every instant" made every pixel one). A pixel at an unseen instant still takes the
    // anchors' values for nodes whose shadow rays the slab's swept box cannot meet from its
    // block (the floor away from the slab's path): 399 rays per pixel against MDLC's 519,
    // where refusing every such pixel cost 519. Its accuracy is then recon's own, so the error
    // is held to twice that of recon on the same scene without motion (measured: relMSE 1.8e-6
    // here, 6.2e-6 on the static twin, where more is interpolated; MDLC's is 4.7e-7, nearly
    // exact with 200 lights in a small cluster).
    light::LightPointOptions lo;
    lo.seed = 4;
    std::vector<float> times;
    for (int k = 0; k < 8; ++k) times.push_back(static_cast<float>(k) / 7.f);
    auto p = test::prepare(lastInstantShadowScene(), 48, 36, 4, lo, times);
    PixelCounters cr;
    const image::Image ref = test::renderWith(p, "brute");
    PixelCounters cm;
    const image::Image rec = test::renderWith(p, "recon", {}, &cr);
    const image::Image md = test::renderWith(p, "mdlc", {}, &cm);
    const int W = ref.width(), H = ref.height();
    // Pixels with a gather point in the slab's shadow at the last instant.
    std::vector<gather::GatherPoint> gps;
    int shadowed = 0, recWithin = 0, mdWithin = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            gather::makeGatherPoints(*p.scene, p.camera, p.gather, x, y, gps);
            bool inShadow = false;
            for (const auto& gp : gps)
                if (gp.surface && gp.instant == 7 &&
                    p.scene->accel().occluded(
                        render::shadowRayTo(gp.position, gp.ng, vec3(0.f, 2.6f, 0.f), gp.time)))
                    inShadow = true;
            if (!inShadow) continue;
            ++shadowed;
            recWithin += pixelWithin(rec, ref, x, y);
            mdWithin += pixelWithin(md, ref, x, y);
        }
    const double anchors =
        static_cast<double>(cr.method[recon::kAnchorPixels]) / static_cast<double>(W * H);
    std::printf(
        "  %d pixels shadowed at the last instant; within 2%%: recon %d, mdlc %d; "
        "anchors %.1f%%; rays/px recon %.1f, mdlc %.1f\n",
        shadowed, recWithin, mdWithin, 100 * anchors, cr.shadowRays / static_cast<double>(W * H),
        cm.shadowRays / static_cast<double>(W * H));
    ASSERT_GT(shadowed, 50);
    EXPECT_LT(anchors, 0.8);
    EXPECT_GE(recWithin, mdWithin - std::max(1, shadowed / 100));
    auto still = test::prepare(lastInstantShadowScene(false), 48, 36, 4, lo, times);
    const double stillErr =
        relMse(test::renderWith(still, "recon"), test::renderWith(still, "brute"));
    std::printf("  relMSE: recon %.3g (static twin %.3g), mdlc %.3g\n", relMse(rec, ref), stillErr,
                relMse(md, ref));
    EXPECT_LE(relMse(rec, ref), 2 * stillErr + 1e-7);
    EXPECT_LT(cr.shadowRays, cm.shadowRays * 0.9);
}

TEST(Recon, InterpolationErrorBoundsTheBilinearErrorOfPointAndEmitterClusters) {
    // interpolationError (recon/anchors.h) gates interpolation on curvature: over random
    // rectangular blocks and clusters of omni lights or emitter samples facing the block, the
    // error of interpolating the exact illumination E = Σ I P / r² bilinearly from the block's
    // corners, at interior points, never exceeds it (in double). Trials where it would allow
    // interpolation at the default tolerance (error ≤ 8e-4 of the largest corner) are counted:
    // the bound must not be vacuous there.
    Rng rng(23);
    auto u01 = [&] { return static_cast<double>(rng.uniform()); };
    auto unit = [&] {
        const double z = 2 * u01() - 1, a = 2 * 3.14159265358979 * u01(), r = std::sqrt(1 - z * z);
        return glm::dvec3(r * std::cos(a), r * std::sin(a), z);
    };
    int trials = 0, tight = 0;
    double worst = 0;  // largest error / bound
    for (int trial = 0; trial < 4000; ++trial) {
        const bool emitters = trial % 2 == 1;
        // The block: a rectangle of sides a, b at the origin's neighbourhood.
        const glm::dvec3 bu = unit();
        glm::dvec3 bv = glm::normalize(glm::cross(bu, unit()));
        const double a = 0.005 + 0.5 * u01() * u01(), b = 0.005 + 0.5 * u01() * u01();
        const glm::dvec3 b0 = unit() * 0.1;
        auto at = [&](double s, double t) { return b0 + bu * (a * s) + bv * (b * t); };
        Bounds3 block;
        for (int k = 0; k < 4; ++k) block.grow(vec3(at(k & 1, k >> 1)));
        // The cluster: 1-8 lights in a box of size up to 1 at distance 0.3-10.
        const double dist = 0.3 + 10 * u01() * u01(), size = u01();
        const glm::dvec3 lc = b0 + unit() * dist;
        struct L {
            glm::dvec3 x, n;
            double i;
        };
        std::vector<L> ls(1 + static_cast<int>(8 * u01()));
        Bounds3 box;
        for (L& l : ls) {
            l.x = lc + (glm::dvec3(u01(), u01(), u01()) - 0.5) * size;
            l.n = glm::normalize(b0 - l.x + unit() * 0.3 * glm::length(b0 - l.x));
            l.i = 0.1 + u01();
            box.grow(vec3(l.x));
        }
        if (!(gap2(block, box) > 0.f)) continue;
        bool front = true;
        auto E = [&](const glm::dvec3& p) {
            double e = 0;
            for (const L& l : ls) {
                const glm::dvec3 d = p - l.x;
                const double r2 = glm::dot(d, d), c = glm::dot(l.n, d) / std::sqrt(r2);
                if (emitters && c <= 0) front = false;
                e += l.i * (emitters ? c : 1.0) / r2;
            }
            return e;
        };
        const double e00 = E(at(0, 0)), e10 = E(at(1, 0)), e01 = E(at(0, 1)), e11 = E(at(1, 1));
        const double hi = std::max({e00, e10, e01, e11});
        double err = 0;
        for (int i = 0; i <= 8; ++i)
            for (int j = 0; j <= 8; ++j) {
                const double s = i / 8.0, t = j / 8.0;
                const double bil =
                    (1 - s) * (1 - t) * e00 + s * (1 - t) * e10 + (1 - s) * t * e01 + s * t * e11;
                err = std::max(err, std::abs(E(at(s, t)) - bil));
            }
        if (!front) continue;  // an emitter's horizon crosses the block: not what it claims
        const light::LightType type =
            emitters ? light::LightType::Oriented : light::LightType::Omni;
        const double bound = recon::interpolationError(block, type, box, static_cast<float>(hi));
        ++trials;
        worst = std::max(worst, err / bound);
        EXPECT_LE(err, bound) << "trial " << trial;
        if (bound <= 8e-4 * hi) ++tight;
    }
    std::printf("  %d trials, %d within the default tolerance; largest error / bound %.3f\n",
                trials, tight, worst);
    EXPECT_GT(trials, 2000);
    EXPECT_GT(tight, 50);
}

TEST(Recon, SegmentsMeetBoxIsConservativeAndTight) {
    // segmentsMeetBox (core/math.h) decides which nodes a moving mesh may shadow: it must be
    // true whenever some segment between the two boxes passes through the third (random
    // trials), and false for boxes clear of every such segment.
    Rng rng(17);
    auto randomBox = [&](float size) {
        const vec3 c(4.f * rng.uniform() - 2.f, 4.f * rng.uniform() - 2.f,
                     4.f * rng.uniform() - 2.f);
        const vec3 h(size * rng.uniform(), size * rng.uniform(), size * rng.uniform());
        return Bounds3(c - h, c + h);
    };
    auto pointIn = [&](const Bounds3& b) {
        return vec3(b.lo.x + (b.hi.x - b.lo.x) * rng.uniform(),
                    b.lo.y + (b.hi.y - b.lo.y) * rng.uniform(),
                    b.lo.z + (b.hi.z - b.lo.z) * rng.uniform());
    };
    int met = 0, clear = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const Bounds3 a = randomBox(0.3f), b = randomBox(0.6f), m = randomBox(0.5f);
        bool sampled = false;
        for (int i = 0; i < 300 && !sampled; ++i) {
            const vec3 x = pointIn(a), y = pointIn(b);
            for (int k = 0; k <= 16 && !sampled; ++k)
                sampled = m.contains(glm::mix(x, y, static_cast<float>(k) / 16.f));
        }
        const bool said = segmentsMeetBox(a, b, m);
        if (sampled) {
            EXPECT_TRUE(said) << "trial " << trial;
        }
        met += sampled;
        clear += !said;
    }
    std::printf("  %d of 3000 trials with a sampled segment through the box, %d said clear\n", met,
                clear);
    EXPECT_GT(met, 100);
    EXPECT_GT(clear, 1000);
    // A box across the straight path meets it; one beside it, or beyond an end, does not.
    const Bounds3 a(vec3(-0.1f), vec3(0.1f)), b(vec3(-0.1f, 4.9f, -0.1f), vec3(0.1f, 5.1f, 0.1f));
    EXPECT_TRUE(segmentsMeetBox(a, b, Bounds3(vec3(-1.f, 2.f, -1.f), vec3(1.f, 2.1f, 1.f))));
    EXPECT_FALSE(segmentsMeetBox(a, b, Bounds3(vec3(0.2f, 2.f, -1.f), vec3(1.f, 2.1f, 1.f))));
    EXPECT_FALSE(segmentsMeetBox(a, b, Bounds3(vec3(-1.f, 5.2f, -1.f), vec3(1.f, 6.f, 1.f))));
    // Near the end the path is as wide as b, near the start as a: a box within b's width just
    // below b meets it, the same box just above a does not reach past a's width.
    EXPECT_TRUE(segmentsMeetBox(a, Bounds3(vec3(-2.f, 5.f, -0.1f), vec3(2.f, 5.1f, 0.1f)),
                                Bounds3(vec3(1.5f, 4.9f, -1.f), vec3(1.6f, 4.95f, 1.f))));
    EXPECT_FALSE(segmentsMeetBox(a, Bounds3(vec3(-2.f, 5.f, -0.1f), vec3(2.f, 5.1f, 0.1f)),
                                 Bounds3(vec3(1.5f, 0.2f, -1.f), vec3(1.6f, 0.3f, 1.f))));
}

TEST(Recon, InterpolatedClustersKeepTheirMeanCosine) {
    // A rough floor under a dome of lights 10 m away, seen from above: a cluster of the dome
    // is far, so its illumination changes little across a block and it is interpolated, but
    // its directions spread over a wide cone. The pixel's material is applied with the
    // cluster's mean cosine; the cosine of its mean direction is larger (by 1/|ω̄|), which
    // made the interpolated pixels too bright.
    scene::SceneDesc d;
    const int floorM = test::addMaterial(d, Rgb(0.6f), 0.f, 0.9f);
    test::addQuad(d, 2.f, 2.f, floorM, vec3(0.f), glm::angleAxis(-kPi / 2, vec3(1, 0, 0)));
    Rng rng(21);
    for (int i = 0; i < 600; ++i) {
        scene::PunctualLightDesc l;
        l.intensity = 0.5f + 1.f * rng.uniform();
        const float phi = 2.f * kPi * rng.uniform(), elevation = 0.15f + 1.2f * rng.uniform();
        test::addLight(d, l,
                       10.f * vec3(std::cos(elevation) * std::cos(phi), std::sin(elevation),
                                   std::cos(elevation) * std::sin(phi)));
    }
    test::addPerspectiveCamera(d, 0.7f, vec3(0.f, 2.5f, 0.5f), vec3(0.f, 0.f, 0.f));
    auto p = test::prepare(std::move(d), 48, 36, 4, 0, 9);
    PixelCounters cr, cm;
    const image::Image ref = test::renderWith(p, "brute");
    const image::Image rec = test::renderWith(p, "recon", {}, &cr);
    const image::Image md = test::renderWith(p, "mdlc", {}, &cm);
    const double wr = image::compareImages(rec, ref, {0.02, 1e-3}).fractionWithin();
    const double wm = image::compareImages(md, ref, {0.02, 1e-3}).fractionWithin();
    std::printf(
        "  within 2%%: recon %.3f, mdlc %.3f; relMSE recon %.3g, mdlc %.3g; interpolated "
        "nodes %llu; rays/px recon %.1f, mdlc %.1f\n",
        wr, wm, relMse(rec, ref), relMse(md, ref),
        static_cast<unsigned long long>(cr.method[recon::kNodesInterpolated]),
        cr.shadowRays / 1728.0, cm.shadowRays / 1728.0);
    EXPECT_GT(cr.method[recon::kNodesInterpolated], 1000u);
    EXPECT_GE(wr, wm - 0.01);
    EXPECT_LE(relMse(rec, ref), 2 * relMse(md, ref) + 1e-7);
}

TEST(Recon, AtTheDefaultsAsAccurateAsMdlcWithinAFactorOfTwo) {
    struct Case {
        const char* name;
        test::Prepared p;
    };
    light::LightPointOptions lo;
    lo.seed = 2;
    const std::vector<float> times = {0.f, 0.2f, 0.4f, 0.6f, 0.8f, 1.f};
    std::vector<Case> cases;
    cases.push_back(
        {"static many lights",
         test::prepare(test::manyLightTestScene({1000, 0.3f, true, false}), 48, 36, 8, 64, 2)});
    cases.push_back({"edges", test::prepare(edgeScene(), 48, 36, 8, 16, 3)});
    cases.push_back({"motion blur", test::prepare(test::movingScene(), 48, 36, 12, lo, times)});
    for (auto& c : cases) {
        PixelCounters cr, cm;
        const image::Image ref = test::renderWith(c.p, "brute");
        const image::Image rec = test::renderWith(c.p, "recon", {}, &cr);
        const image::Image md = test::renderWith(c.p, "mdlc", {}, &cm);
        const double er = relMse(rec, ref), em = relMse(md, ref);
        const double pr = p99(rec, ref), pm = p99(md, ref);
        std::printf(
            "  %s: relMSE recon %.3g, mdlc %.3g; p99 recon %.4f, mdlc %.4f; rays/px "
            "recon %.1f, mdlc %.1f\n",
            c.name, er, em, pr, pm, cr.shadowRays / double(ref.width() * ref.height()),
            cm.shadowRays / double(ref.width() * ref.height()));
        EXPECT_LE(er, 2 * em + 1e-7) << c.name;
        EXPECT_LE(pr, 2 * pm + 1e-4) << c.name;
        EXPECT_LT(cr.shadowRays, cm.shadowRays) << c.name;
    }
}

TEST(Recon, DeterministicForAnyThreadCount) {
    auto p = test::prepare(edgeScene(), 40, 30, 4, 16, 5);
    image::Image one, two;
    tbb::task_arena(1).execute([&] { one = test::renderWith(p, "recon"); });
    tbb::task_arena(2).execute([&] { two = test::renderWith(p, "recon"); });
    EXPECT_EQ(one.pixels, two.pixels);
}

TEST(Recon, SpacingMustBeAPowerOfTwoOfAtLeastTwo) {
    const integrator::MethodInfo& m = app::methodTable().get("recon");
    for (int64_t bad : {0, 1, 3, 6, 12})
        EXPECT_NE(test::errorMessage([&] {
                      m.resolve({{"recon-spacing", bad}});
                  }).find("--recon-spacing"),
                  std::string::npos)
            << bad;
    EXPECT_EQ(m.resolve({{"recon-spacing", int64_t{16}}}).integer("recon-spacing"), 16);
}
