// The single-sample pass of view depth, object and normal per pixel (toon outlines and the extra
// buffers of format 1.1; format 1.2's uv), its readback, and the 16-bit buffer images made from it.
#pragma once

#include "Frame.h"
#include "ProgramCache.h"
#include "assets/Image.h"

#include <cstdint>
#include <vector>

namespace trompe::gl {

// Per pixel: view depth and object number (plan index + 1), and the normal buffer's levels
// (RGBA16) when asked, and the uv buffer's (RGBA16). Depth, normal and uv hold something only where
// the object is not 0 (they are not cleared: nothing reads them elsewhere).
struct PixelIds {
    std::vector<float> viewDepth;
    std::vector<int32_t> object;
    std::vector<uint16_t> normal;
    std::vector<uint16_t> uv;
    bool bottomFirst = false;         // rows as glReadPixels gives them (bufferImage reads them so); outlines flip them
    void flip(int width, int height); // top row first, in place
};

struct ViewState;

// The view's pixel ids (ViewState::ids), where ViewState::idsWanted: read from the opaque pass's
// attachments where it wrote them (ViewState::idsInColorPass: a single-sample colour pass has the
// same triangles, positions and depth test, so the same pixels), else drawn by the object-depth
// pass (MSAA, or no colour).
void idsPass(ViewState& view);

// Draws the object-depth pass into the id target and reads it; with `uv`, from the meshes and
// mappings of Frame::uvMesh and uvTexturing.
// `instances`: as drawColor's (ScenePass.h).
PixelIds drawPixelIds(const Frame& frame, const FramePlan& plan, ProgramCache& programs, RenderTargets& targets, bool normals, bool uv = false,
                      GLuint instances = 0);
// Reads the ids from `fbo`'s attachments from `firstAttachment` on (depth, object, normal, uv),
// bottom row first.
PixelIds readPixelIds(GLuint fbo, GLenum firstAttachment, bool normals, int width, int height, bool uv = false);
// A 16-bit buffer image (SCENE-FORMAT.md, output.buffers), top row first.
Image bufferImage(trompe::Buffer buffer, const FramePlan& plan, const PixelIds& ids, int width, int height);

} // namespace trompe::gl
