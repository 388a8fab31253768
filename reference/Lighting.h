// The normative lighting at one point (SCENE-FORMAT.md, lights and shading): the sums of the
// lit modes (lightAt, in ReferenceRenderer.h) and the toon terms, with format 1.2's shadows.
#pragma once

#include "ReferenceRenderer.h"
#include "ShadowBvh.h"

#include <glm/glm.hpp>

#include <cstdint>

namespace trompe::reference {

// The lit modes' sums at P with unit normal N (after the two-sided flip); `shadows` null: no light
// is shadowed here (no light asks for it, or the object's receive_shadows is false).
LightSums lightAt(const Scene& scene, const ShadowBvh* shadows, double shininess, const glm::dvec3& P, const glm::dvec3& N, const glm::dvec3& V);

// Toon: dt = max att·spot·max(N·L, 0); st = max att·spot·r^shininess where N·L > 0.
struct ToonTerms {
    double dt = 0, st = 0;
};
ToonTerms toonTerms(const Scene& scene, const ShadowBvh* shadows, double shininess, const glm::dvec3& P, const glm::dvec3& N, const glm::dvec3& V);

// The lights found shadowed (S = 0 where they would light the point), bit l for scene.lights[l],
// over every evaluation since the output stage reset it (before a pixel centre's; one per thread).
extern constinit thread_local uint32_t lightsShadowed;

// Format 1.2's shadow query, the one place it belongs: the visibility S of `light` (at `position`,
// travelling along `direction`, both in world space) at P with unit normal N: the open segment (a
// ray, for a directional light) from P_o = P + δ·N towards it, through the casting triangles.
bool lightVisible(const ShadowBvh* shadows, const Light& light, const glm::dvec3& position, const glm::dvec3& direction, const glm::dvec3& P,
                  const glm::dvec3& N);

} // namespace trompe::reference
