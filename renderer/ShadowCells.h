// Format 1.2's shadows, the fast path: per shadowed light, the casting triangles binned by where
// they lie as the light sees them. Every segment from a point P to a point light lies on one ray
// from the light, so the triangles that can block it are among those whose projection from the
// light (onto a cube around it) covers P's projection; for a directional light the segments are
// parallel and project, along the direction, to one point of a plane. The shaders look up P's cell
// and test its triangles, nearest to the light first, stopping at the first that is not nearer
// than P: exactly the BVH's answer (ShadowBvh.h) in a few tests where the BVH walks dozens of
// nodes. A cell whose triangles all belong to one flat object, with P and the light on one side
// of it, needs no test at all (a ground plane's own cells). GL-free.
//
// Layout, as the shaders read it (ivec4s):
//   headers: per cell (first entry, count, the flat object every entry belongs to or −1, 0); a
//            point light's grid is six faces of size² cells (face = 2·axis + (negative)), a
//            directional light's one.
//   entries: (triangle index into ShadowBvh::triangles, a lower bound of its distance from the
//            light (directional: of its depth along the light) as float bits, object, 0).
#pragma once

#include "ShadowBvh.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace trompe {

// A light as the cells see it, normalised as ShadowBvh: a position, or the way it travels (unit).
struct ShadowLight {
    bool directional = false;
    glm::dvec3 vector{0.0};
    bool operator==(const ShadowLight&) const = default;
};

struct ShadowGrid {
    ShadowLight light;
    int size = 0;       // cells a side (per face); 0: too many entries, the light walks the BVH
    int headerBase = 0; // its first header
    // Directional: the cell of p is ⌊p·u.xyz + u.w⌋, ⌊p·v.xyz + v.w⌋ (the axes scaled to cells).
    glm::dvec4 u{0.0}, v{0.0};
};

struct ShadowCells {
    std::vector<ShadowGrid> grids; // per light asked for
    std::vector<glm::ivec4> headers;
    std::vector<glm::ivec4> entries;
    // Per object of the BVH: its plane (n, w) with n·p + w = 0 in normalised coordinates, where
    // every vertex lies within 10⁻⁷ of it; 0 where the object is not flat.
    std::vector<glm::dvec4> planes;
    size_t bytes() const { return (headers.size() + entries.size()) * sizeof(glm::ivec4); }
};

// The cells of each light; a light whose cells would hold more than `maxEntries` entries, whose
// lists would be longer than a walk, or whose cells would take the whole past `maxBytes`, gets a
// grid of size 0 (the shaders walk the BVH for it).
ShadowCells buildShadowCells(const ShadowBvh& bvh, size_t objects, const std::vector<ShadowLight>& lights, size_t maxEntries, size_t maxBytes = SIZE_MAX);
// Cells a side (per face) for a BVH of `triangles` (the admission's estimate uses it too).
int shadowCellSize(size_t triangles);

// The shaders' answer for the segment from `from` to light `l` (directional: the ray), on the CPU
// (tests): whether a triangle of its cell blocks it (no flat receiver's own entries skipped).
bool shadowCellsBlocked(const ShadowBvh& bvh, const ShadowCells& cells, size_t l, const glm::vec3& from);

} // namespace trompe
