#include "ShadowCells.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace trompe {

namespace {

constexpr size_t kMaxMeanList = 24; // entries per cell in use, on average

struct Rect {
    int face, i0, i1, j0, j1;
};

std::array<glm::dvec3, 3> cornersOf(const ShadowBvh& bvh, size_t t) {
    glm::dvec3 v0(bvh.triangles[3 * t]);
    return {v0, v0 + glm::dvec3(bvh.triangles[3 * t + 1]), v0 + glm::dvec3(bvh.triangles[3 * t + 2])};
}

// The two axes of a cube face besides its own, in a fixed order.
void faceAxes(int axis, int& b, int& c) {
    b = axis == 0 ? 1 : 0;
    c = axis == 2 ? 1 : 2;
}

int cellIndex(double coordinate, int size) { // coordinate in [−1, 1]
    return std::clamp(int(std::floor((coordinate + 1) * 0.5 * size)), 0, size - 1);
}

// The cells of each face that the triangle covers as seen from `light`: the triangle clipped to
// the face's half-space (in front of the light along the face's axis), projected, its bounding
// rectangle clamped to the face and grown by the shaders' rounding.
void pointRects(const std::array<glm::dvec3, 3>& corners, const glm::dvec3& light, int size, std::vector<Rect>& out) {
    for (int face = 0; face < 6; ++face) {
        const int axis = face / 2;
        const double sign = face % 2 ? -1.0 : 1.0;
        int b, c;
        faceAxes(axis, b, c);
        double u0 = HUGE_VAL, u1 = -HUGE_VAL, v0 = HUGE_VAL, v1 = -HUGE_VAL;
        auto add = [&](const glm::dvec3& p) {
            double depth = std::max(sign * p[axis], 1e-300);
            double u = std::clamp(p[b] / depth, -1.0, 1.0), v = std::clamp(p[c] / depth, -1.0, 1.0);
            u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
        };
        bool any = false;
        for (int k = 0; k < 3; ++k) { // Sutherland–Hodgman against depth > 0, one edge at a time
            glm::dvec3 p = corners[k] - light, q = corners[(k + 1) % 3] - light;
            double dp = sign * p[axis], dq = sign * q[axis];
            if (dp > 0) add(p), any = true;
            if ((dp > 0) != (dq > 0) && dp != dq) {
                glm::dvec3 x = p + (q - p) * (dp / (dp - dq)); // on the light's plane: its projection is unbounded
                glm::dvec3 away = (dp > 0 ? p : q) - x;        // toward the side in front
                add(x + away * 1e-9);
                any = true;
            }
        }
        if (!any || u0 > 1 || v0 > 1 || u1 < -1 || v1 < -1) continue;
        // Grown by 10⁻⁵ (the shaders' float rounding of a face coordinate is ~10⁻⁷), not by a cell.
        out.push_back({face, cellIndex(u0 - 1e-5, size), cellIndex(u1 + 1e-5, size), cellIndex(v0 - 1e-5, size), cellIndex(v1 + 1e-5, size)});
    }
}

void directionalAxes(const glm::dvec3& direction, int size, glm::dvec4& u, glm::dvec4& v) {
    glm::dvec3 helper = std::fabs(direction.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    glm::dvec3 a = glm::normalize(glm::cross(direction, helper)), b = glm::cross(direction, a);
    // Normalised coordinates lie within 0.5 (plus δ) of the origin: the grid spans ±0.51.
    const double perUnit = size / 1.02;
    u = glm::dvec4(a * perUnit, 0.51 * perUnit);
    v = glm::dvec4(b * perUnit, 0.51 * perUnit);
}

void directionalRect(const std::array<glm::dvec3, 3>& corners, const ShadowGrid& g, std::vector<Rect>& out) {
    double u0 = HUGE_VAL, u1 = -HUGE_VAL, v0 = HUGE_VAL, v1 = -HUGE_VAL;
    for (const glm::dvec3& p : corners) {
        double u = glm::dot(p, glm::dvec3(g.u)) + g.u.w, v = glm::dot(p, glm::dvec3(g.v)) + g.v.w;
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    auto cell = [&](double x) { return std::clamp(int(std::floor(x)), 0, g.size - 1); };
    const double grow = 1e-3; // cells: the shaders' float rounding of p·u + w is ~10⁻⁴ of one at 2,048 a side
    out.push_back({0, cell(u0 - grow), cell(u1 + grow), cell(v0 - grow), cell(v1 + grow)});
}

// A lower bound of the triangle's distance from the light (directional: of its depth along it),
// rounded down into float: the shaders stop at the first entry not nearer than their point.
float nearOf(const std::array<glm::dvec3, 3>& corners, const ShadowLight& light) {
    double near;
    if (light.directional) {
        near = std::min({glm::dot(corners[0], light.vector), glm::dot(corners[1], light.vector), glm::dot(corners[2], light.vector)});
    } else {
        glm::dvec3 centre = (corners[0] + corners[1] + corners[2]) / 3.0;
        double radius = std::max({glm::length(corners[0] - centre), glm::length(corners[1] - centre), glm::length(corners[2] - centre)});
        near = std::max(0.0, glm::length(centre - light.vector) - radius);
    }
    near -= 1e-6 * (1 + std::fabs(near));
    return float(near) > near ? std::nextafter(float(near), -HUGE_VALF) : float(near);
}

std::vector<glm::dvec4> planesOf(const ShadowBvh& bvh, size_t objects) {
    std::vector<glm::dvec4> planes(objects, glm::dvec4(0.0));
    std::vector<double> area(objects, 0.0);
    for (size_t t = 0; t < bvh.triangleCount(); ++t) { // each object's largest triangle gives its plane
        auto c = cornersOf(bvh, t);
        glm::dvec3 n = glm::cross(c[1] - c[0], c[2] - c[0]);
        double a = glm::length(n);
        size_t o = size_t(bvh.objects[t]);
        if (a > area[o]) area[o] = a, planes[o] = glm::dvec4(n / a, -glm::dot(n / a, c[0]));
    }
    for (size_t t = 0; t < bvh.triangleCount(); ++t) { // ...where every vertex lies in it
        size_t o = size_t(bvh.objects[t]);
        for (const glm::dvec3& p : cornersOf(bvh, t))
            if (std::fabs(glm::dot(glm::dvec3(planes[o]), p) + planes[o].w) > 1e-7) planes[o] = glm::dvec4(0.0);
    }
    return planes;
}

// One light's grid: the rectangles of every triangle, then the entries by cell, each cell's
// nearest first (the triangles are visited nearest first, and each cell keeps that order).
void buildGrid(const ShadowBvh& bvh, ShadowCells& cells, ShadowGrid& g, size_t maxEntries) {
    const size_t triangles = bvh.triangleCount();
    std::vector<float> near(triangles);
    std::vector<uint32_t> order(triangles);
    std::vector<Rect> rects;
    std::vector<uint32_t> rectStart(triangles + 1, 0);
    for (size_t t = 0; t < triangles; ++t) near[t] = nearOf(cornersOf(bvh, t), g.light);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return near[a] < near[b]; });
    size_t entries = 0;
    for (size_t k = 0; k < triangles; ++k) {
        auto corners = cornersOf(bvh, order[k]);
        if (g.light.directional)
            directionalRect(corners, g, rects);
        else
            pointRects(corners, g.light.vector, g.size, rects);
        rectStart[k + 1] = uint32_t(rects.size());
        for (size_t r = rectStart[k]; r < rects.size(); ++r) entries += size_t(rects[r].i1 - rects[r].i0 + 1) * size_t(rects[r].j1 - rects[r].j0 + 1);
        if (entries > maxEntries) {
            g.size = 0; // the BVH answers for this light
            return;
        }
    }
    const size_t faces = g.light.directional ? 1 : 6, perFace = size_t(g.size) * size_t(g.size);
    g.headerBase = int(cells.headers.size());
    cells.headers.resize(cells.headers.size() + faces * perFace, glm::ivec4(0, 0, -2, 0)); // −2: no entry yet
    glm::ivec4* header = cells.headers.data() + g.headerBase;
    auto forEachCell = [&](auto visit) {
        for (size_t k = 0; k < triangles; ++k)
            for (size_t r = rectStart[k]; r < rectStart[k + 1]; ++r)
                for (int j = rects[r].j0; j <= rects[r].j1; ++j)
                    for (int i = rects[r].i0; i <= rects[r].i1; ++i)
                        visit(order[k], header[size_t(rects[r].face) * perFace + size_t(j) * size_t(g.size) + size_t(i)]);
    };
    forEachCell([&](uint32_t t, glm::ivec4& h) {
        ++h.y;
        int object = bvh.objects[t];
        h.z = h.z == -2 || h.z == object ? (cells.planes[size_t(object)] != glm::dvec4(0.0) ? object : -1) : -1;
    });
    int first = int(cells.entries.size());
    for (size_t c = 0; c < faces * perFace; ++c) {
        header[c].x = first;
        first += header[c].y;
        header[c].y = 0;
        if (header[c].z == -2) header[c].z = -1;
    }
    cells.entries.resize(size_t(first));
    forEachCell([&](uint32_t t, glm::ivec4& h) {
        cells.entries[size_t(h.x) + size_t(h.y++)] = glm::ivec4(int(t), std::bit_cast<int32_t>(near[t]), bvh.objects[t], 0);
    });
}

} // namespace

int shadowCellSize(size_t triangles) {
    // The finer, the shorter each cell's list, within 4 MiB of headers a face.
    return triangles <= 8000 ? 128 : triangles <= 32000 ? 256 : 512;
}

ShadowCells buildShadowCells(const ShadowBvh& bvh, size_t objects, const std::vector<ShadowLight>& lights, size_t maxEntries, size_t maxBytes) {
    ShadowCells cells;
    cells.planes = planesOf(bvh, objects);
    const int size = shadowCellSize(bvh.triangleCount());
    for (const ShadowLight& light : lights) {
        ShadowGrid g;
        g.light = light;
        g.size = light.directional ? 2 * size : size;
        if (light.directional) directionalAxes(light.vector, g.size, g.u, g.v);
        const size_t headersBefore = cells.headers.size(), entriesBefore = cells.entries.size();
        const size_t worst = (6 * size_t(size) * size_t(size) + maxEntries) * sizeof(glm::ivec4);
        if (cells.bytes() + worst > maxBytes)
            g.size = 0;
        else
            buildGrid(bvh, cells, g, maxEntries);
        // Lists longer than a BVH walk: the BVH answers for this light (its headers stay, unused).
        if (g.size > 0) {
            const size_t faces = light.directional ? 1 : 6, first = size_t(g.headerBase), count = faces * size_t(g.size) * size_t(g.size);
            size_t used = 0, entries = 0;
            for (size_t c = first; c < first + count; ++c) used += cells.headers[c].y > 0, entries += size_t(cells.headers[c].y);
            if (used && entries > kMaxMeanList * used) g.size = 0;
        }
        if (g.size == 0) { // nothing of it kept
            cells.headers.resize(headersBefore);
            cells.entries.resize(entriesBefore);
        }
        cells.grids.push_back(g);
    }
    return cells;
}

bool shadowCellsBlocked(const ShadowBvh& bvh, const ShadowCells& cells, size_t l, const glm::vec3& from) {
    const ShadowGrid& g = cells.grids[l];
    const glm::vec3 light(g.light.vector);
    size_t cell;
    float key;
    glm::vec3 d;
    if (g.light.directional) {
        d = -3.0f * light;
        key = glm::dot(from, light);
        int i = std::clamp(int(std::floor(glm::dot(glm::dvec3(from), glm::dvec3(g.u)) + g.u.w)), 0, g.size - 1);
        int j = std::clamp(int(std::floor(glm::dot(glm::dvec3(from), glm::dvec3(g.v)) + g.v.w)), 0, g.size - 1);
        cell = size_t(j) * size_t(g.size) + size_t(i);
    } else {
        d = light - from;
        key = glm::length(d);
        glm::vec3 r = -d, m = glm::abs(r);
        int axis = m.x >= m.y && m.x >= m.z ? 0 : m.y >= m.z ? 1 : 2;
        int b, c;
        faceAxes(axis, b, c);
        int face = 2 * axis + (r[axis] < 0);
        cell = size_t(face) * size_t(g.size) * size_t(g.size) + size_t(cellIndex(r[c] / m[axis], g.size)) * size_t(g.size) +
               size_t(cellIndex(r[b] / m[axis], g.size));
    }
    const glm::ivec4 h = cells.headers[size_t(g.headerBase) + cell];
    for (int e = h.x; e < h.x + h.y; ++e) {
        const glm::ivec4 entry = cells.entries[size_t(e)];
        if (std::bit_cast<float>(entry.y) >= key) break;
        if (shadowTriangleBlocks(bvh, size_t(entry.x), from, d)) return true;
    }
    return false;
}

} // namespace trompe
