// What specialises the shaders for one draw: code runs only for what the object uses. GL-free.
// The program cache is keyed by this set; `defines()` is the text the shaders are compiled with.
#pragma once

#include "Texturing.h"

#include <compare>
#include <string>

namespace trompe::gl {

enum class Pass {
    Color,       // the colour pass
    ObjectDepth, // the single-sample pass of view depth, object and normal (objectDepth.*)
    Resolve,     // the MSAA resolve that unpremultiplies or averages sRGB samples in linear (resolve.*)
};

struct ShaderFeatures {
    Pass pass = Pass::Color;
    // The colour pass.
    ShadingMode shading = ShadingMode::Unlit;
    int lights = 0; // lit modes only
    bool specular = false, blinn = false, orthographic = false;
    bool lightAmbient = false, spotLights = false, attenuation = false, allDirectional = false, allPositional = false;
    bool safeDirections = false; // lit modes at extreme magnitudes (!FramePlan::plainDirections)
    bool srgbOutput = false;     // the colour pass encodes (not in the normals mode); the resolve pass decodes and encodes
    bool vertexColors = false, faceAttributes = false;
    bool textured = false;
    Combine combine = Combine::Modulate;          // textured only
    bool separateSpecular = false;                // textured only
    bool mappingFragment = false;                 // textured only
    UvMappingType mapping = UvMappingType::Given; // evaluated per fragment only
    Axis axis = Axis::X;                          // likewise
    // Both passes.
    bool extraBuffers = false; // the colour pass writes the pixel ids too (single-sample frames)
    bool writeNormal = false;  // ...and the normal buffer
    bool faceNormal = false;   // the object-depth pass writes a flat object's face normal
    // The resolve pass: 0 in one pass; 1 writes the pixels of equal samples and marks the others
    // (depth 1); 2 resolves the marked ones. sRGB output takes two.
    int resolveStep = 0;

    // Features that give the same text are equal: a field is left at its default where it changes nothing.
    auto operator<=>(const ShaderFeatures&) const = default; // NOLINT(modernize-use-nullptr): clang-tidy 14 reads the 0 of the defaulted <=> as a null pointer
    std::string defines() const;
};

// The colour pass's features of one object in a view.
ShaderFeatures colorFeatures(const Scene& scene, const ResolvedScene& resolved, const FramePlan& plan, const PlannedObject& planned);
// The object-depth pass's: the normal asked for, flat objects' faces.
ShaderFeatures objectDepthFeatures(bool normals, bool flat);
// The resolve pass's: sRGB output or not, and its step (ShaderFeatures::resolveStep).
ShaderFeatures resolveFeatures(bool srgb, int step);

} // namespace trompe::gl
