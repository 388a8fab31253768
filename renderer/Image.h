// An 8-bit image, top row first, as it goes into a PNG.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace trompe {

struct Image {
    int width = 0;
    int height = 0;
    int channels = 4;            // 3 (RGB) or 4 (RGBA)
    std::vector<uint8_t> pixels; // row-major, row 0 = top

    const uint8_t* at(int x, int y) const { return pixels.data() + (size_t(y) * width + x) * channels; }
};

} // namespace trompe
