// Toon outlines by the format's image-space rule, on the CPU from single-sample buffers (no GL).
#pragma once

#include <cstdint>
#include <vector>

namespace trompe {

// `viewDepth` and `object` are W×H, row 0 at the top; object = index + 1 (0: background).
// `widthOf[object]` is that object's outline width in pixels (0: not a toon object, or none).
// Returns, per pixel, the object whose outline covers it (index + 1), or 0.
//
// SCENE-FORMAT.md: an edge pixel is a pixel p of a toon object with an 8-neighbour q (inside the
// image) that shows the background or a surface with view depth z_q > 1.1·z_p; a pixel of that
// object within Chebyshev distance < width of one of its edge pixels is painted.
std::vector<int32_t> toonOutline(int width, int height, const std::vector<float>& viewDepth, const std::vector<int32_t>& object,
                                 const std::vector<int>& widthOf);

} // namespace trompe
