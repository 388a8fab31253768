// Triangle meshes from scene meshes: the format's exact tessellations and computed normals, no GL.
#pragma once

#include "protocol/Scene.h"

#include <array>
#include <cstdint>
#include <vector>

namespace trompe {

struct MeshData {
    std::vector<float> positions;             // xyz per vertex, relative to `origin`
    std::array<double, 3> origin{0, 0, 0};    // object-space position of the local origin (inline meshes: the bounding-box centre)
    std::vector<float> normals;               // xyz per vertex, unit length
    std::vector<float> uvs;                   // uv per vertex, or empty
    std::vector<float> colors;                // RGBA per vertex, or empty
    std::vector<uint32_t> indices;            // three per triangle, counter-clockwise seen from outside
    std::array<double, 3> boundsMin{0, 0, 0}; // of `positions`, i.e. relative to `origin`
    std::array<double, 3> boundsMax{0, 0, 0};

    size_t vertexCount() const { return positions.size() / 3; }
    size_t triangleCount() const { return indices.size() / 3; }
    void computeBounds();
};

// The mesh as triangles; primitives tessellated exactly as SCENE-FORMAT.md says.
// Precondition: the mesh passed validation and is not a file or a house (those are refused there).
MeshData buildMesh(const Mesh& mesh);

MeshData tessellate(const Primitive& primitive);

// Replaces `mesh.normals` by averaged face normals over welded positions (see SCENE-FORMAT.md,
// compute_normals). Zero-area triangles are skipped; a vanishing sum falls back to an adjacent
// face normal, and a vertex with no usable face gets +z. Never NaN. Below 180 degrees, faces
// meeting more sharply than `creaseDegrees` do not share normals: their vertices are split.
void computeNormals(MeshData& mesh, NormalWeighting weighting, double creaseDegrees = 180);

} // namespace trompe
