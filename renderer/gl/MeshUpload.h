// A mesh's vertices as the shaders read them, and on the GPU.
#pragma once

#include "VertexLayout.h"
#include "renderer/FramePlan.h"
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

// Format 1.2's instances: a run of consecutive planned objects, all instances of one object with
// one winding and culling, drawn by one call with their transforms from `buffer` (uploadInstances),
// as attributes 6 to 12 (INSTANCED in the shaders). GL draws instances in order, as the format does.
struct InstanceRun {
    GLuint buffer = 0;
    size_t first = 0; // the plan index of the run's first instance
    size_t count = 1; // 1: one plain draw, its transforms the uniforms

    bool instanced() const { return count > 1; }
};
// Each planned object's modelFromEye (16 floats) and normal matrix (9 floats), in plan order,
// as the uniforms of a draw of its own hold them; an empty buffer where the plan has no object
// with more than one instance.
Buffer uploadInstances(const FramePlan& plan);

// One object's draw call, with its winding and culling; for an instanced `run`, the run's instances.
void draw(const GpuMesh& gpu, Cull cull, bool mirrored, const InstanceRun& run = {});

} // namespace trompe::gl
