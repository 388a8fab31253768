// What specialises the shaders for one draw: code runs only for what the object uses. GL-free.
// The program cache is keyed by this set; `defines()` is the text the shaders are compiled with.
#pragma once

#include "EnumSet.h"
#include "Texturing.h"

#include <compare>
#include <cstdint>
#include <string>

namespace trompe::gl {

enum class Pass {
    Color,       // the colour pass
    ObjectDepth, // the single-sample pass of view depth, object and normal (objectDepth.*)
    Resolve,     // the MSAA resolve that unpremultiplies or averages sRGB samples in linear (resolve.*)
    Composite,   // format 1.2's composited frames: the premultiplied samples' mean, unpremultiplied, encoded (composite.frag)
};

// The on/off features, each a #define of the same name in SCREAMING_CASE (defines() writes them in
// this order): the flag set keys the program cache with the rest of ShaderFeatures.
enum class ShaderFlag : uint32_t {
    // The colour pass.
    Specular = 1u << 0,       // HAS_SPECULAR
    SpecularBlinn = 1u << 1,  // SPECULAR_BLINN
    Orthographic = 1u << 2,   // ORTHOGRAPHIC
    LightAmbient = 1u << 3,   // HAS_LIGHT_AMBIENT
    SpotLights = 1u << 4,     // HAS_SPOT_LIGHTS
    Attenuation = 1u << 5,    // HAS_ATTENUATION
    AllDirectional = 1u << 6, // ALL_DIRECTIONAL
    AllPositional = 1u << 7,  // ALL_POSITIONAL
    SafeDirections = 1u << 8, // SAFE_DIRECTIONS: lit modes at extreme magnitudes (!FramePlan::plainDirections)
    // SRGB_OUTPUT: the colour pass encodes (not in the normals mode); the resolve pass decodes and encodes.
    SrgbOutput = 1u << 9,
    VertexColors = 1u << 10,     // HAS_VERTEX_COLORS
    FaceAttributes = 1u << 11,   // FACE_ATTRIBUTES: the de-indexed vertex layout (VertexLayout::faceAttributes)
    Textured = 1u << 12,         // HAS_TEXTURE, and the combine mode's COMBINE_*
    SeparateSpecular = 1u << 13, // SEPARATE_SPECULAR (textured only)
    MappingFragment = 1u << 14,  // MAPPING_FRAGMENT, MAPPING_* and MAPPING_AXIS (textured only)
    // Both passes.
    ExtraBuffers = 1u << 15, // EXTRA_BUFFERS: the colour pass writes the pixel ids too (single-sample frames)
    WriteNormal = 1u << 16,  // WRITE_NORMAL: ...and the normal buffer (the colour pass only with ExtraBuffers)
    FaceNormal = 1u << 17,   // FACE_NORMAL: the object-depth pass writes a flat object's face normal
    // Format 1.2's shadows: some shadowed light walks the BVH (no cells: ShadowCells.h). Apart,
    // because llvmpipe runs code its lanes skip: a walk no light needs would still cost.
    ShadowWalk = 1u << 18, // SHADOW_WALK
    // Format 1.2's bit_depth 16, where it changes the text: the colour and resolve passes' sRGB
    // curve exact to 16 bits (color.glsl), the resolve's decode without the 8-bit table.
    Color16 = 1u << 19, // COLOR_16
    // Format 1.2's uv buffer: the object-depth pass writes the mapping's fractions (with
    // FACE_ATTRIBUTES and MAPPING_FRAGMENT as the mapping needs them).
    WriteUv = 1u << 20, // WRITE_UV
    // Format 1.2's alpha modes: mask discards where alpha < cutoff (both passes); blend writes
    // premultiplied linear colour (the blend pass); a normals-mode object in a composited sRGB
    // frame writes its value decoded, so that the composite pass's encode gives it back.
    AlphaMask = 1u << 21,         // ALPHA_MASK
    AlphaBlend = 1u << 22,        // ALPHA_BLEND
    NormalsLinearised = 1u << 23, // NORMALS_LINEARISED
    // Format 1.2's instances (both passes): the transforms are per-instance attributes, not uniforms.
    Instanced = 1u << 24, // INSTANCED
};
using ShaderFlags = EnumSet<ShaderFlag>;

struct ShaderFeatures {
    Pass pass = Pass::Color;
    ShaderFlags flags;
    // The colour pass's features that are not on/off.
    ShadingMode shading = ShadingMode::Unlit;
    int lights = 0;                               // lit modes only
    Combine combine = Combine::Modulate;          // Textured only
    UvMappingType mapping = UvMappingType::Given; // MappingFragment only
    Axis axis = Axis::X;                          // likewise
    // Format 1.2: bit i for plan light i with shadows, where the object receives them and its mode
    // is lit (HAS_SHADOWS and SHADOW_LIGHTS: shadow.glsl). 0 for every scene without shadows.
    uint32_t shadowLights = 0;
    // The resolve pass: 0 in one pass; 1 writes the pixels of equal samples and marks the others
    // (depth 1); 2 resolves the marked ones. sRGB output takes two. The composite pass: its
    // samples per pixel, 1 or 4.
    int resolveStep = 0;

    bool has(ShaderFlag flag) const { return flags.contains(flag); }
    // Features that give the same text are equal: a field is left at its default where it changes nothing.
    auto operator<=>(const ShaderFeatures&) const = default; // NOLINT(modernize-use-nullptr): clang-tidy 14 reads the 0 of the defaulted <=> as a null pointer
    std::string defines() const;
};

// The colour pass's features of one object in a view, textured as `texturing` says (Frame::texturingOf).
ShaderFeatures colorFeatures(const Scene& scene, const ResolvedScene& resolved, const FramePlan& plan, const PlannedObject& planned,
                             const Texturing& texturing);
// The object-depth pass's: the normal asked for, flat objects' faces, and the uv buffer's mapping
// where `uv` is given (the object's Frame::uvTexturing).
ShaderFeatures objectDepthFeatures(bool normals, bool flat, const Texturing* uv = nullptr);
// ...and a mask object's alpha: its texture as `texturing` says (combined by `combine`), its
// vertex colours' alpha where `vertexAlpha`.
void addMask(ShaderFeatures& f, const Texturing& texturing, Combine combine, bool vertexAlpha);
// The composite pass's: one sample or four, sRGB output or not, 16-bit or not.
ShaderFeatures compositeFeatures(bool multisample, bool srgb, bool deep);
// The resolve pass's: sRGB output or not, 16-bit or not, and its step (ShaderFeatures::resolveStep).
ShaderFeatures resolveFeatures(bool srgb, bool deep, int step);

} // namespace trompe::gl
