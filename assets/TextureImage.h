// Texture sources to texels, no GL: PNG/JPEG data URIs decoded safely, texel arrays, procedurals.
#pragma once

#include "Image.h"
#include "protocol/Expected.h"
#include "protocol/Scene.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace trompe {

struct TextureTexels {
    int width = 0, height = 0;
    // Row 0 is t = 0 (the bottom of an image). Exactly one of the two is filled:
    std::vector<uint8_t> rgba8; // image and texels sources: stored values (sRGB-encoded in "srgb" output)
    std::vector<float> rgba;    // procedural sources: linear values
    bool encoded() const { return !rgba8.empty(); }
    // Texel (x, y) as stored, 0..1.
    std::array<double, 4> at(int x, int y) const;
};

// Checks a PNG's or JPEG's magic bytes and declared size before decoding it (a 1 KB file that
// declares 65535² is refused without allocating it); only those two readers are ever used.
Expected<TextureTexels> decodeTexture(const Texture& texture);

// A PNG data URI from a client (POST /v1/compare) as RGBA8, top row first, decoded with the same
// checks: PNG magic and declared size before any allocation (at most maxSide per side and
// maxPixels in all), the PNG reader only.
Expected<Image> decodeUntrustedPng(const std::string& dataUri, int maxSide, size_t maxPixels);

// The declared width and height of a PNG or JPEG, from its header; nullopt if it is neither.
struct DeclaredImage {
    int width = 0, height = 0;
    bool png = false; // else JPEG
};
std::optional<DeclaredImage> declaredImage(const std::string& bytes);

} // namespace trompe
