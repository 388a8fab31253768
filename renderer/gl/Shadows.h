// Format 1.2's shadows on the GPU: the frame's ShadowBvh (renderer/ShadowBvh.h) in two shader
// storage buffers, built only when a light has shadows and kept in the render cache across
// renders of the same casting meshes and transforms.
#pragma once

#include "Frame.h"
#include "GpuShadows.h"
#include "renderer/ShadowBvh.h"

namespace trompe::gl {

// The frame's shadows (Frame::shadows), where a light has them and a visible object casts.
void prepareShadows(Frame& f, const FramePlan& plan, const MeshOwners& owners, RenderCache& cache);
// Binds the frame's buffer textures for the colour pass, on these units (the material's texture is on 0).
constexpr GLint kShadowNodeUnit = 1, kShadowTriangleUnit = 2, kShadowHeaderUnit = 3, kShadowEntryUnit = 4;
// A plan light as the cells see it (normalised).
ShadowLight shadowLightOf(const GpuShadows& shadows, const FramePlan& plan, const PlannedLight& l);
// Whether plan light i answers from its cells in this view: they were built, for the first view's
// lights (a view-space light of another view walks the BVH).
bool usesCells(const GpuShadows& shadows, const FramePlan& plan, size_t i);
void bindShadows(const GpuShadows& shadows);
// An object's uShadowFromObject: object → normalised world, in double.
glm::dmat4 shadowFromObject(const GpuShadows& shadows, const PlannedObject& o);
// A light's uShadowLight: its normalised position (w = 1), or 3·(−direction) (w = 0).
glm::dvec4 shadowLight(const GpuShadows& shadows, const FramePlan& plan, const PlannedLight& l);

} // namespace trompe::gl
