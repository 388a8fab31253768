// Stage 4, output: the format's quantisation of each pixel's centre, the Conformance rule's range
// over the points `jitter` from it, the per-pixel buffers, toon outlines and the 1.1 and 1.2 buffer images.
#pragma once

#include "ReferenceRenderer.h"
#include "Tracer.h"

#include "protocol/Resolve.h"

#include <cstdint>
#include <vector>

namespace trompe::reference {

// Every pixel of the image through `tracer`: colours, buffers, ranges and ties. Sets
// uncertainCover where another surface (or none) lies within the jitter of a pixel's centre.
Result renderPixels(const Scene& scene, const Tracer& tracer, const Options& options, std::vector<bool>& uncertainCover);

// The output rule's quantisation of one linear RGBA value (clamp, encode, ⌊m·c + ½⌋), in the levels
// of output.bit_depth; `channels` of them written.
void quantise(const Scene& scene, const glm::dvec4& color, bool normalsMode, uint16_t* out);

// Levels q into pixel `pixel` of an 8- or 16-bit (big-endian) image.
void storePixel(Image& image, size_t pixel, const uint16_t* q);

// The toon outlines over a rendered image (Outlines.cpp).
void paintOutlines(const Scene& scene, const ResolvedScene& resolved, Result& r, const std::vector<bool>& uncertainCover);

} // namespace trompe::reference
