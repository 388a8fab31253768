// The acceleration structures of the ray stages. Camera rays: screen tiles of candidate triangles
// (TileGrid), so that each ray tests only what projects near it. Format 1.2's shadow rays start
// anywhere in the world: their world-space BVH over the casting WorldMesh triangles is ShadowBvh.h
// (one per render, built after the world meshes).
#pragma once

#include "Rays.h"
#include "WorldMesh.h"

#include <utility>
#include <vector>

namespace trompe::reference {

// A triangle: its world mesh and its index there.
using TriangleRef = std::pair<const WorldMesh*, size_t>;

// 8×8-pixel tiles over the image, each with the triangles whose projection (padded by a pixel)
// overlaps it; triangles crossing the eye plane are tested everywhere.
class TileGrid {
public:
    TileGrid(int width, int height) : width_(width), height_(height), tilesX_((width + 7) / 8), tilesY_((height + 7) / 8), tiles_(size_t(tilesX_) * tilesY_) {}

    void add(const RayCamera& c, const WorldMesh& m, size_t t);

    const std::vector<TriangleRef>& at(int x, int y) const { return tiles_[size_t(y / 8) * tilesX_ + x / 8]; }
    const std::vector<TriangleRef>& everywhere() const { return everywhere_; }

private:
    void addEverywhere(const WorldMesh& m, size_t t) { everywhere_.push_back({&m, t}); }
    int width_, height_, tilesX_, tilesY_;
    std::vector<std::vector<TriangleRef>> tiles_;
    std::vector<TriangleRef> everywhere_;
};

// Every triangle of the world's meshes but the analytic spheres'.
TileGrid tileGridOf(const RayCamera& c, const std::vector<WorldMesh>& world, int width, int height);

} // namespace trompe::reference
