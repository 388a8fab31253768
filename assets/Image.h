// An image, top row first, as it goes into a PNG: 8-bit colour, or a 16-bit buffer (format 1.1's
// depth, normal, object id), whose samples are stored big-endian as a PNG holds them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace trompe {

struct Image {
    int width = 0;
    int height = 0;
    int channels = 4;            // 1 (grey, 16-bit buffers), 3 (RGB) or 4 (RGBA)
    std::vector<uint8_t> pixels; // row-major, row 0 = top
    int bitDepth = 8;            // 8, or 16

    size_t pixelBytes() const { return size_t(channels) * (bitDepth / 8); }
    const uint8_t* at(int x, int y) const { return pixels.data() + (size_t(y) * width + x) * pixelBytes(); }
    // A 16-bit image's sample c at (x, y).
    uint16_t sample16(int x, int y, int c) const {
        const uint8_t* p = at(x, y) + 2 * size_t(c);
        return uint16_t(p[0] << 8 | p[1]);
    }
};

} // namespace trompe
