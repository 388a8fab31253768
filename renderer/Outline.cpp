#include "Outline.h"

#include <algorithm>

namespace trompe {

std::vector<int32_t> toonOutline(int width, int height, const std::vector<float>& viewDepth, const std::vector<int32_t>& object,
                                 const std::vector<int>& widthOf) {
    std::vector<int32_t> painted(size_t(width) * height, 0);
    auto at = [width](int x, int y) { return size_t(y) * width + x; };
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            int32_t id = object[at(x, y)];
            if (id <= 0 || size_t(id) >= widthOf.size() || widthOf[size_t(id)] <= 0) continue;
            double zp = viewDepth[at(x, y)];
            bool edge = false;
            for (int dy = -1; dy <= 1 && !edge; ++dy)
                for (int dx = -1; dx <= 1 && !edge; ++dx) {
                    int qx = x + dx, qy = y + dy;
                    if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= width || qy >= height) continue;
                    edge = object[at(qx, qy)] == 0 || double(viewDepth[at(qx, qy)]) > 1.1 * zp;
                }
            if (!edge) continue;
            // Paint the Chebyshev ball of radius width − 1, on this object's pixels only.
            int r = widthOf[size_t(id)] - 1;
            for (int py = std::max(0, y - r); py <= std::min(height - 1, y + r); ++py)
                for (int px = std::max(0, x - r); px <= std::min(width - 1, x + r); ++px)
                    if (object[at(px, py)] == id) painted[at(px, py)] = id;
        }
    return painted;
}

} // namespace trompe
