// The reference's own mesh data, built from the protocol's structs (not from the product's
// renderer/Geometry): inline meshes' arrays as given, primitives by its own tessellation
// (Primitives.h), compute_normals by its own cornerNormals.
#pragma once

#include "protocol/Resolve.h"
#include "protocol/Scene.h"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace trompe::reference {

// A mesh as the GL would receive it: float attributes relative to `origin`, so that the reference
// sees the same rounded positions as the product's buffers (that rounding is the data).
struct SceneMesh {
    std::vector<float> positions;             // xyz per vertex, relative to `origin`
    std::array<double, 3> origin{0, 0, 0};    // object space: the bounding-box centre of an inline mesh, else 0
    std::vector<float> normals;               // xyz per vertex
    std::vector<float> uvs;                   // uv per vertex, or empty
    std::vector<float> colors;                // RGBA per vertex, or empty
    std::vector<uint32_t> indices;            // three per triangle
    std::array<double, 3> boundsMin{0, 0, 0}; // of `positions` (as rounded), i.e. relative to `origin`
    std::array<double, 3> boundsMax{0, 0, 0};

    size_t vertexCount() const { return positions.size() / 3; }
    size_t triangleCount() const { return indices.size() / 3; }
};

// Mesh name → its data, for the meshes of visible objects.
using SceneMeshes = std::map<std::string, SceneMesh>;

// Precondition: the scene passed parseScene (mesh files already imported as inline meshes).
SceneMeshes meshesOf(const Scene& scene, const ResolvedScene& resolved);

} // namespace trompe::reference
