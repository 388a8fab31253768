// PNG encoding (libdeflate) and decoding (OpenImageIO), in memory.
#pragma once

#include "Image.h"
#include "protocol/Scene.h"

#include <optional>
#include <string>
#include <string_view>

namespace trompe {

// Encodes with no colour chunks (gAMA, sRGB, iCCP); `compression` trades speed for size only.
std::string encodePng(const Image& image, PngCompression compression);

// Decodes an 8-bit PNG (tests and the CLI use it to read goldens); nullopt with `error` set on failure.
std::optional<Image> decodePng(std::string_view bytes, std::string* error = nullptr);

} // namespace trompe
