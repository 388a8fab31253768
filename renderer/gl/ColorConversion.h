// The Output rule (SCENE-FORMAT.md) on the CPU, GL-free: levels of single values (a background, an
// outline colour), and the rows of a read 8- or 16-bit frame to the output's channels. (The per-sample
// part runs in the shaders: scene.frag encodes sRGB, resolve.frag averages and unpremultiplies.)
#pragma once

#include "protocol/Scene.h"

#include <array>
#include <cstddef>
#include <cstdint>

namespace trompe::gl {

double srgbEncode(double c); // IEC 61966-2-1, of a linear value in [0, 1]
double srgbDecode(double e); // its inverse
// The linear value of each 8-bit sRGB level, computed in double: the resolve's table, and the
// texels a 16-bit output decodes on the CPU.
const std::array<float, 256>& srgbLevelsDecoded();
uint8_t quantize(double c);    // ⌊255·clamp(c, 0, 1) + 0.5⌋
uint16_t quantize16(double c); // ⌊65535·clamp(c, 0, 1) + 0.5⌋ (format 1.2's bit_depth 16)

// `c` (a linear value) clamped to [0, 1] and in the output's colour space, before quantising: the
// background as the GL clears to it or the resolve pass writes it.
double outputValue(double c, ColorSpace space);
// Its level: an outline's colour, the background's; at 16 bits where `bitDepth` is 16.
uint8_t outputLevel(double c, ColorSpace space);
uint16_t outputLevel(double c, ColorSpace space, int bitDepth);
// The background's levels at the output's bit depth (RGB in the output's colour space, alpha
// linear) as k/255 or k/65535, floats the GL converts back to exactly those levels (no tie for
// ⌊255·c + ½⌋ to break either way): a clear and the resolve pass then give a background pixel the
// same bytes.
std::array<float, 4> backgroundLevels(const Output& output);

// One row of an 8-bit RGBA frame to `channels` (3 or 4) levels: the bytes as they are.
void convertByteRow(const uint8_t* rgba, size_t pixels, int channels, uint8_t* out);

// One row of an 8-bit frame of one sample cleared to 0 where the background is not opaque: every
// object is opaque, so a pixel is covered (alpha 255: its bytes) or not (alpha 0: `background`,
// the background's RGB levels and its alpha's), nothing in between to unpremultiply.
void convertCoverageByteRow(const uint8_t* rgba, size_t pixels, int channels, const uint8_t background[4], uint8_t* out);

// The same for a 16-bit frame read as native shorts: to `channels` big-endian samples (a PNG's),
// and where `background` is given, the uncovered pixels (alpha 0) as it says.
void convertShortRow(const uint16_t* rgba, size_t pixels, int channels, const uint16_t* background, uint8_t* out);
// ...and in place, for four channels: `rgba` holds native shorts, and then the PNG's samples.
void shortsToBigEndian(uint8_t* rgba, size_t pixels, const uint16_t* background);

} // namespace trompe::gl
