#pragma once
// The only module that talks to OpenImageIO, OpenEXR and OpenColorIO. EXR goes through OpenEXR
// (exr_io.h); PNG and the other formats through OpenImageIO, which is loaded only when one of
// them is asked for (oiio_module.h: 0.3-0.5 s and 120 MB saved at every start of a process that
// does not need it).
//
// Every writer goes through a temporary file in the destination's directory that is renamed into
// place only once it is complete, so a killed render never leaves a half-written image.

#include <cstdint>
#include <string>
#include <vector>

#include "image/image.h"

namespace mdlc::image {

/// Writes a 32-bit float EXR of all of img's channels, its data window inside its display
/// window, and each metadata entry as a string attribute. Throws mdlc::Error naming the path.
///
/// Details: zip compression (lossless: floats round-trip bit for bit); channel names must be
/// unique and non-empty; pixels.size() must match the data window. Metadata keys should be
/// namespaced ("mdlc:method"); "DateTime", "ImageDescription" and "Copyright" (OpenImageIO's
/// names) are written as EXR's standard capDate, comments and owner (exr_io.h). Without a
/// "DateTime" entry the file carries no capture date, so identical inputs give byte-identical
/// files. Written as DIR/.NAME.PID.N.tmp.exr, renamed into place
/// after a successful close; on failure nothing is left behind.
void writeExr(const std::string& path, const Image& img, const Metadata& meta);

/// Reads an EXR (through OpenEXR) or another image OpenImageIO reads (through its module; the
/// reader chosen as for readPicture below) back as float, with its windows, channel names and
/// string metadata. Throws mdlc::Error naming the path.
///
/// Channel order: OpenEXR stores channels sorted by name, and they are read in OpenImageIO's
/// order, per layer R, G, B, A, Z first (exr_io.h); look channels up with Image::channelIndex
/// rather than by position. meta receives the string-typed attributes only, without
/// OpenImageIO's synthesised "oiio:*" hints and without an empty DateTime; everything writeExr
/// wrote comes back exactly.
Image readImage(const std::string& path, Metadata* meta = nullptr);

/// The largest image readImage, readPicture and decodePicture accept, in bytes of decoded
/// float pixels (width x height x channels x 4). A bigger one is refused, before any pixel
/// memory is allocated, with an mdlc::Error that gives the size it would need. Default: the
/// machine's physical memory; setMaxImageBytes(0) restores it. The fuzz targets set a lower
/// limit, to stay within libFuzzer's memory limit.
uint64_t maxImageBytes();
void setMaxImageBytes(uint64_t bytes);

/// Display options for previews. Empty strings mean: $OCIO if set, else the built-in config
/// (linear Rec.709 scene-linear -> sRGB display); the config's default display and view.
struct DisplayOptions {
    std::string ocioConfig;  ///< path to a config.ocio; overrides $OCIO
    std::string display;
    std::string view;
    float exposure = 0.f;  ///< stops, applied in scene-linear before the view transform
};

/// Writes an 8-bit PNG of img's R, G, B channels through an OCIO display transform.
/// Throws mdlc::Error for an unknown display/view/config or a write failure.
///
/// Pipeline: R,G,B (by name) * 2^exposure -> OCIO (scene_linear role -> display/view, see
/// applyDisplayTransform) -> round(255 v), clamped to [0,255], NaN -> 0. A cropped image gives
/// a PNG of its data window only (PNG has no display window). Atomic like writeExr.
void writePngPreview(const std::string& path, const Image& img, const DisplayOptions& opts);

/// Writes an 8-bit sRGB-encoded PNG of already display-referred RGB data in [0,1]
/// (heatmaps, legends): width*height*3 floats, row 0 at the top. Values are only quantised
/// (round(255 v), clamped), no colour transform. Atomic like writeExr.
void writePngDisplay(const std::string& path, int width, int height, const std::vector<float>& rgb);

/// Decodes a texture from a file or from memory (PNG, JPEG, EXR, HDR, ... as OIIO supports).
/// Throws mdlc::Error with nameForErrors in the message on failure.
///
/// Subimage 0, MIP level 0, all channels; integer formats normalised to [0,1], float formats
/// unconverted; alpha is returned as stored (straight, not premultiplied). Both pick one reader:
/// the one the data's signature names (PNG, JPEG, EXR, HDR, TIFF, BMP, GIF, WebP), else the one
/// the name's extension names (e.g. .tga); data with neither is refused, never handed to every
/// reader of OIIO in turn. decodePicture never opens a file.
Picture readPicture(const std::string& path);
Picture decodePicture(const uint8_t* bytes, size_t size, const std::string& nameForErrors);

/// Throws the mdlc::Error a PNG writer (or a reader of a format other than EXR) would throw when
/// OpenImageIO's module cannot be loaded (oiio_module.h), so that a command refuses before it
/// renders rather than after. Loads the module (once per process).
void requirePngSupport();

/// Writes `contents` to `path` atomically (temporary file + rename). For JSON statistics etc.
void writeFileAtomic(const std::string& path, const std::string& contents);

// The display transform that writePngPreview applies, in its parts.

/// The OCIO config, display and view a DisplayOptions resolves to, after defaults.
struct ResolvedDisplay {
    std::string config;  ///< the config file's path, or "built-in"
    std::string display;
    std::string view;
};

/// Resolves opts: config = opts.ocioConfig, else $OCIO (if set and non-empty), else the
/// built-in config; display = opts.display or the config's default display; view = opts.view or
/// that display's default view. Throws mdlc::Error for an unreadable config or an unknown
/// display/view; the message lists the displays (or the display's views) that do exist.
ResolvedDisplay resolveDisplay(const DisplayOptions& opts);

/// In place: multiplies scene-linear RGB triples (rgb.size() a multiple of 3) by 2^exposure and
/// applies the resolved OCIO display/view transform. The result is display-encoded, not clamped
/// (values may fall outside [0,1]). Throws like resolveDisplay.
void applyDisplayTransform(std::vector<float>& rgb, const DisplayOptions& opts);

/// The built-in config serialised as an OCIO 2.1 YAML config (what is used when neither
/// opts.ocioConfig nor $OCIO is set), e.g. as a starting point for a custom config file:
///   colour spaces "Linear Rec.709 (sRGB)" (roles scene_linear, default), "sRGB - Display"
///   (the piecewise sRGB encoding) and "Raw" (data); display "sRGB" with views "Standard" and
///   "Raw".
std::string builtinOcioConfig();

}  // namespace mdlc::image
