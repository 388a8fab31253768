#include "ColorConversion.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace trompe::gl {

double srgbEncode(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

uint8_t quantize(double c) {
    return uint8_t(std::floor(255.0 * std::clamp(c, 0.0, 1.0) + 0.5));
}

uint16_t quantize16(double c) {
    return uint16_t(std::floor(65535.0 * std::clamp(c, 0.0, 1.0) + 0.5));
}

double srgbDecode(double e) {
    return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
}

const std::array<float, 256>& srgbLevelsDecoded() {
    static const std::array<float, 256> decoded = [] {
        std::array<float, 256> d{};
        for (size_t k = 0; k < d.size(); ++k) d[k] = float(srgbDecode(double(k) / 255.0));
        return d;
    }();
    return decoded;
}

double outputValue(double c, ColorSpace space) {
    c = std::clamp(c, 0.0, 1.0);
    return space == ColorSpace::Srgb ? srgbEncode(c) : c;
}

uint8_t outputLevel(double c, ColorSpace space) {
    return quantize(outputValue(c, space));
}

uint16_t outputLevel(double c, ColorSpace space, int bitDepth) {
    return bitDepth == 16 ? quantize16(outputValue(c, space)) : quantize(outputValue(c, space));
}

std::array<float, 4> backgroundLevels(const Output& output) {
    std::array<float, 4> out{};
    const float top = output.bitDepth == 16 ? 65535.0f : 255.0f;
    for (int c = 0; c < 4; ++c)
        out[size_t(c)] = float(outputLevel(output.background[c], c < 3 ? output.colorSpace : ColorSpace::Linear, output.bitDepth)) / top;
    return out;
}

void convertByteRow(const uint8_t* src, size_t pixels, int channels, uint8_t* dst) {
    if (channels == 4) {
        std::copy(src, src + pixels * 4, dst);
        return;
    }
    for (size_t x = 0; x < pixels; ++x) dst[3 * x] = src[4 * x], dst[3 * x + 1] = src[4 * x + 1], dst[3 * x + 2] = src[4 * x + 2];
}

void convertCoverageByteRow(const uint8_t* src, size_t pixels, int channels, const uint8_t background[4], uint8_t* dst) {
    if (channels == 4) { // whole pixels as words: a select the compiler vectorises
        uint32_t bg;
        std::memcpy(&bg, background, 4);
        for (size_t x = 0; x < pixels; ++x) {
            uint32_t p;
            std::memcpy(&p, src + 4 * x, 4);
            p = src[4 * x + 3] ? p : bg;
            std::memcpy(dst + 4 * x, &p, 4);
        }
        return;
    }
    for (size_t x = 0; x < pixels; ++x, src += 4, dst += channels) {
        const uint8_t* from = src[3] ? src : background;
        dst[0] = from[0], dst[1] = from[1], dst[2] = from[2];
        if (channels == 4) dst[3] = from[3];
    }
}

void convertShortRow(const uint16_t* src, size_t pixels, int channels, const uint16_t* background, uint8_t* dst) {
    const size_t n = size_t(channels);
    for (size_t x = 0; x < pixels; ++x, src += 4, dst += 2 * n) {
        const uint16_t* from = background && src[3] == 0 ? background : src;
        for (size_t c = 0; c < n; ++c) dst[2 * c] = uint8_t(from[c] >> 8), dst[2 * c + 1] = uint8_t(from[c]);
    }
}

void shortsToBigEndian(uint8_t* rgba, size_t pixels, const uint16_t* background) {
    uint64_t painted = 0; // the background as the PNG's bytes
    if (background)
        for (int c = 0; c < 4; ++c) painted |= uint64_t(__builtin_bswap16(background[c])) << (16 * c);
    for (size_t x = 0; x < pixels; ++x) {
        uint64_t p;
        std::memcpy(&p, rgba + 8 * x, 8);
        // Each short's two bytes swapped: a select and two shifts the compiler vectorises.
        p = ((p & 0x00ff00ff00ff00ffull) << 8) | ((p >> 8) & 0x00ff00ff00ff00ffull);
        if (background && (p >> 48) == 0) p = painted;
        std::memcpy(rgba + 8 * x, &p, 8);
    }
}

} // namespace trompe::gl
