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
    bool closed = false; // a closed two-manifold, consistently wound (isClosedTwoManifold); set by buildMeshes

    size_t vertexCount() const { return positions.size() / 3; }
    size_t triangleCount() const { return indices.size() / 3; }
    void computeBounds();
};

// The mesh as triangles; primitives tessellated exactly as SCENE-FORMAT.md says.
// Precondition: the mesh passed validation and is not a file or a house (those are refused there).
MeshData buildMesh(const Mesh& mesh);

MeshData tessellate(const Primitive& primitive);

// Whether the triangles bound a solid, facing out: over positions welded within 1e-9 of the mesh's
// extent, every edge of a non-degenerate triangle is used exactly once in each direction (so the
// surface is closed, two-manifold and consistently wound), and each connected part encloses a
// positive volume (wound counter-clockwise seen from outside, not inside out). Seen from outside
// such a mesh, a back face is always behind a front face of it. Meshes over `maxTriangles` are
// not examined (false).
bool isClosedTwoManifold(const MeshData& mesh, size_t maxTriangles = size_t(1) << 18);

// What isClosedTwoManifold says of the primitive's tessellation, without examining it: every
// primitive but the plane and an uncapped cylinder or cone bounds a solid (GeometryTest checks
// the two agree).
bool primitiveIsClosed(const Primitive& primitive);

// Replaces `mesh.normals` by averaged face normals over welded positions (see SCENE-FORMAT.md,
// compute_normals). Zero-area triangles are skipped; a vanishing sum falls back to an adjacent
// face normal, and a vertex with no usable face gets +z. Never NaN. Below 180 degrees, faces
// meeting more sharply than `creaseDegrees` do not share normals: their vertices are split.
void computeNormals(MeshData& mesh, NormalWeighting weighting, double creaseDegrees = 180);

} // namespace trompe
