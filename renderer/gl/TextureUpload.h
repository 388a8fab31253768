// A texture on the GPU: texels as stored (sRGB-decoded by GL in "srgb" output), its sampling state.
#pragma once

#include "assets/TextureImage.h"
#include "renderer/Gl.h"

namespace trompe::gl {

GLenum wrapOf(Wrap w);
// Mipmaps (trilinear only) where `minified` (isMinified, Texturing.h); for a 16-bit output where `deep`.
Texture uploadTexture(const trompe::Texture& texture, const TextureTexels& texels, bool srgbOutput, bool minified, bool deep);

} // namespace trompe::gl
