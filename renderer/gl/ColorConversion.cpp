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

double halfToDouble(uint16_t h) {
    int exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
    double magnitude = exponent == 0 ? std::ldexp(mantissa, -24) : exponent == 31 ? (mantissa ? NAN : HUGE_VAL) : std::ldexp(1024 + mantissa, exponent - 25);
    return h & 0x8000 ? -magnitude : magnitude;
}

uint8_t outputLevel(double c, ColorSpace space) {
    return quantize(space == ColorSpace::Srgb ? srgbEncode(c) : c);
}

namespace {

// The output level of every half-float value c of an opaque pixel, in both colour spaces:
// quantize(c) and quantize(srgbEncode(c)) over c clamped to [0, 1], as the per-pixel code
// computes them, so a lookup gives the same bytes. 256 marks a NaN.
struct HalfLevels {
    uint16_t linear[65536], srgb[65536];
    HalfLevels() {
        for (uint32_t h = 0; h < 65536; ++h) {
            double c = halfToDouble(uint16_t(h));
            bool nan = std::isnan(c);
            c = std::clamp(nan ? 0.0 : c, 0.0, 1.0);
            linear[h] = nan ? 256 : quantize(c);
            srgb[h] = nan ? 256 : quantize(srgbEncode(c));
        }
    }
};

} // namespace

HalfRowConverter::HalfRowConverter(int channels, ColorSpace space, const Vec4& bg) : channels_(channels), srgb_(space == ColorSpace::Srgb) {
    static const HalfLevels halfLevels;
    levelOf_ = srgb_ ? halfLevels.srgb : halfLevels.linear;
    for (int c = 0; c < 3; ++c) backgroundLevel_[c] = outputLevel(std::clamp(bg[c], 0.0, 1.0), space);
}

size_t HalfRowConverter::operator()(const uint16_t* src, size_t pixels, uint8_t* dst) const {
    const int channels = channels_;
    const bool srgb = srgb_;
    const uint16_t* levelOf = levelOf_;
    const uint8_t* backgroundLevel = backgroundLevel_;
    constexpr uint16_t halfOne = 0x3c00;
    size_t nonFinitePixels = 0;
    for (size_t x = 0; x < pixels; ++x, src += 4, dst += channels) {
        uint16_t alphaBits = src[3];
        bool opaque = alphaBits >= halfOne && alphaBits < 0x7c00; // 1 ≤ a < ∞: clamped to 1, nothing to divide
        if (opaque) {
            uint16_t l0 = levelOf[src[0]], l1 = levelOf[src[1]], l2 = levelOf[src[2]];
            if ((l0 | l1 | l2) & 256) ++nonFinitePixels, l0 &= 255, l1 &= 255, l2 &= 255;
            dst[0] = uint8_t(l0), dst[1] = uint8_t(l1), dst[2] = uint8_t(l2);
            if (channels == 4) dst[3] = 255;
            continue;
        }
        auto nonFinite = [](uint16_t h) { return (h & 0x7c00) == 0x7c00; };
        if ((alphaBits & 0x7fff) == 0) { // a = ±0: no coverage, the background's RGB
            if (nonFinite(src[0]) || nonFinite(src[1]) || nonFinite(src[2])) ++nonFinitePixels;
            std::copy_n(backgroundLevel, 3, dst);
            if (channels == 4) dst[3] = 0;
            continue;
        }
        double value[4];
        for (int c = 0; c < 4; ++c) value[c] = halfToDouble(src[c]);
        if (!std::isfinite(value[0]) || !std::isfinite(value[1]) || !std::isfinite(value[2]) || !std::isfinite(value[3])) ++nonFinitePixels;
        double a = std::clamp(value[3], 0.0, 1.0);
        for (int c = 0; c < 3; ++c) {
            if (!(a > 0)) {
                dst[c] = backgroundLevel[c]; // no coverage: background RGB
                continue;
            }
            double v = std::clamp(value[c] / a, 0.0, 1.0); // stored unpremultiplied
            dst[c] = quantize(srgb ? srgbEncode(v) : v);
        }
        if (channels == 4) dst[3] = quantize(a);
    }
    return nonFinitePixels;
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
