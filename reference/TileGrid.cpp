#include "TileGrid.h"

#include <algorithm>
#include <cmath>

namespace trompe::reference {

void TileGrid::add(const RayCamera& c, const WorldMesh& m, size_t t) {
    double minX = HUGE_VAL, maxX = -HUGE_VAL, minY = HUGE_VAL, maxY = -HUGE_VAL;
    for (int k = 0; k < 3; ++k) {
        glm::dvec3 rel = m.positions[m.indices[3 * t + k]] - c.eye;
        double z = glm::dot(rel, c.forward);
        if (!c.orthographic && z <= 1e-9) return addEverywhere(m, t); // crosses the eye plane
        double x = glm::dot(rel, c.right) / ((c.orthographic ? 1 : z) * c.halfWidth);
        double y = glm::dot(rel, c.up) / ((c.orthographic ? 1 : z) * c.halfHeight);
        minX = std::min(minX, x), maxX = std::max(maxX, x), minY = std::min(minY, y), maxY = std::max(maxY, y);
    }
    // NDC → pixel columns/rows, padded by a pixel for rounding.
    int x0 = int(std::floor((minX + 1) / 2 * width_)) - 1, x1 = int(std::floor((maxX + 1) / 2 * width_)) + 1;
    int y0 = int(std::floor((1 - maxY) / 2 * height_)) - 1, y1 = int(std::floor((1 - minY) / 2 * height_)) + 1;
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, width_ - 1), y1 = std::min(y1, height_ - 1);
    for (int ty = y0 / 8; ty <= y1 / 8 && y0 <= y1; ++ty)
        for (int tx = x0 / 8; tx <= x1 / 8 && x0 <= x1; ++tx) tiles_[size_t(ty) * tilesX_ + tx].push_back({&m, t});
}

TileGrid tileGridOf(const RayCamera& c, const std::vector<WorldMesh>& world, int width, int height) {
    TileGrid grid(width, height);
    for (const WorldMesh& m : world)
        if (!m.analyticSphere)
            for (size_t t = 0; t < m.indices.size() / 3; ++t) grid.add(c, m, t);
    return grid;
}

} // namespace trompe::reference
