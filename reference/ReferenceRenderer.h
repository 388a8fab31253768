// The CPU reference: an exact, double-precision evaluation of SCENE-FORMAT.md per pixel centre,
// by ray casting — analytic spheres where asked, otherwise the primitives' exact tessellation.
// It exists to measure the GL renderer's error; it is slow and has no MSAA.
#pragma once

#include "assets/Image.h"
#include "protocol/Scene.h"

#include <cstdint>
#include <vector>

namespace trompe::reference {

struct Options {
    // Sphere primitives are traced as exact spheres (normal = p/r), not as their triangles.
    bool analyticSpheres = false;
    // Result::low/high also span the exact values at four points this far from each pixel centre
    // (in pixels; the Conformance rule allows 0.02); 0 evaluates the centre only (5× faster).
    double jitter = 0.02;
    // The camera to render (format 1.1 views); null: the scene's, or its first view's.
    const Camera* camera = nullptr;
};

struct Result {
    Image image;                   // 8- or 16-bit (output.bit_depth), as the format's output rule quantises
    std::vector<double> linear;    // RGBA per pixel before quantisation, unpremultiplied (blend layers composited)
    std::vector<int64_t> triangle; // per pixel: object·2³² + triangle index (analytic: object·2³²), −1 = background
    std::vector<double> viewDepth; // per pixel: (P − eye)·forward of the visible surface
    std::vector<int> object;       // per pixel: the visible object's index (on every instance of objects[k]: k), −1 = background
    // Format 1.2, only where some visible object has instances (else empty): per pixel the visible
    // surface's instance (0 for an object without instances), −1 = background. The instances of one
    // object share `object` and `triangle`; with them this names the surface.
    std::vector<int> instance;
    // per pixel: the shading normal in view space after the two-sided flip (flat objects: the face
    // normal), unit, xyz; 0 on the background (format 1.1's normal buffer before quantisation)
    std::vector<double> normal;
    // Format 1.2, only where the scene asks for the uv buffer (else empty): per pixel the centre's
    // (u′, v′), the mapping in effect after scale and offset and before wrap; 0 on the background.
    std::vector<double> uv;
    double near = 0, far = 0;  // the near and far used (auto or given)
    std::vector<bool> outline; // per pixel: painted by a toon outline
    // What the Conformance rule accepts, per pixel and channel (as `image`, in its levels: 0..255
    // or 0..65535): the range of the quantised exact values over the centre and the points `jitter`
    // from it (outlines: the outline colour); a conforming render lies within [low − 1, high + 1]
    // (16-bit: [low − 8, high + 8]) ...
    std::vector<uint16_t> low, high;
    // ... except where `tie` is set: a discrete choice (nearest texel, toon band, spot cone edge)
    // was within 10⁻⁵ of its tie, so either side conforms.
    std::vector<bool> tie;
    // Format 1.2, per pixel: bit l set where scene.lights[l] has S = 0 at the centre's shaded
    // point(s) (under gouraud: at any of the triangle's corners; asked only where the light would
    // add light), for the rule that a neighbourhood not sharing its shadow decisions is an edge.
    std::vector<uint32_t> shadowed;
    // Format 1.2, only where some visible object blends (else empty), per pixel: a hash of the blend
    // layers drawn at the centre, (object, instance, triangle, facing) in drawing order, 0 where
    // none; with `triangle` (the opaque surface) it names the sequence of surfaces along the
    // centre's ray, for the rule that a neighbourhood not sharing that sequence is an edge. triangle,
    // object, instance, viewDepth, normal, uv and outline see opaque and mask surfaces only.
    std::vector<uint64_t> layers;
};

// Precondition: the scene passed parseScene; samples are ignored (one ray per pixel centre).
Result render(const Scene& scene, const Options& options = {});

// Format 1.1's extra buffers from a reference render, exactly as SCENE-FORMAT.md (output.buffers)
// quantises them: 16-bit grey (depth, object id) or RGB (normal; format 1.2's uv, which needs a
// render of a scene that asks for it: Result::uv).
Image bufferImage(const Result& result, Buffer buffer, int width, int height);

// The normative lighting at one point, in world space; exposed for the reference's own tests.
struct LightSums {
    double ambient[3];
    double diffuse[3];
    double specular[3];
};
LightSums lightAt(const Scene& scene, double shininess, const double P[3], const double N[3], const double V[3]);

} // namespace trompe::reference
