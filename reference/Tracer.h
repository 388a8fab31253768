// One ray through the image, through the stages: camera ray (Rays.h) → nearest hit (Hits.h) →
// shading (Shading.h), and format 1.2's blend layers over it (Transparency.h); what it saw, for the
// output stage (Output.h) to quantise and record.
#pragma once

#include "Frame.h"
#include "Hits.h"
#include "Shading.h"
#include "TileGrid.h"
#include "Transparency.h"

#include <cstdint>
#include <vector>

namespace trompe::reference {

struct Sample {
    glm::dvec4 color{0.0};    // the shaded surface (alpha 1) or the background, linear
    bool normalsMode = false; // a normals-mode surface: its colour is written as is, not encoded
    int object = -1;          // the visible object's index (every instance of objects[k]: k), −1 = background
    int instance = -1;        // format 1.2: its instance (0 for an object without instances), −1 = background
    double depth = 0;         // view depth (P − eye)·forward of the visible surface
    int64_t triangle = -1;    // object·2³² + triangle index (analytic: object·2³²), −1 = background
    glm::dvec3 normal{0.0};   // world space, unit: Shaded::normal; 0 on the background
    glm::dvec2 uv{0.0};       // Shaded::uv: (u′, v′) where the mesh is mapped; 0 on the background
    uint64_t layers = 0;      // format 1.2: Composite::layers, the blend layers drawn over it; 0: none
};

// The scene as the rays see it, built once per render (its members outlive it).
struct Tracer {
    const Scene& scene;
    const RayCamera& camera;
    const Frame& frame;
    const std::vector<WorldMesh>& world;
    const TileGrid& grid;
    ShadingContext shading;
    const Transparency& transparency;

    // The exact evaluation at (i + ½ + dx, j + ½ + dy) in pixels.
    Sample sample(int i, int j, double dx, double dy) const;

private:
    // The nearest surface (opaque, or mask kept) into s, which holds the background's sample.
    Hit opaqueSurface(const Ray& ray, int i, int j, const ClipRange& clip, Sample& s) const;
    // Format 1.2: the blend layers along the ray nearer than `opaque`, composited over s.
    void blendOver(const Ray& ray, int i, int j, const ClipRange& clip, const Hit& opaque, Sample& s) const;
};

} // namespace trompe::reference
