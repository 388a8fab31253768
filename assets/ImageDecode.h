// PNG (libspng) and JPEG (libjpeg-turbo) files decoded as they store their values: no gamma, no
// colour management, alpha not multiplied in. Small, fuzzed libraries linked into the binary, so
// that images need neither OpenImageIO (~250 shared libraries) nor the codec module. The callers
// check the declared size first (TextureImage.h): these read what they are given.
#pragma once

#include "protocol/Expected.h"

#include <cstdint>
#include <string_view>
#include <vector>

namespace trompe {

// An image as its file stores it: 1 to 4 channels (grey, grey + alpha, RGB, RGBA) of 8 or 16
// bits, top row first. Palette images are expanded; a tRNS chunk becomes an alpha channel; grey
// below 8 bits is scaled to 8.
struct StoredImage {
    int width = 0, height = 0, channels = 0;
    std::vector<uint8_t> pixels8;   // 8-bit files (and below)
    std::vector<uint16_t> pixels16; // 16-bit files
};

Expected<StoredImage> readPngFile(std::string_view bytes);
// Grey or RGB (YCbCr files converted by libjpeg, CMYK ones here), 8 bits.
Expected<StoredImage> readJpegFile(std::string_view bytes);

} // namespace trompe
