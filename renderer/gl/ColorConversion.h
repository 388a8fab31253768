// The Output rule (SCENE-FORMAT.md) on the CPU, GL-free: a resolved pixel to its 8-bit levels.
#pragma once

#include "protocol/Scene.h"

#include <cstddef>
#include <cstdint>

namespace trompe::gl {

double srgbEncode(double c); // IEC 61966-2-1, of a linear value in [0, 1]
uint8_t quantize(double c);  // ⌊255·clamp(c, 0, 1) + 0.5⌋
double halfToDouble(uint16_t h);

// The level of `c` (a linear value) in the output's colour space: an outline's colour, the background's.
uint8_t outputLevel(double c, ColorSpace space);

// One row of a frame kept as half floats (premultiplied RGBA, as resolved) to the output's
// `channels` (3 or 4) 8-bit levels: an opaque pixel by a lookup in a table of every half value
// (built with the formula above, so the bytes are the per-pixel formula's), a partly covered one
// unpremultiplied in double, an uncovered one the background's RGB with alpha 0. Returns the
// pixels whose value was NaN or infinite.
class HalfRowConverter {
public:
    HalfRowConverter(int channels, ColorSpace space, const Vec4& background);
    size_t operator()(const uint16_t* rgba, size_t pixels, uint8_t* out) const;

private:
    int channels_;
    bool srgb_;
    const uint16_t* levelOf_;
    uint8_t backgroundLevel_[3];
};

// One row of an 8-bit RGBA frame to `channels` (3 or 4) levels: the bytes as they are.
void convertByteRow(const uint8_t* rgba, size_t pixels, int channels, uint8_t* out);

// One row of an 8-bit frame of one sample cleared to 0 where the background is not opaque: every
// object is opaque, so a pixel is covered (alpha 255: its bytes) or not (alpha 0: `background`,
// the background's RGB levels and its alpha's), nothing in between to unpremultiply.
void convertCoverageByteRow(const uint8_t* rgba, size_t pixels, int channels, const uint8_t background[4], uint8_t* out);

} // namespace trompe::gl
