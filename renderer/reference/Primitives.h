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
