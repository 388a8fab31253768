// How an object is textured and which vertex layout that needs; whether a texture is minified. GL-free.
#pragma once

#include "assets/TextureImage.h"
#include "protocol/Resolve.h"
#include "renderer/FramePlan.h"

#include <string>

namespace trompe::gl {

struct Texturing {
    bool textured = false;
    UvMapping mapping;           // effective (defaults applied)
    bool fragment = false;       // mapping evaluated per fragment
    bool faceAttributes = false; // de-indexed layout with per-triangle face normal and centroid
    std::string uvKey = "none";  // which uvs the GPU mesh carries
};

Texturing texturingOf(const ResolvedScene& resolved, const PlannedObject& o);

// Whether any triangle of an object textured with `name` covers more texels than pixels, i.e. the
// texture is minified there (conservative: triangles crossing the eye plane count as minified).
bool isMinified(const ResolvedScene& resolved, const FramePlan& plan, const std::string& name, const TextureTexels& texels, int width, int height);

} // namespace trompe::gl
