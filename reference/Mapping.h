// The reference's own mapping functions (SCENE-FORMAT.md, "Mapping functions"), written from the
// format's text and independent of renderer/UvMapping.cpp (the product's CPU twin of its shader).
#pragma once

#include "protocol/Scene.h"

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace trompe::reference {

struct UvFrame {
    glm::dvec3 center{0.0}; // object space: bbox centre, area-weighted surface centroid, or the point
    glm::dvec3 size{0.0};   // the mesh's object-space bounding-box sizes
};

// The frame of `mapping` for a mesh's object-space positions (xyz per vertex) and triangles.
UvFrame referenceFrame(const UvMapping& mapping, const std::vector<glm::dvec3>& positions, const std::vector<uint32_t>& indices);

// (u, v) before scale and offset at object-space point `point` of a triangle with geometric
// object-space normal n.
glm::dvec2 referenceUv(const UvMapping& mapping, const UvFrame& frame, const glm::dvec3& point, const glm::dvec3& n);

} // namespace trompe::reference
