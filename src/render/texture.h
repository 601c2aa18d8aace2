#pragma once
// Texture lookups for the frozen render scene: bilinear (or nearest) filtering with the glTF
// sampler's wrap modes. No mip-mapping: every texel footprint is one lookup, which is what the
// many gather points of a pixel average over anyway.

#include "core/math.h"
#include "scene/scene_desc.h"

namespace mdlc::render {

/// RGBA at texture coordinate uv (glTF: u right, v down; (0,0) is the image's top-left corner).
vec4 sampleTexture(const scene::TextureImage& img, const scene::TextureRef& ref, const vec2& uv);

}  // namespace mdlc::render
