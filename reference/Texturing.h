// Textures as the format defines them: texels (the procedurals by their formulas), GL's nearest or
// bilinear lookup with the wrap modes, and the per-triangle mapping choices that can tie.
#pragma once

#include "assets/TextureImage.h"
#include "protocol/Scene.h"

#include <glm/glm.hpp>

namespace trompe::reference {

double srgbDecode(double c);
double srgbEncode(double c);

// A texture's texels: the procedurals from the format's formulas (textures, "checker" and
// "uv_grid"), here rather than by the product's generator; images and texel arrays as decoded.
Expected<TextureTexels> texelsOf(const Texture& texture);

// GL's nearest or bilinear lookup on level 0 (trilinear is approximated by linear: it is not
// reference-exact by the format), texels decoded from sRGB when the output is sRGB.
glm::dvec4 sampleTexture(const Texture& tex, const TextureTexels& t, double u, double v, bool srgb);

// The box face (the dominant axis of n, ties x, y, z) or the cylinder cap (|n̂·a| > cos 45°) of a
// triangle with geometric normal n, within 10⁻⁵ of its tie.
bool mappingTie(const UvMapping& mapping, const glm::dvec3& n);

} // namespace trompe::reference
