// Stage 2, hits along a ray: ray–triangle and ray–sphere intersection within the clip range, and
// the nearest visible surface. Format 1.2: the nearest one passes a filter (a mask's discarded
// samples and blend objects are not there), and the blend layers need every hit along the ray: a
// sibling of nearestHit (allHits) over the same intersectors.
#pragma once

#include "Rays.h"
#include "TileGrid.h"
#include "WorldMesh.h"

#include <cmath>
#include <functional>
#include <vector>

namespace trompe::reference {

// Relative, in ray distance: surfaces of two objects this close are a coplanar overlap.
constexpr double coplanarTolerance = 1e-5;

// Clipping, as the GL clips: only surfaces with view depth (P − eye)·forward in [near, far].
struct ClipRange {
    glm::dvec3 eye{0.0}, forward{0.0};
    double near = -HUGE_VAL, far = HUGE_VAL;
    bool clipped(const glm::dvec3& p) const {
        double z = glm::dot(p - eye, forward);
        return z < near || z > far;
    }
};

struct Hit {
    double t = HUGE_VAL;
    const WorldMesh* mesh = nullptr;
    size_t triangle = 0;
    double b[3] = {0, 0, 0}; // barycentrics
    glm::dvec3 position{0.0};
    glm::dvec3 sphereNormal{0.0}; // analytic sphere: world unit normal
    ClipRange clip;
    bool coplanar = false; // another placement's surface (object or instance) within coplanarTolerance of this one
    bool front = false;    // the surface faces the ray, as `cull` judges it (mirroring included)
};

// Format 1.2's alpha modes: whether a surface counts for the nearest hit (a mask sample kept, a
// surface not of a blend object); null: every surface counts.
using SurfaceFilter = std::function<bool(const Hit&)>;

// The nearest unculled, unclipped surface along the ray through pixel (i, j) (or near it: the
// grid's tile of that pixel holds the candidates), of those `keep` accepts (where not null);
// hit.mesh is null where there is none.
Hit nearestHit(const Ray& ray, const std::vector<WorldMesh>& world, const TileGrid& grid, int i, int j, const ClipRange& clip,
               const SurfaceFilter* keep = nullptr);

// Every unculled, unclipped surface along the same ray of the meshes `which` selects, nearer than
// `limit` (a ray distance), in no particular order: format 1.2's blend layers.
std::vector<Hit> allHits(const Ray& ray, const std::vector<WorldMesh>& world, const TileGrid& grid, int i, int j, const ClipRange& clip,
                         const std::function<bool(const WorldMesh&)>& which, double limit);

} // namespace trompe::reference
