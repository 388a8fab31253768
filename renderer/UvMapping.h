// The format's mapping functions (planar, cylindrical, spherical, box) in double, no GL: per vertex
// for `evaluate: "vertex"`, and for the CPU reference; shaders/mapping.glsl is the GPU twin.
#pragma once

#include "Geometry.h"
#include "protocol/Scene.h"

#include <array>

namespace trompe {

struct MappingFrame {
    std::array<double, 3> center; // object space
    std::array<double, 3> size;   // the mesh's object-space bounding-box sizes
};

// `center` per the mapping (bbox centre, area-weighted surface centroid, or a point), in object space.
MappingFrame mappingFrameOf(const UvMapping& mapping, const MeshData& mesh);

// (u, v) before scale and offset, at object-space point p on a triangle whose geometric object-space
// normal is n (used by box, and by cylindrical for its caps).
std::array<double, 2> mapUv(const UvMapping& mapping, const MappingFrame& frame, const std::array<double, 3>& p, const std::array<double, 3>& n);

} // namespace trompe
