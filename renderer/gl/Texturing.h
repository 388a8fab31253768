// How an object is textured and which vertex layout that needs; whether a texture is minified. GL-free.
#pragma once

#include "VertexLayout.h"
#include "assets/TextureImage.h"
#include "protocol/Resolve.h"
#include "renderer/FramePlan.h"

#include <string>
#include <vector>

namespace trompe::gl {

struct Texturing {
    bool textured = false;
    UvMapping mapping;     // effective (defaults applied)
    bool fragment = false; // mapping evaluated per fragment
    VertexLayout layout;   // the GPU mesh it is drawn from
};

// Computed once per object and frame, by the upload (prepareFrame, Frame.h), which hands it on:
// Frame::texturingOf gives it to the passes and colorFeatures.
Texturing texturingOf(const ResolvedObject& object);
// The texturing format 1.2's uv buffer evaluates: the object's mapping in effect, as if textured.
Texturing uvTexturingOf(const ResolvedObject& object);

// Whether any triangle of an object textured with `name` covers more texels than pixels, i.e. the
// texture is minified there (conservative: triangles crossing the eye plane count as minified).
// `texturingOf[i]` is scene object i's texturing (the visible ones').
bool isMinified(const ResolvedScene& resolved, const std::vector<Texturing>& texturingOf, const FramePlan& plan, const std::string& name,
                const TextureTexels& texels, int width, int height);

} // namespace trompe::gl
