// Format 1.2's exact shadows (SCENE-FORMAT.md, "Shadows, normative"), their CPU half: the casting
// triangles of a frame in world space, normalised to the box of the visible objects, and a
// bounding volume hierarchy over them that the shaders walk (shaders/shadow.glsl) with one ray per
// shaded point and shadowed light. GL-free.
//
// The shaders cast in float. Coordinates are normalised, n = (world − centre)·scale with scale =
// 1/D (D the box's diagonal), so that a scene at 10⁻²⁰ or 10²⁰ units casts as one at 1, and the
// format's δ = 10⁻⁴·D is 10⁻⁴ there.
//
// Layout, std430 as the shaders read it (vec4s):
//   nodes: two per node in depth-first order, (lo.xyz, escape) and (hi.xyz, leaf), the two ints
//          as float bits. escape: the node after this one's subtree (where a ray that misses the
//          box, or has tested the leaf, goes next); leaf: −1 for an inner node (its first child is
//          the next node), else first·8 + count, its `count` (1..7) triangles from `first`.
//   triangles: three per triangle, (v0, e1 = v1 − v0, e2 = v2 − v0), w unused.
// A walk without a stack: the first hit ends it (any hit decides a shadow), so no child order.
#pragma once

#include "FramePlan.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace trompe {

struct ShadowBvh {
    glm::dvec3 centre{0.0};
    double scale = 1; // 1/D, or 1 where D = 0
    std::vector<glm::vec4> nodes;
    std::vector<glm::vec4> triangles;
    std::vector<int32_t> objects; // per triangle (in `triangles`' order): the planned object's index

    size_t nodeCount() const { return nodes.size() / 2; }
    size_t triangleCount() const { return triangles.size() / 3; }
    size_t bytes() const { return (nodes.size() + triangles.size()) * sizeof(glm::vec4); }
    // A world-space point, normalised.
    glm::dvec3 normalised(const glm::dvec3& world) const { return (world - centre) * scale; }
};

// Whether any enabled light of the scene asks for shadows (only then is a BVH built).
bool sceneHasShadows(const Scene& scene);

// The box of every visible object's transformed bounding-box corners (auto near/far's), as its
// centre and diagonal D: the frame of ShadowBvh.
void shadowSpace(const FramePlan& plan, glm::dvec3& centre, double& diagonal);

// Every triangle of the plan's visible objects whose cast_shadows is true, both facings, whatever
// the view or culling, in a binned-SAH BVH.
ShadowBvh buildShadowBvh(const Scene& scene, const FramePlan& plan);

// The shaders' triangle test on the CPU (shadow.glsl's triangleBlocks, in float): whether the open
// segment from `from` to from + d meets triangle t.
bool shadowTriangleBlocks(const ShadowBvh& bvh, size_t t, const glm::vec3& from, const glm::vec3& d);
// The shaders' walk on the CPU (for tests): whether the open segment from `from` to `to`
// (normalised coordinates) meets a triangle.
bool shadowSegmentBlocked(const ShadowBvh& bvh, const glm::vec3& from, const glm::vec3& to);

} // namespace trompe
