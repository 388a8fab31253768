// The colour stage after drawing: MSAA resolve, readback in strips, conversion to the output's
// 8-bit levels (ColorConversion.h), top row first; toon outlines painted over it.
#pragma once

#include "Frame.h"
#include "IdPass.h"
#include "assets/Image.h"

#include <vector>

namespace trompe::gl {

// `nonFinitePixels` counts the pixels whose resolved value was NaN or infinite. The image's pixels
// are written into `storage` (RenderTargets::takePixels: the last frame's, already faulted in),
// every byte of it: it may hold the last frame's.
Image readColor(const Frame& frame, size_t& nonFinitePixels, std::vector<uint8_t> storage = {});

// Outlines (Outline.h) replace the colour, covered (alpha 1), in the output colour space.
// `outlineWidthOf[k]` is the outline width of the plan's object k − 1 (0: none).
void paintOutlines(const Scene& scene, const FramePlan& plan, const PixelIds& ids, const std::vector<int>& outlineWidthOf, Image& image);

} // namespace trompe::gl
