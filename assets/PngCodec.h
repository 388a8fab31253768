// PNG encoding (libdeflate, or ISA-L igzip for the fast setting) and decoding (libspng, through assets/ImageDecode.h), in memory.
#pragma once

#include "assets/Image.h"
#include "protocol/Expected.h"
#include "protocol/Scene.h"

#include <optional>
#include <string>
#include <string_view>

namespace trompe {

// Encodes with no colour chunks (gAMA, sRGB, iCCP); `compression` trades speed for size only.
std::string encodePng(const Image& image, PngCompression compression);

// Decodes a PNG (tests and the CLI use it to read goldens), or says why it cannot.
// A 16-bit file becomes 8 bits, or stays 16 with `keepSixteenBits` (Image::bitDepth says which).
Expected<Image> decodePng(std::string_view bytes, bool keepSixteenBits = false);

} // namespace trompe
