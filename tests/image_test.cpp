// Image module: EXR round trips (bits, windows, metadata), atomic writes, OCIO previews,
// texture decoding from files and memory.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "image/compare.h"
#include "image/image.h"
#include "image/image_io.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace mdlc;
using namespace mdlc::image;

namespace {

std::set<std::string> listDir(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

uint32_t bitsOf(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

std::string readBytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

/// The sRGB encoding (IEC 61966-2-1) the built-in "Standard" view must reproduce.
double srgbEncode(double lin) {
    return lin <= 0.0031308 ? 12.92 * lin : 1.055 * std::pow(lin, 1.0 / 2.4) - 0.055;
}

Image constantImage(int w, int h, float r, float g, float b) {
    Image img = Image::make({0, 0, w, h}, {0, 0, w, h}, {"R", "G", "B"});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            img.at(x, y, 0) = r;
            img.at(x, y, 1) = g;
            img.at(x, y, 2) = b;
        }
    return img;
}

/// Sets an environment variable for the scope and restores the previous state afterwards.
class ScopedEnv {
  public:
    ScopedEnv(const char* name, const std::string& value) : name_(name) {
        if (const char* old = std::getenv(name)) {
            hadOld_ = true;
            old_ = old;
        }
        ::setenv(name, value.c_str(), 1);
    }
    ~ScopedEnv() {
        if (hadOld_)
            ::setenv(name_, old_.c_str(), 1);
        else
            ::unsetenv(name_);
    }

  private:
    const char* name_;
    bool hadOld_ = false;
    std::string old_;
};

/// Clears $OCIO for tests that rely on the built-in config.
class NoOcioEnv {
  public:
    NoOcioEnv() {
        if (const char* old = std::getenv("OCIO")) {
            had_ = true;
            old_ = old;
        }
        ::unsetenv("OCIO");
    }
    ~NoOcioEnv() {
        if (had_) ::setenv("OCIO", old_.c_str(), 1);
    }

  private:
    bool had_ = false;
    std::string old_;
};

}  // namespace

TEST(Image, MakeAndChannelIndex) {
    Image img = Image::make({0, 0, 8, 6}, {2, 1, 6, 4}, {"R", "G", "B", "cutsize"});
    EXPECT_EQ(img.width(), 4);
    EXPECT_EQ(img.height(), 3);
    EXPECT_EQ(img.numChannels(), 4);
    EXPECT_EQ(img.pixels.size(), 4u * 3u * 4u);
    EXPECT_EQ(img.channelIndex("B"), 2);
    EXPECT_EQ(img.channelIndex("cutsize"), 3);
    EXPECT_EQ(img.channelIndex("A"), -1);
    img.at(3, 2, 3) = 7.f;
    EXPECT_EQ(img.pixels.back(), 7.f);
}

TEST(ImageIo, ExrRoundTripIsBitExactWithMetadataAndAovs) {
    test::TempDir dir;
    const std::vector<std::string> names = {"R", "G", "B", "cutsize", "albedo.R", "Z"};
    Image img = Image::make({0, 0, 37, 23}, {0, 0, 37, 23}, names);
    std::mt19937 rng(1234);
    std::uniform_real_distribution<float> uni(-4.f, 4.f);
    std::uniform_int_distribution<int> pick(0, 7);
    const float specials[] = {
        0.f, -0.f, 1e-42f /* denormal */, 1.17549435e-38f, 3.0e38f, -2.5e37f, 6.1e-5f, 65504.f};
    for (float& v : img.pixels) {
        int k = pick(rng);
        v = k < 4 ? uni(rng) * std::pow(10.f, static_cast<float>(k * 3 - 6)) : specials[pick(rng)];
    }
    Metadata meta = {
        {"mdlc:method", "mdlc"},
        {"mdlc:stats", R"({"gather": {"cuts": 123, "avg": 45.5}, "note": "quotes \" and
newlines"})"},
        {"mdlc:version", "0.1.0"},
    };
    const std::string path = dir.file("beauty.exr");
    writeExr(path, img, meta);

    Metadata back;
    Image r = readImage(path, &back);
    EXPECT_EQ(r.displayWindow, img.displayWindow);
    EXPECT_EQ(r.dataWindow, img.dataWindow);
    ASSERT_EQ(r.numChannels(), img.numChannels());
    // OpenEXR stores channels sorted by name, so compare by name, not by position.
    for (const auto& n : names) {
        int ci = img.channelIndex(n), cr = r.channelIndex(n);
        ASSERT_GE(cr, 0) << "channel " << n << " missing after the round trip";
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x)
                ASSERT_EQ(bitsOf(r.at(x, y, cr)), bitsOf(img.at(x, y, ci)))
                    << n << " at " << x << "," << y << ": " << img.at(x, y, ci);
    }
    for (const auto& [k, v] : meta) {
        ASSERT_TRUE(back.count(k)) << k;
        EXPECT_EQ(back.at(k), v) << k;
    }
}

TEST(ImageIo, ExrIsByteReproducibleUnlessADateIsGiven) {
    test::TempDir dir;
    Image img = Image::make({0, 0, 8, 8}, {0, 0, 8, 8}, {"R", "G", "B"});
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::sqrt(static_cast<float>(i));
    writeExr(dir.file("a.exr"), img, {{"mdlc:method", "mdlc"}});
    writeExr(dir.file("b.exr"), img, {{"mdlc:method", "mdlc"}});
    EXPECT_EQ(readBytes(dir.file("a.exr")), readBytes(dir.file("b.exr")));
    Metadata meta;
    readImage(dir.file("a.exr"), &meta);
    EXPECT_FALSE(meta.count("DateTime"));  // no synthetic entries either:
    for (const auto& [k, v] : meta) EXPECT_NE(k.rfind("oiio:", 0), 0u) << k;

    writeExr(dir.file("c.exr"), img, {{"DateTime", "2024:05:06 07:08:09"}});
    readImage(dir.file("c.exr"), &meta);
    EXPECT_EQ(meta["DateTime"], "2024:05:06 07:08:09");
}

TEST(ImageIo, TheFileContentChoosesTheReaderWithoutFallback) {
    // An EXR under another name is read as EXR; a damaged EXR fails as an EXR, at once, instead
    // of being tried with every other reader of OpenImageIO (image_io.cpp, openByContent).
    test::TempDir dir;
    Image img = Image::make({0, 0, 4, 4}, {0, 0, 4, 4}, {"R", "G", "B"});
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = 0.25f * static_cast<float>(i);
    writeExr(dir.file("real.exr"), img, {});
    std::filesystem::copy_file(dir.file("real.exr"), dir.file("named.hdr"));
    const Image back = readImage(dir.file("named.hdr"));
    EXPECT_EQ(back.pixels, img.pixels);

    // A PNG signature with nothing of a PNG after it, under a name that says EXR: the PNG
    // reader alone is tried, and the message says so.
    {
        std::ofstream f(dir.file("damaged.exr"), std::ios::binary);
        f << "\x89PNG\r\n\x1a\n" << std::string(200, 'x');
    }
    try {
        readImage(dir.file("damaged.exr"));
        FAIL() << "a damaged PNG was read";
    } catch (const mdlc::Error& e) {
        EXPECT_CONTAINS(std::string(e.what()), "damaged.exr (png data)");
    }
}

TEST(ImageIo, ExrCropKeepsDataWindowInsideDisplayWindow) {
    test::TempDir dir;
    Image img = Image::make({0, 0, 64, 48}, {10, 5, 40, 25}, {"R", "G", "B"});
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<float>(i) * 0.25f;
    const std::string path = dir.file("crop.exr");
    writeExr(path, img, {});
    Image r = readImage(path);
    EXPECT_EQ(r.displayWindow, (Window{0, 0, 64, 48}));
    EXPECT_EQ(r.dataWindow, (Window{10, 5, 40, 25}));
    EXPECT_EQ(r.width(), 30);
    EXPECT_EQ(r.height(), 20);
    ASSERT_EQ(r.channels, img.channels);
    EXPECT_EQ(r.pixels, img.pixels);
}

TEST(ImageIo, AtomicWritesLeaveOnlyTheDestination) {
    NoOcioEnv noEnv;
    test::TempDir dir;
    Image img = constantImage(5, 4, 0.18f, 0.18f, 0.18f);
    writeExr(dir.file("a.exr"), img, {{"mdlc:method", "brute"}});
    writeExr(dir.file("a.exr"), img, {{"mdlc:method", "mdlc"}});  // overwrite in place
    writePngPreview(dir.file("a.png"), img, {});
    writePngDisplay(dir.file("heat.png"), 2, 1, {0.f, 0.5f, 1.f, 1.f, 0.5f, 0.f});
    writeFileAtomic(dir.file("stats.json"), "{\"ok\": true}\n");
    EXPECT_EQ(listDir(dir.path()),
              (std::set<std::string>{"a.exr", "a.png", "heat.png", "stats.json"}));
    Metadata meta;
    readImage(dir.file("a.exr"), &meta);
    EXPECT_EQ(meta["mdlc:method"], "mdlc");
    EXPECT_EQ(readBytes(dir.file("stats.json")), "{\"ok\": true}\n");
}

TEST(ImageIo, FailedWritesLeaveNeitherDestinationNorTemporary) {
    NoOcioEnv noEnv;
    test::TempDir dir;
    Image img = constantImage(4, 4, 0.5f, 0.5f, 0.5f);

    // Destination directory does not exist: every writer throws, naming the path.
    const std::string missing = dir.file("no-such-dir/out.exr");
    std::string msg = test::errorMessage([&] { writeExr(missing, img, {}); });
    EXPECT_NE(msg.find(missing), std::string::npos) << msg;
    const std::string missingPng = dir.file("no-such-dir/out.png");
    msg = test::errorMessage([&] { writePngPreview(missingPng, img, {}); });
    EXPECT_NE(msg.find(missingPng), std::string::npos) << msg;
    msg = test::errorMessage([&] { writePngDisplay(missingPng, 1, 1, {1.f, 1.f, 1.f}); });
    EXPECT_NE(msg.find(missingPng), std::string::npos) << msg;
    const std::string missingJson = dir.file("no-such-dir/stats.json");
    msg = test::errorMessage([&] { writeFileAtomic(missingJson, "{}"); });
    EXPECT_NE(msg.find(missingJson), std::string::npos) << msg;
    EXPECT_TRUE(listDir(dir.path()).empty());

    // The file is complete but cannot be renamed over the destination (a directory): the
    // temporary file must still be removed.
    fs::create_directory(dir.path() / "taken.exr");
    msg = test::errorMessage([&] { writeExr(dir.file("taken.exr"), img, {}); });
    EXPECT_NE(msg.find(dir.file("taken.exr")), std::string::npos) << msg;
    fs::create_directory(dir.path() / "taken.json");
    msg = test::errorMessage([&] { writeFileAtomic(dir.file("taken.json"), "{}"); });
    EXPECT_NE(msg.find(dir.file("taken.json")), std::string::npos) << msg;
    EXPECT_EQ(listDir(dir.path()), (std::set<std::string>{"taken.exr", "taken.json"}));
    EXPECT_TRUE(fs::is_empty(dir.path() / "taken.exr"));

    // Inconsistent input is rejected before anything is created.
    Image bad = img;
    bad.pixels.pop_back();
    msg = test::errorMessage([&] { writeExr(dir.file("bad.exr"), bad, {}); });
    EXPECT_NE(msg.find("bad.exr"), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(dir.path() / "bad.exr"));
    EXPECT_EQ(listDir(dir.path()).size(), 2u);
}

TEST(ImageIo, BuiltinConfigIsTheSrgbEncoding) {
    NoOcioEnv noEnv;
    ResolvedDisplay r = resolveDisplay({});
    EXPECT_EQ(r.config, "built-in");
    EXPECT_EQ(r.display, "sRGB");
    EXPECT_EQ(r.view, "Standard");

    // Direction check: linear -> encoded (0.18 -> 0.4614, 1 -> 1, the breakpoint 0.0031308 ->
    // 0.04045), across the whole range, with tolerance far below one 8-bit step.
    std::vector<float> rgb = {0.18f, 1.f, 0.0031308f};
    applyDisplayTransform(rgb, {});
    EXPECT_NEAR(rgb[0], 0.4614, 2e-4);
    EXPECT_NEAR(rgb[1], 1.0, 2e-4);
    EXPECT_NEAR(rgb[2], 0.04045, 2e-4);
    std::vector<float> ramp;
    for (int i = 0; i <= 300; ++i) ramp.push_back(std::pow(i / 300.f, 2.2f));
    std::vector<float> enc = ramp;
    enc.resize(ramp.size() / 3 * 3);
    ramp.resize(enc.size());
    applyDisplayTransform(enc, {});
    for (size_t i = 0; i < enc.size(); ++i)
        EXPECT_NEAR(enc[i], srgbEncode(ramp[i]), 5e-4) << "linear " << ramp[i];

    // Exposure is a scene-linear gain of 2^stops.
    std::vector<float> e = {0.09f, 0.09f, 0.09f};
    DisplayOptions plus1;
    plus1.exposure = 1.f;
    applyDisplayTransform(e, plus1);
    EXPECT_NEAR(e[0], 0.4614, 2e-4);
}

TEST(ImageIo, PngPreviewOfMiddleGrey) {
    NoOcioEnv noEnv;
    test::TempDir dir;
    Image img = constantImage(6, 4, 0.18f, 0.18f, 0.18f);
    writePngPreview(dir.file("grey.png"), img, {});
    Picture p = readPicture(dir.file("grey.png"));
    ASSERT_EQ(p.width, 6);
    ASSERT_EQ(p.height, 4);
    ASSERT_EQ(p.channels, 3);
    for (float v : p.data) EXPECT_NEAR(v * 255.f, 118.f, 1.01f);

    DisplayOptions opts;
    opts.exposure = 1.f;
    writePngPreview(dir.file("grey+1.png"), img, opts);
    p = readPicture(dir.file("grey+1.png"));
    const float expected = std::round(255.0 * srgbEncode(0.36));  // 161
    for (float v : p.data) EXPECT_NEAR(v * 255.f, expected, 1.01f);
}

TEST(ImageIo, PngPreviewOfCropIsTheDataWindow) {
    NoOcioEnv noEnv;
    test::TempDir dir;
    Image img = Image::make({0, 0, 20, 10}, {4, 2, 9, 5}, {"R", "G", "B", "cutsize"});
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            img.at(x, y, 0) = 1.f;  // red, so the channel mapping is checked as well
            img.at(x, y, 3) = 100.f;
        }
    writePngPreview(dir.file("crop.png"), img, {});
    Picture p = readPicture(dir.file("crop.png"));
    EXPECT_EQ(p.width, 5);
    EXPECT_EQ(p.height, 3);
    ASSERT_EQ(p.channels, 3);
    EXPECT_FLOAT_EQ(p.data[0], 1.f);
    EXPECT_FLOAT_EQ(p.data[1], 0.f);
    EXPECT_FLOAT_EQ(p.data[2], 0.f);
}

TEST(ImageIo, RawViewPassesValuesThrough) {
    NoOcioEnv noEnv;
    test::TempDir dir;
    Image img = constantImage(3, 2, 0.18f, 0.5f, 2.f);
    DisplayOptions raw;
    raw.view = "Raw";
    writePngPreview(dir.file("raw.png"), img, raw);
    Picture p = readPicture(dir.file("raw.png"));
    ASSERT_EQ(p.channels, 3);
    EXPECT_NEAR(p.data[0] * 255.f, 46.f, 0.01f);   // round(0.18 * 255 = 45.9)
    EXPECT_NEAR(p.data[1] * 255.f, 128.f, 0.01f);  // round(127.5) = 128
    EXPECT_NEAR(p.data[2] * 255.f, 255.f, 0.01f);  // clamped
}

TEST(ImageIo, UnknownDisplayOrViewListsTheAvailableOnes) {
    NoOcioEnv noEnv;
    test::TempDir dir;
    Image img = constantImage(2, 2, 0.18f, 0.18f, 0.18f);
    DisplayOptions opts;
    opts.view = "Filmic";
    std::string msg = test::errorMessage([&] { writePngPreview(dir.file("x.png"), img, opts); });
    EXPECT_NE(msg.find("Filmic"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'Standard'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'Raw'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(dir.file("x.png")), std::string::npos) << msg;

    opts = {};
    opts.display = "P3-D65";
    msg = test::errorMessage([&] { resolveDisplay(opts); });
    EXPECT_NE(msg.find("P3-D65"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'sRGB'"), std::string::npos) << msg;

    opts = {};
    opts.ocioConfig = dir.file("missing/config.ocio");
    msg = test::errorMessage([&] { resolveDisplay(opts); });
    EXPECT_NE(msg.find(opts.ocioConfig), std::string::npos) << msg;
    EXPECT_TRUE(listDir(dir.path()).empty());
}

TEST(ImageIo, OcioEnvironmentVariableIsHonoured) {
    test::TempDir dir;
    // A custom config: the built-in one with its display renamed.
    std::string yaml = builtinOcioConfig();
    const std::string from = "displays:\n  sRGB:";
    size_t at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << yaml;
    yaml.replace(at, from.size(), "displays:\n  TestMonitor:");
    at = yaml.find("active_displays: [sRGB]");
    ASSERT_NE(at, std::string::npos) << yaml;
    yaml.replace(at, std::string("active_displays: [sRGB]").size(),
                 "active_displays: [TestMonitor]");
    const std::string cfgPath = dir.file("config.ocio");
    test::writeText(cfgPath, yaml);

    Image img = constantImage(2, 2, 0.18f, 0.18f, 0.18f);
    {
        ScopedEnv env("OCIO", cfgPath);
        ResolvedDisplay r = resolveDisplay({});
        EXPECT_EQ(r.config, cfgPath);
        EXPECT_EQ(r.display, "TestMonitor");
        EXPECT_EQ(r.view, "Standard");
        writePngPreview(dir.file("env.png"), img, {});
        Picture p = readPicture(dir.file("env.png"));
        EXPECT_NEAR(p.data[0] * 255.f, 118.f, 1.01f);

        DisplayOptions srgb;
        srgb.display = "sRGB";  // exists only in the built-in config
        std::string msg = test::errorMessage([&] { resolveDisplay(srgb); });
        EXPECT_NE(msg.find("'TestMonitor'"), std::string::npos) << msg;
        EXPECT_NE(msg.find(cfgPath), std::string::npos) << msg;
    }
    {
        // opts.ocioConfig overrides $OCIO, even a broken one.
        ScopedEnv env("OCIO", dir.file("nonexistent.ocio"));
        EXPECT_NE(test::errorMessage([] { resolveDisplay({}); }).find("nonexistent.ocio"),
                  std::string::npos);
        DisplayOptions opts;
        opts.ocioConfig = cfgPath;
        EXPECT_EQ(resolveDisplay(opts).display, "TestMonitor");
    }
    {
        // An unreadable config is an Error naming it.
        test::writeText(dir.file("garbage.ocio"), "this: is: not [an OCIO config");
        DisplayOptions opts;
        opts.ocioConfig = dir.file("garbage.ocio");
        std::string msg = test::errorMessage([&] { resolveDisplay(opts); });
        EXPECT_NE(msg.find("garbage.ocio"), std::string::npos) << msg;
    }
}

TEST(ImageIo, DecodePictureFromMemory) {
    test::TempDir dir;
    const int w = 4, h = 3;
    std::vector<float> rgb(w * h * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<float>(i) / (rgb.size() - 1);
    writePngDisplay(dir.file("tex.png"), w, h, rgb);
    const std::string bytes = readBytes(dir.file("tex.png"));
    ASSERT_FALSE(bytes.empty());

    // The name is only for messages (here without an extension): the data decides the format.
    Picture p = decodePicture(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(),
                              "scene.gltf: images[0]");
    ASSERT_EQ(p.width, w);
    ASSERT_EQ(p.height, h);
    ASSERT_EQ(p.channels, 3);
    ASSERT_EQ(p.data.size(), rgb.size());
    for (size_t i = 0; i < rgb.size(); ++i)  // row 0 on top, integer data normalised to [0,1]
        EXPECT_FLOAT_EQ(p.data[i], std::round(rgb[i] * 255.f) / 255.f) << i;

    Picture f = readPicture(dir.file("tex.png"));
    EXPECT_EQ(f.data, p.data);

    // Float data from memory is unconverted.
    Image img = Image::make({0, 0, 2, 1}, {0, 0, 2, 1}, {"R", "G", "B", "A"});
    img.pixels = {0.25f, 2.f, -1.f, 0.5f, 100.f, 0.f, 1e-3f, 1.f};
    writeExr(dir.file("tex.exr"), img, {});
    const std::string exr = readBytes(dir.file("tex.exr"));
    Picture e = decodePicture(reinterpret_cast<const uint8_t*>(exr.data()), exr.size(), "tex.exr");
    ASSERT_EQ(e.channels, 4);
    EXPECT_EQ(e.data, img.pixels);
}

TEST(ImageIo, DecodeFormatWithoutSignatureFromMemory) {
    // A 2x1 uncompressed true-colour TGA (no magic number): the name's extension names the
    // reader. Without one, the bytes are refused, not handed to every reader of OpenImageIO.
    const uint8_t tga[] = {0,           0, 2,   0,   0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 1, 0, 24, 0x20,
                           /* BGR */ 0, 0, 255, 255, 0, 0};
    EXPECT_CONTAINS(
        test::errorMessage([&] { decodePicture(tga, sizeof tga, "scene.gltf: images[1]"); }),
        "scene.gltf: images[1]: not a recognised image format");
    Picture p = decodePicture(tga, sizeof tga, "textures/red-blue.TGA");
    ASSERT_EQ(p.width, 2);
    ASSERT_EQ(p.height, 1);
    ASSERT_EQ(p.channels, 3);
    EXPECT_EQ(p.data, (std::vector<float>{1.f, 0.f, 0.f, 0.f, 0.f, 1.f}));
}

TEST(ImageIo, DecodeGarbageIsAClearError) {
    const std::string junk = "definitely not an image, just some bytes \x01\x02\x03";
    std::string msg = test::errorMessage([&] {
        decodePicture(reinterpret_cast<const uint8_t*>(junk.data()), junk.size(),
                      "scene.gltf: images[3]");
    });
    EXPECT_NE(msg.find("scene.gltf: images[3]"), std::string::npos) << msg;

    // A truncated PNG: the signature is right, the data is not.
    test::TempDir dir;
    writePngDisplay(dir.file("t.png"), 8, 8, std::vector<float>(8 * 8 * 3, 0.5f));
    std::string bytes = readBytes(dir.file("t.png"));
    bytes.resize(bytes.size() / 2);
    msg = test::errorMessage([&] {
        decodePicture(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "half.png");
    });
    EXPECT_NE(msg.find("half.png"), std::string::npos) << msg;

    msg = test::errorMessage([&] { readPicture(dir.file("absent.jpg")); });
    EXPECT_NE(msg.find("absent.jpg"), std::string::npos) << msg;
}

namespace {
/// A 10 × 10 RGB image whose channel c of pixel i (row-major) is value(i, c).
template <class F>
image::Image rgb10x10(F&& value) {
    const image::Window w{0, 0, 10, 10};
    image::Image img = image::Image::make(w, w, {"R", "G", "B"});
    for (int i = 0; i < 100; ++i)
        for (int c = 0; c < 3; ++c) img.at(i % 10, i / 10, c) = value(i, c);
    return img;
}
}  // namespace

TEST(Compare, WithinFractionAndQuantilesOfTheNeededTolerance) {
    // 100 grey pixels: the test image is off by i/1000 relative at pixel i (i = 0..99), and one
    // channel of pixel 0 is off by less than the absolute floor.
    const image::Image ref = rgb10x10([](int, int) { return 1.f; });
    image::Image test = rgb10x10(
        [](int i, int c) { return 1.f + (c == 1 ? 0.001f * static_cast<float>(i) : 0.f); });
    test.at(0, 0, 2) = 1.0005f;
    image::CompareOptions o;
    o.relTolerance = 0.02;
    o.absFloor = 1e-3;
    image::CompareResult r = image::compareImages(test, ref, o);
    EXPECT_EQ(r.pixels, 100);
    EXPECT_EQ(r.within, 21);  // i ≤ 20
    // The smallest tolerance admitting 50% of pixels is pixel 49's error, 99% pixel 98's; pixel 0
    // and pixel 1 (error at the floor) need none.
    EXPECT_NEAR(r.relErrorP50, 0.049, 1e-5);
    EXPECT_NEAR(r.relErrorP99, 0.098, 1e-5);
    EXPECT_NEAR(r.maxRelError, 0.099, 1e-5);
    const auto j = r.toJson();
    EXPECT_NEAR(j.at("rel_error_p99").get<double>(), 0.098, 1e-5);
}

TEST(Compare, LitFractionCountsOnlyPixelsWhoseReferenceIsLitEnough) {
    // 100 pixels: 40 lit (reference 1) off by 1%, 60 black in the reference (0), where the test
    // image is off by 0.5, 0.5, 0.5 in 10 of them: over every pixel 90% are within 2%; over the
    // lit ones (reference luminance >= 0.5 x the mean 0.4) 100%, and the error statistics are
    // the lit pixels' alone.
    const image::Image ref = rgb10x10([](int i, int) { return i < 40 ? 1.f : 0.f; });
    const image::Image test =
        rgb10x10([](int i, int) { return i < 40 ? 1.01f : (i < 50 ? 0.5f : 0.f); });
    image::CompareOptions o;
    image::CompareResult all = image::compareImages(test, ref, o);
    EXPECT_EQ(all.pixels, 100);
    EXPECT_EQ(all.within, 90);
    o.litFraction = 0.5;
    image::CompareResult lit = image::compareImages(test, ref, o);
    EXPECT_EQ(lit.pixels, 40);
    EXPECT_EQ(lit.within, 40);
    EXPECT_NEAR(lit.litLuminance, 0.2, 1e-6);
    EXPECT_NEAR(lit.maxRelError, 0.01, 1e-5);
    EXPECT_NEAR(lit.rmse, 0.01, 1e-5);
    EXPECT_NEAR(lit.relErrorP99, 0.01, 1e-5);
    EXPECT_GT(all.rmse, 0.1);
    // Nothing reaches twice the mean of a uniform image: a clear error, not an empty result.
    const image::Image uniform = rgb10x10([](int, int) { return 1.f; });
    o.litFraction = 2.0;
    EXPECT_CONTAINS(test::errorMessage([&] { image::compareImages(uniform, uniform, o); }),
                    "no pixel's reference reaches");
}

TEST(Compare, StddevChannelCountsErrorsWithinZTimesIt) {
    // 100 grey pixels off by 0.01 · i in luminance (i = 0..99), each with a stddev of 0.01:
    // within 2.576 × 0.01 are i ≤ 2 (3 pixels); the median of |error| / stddev is pixel 50's,
    // 50 (nth_element at size/2).
    const image::Image ref = rgb10x10([](int, int) { return 1.f; });
    image::Image rgb = rgb10x10([](int i, int) { return 1.f + 0.01f * static_cast<float>(i); });
    image::Image test =
        image::Image::make(rgb.displayWindow, rgb.dataWindow, {"R", "G", "B", "sd"});
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 10; ++x) {
            for (int c = 0; c < 3; ++c) test.at(x, y, c) = rgb.at(x, y, c);
            test.at(x, y, 3) = 0.01f;
        }
    image::CompareOptions o;
    o.stddevChannel = "sd";
    const image::CompareResult r = image::compareImages(test, ref, o);
    ASSERT_TRUE(r.hasStddev);
    EXPECT_EQ(r.withinStddev, 3);
    EXPECT_NEAR(r.medianErrorOverStddev, 50.0, 1e-3);
    EXPECT_NEAR(r.toJson().at("fraction_within_stddev").get<double>(), 0.03, 1e-9);
    o.stddevChannel = "stddev";
    EXPECT_CONTAINS(test::errorMessage([&] { image::compareImages(test, ref, o); }),
                    "no channel 'stddev'");
}

// Found by fuzz_envmap (tests/fuzz/regress/envmap/): a few bytes of header can claim any size.
TEST(ImageIo, ImagesLargerThanTheLimitAreRefusedBeforeAllocation) {
    test::TempDir dir;
    const std::string path = dir.file("map.exr");
    writeExr(path, Image::make({0, 0, 64, 32}, {0, 0, 64, 32}, {"R", "G", "B"}), {});
    EXPECT_GT(maxImageBytes(), uint64_t(1) << 30);  // default: the machine's memory
    setMaxImageBytes(64 * 32 * 3 * 4);              // exactly the image: accepted
    EXPECT_EQ(readImage(path).width(), 64);
    setMaxImageBytes(64 * 32 * 3 * 4 - 1);
    const std::string e = test::errorMessage([&] { readImage(path); });
    EXPECT_CONTAINS(e, path);
    EXPECT_CONTAINS(e, "a 64 x 32 image of 3 channels needs");
    EXPECT_CONTAINS(test::errorMessage([&] { readPicture(path); }), "GiB limit");
    setMaxImageBytes(0);
    EXPECT_GT(maxImageBytes(), uint64_t(1) << 30);
}

TEST(ImageIo, ExrHeaderAttributePastTheEndOfTheFileIsRefused) {
    test::TempDir dir;
    // Magic, version 2, then "Software" of type string claiming 0x61686355 bytes (1.6 GB).
    std::string bytes("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
    bytes.append("Software\0string\0", 16);
    bytes.append("Uchannels");  // the size "Ucha" (little-endian), then too few bytes
    const std::string path = dir.file("bad.exr");
    test::writeText(path, bytes);
    EXPECT_CONTAINS(test::errorMessage([&] { readImage(path); }),
                    "invalid EXR: header attribute 'Software' claims 1634231125 bytes");
    const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
    EXPECT_CONTAINS(test::errorMessage([&] { decodePicture(data, bytes.size(), "tex.exr"); }),
                    "invalid EXR");
}

// Found by fuzz_envmap: OpenImageIO's GIF reader allocates the logical screen's canvas, and its
// WebP reader decodes the whole image, when they open a file, so these headers' sizes are
// checked against the limit before the reader sees them.
TEST(ImageIo, GifAndWebpSizesBeyondTheLimitAreRefusedBeforeOpening) {
    test::TempDir dir;
    auto le16 = [](unsigned v) { return std::string{char(v & 0xff), char(v >> 8)}; };
    // Screen 60000 x 50000, no colour table, then the trailer: 14 bytes.
    const std::string gif =
        std::string("GIF89a") + le16(60000) + le16(50000) + std::string("\0\0\0", 3) + ";";
    // RIFF, VP8X with a canvas of 20000 x 10000 (sizes minus one, 24 bits each).
    auto le24 = [](unsigned v) {
        return std::string{char(v & 0xff), char(v >> 8 & 0xff), char(v >> 16)};
    };
    const std::string webpX = std::string("RIFF\x16\0\0\0WEBPVP8X\x0a\0\0\0", 20) +
                              std::string(4, '\0') + le24(19999) + le24(9999);
    // VP8L: signature 0x2f, then width-1 and height-1 in 14 bits each: 16384 x 16384.
    const std::string webpL = std::string("RIFF\x16\0\0\0WEBPVP8L\x0a\0\0\0\x2f", 21) +
                              std::string("\xff\xff\xff\x0f", 4) + std::string(5, '\0');
    setMaxImageBytes(1 << 20);
    struct Case {
        std::string name, bytes, size;
    };
    for (const Case& c :
         {Case{"huge.gif", gif, "a 60000 x 50000 image of 4 channels needs"},
          // giflib takes any "GIF" start (found by fuzz_envmap: a 16-byte file named .hdr
          // made it allocate 3 GB)
          Case{"sky.hdr", "GIF7xx" + le16(40000) + le16(30000) + "creA",
               "a 40000 x 30000 image of 4 channels needs"},
          Case{"huge-x.webp", webpX, "a 20000 x 10000 image of 4 channels needs"},
          Case{"huge-l.webp", webpL, "a 16384 x 16384 image of 4 channels needs"}}) {
        SCOPED_TRACE(c.name);
        const std::string path = dir.file(c.name);
        test::writeText(path, c.bytes);
        const std::string e = test::errorMessage([&] { readImage(path); });
        EXPECT_CONTAINS(e, path);
        EXPECT_CONTAINS(e, c.size);
        EXPECT_CONTAINS(test::errorMessage([&] { readPicture(path); }), c.size);
        const auto* data = reinterpret_cast<const uint8_t*>(c.bytes.data());
        EXPECT_CONTAINS(test::errorMessage([&] { decodePicture(data, c.bytes.size(), c.name); }),
                        c.size);
    }
    setMaxImageBytes(0);
    // Under the default limit (the machine's memory) the small GIF header is only a damaged
    // file: refused by the reader, not for its size.
    const std::string small = std::string("GIF89a") + le16(2) + le16(2) + std::string("\0\0\0", 3);
    const std::string path = dir.file("small.gif");
    test::writeText(path, small);
    const std::string e = test::errorMessage([&] { readImage(path); });
    EXPECT_CONTAINS(e, "(gif data)");
    EXPECT_EQ(e.find("needs"), std::string::npos) << e;
}

// Found by fuzz_envmap: OpenEXR reads a value of a type it knows at that type's length, not at
// the size the file states, so the header walk refuses a stated size that differs; otherwise
// the two part ways, and OpenEXR reads attributes the walk never checked.
TEST(ImageIo, ExrAttributeSizeThatDiffersFromItsTypeIsRefused) {
    test::TempDir dir;
    auto i32 = [](int32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    const std::string magic("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
    // One channel "Y" (2 + 16 bytes) and the list's NUL: 19 bytes, stated as 12.
    const std::string chlist = std::string("Y\0", 2) + std::string(16, '\1') + std::string(1, '\0');
    const std::string shortList =
        magic + std::string("channels\0chlist\0", 16) + i32(12) + chlist + std::string(1, '\0');
    // A box2i stated as 8 bytes; a preview whose 2 x 2 pixels need 24 bytes, stated as 8.
    const std::string shortBox = magic + std::string("dataWindow\0box2i\0", 17) + i32(8) +
                                 std::string(16, '\0') + std::string(1, '\0');
    const std::string shortPreview = magic + std::string("thumb\0preview\0", 14) + i32(8) + i32(2) +
                                     i32(2) + std::string(17, '\0');
    // A preview of 2^32 − 1 squared pixels (found by fuzz_envmap: its byte count overflowed).
    const std::string hugePreview = magic + std::string("thumb\0preview\0", 14) + i32(8) + i32(-1) +
                                    i32(-1) + std::string(17, '\0');
    struct Case {
        std::string name, bytes, message;
    };
    for (const Case& c :
         {Case{"list.exr", shortList,
               "header attribute 'channels' has 12 bytes, but its type chlist holds 19"},
          Case{"box.exr", shortBox,
               "header attribute 'dataWindow' has 8 bytes, but its type box2i holds 16"},
          Case{"preview.exr", shortPreview,
               "header attribute 'thumb' has 8 bytes, but its type preview holds 24"},
          Case{"huge-preview.exr", hugePreview,
               "header attribute 'thumb' (preview) runs past the end of the file"}}) {
        SCOPED_TRACE(c.name);
        const std::string path = dir.file(c.name);
        test::writeText(path, c.bytes);
        EXPECT_CONTAINS(test::errorMessage([&] { readImage(path); }), c.message);
        const auto* data = reinterpret_cast<const uint8_t*>(c.bytes.data());
        EXPECT_CONTAINS(test::errorMessage([&] { decodePicture(data, c.bytes.size(), "tex.exr"); }),
                        c.message);
    }
    // The same list at its true size is not refused by the walk (OpenEXR then finds the
    // required attributes missing).
    const std::string rightList =
        magic + std::string("channels\0chlist\0", 16) + i32(19) + chlist + std::string(1, '\0');
    const std::string path = dir.file("right.exr");
    test::writeText(path, rightList);
    const std::string e = test::errorMessage([&] { readImage(path); });
    EXPECT_EQ(e.find("header attribute 'channels'"), std::string::npos) << e;
}

// Found by fuzz_envmap: OpenEXR allocates its line buffers from the data window when it opens
// the file, so the window is checked against the limit before OpenEXR sees it.
TEST(ImageIo, ExrDataWindowBeyondTheLimitIsRefusedBeforeOpening) {
    test::TempDir dir;
    auto i32 = [](int32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    std::string bytes("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
    bytes += std::string("channels\0chlist\0", 16) + i32(19) + std::string("R\0", 2) +
             std::string(16, '\0') + std::string(1, '\0');
    bytes += std::string("dataWindow\0box2i\0", 17) + i32(16) + i32(0) + i32(0) + i32(99999) +
             i32(99999) + std::string(1, '\0');
    const std::string path = dir.file("huge.exr");
    test::writeText(path, bytes);
    setMaxImageBytes(1 << 20);
    const std::string e = test::errorMessage([&] { readImage(path); });
    setMaxImageBytes(0);
    EXPECT_CONTAINS(e, "a 100000 x 100000 image of 1 channels needs");
}

// EXR is read through OpenEXR itself (src/image/exr_io.h), in the channel order OpenImageIO gave
// (the order mdlc's images and users' scripts saw before): per layer R, G, B, A, Z and then the
// others by name, and a layer holding X and Y as X, Y, Z. (Checked against `oiiotool --info -v`
// of the same file.)
TEST(ImageIo, ExrChannelsComeBackInOpenImageIOsOrder) {
    test::TempDir dir;
    const std::vector<std::string> names = {"cutsize", "Z",    "N.Z",      "B",   "albedo.G",
                                            "N.X",     "A",    "albedo.B", "N.Y", "G",
                                            "R",       "rays", "albedo.R"};
    Image img = Image::make({0, 0, 3, 2}, {0, 0, 3, 2}, names);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<float>(i);
    writeExr(dir.file("order.exr"), img, {});
    const Image back = readImage(dir.file("order.exr"));
    EXPECT_EQ(back.channels,
              (std::vector<std::string>{"R", "G", "B", "A", "Z", "cutsize", "rays", "N.X", "N.Y",
                                        "N.Z", "albedo.R", "albedo.G", "albedo.B"}));
    for (const std::string& n : names)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 3; ++x)
                EXPECT_EQ(back.at(x, y, back.channelIndex(n)), img.at(x, y, img.channelIndex(n)));
}

// A luminance/chroma EXR (tests/data/exr/luminance_chroma.exr, 8x6, written by OpenEXR's
// RgbaOutputFile with WRITE_YCA) has subsampled RY and BY channels: refused with the channel
// named, as OpenImageIO 2.4 refuses it, never misread.
TEST(ImageIo, ExrWithSubsampledChannelsIsRefusedNamingTheChannel) {
    const std::string path = test::testDataDir() + "/exr/luminance_chroma.exr";
    const std::string e = test::errorMessage([&] { readImage(path); });
    EXPECT_CONTAINS(e, path);
    EXPECT_CONTAINS(e, "subsampled channels are not supported");
    EXPECT_CONTAINS(e, "has sampling 2,2");
}
