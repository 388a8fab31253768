// The reference's own tessellation of the built-in primitives (SCENE-FORMAT.md, meshes), in double
// precision and independent of renderer/Geometry.cpp: vertex attributes and triangles, each wound
// counter-clockwise seen from outside.
#pragma once

#include "protocol/Scene.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace trompe::reference {

struct RefMesh {
    std::vector<glm::dvec3> positions, normals; // object space; normals unit length
    std::vector<glm::dvec2> uvs;                // natural uvs, or empty (the house)
    std::vector<uint32_t> indices;              // three per triangle
};

RefMesh tessellate(const Primitive& primitive);

} // namespace trompe::reference

namespace trompe::reference {

// compute_normals (SCENE-FORMAT.md, meshes), per triangle corner: positions welded where equal,
// zero-area triangles skipped, each corner the weighted mean of the unit face normals around its
// welded position that are within `creaseDegrees` of its own face's (all of them at 180), a
// vanishing mean falling back to the first adjacent face's normal (in triangle order).
// `positions` xyz per vertex; the answer has 3 normals per triangle, corner by corner.
std::vector<glm::dvec3> cornerNormals(const std::vector<float>& positions, const std::vector<uint32_t>& indices, NormalWeighting weighting,
                                      double creaseDegrees);

} // namespace trompe::reference
