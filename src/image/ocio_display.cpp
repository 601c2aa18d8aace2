// OpenColorIO: config resolution, the built-in config, and the display/view transform used for
// PNG previews. The only file in the project that includes OpenColorIO.

#include <OpenColorIO/OpenColorIO.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "image/image_io.h"

namespace OCIO = OCIO_NAMESPACE;

namespace mdlc::image {
namespace {

constexpr const char* kBuiltinName = "built-in";
constexpr const char* kLinearName = "Linear Rec.709 (sRGB)";
constexpr const char* kSrgbName = "sRGB - Display";
constexpr const char* kRawName = "Raw";

// OCIO 2.1 ships no built-in configs (they arrived in 2.2), so the default one is assembled with
// the API. It is the minimal sRGB setup: scene-linear Rec.709 in, IEC 61966-2-1 sRGB out.
OCIO::ConstConfigRcPtr makeBuiltinConfig() {
    OCIO::ConfigRcPtr cfg = OCIO::Config::Create();
    cfg->setName("mdlc-builtin");
    cfg->setDescription("mdlc built-in config: scene-linear Rec.709 to an sRGB display");

    auto lin = OCIO::ColorSpace::Create(OCIO::REFERENCE_SPACE_SCENE);
    lin->setName(kLinearName);
    lin->setFamily("Scene-linear");
    lin->setEncoding("scene-linear");
    lin->setDescription("Scene-linear, Rec.709 primaries, D65 white: the renderer's output");
    cfg->addColorSpace(lin);

    // ExponentWithLinearTransform in its forward direction is the decoding curve
    //   lin = ((v + offset) / (1 + offset))^gamma   above the breakpoint,
    //   lin = v / slope                              below it (slope chosen for continuity),
    // with gamma 2.4 and offset 0.055 exactly the sRGB EOTF (breakpoint v = 0.04045, lin =
    // 0.0031308, slope 12.92). From the linear reference we need the encoding, i.e. the inverse:
    //   v = 1.055 lin^(1/2.4) - 0.055, so 0.18 -> 0.4614, 1 -> 1, 0.0031308 -> 0.04045
    // (checked numerically by the tests). Negative style: OCIO 2.1 accepts only LINEAR or MIRROR
    // for this transform (CLAMP throws), so negatives continue the linear toe and the 8-bit
    // quantiser clamps them to 0.
    auto srgbCurve = OCIO::ExponentWithLinearTransform::Create();
    const double gamma[4] = {2.4, 2.4, 2.4, 1.0};
    const double offset[4] = {0.055, 0.055, 0.055, 0.0};
    srgbCurve->setGamma(gamma);
    srgbCurve->setOffset(offset);
    srgbCurve->setNegativeStyle(OCIO::NEGATIVE_LINEAR);
    srgbCurve->setDirection(OCIO::TRANSFORM_DIR_INVERSE);
    auto srgb = OCIO::ColorSpace::Create(OCIO::REFERENCE_SPACE_SCENE);
    srgb->setName(kSrgbName);
    srgb->setFamily("Display");
    srgb->setEncoding("sdr-video");
    srgb->setDescription("sRGB (IEC 61966-2-1) piecewise encoding of linear Rec.709");
    srgb->setTransform(srgbCurve, OCIO::COLORSPACE_DIR_FROM_REFERENCE);
    cfg->addColorSpace(srgb);

    // A data colour space: OCIO converts nothing into or out of it, so the view is a no-op.
    auto raw = OCIO::ColorSpace::Create(OCIO::REFERENCE_SPACE_SCENE);
    raw->setName(kRawName);
    raw->setFamily("Utility");
    raw->setEncoding("data");
    raw->setIsData(true);
    raw->setDescription("No transform: scene values written as they are");
    cfg->addColorSpace(raw);

    cfg->setRole(OCIO::ROLE_SCENE_LINEAR, kLinearName);
    cfg->setRole(OCIO::ROLE_DEFAULT, kLinearName);
    cfg->setRole(OCIO::ROLE_DATA, kRawName);

    cfg->addDisplayView("sRGB", "Standard", kSrgbName, "");
    cfg->addDisplayView("sRGB", "Raw", kRawName, "");
    cfg->setActiveDisplays("sRGB");
    cfg->setActiveViews("Standard, Raw");

    cfg->validate();  // a bug here is a programming error; OCIO's exception says what is wrong
    return cfg;
}

const OCIO::ConstConfigRcPtr& builtinConfig() {
    static const OCIO::ConstConfigRcPtr cfg = makeBuiltinConfig();  // thread-safe init
    return cfg;
}

struct LoadedConfig {
    OCIO::ConstConfigRcPtr config;
    std::string source;  // path or "built-in"
};

LoadedConfig loadConfig(const DisplayOptions& opts) {
    std::string path, origin;
    if (!opts.ocioConfig.empty()) {
        path = opts.ocioConfig;
        origin = "OCIO config";
    } else if (const char* env = std::getenv("OCIO"); env && *env) {
        path = env;
        origin = "OCIO config from $OCIO";
    } else {
        return {builtinConfig(), kBuiltinName};
    }
    try {
        return {OCIO::Config::CreateFromFile(path.c_str()), path};
    } catch (const OCIO::Exception& e) {
        throw Error("cannot read " + origin + " " + path + ": " + e.what());
    }
}

std::string joinList(const std::vector<std::string>& items) {
    std::string s;
    for (const auto& i : items) s += (s.empty() ? "" : ", ") + ("'" + i + "'");
    return s.empty() ? "(none)" : s;
}

ResolvedDisplay resolveIn(const LoadedConfig& lc, const DisplayOptions& opts) {
    const OCIO::Config& cfg = *lc.config;
    ResolvedDisplay r;
    r.config = lc.source;

    std::vector<std::string> displays;
    for (int i = 0; i < cfg.getNumDisplays(); ++i) displays.emplace_back(cfg.getDisplay(i));
    r.display = opts.display.empty() ? std::string(cfg.getDefaultDisplay()) : opts.display;
    bool found = false;
    for (const auto& d : displays) found = found || d == r.display;
    if (!found)
        throw Error("unknown OCIO display '" + r.display + "' in config " + lc.source +
                    "; available displays: " + joinList(displays));

    std::vector<std::string> views;
    for (int i = 0; i < cfg.getNumViews(r.display.c_str()); ++i)
        views.emplace_back(cfg.getView(r.display.c_str(), i));
    r.view = opts.view.empty() ? std::string(cfg.getDefaultView(r.display.c_str())) : opts.view;
    found = false;
    for (const auto& v : views) found = found || v == r.view;
    if (!found)
        throw Error("unknown OCIO view '" + r.view + "' for display '" + r.display +
                    "' in config " + lc.source + "; available views: " + joinList(views));
    return r;
}

}  // namespace

ResolvedDisplay resolveDisplay(const DisplayOptions& opts) {
    return resolveIn(loadConfig(opts), opts);
}

void applyDisplayTransform(std::vector<float>& rgb, const DisplayOptions& opts) {
    if (rgb.size() % 3 != 0)
        throw Error("display transform: RGB buffer size is not a multiple of 3");
    LoadedConfig lc = loadConfig(opts);
    ResolvedDisplay r = resolveIn(lc, opts);

    // Exposure is a scene-linear gain, applied before the view transform: +1 stop doubles the
    // light, as a camera's exposure would.
    const float gain = std::exp2(opts.exposure);
    if (gain != 1.f)
        for (float& v : rgb) v *= gain;
    if (rgb.empty()) return;

    try {
        if (!lc.config->getColorSpace(OCIO::ROLE_SCENE_LINEAR))
            throw Error("OCIO config " + lc.source + " has no scene_linear role");
        OCIO::ConstProcessorRcPtr proc =
            lc.config->getProcessor(OCIO::ROLE_SCENE_LINEAR, r.display.c_str(), r.view.c_str(),
                                    OCIO::TRANSFORM_DIR_FORWARD);
        OCIO::ConstCPUProcessorRcPtr cpu = proc->getDefaultCPUProcessor();
        // One row of N pixels: OCIO's packed layout is row-major RGB, so the shape is immaterial.
        OCIO::PackedImageDesc desc(rgb.data(), static_cast<long>(rgb.size() / 3), 1, 3);
        cpu->apply(desc);
    } catch (const OCIO::Exception& e) {
        throw Error("OCIO display transform '" + r.display + "' / '" + r.view + "' (config " +
                    lc.source + ") failed: " + e.what());
    }
}

std::string builtinOcioConfig() {
    std::ostringstream os;
    builtinConfig()->serialize(os);
    return os.str();
}

}  // namespace mdlc::image
