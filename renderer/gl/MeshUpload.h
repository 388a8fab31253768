// A mesh's vertices as the shaders read them, and on the GPU.
#pragma once

#include "VertexLayout.h"
#include "renderer/Geometry.h"
#include "renderer/Gl.h"

#include <vector>

namespace trompe::gl {

// Interleaved floats per vertex: position (3), normal (3), colour (4), [face normal (3),
// centroid (3),] uv (2). Indexed, or de-indexed (three vertices per triangle) with the face
// attributes for flat shading and mappings evaluated per face or per corner. GL-free.
struct VertexData {
    std::vector<float> floats;
    int stride = 12; // floats per vertex: 12, or 18 with face attributes
    bool indexed = true;
    bool hasColors = false;
};
VertexData interleave(const MeshData& mesh, const VertexLayout& layout);

// Geometry on the GPU for one mesh in one layout.
struct GpuMesh {
    VertexArray vao;
    Buffer vertices;
    Buffer indices;
    GLsizei count = 0;
    bool indexed = false;
    bool hasColors = false;
};
GpuMesh upload(const MeshData& mesh, const VertexLayout& layout);

// One object's draw call, with its winding and culling.
void draw(const GpuMesh& gpu, Cull cull, bool mirrored);

} // namespace trompe::gl
