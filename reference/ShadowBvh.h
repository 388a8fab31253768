// Format 1.2's shadow rays (SCENE-FORMAT.md, "Shadows, normative"): a world-space BVH over every
// triangle (either facing, culling ignored) of the visible objects whose cast_shadows is true (format
// 1.2: of every instance of them, each placed with its own transform), and
// any-hit queries along an open segment or a ray. Built once per render, from the world meshes.
// Coordinates are stored relative to the world box's centre and in units of its diagonal D, so
// that scenes at 1e-20 or 1e20 units trace as at 1.
#pragma once

#include "Frame.h"
#include "WorldMesh.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace trompe::reference {

// The diagonal D of the world-space box around every visible object's 8 transformed
// bounding-box corners (the box auto near/far uses; every instance counts as an object); 0 with
// nothing visible.
struct WorldBox {
    glm::dvec3 min{HUGE_VAL}, max{-HUGE_VAL};
    double diagonal() const { return min.x <= max.x ? glm::length(max - min) : 0.0; }
    glm::dvec3 centre() const { return min.x <= max.x ? (min + max) / 2.0 : glm::dvec3(0.0); }
};
WorldBox worldBoxOf(const Frame& frame);

// How a shadow query ended, in increasing order: a clear miss, a miss or a hit that a perturbation
// of 10⁻⁵ could change (the Conformance rule's shadow tie), or a hit that none removes.
enum class ShadowVerdict { Miss, Marginal, MarginalHit, Hit };

class ShadowBvh {
public:
    // The casting surfaces of `world` (objects with cast_shadows true; analytic spheres as
    // spheres), in the box `box`.
    ShadowBvh(const Scene& scene, const std::vector<WorldMesh>& world, const WorldBox& box);

    // δ = 10⁻⁴·D: how far P_o lies from the shaded point along its normal.
    double offset() const { return offset_; }
    // Whether the open segment from `from` to `to` meets a casting surface.
    bool segmentBlocked(const glm::dvec3& from, const glm::dvec3& to) const;
    // Whether the ray from `from` along `direction` (any length but zero) meets one.
    bool rayBlocked(const glm::dvec3& from, const glm::dvec3& direction) const;
    size_t triangleCount() const { return triangles_.size(); }

private:
    struct Node {
        glm::dvec3 min, max;
        uint32_t first, count; // leaf: triangles [first, first + count); inner: count 0, children first, first + 1
    };
    struct Triangle {
        glm::dvec3 p0, e1, e2; // normalised coordinates
    };
    using Box = std::array<glm::dvec3, 2>;
    void build(std::vector<uint32_t>& order, const std::vector<Box>& boxes, uint32_t node, uint32_t first, uint32_t count);
    // Any hit along from + t·direction (world space), 0 < t < tMax.
    bool blocked(const glm::dvec3& from, const glm::dvec3& direction, double tMax) const;
    ShadowVerdict treeVerdict(const glm::dvec3& o, const glm::dvec3& d, double tMax) const;

    glm::dvec3 centre_{0.0};
    double scale_ = 1, offset_ = 0; // scale_ = D (1 where D is 0)
    std::vector<Triangle> triangles_;
    std::vector<Node> nodes_;
    std::vector<const WorldMesh*> spheres_;
};

} // namespace trompe::reference
