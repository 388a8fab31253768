// Differential testing against the CPU reference: the format's Conformance rule as a function, a
// seeded generator of random valid scenes across the format, and a shrinker that reduces a failing
// scene to a minimal one. Used by tests/renderer/DifferentialGLTest.cpp (300 scenes) and
// bench/Differential.cpp (thousands, with a pass rate per feature).
#pragma once

#include "assets/Image.h"
#include "reference/ReferenceRenderer.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <set>
#include <string>

namespace trompe::reference {

// Pixels whose 3×3 neighbourhood the reference covers with one triangle (or, where !oneTriangle,
// one object; format 1.2: of one instance, either way) and shares one shadow decision per light and
// one sequence of blend layers (format 1.2; layers over the background count as covered): where the
// format's Conformance paragraphs apply. Holds `ref` by reference.
std::function<bool(int, int)> interiorOf(const Result& ref, bool oneTriangle);

// The Conformance rule: at pixels whose 3×3 neighbourhood the reference covers with one triangle
// (or, where !oneTriangle, one object) and `include` holds, a render conforms where every channel
// lies within `levels` of [low, high], in the image's levels (8- or 16-bit, as ref.image: format
// 1.2's bit_depth 16 conforms within levels = 8); pixels with a tie are counted and not compared.
// An `actual` of another size, channel count or bit depth than ref.image is one pixel over, with
// `error` saying why.
struct Conformance {
    size_t pixels = 0, over = 0, ties = 0;
    int worst = 0;                // levels beyond the accepted range, over all compared pixels
    int firstX = -1, firstY = -1; // the first pixel over, row-major
    std::string error;            // the image cannot be compared, or (set by callers) the render failed outright
    std::string image = "color";  // the image compared: "color", or "uv" (uvConformance)
};
Conformance conformance(const Image& actual, const Result& ref, bool oneTriangle = true, int levels = 1,
                        const std::function<bool(int, int)>& include = nullptr);

// Format 1.2's rule for the uv buffer: at pixels whose 3×3 neighbourhood one triangle covers
// (interiorOf(ref, true)) and where neither u′ nor v′ crosses an integer over the neighbourhood,
// every channel of `actual` (16-bit RGB) lies within `levels` of bufferImage(ref, Buffer::Uv).
// Precondition: ref is a render of a scene that asks for the uv buffer.
Conformance uvConformance(const Image& actual, const Result& ref, int levels = 2);

// The object_id buffer (format 1.2: k + 1 on every instance of objects[k]), exactly: at pixels whose
// 3×3 neighbourhood one triangle of one instance covers (interiorOf(ref, true)), `actual` (16-bit
// grey) equals bufferImage(ref, Buffer::ObjectId); pixels with a tie (a coplanar overlap among them)
// are counted and not compared.
Conformance idConformance(const Image& actual, const Result& ref);

// A random valid scene (SCENE-FORMAT.md version 1; about two in five add version 1.2's shadows,
// about one in eight its 16-bit colour, one in eight its uv buffer, one in four its transparency,
// one in four its instances), a pure function of the seed, and the features it uses ("shading:toon",
// "texture:checker", "shadows:spot", "shadows:no_cast", "bit_depth:16", "buffer:uv", "alpha:mask",
// "alpha:blend", "alpha:texture", "alpha:vertex", "instances", "instances:mirrored",
// "instances:blend", "instances:shadows", "instances:toon", "buffer:object_id", ...), for pass rates
// per feature.
// Only what the Conformance rule covers: samples 1, nearest and linear filters.
struct RandomScene { // NOLINT(bugprone-exception-escape): json's moves are noexcept in practice
    nlohmann::json scene;
    std::set<std::string> features;
};
RandomScene randomScene(uint64_t seed, int size = 96);

// Whether the Conformance rule covers the scene: samples 1, every texture filtered nearest or linear
// (removing a filter while shrinking would make it trilinear, which the rule leaves to a tolerance).
bool withinConformance(const nlohmann::json& scene);

// Greedy shrinking: removes members (at any depth) and elements of `objects` and `lights` while
// the scene stays valid and `fails` still holds; returns the smallest scene found.
nlohmann::json shrink(nlohmann::json scene, const std::function<bool(const nlohmann::json&)>& fails);

} // namespace trompe::reference
