// The normative lighting at one point (SCENE-FORMAT.md, lights and shading): the sums of the
// lit modes (lightAt, in ReferenceRenderer.h) and the toon terms.
#pragma once

#include "ReferenceRenderer.h"

#include <glm/glm.hpp>

#include <utility>

namespace trompe::reference {

// Toon: dt = max att·spot·max(N·L, 0); st = max att·spot·r^shininess where N·L > 0.
std::pair<double, double> toonTerms(const Scene& scene, double shininess, const glm::dvec3& P, const glm::dvec3& N, const glm::dvec3& V);

// Format 1.2's shadow query, the one place it belongs: whether the light reaches P along L (unit,
// towards the light). Every light is visible until 1.2 (it will cast a ray through the world's
// BVH, TileGrid.h); a light that is not adds its per-light ambient term only.
bool lightVisible(const Light& light, const glm::dvec3& P, const glm::dvec3& L);

} // namespace trompe::reference
