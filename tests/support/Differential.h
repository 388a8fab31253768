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
// one object) and shares one shadow decision per light (format 1.2): where the format's
// Conformance paragraphs apply. Holds `ref` by reference.
std::function<bool(int, int)> interiorOf(const Result& ref, bool oneTriangle);

// The Conformance rule: at pixels whose 3×3 neighbourhood the reference covers with one triangle
// (or, where !oneTriangle, one object) and `include` holds, a render conforms where every channel
// lies within `levels` of [low, high]; pixels with a tie are counted and not compared.
struct Conformance {
    size_t pixels = 0, over = 0, ties = 0;
    int worst = 0;                // levels beyond the accepted range, over all compared pixels
    int firstX = -1, firstY = -1; // the first pixel over, row-major
    std::string error;            // set by callers whose render failed outright
};
Conformance conformance(const Image& actual, const Result& ref, bool oneTriangle = true, int levels = 1,
                        const std::function<bool(int, int)>& include = nullptr);

// A random valid scene (SCENE-FORMAT.md version 1; about two in five add version 1.2's shadows), a
// pure function of the seed, and the features it uses ("shading:toon", "texture:checker",
// "shadows:spot", "shadows:no_cast", ...), for pass rates per feature.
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
