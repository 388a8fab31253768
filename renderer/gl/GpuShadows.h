// A frame's shadow BVH on the GPU (Shadows.h builds and binds it; the render cache keeps it).
#pragma once

#include "renderer/Gl.h"
#include "renderer/ShadowCells.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <vector>

namespace trompe::gl {

struct GpuShadows {
    Buffer nodes, triangles;              // ShadowBvh's two arrays...
    Texture nodeTexture, triangleTexture; // ...as buffer textures (RGBA32I, RGBA32F): units 1 and 2 of shadow.glsl
    Buffer headers, entries;              // ShadowCells's two arrays...
    Texture headerTexture, entryTexture;  // ...as buffer textures (RGBA32I): units 3 and 4
    std::vector<ShadowGrid> grids;        // per plan light (size 0: no cells, the BVH)
    std::vector<glm::dvec4> planes;       // per plan object: its plane where flat
    GLint nodeCount = 0;
    glm::dvec3 centre{0.0}; // the normalisation: (world − centre)·scale
    double scale = 1;
    size_t bytes = 0;
};

} // namespace trompe::gl
