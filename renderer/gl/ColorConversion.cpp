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

double srgbDecode(double e) {
    return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
}

double outputValue(double c, ColorSpace space) {
    c = std::clamp(c, 0.0, 1.0);
    return space == ColorSpace::Srgb ? srgbEncode(c) : c;
}

uint8_t outputLevel(double c, ColorSpace space) {
    return quantize(outputValue(c, space));
}

std::array<float, 4> backgroundLevels(const Output& output) {
    std::array<float, 4> out{};
    for (int c = 0; c < 4; ++c) out[size_t(c)] = float(outputLevel(output.background[c], c < 3 ? output.colorSpace : ColorSpace::Linear)) / 255.0f;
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

} // namespace trompe::gl
