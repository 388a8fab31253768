// Format 1.2's transparency ("Transparency, normative"), as the ray stages see it: which surfaces a
// mask discards, which objects blend and in what order they draw, and the compositing of a ray's
// blend layers over its opaque surface or the background.
#pragma once

#include "Frame.h"
#include "Hits.h"
#include "Shading.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace trompe::reference {

struct Transparency {
    bool filtered = false; // some visible object is mask or blend: the nearest hit is filtered
    // Per placement (Frame::objects: an object, or one of its instances): its place in the blend
    // drawing order (0 draws first), −1 where not blend.
    std::vector<int> rank;
    // Per place: the view depth of that placement's world-space bounding-box centre.
    std::vector<double> depth;
    bool blends() const { return !depth.empty(); }
};

// The visible blend objects' placements (format 1.2: every instance counts as an object for sorting)
// sorted by the view depth of their world-space bounding-box centre (the transformed box's, as auto
// near/far takes its corners), farthest first, ties by object index, then instance index.
Transparency transparencyOf(const ResolvedScene& resolved, const RayCamera& camera, const Frame& frame);

// Whether a hit counts as the opaque surface: not a blend object's, and under mask a ≥ alpha_cutoff.
bool keptSurface(const ShadingContext& context, const Hit& hit);

// A sample's premultiplied value (P, A) as its blend layers composite over it, and the layers'
// identity: a hash of (object, instance, triangle, facing) in drawing order, 0 where no layer was drawn.
struct Composite {
    glm::dvec3 P{0.0};
    double A = 0;
    uint64_t layers = 0;
};

// The blend layers among `hits` (the blend surfaces along the ray: allHits), in drawing order,
// composited over `start` where nearer than the opaque surface at ray distance `limit` (depth test
// LESS): P ← a·C + (1 − a)·P, A ← a + (1 − a)·A. A normals-mode layer's colour enters decoded where
// the output is sRGB, so that the output's encode writes it as is where it covers alone.
Composite compositeLayers(const ShadingContext& context, const Transparency& transparency, std::vector<Hit> hits, double limit, Composite start);

} // namespace trompe::reference
