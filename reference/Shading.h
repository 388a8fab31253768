// Stage 3, shading at a hit: the object's shading mode (lit, flat, Gouraud, toon, unlit, normals)
// with its material, vertex colours and texture, by the format's equations in double precision.
#pragma once

#include "Hits.h"
#include "Rays.h"
#include "ShadowBvh.h"

#include "protocol/Resolve.h"

#include <glm/glm.hpp>

namespace trompe::reference {

struct ShadingContext {
    const Scene& scene;
    const ResolvedScene& resolved;
    const RayCamera& camera;
    const ShadowBvh* shadows = nullptr; // format 1.2: null where no light casts shadows
};

struct Shaded {
    glm::dvec3 color{0.0}; // clamped to [0, 1], linear
    // World space, unit: the shading normal after the two-sided flip (flat objects: the face
    // normal), for the normal buffer.
    glm::dvec3 normal{0.0};
    // (u′, v′): the mapping in effect after scale and offset, before any wrap, where the mesh is
    // mapped (WorldMesh::mapped), for format 1.2's uv buffer and the texture; else 0.
    glm::dvec2 uv{0.0};
};

// Precondition: hit.mesh is set.
Shaded shade(const ShadingContext& context, const Hit& hit);

// Format 1.2's alpha at a hit ("Transparency, normative"): opacity · the vertex colour's alpha
// (WorldMesh::alphas) · T.a where the texture combines by modulate or replace, interpolated and
// sampled as the colour is (normals mode is untextured: no T.a). Analytic spheres, which the
// reference shades without texture or vertex colours, have the opacity alone.
// Precondition: hit.mesh is set.
double alphaAt(const ShadingContext& context, const Hit& hit);

} // namespace trompe::reference
