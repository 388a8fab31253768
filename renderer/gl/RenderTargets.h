// The frame's framebuffers, kept for the next frame of the same size and format (a worker's frames
// mostly are: allocating and zeroing renderbuffers costs more than drawing small scenes), except
// large ones, which an idle worker would hold.
#pragma once

#include "renderer/Gl.h"

#include <cstddef>
#include <memory>

namespace trompe::gl {

// Colour and depth, at the frame's sample count, and the single-sample colour an MSAA frame resolves to.
struct ColorTarget {
    int width = 0, height = 0, samples = 1;
    GLenum format = 0;
    Framebuffer fbo, resolved;
    Renderbuffer color, depth, resolvedColor;

    size_t bytes() const {
        size_t pixels = size_t(width) * height, texel = format == GL_RGBA8 ? 4 : 8;
        return pixels * samples * (texel + 4) + (samples > 1 ? pixels * texel : 0);
    }
};

// The single-sample pass's framebuffer: view depth (R32F), object (R32I), depth, and the normal
// buffer's value (RGBA16: 0.5 + 0.5·N, quantised as the format says by GL's unorm conversion)
// when a frame asked for it.
struct IdTarget {
    int width = 0, height = 0;
    bool normals = false;
    Framebuffer fbo;
    Renderbuffer depthColor, idColor, depth, normalColor;

    size_t bytes() const { return size_t(width) * height * (normals ? 28 : 12); }
};

class RenderTargets {
public:
    static constexpr size_t keptBytes = size_t(64) << 20; // larger targets go after their frame

    // The colour target; nullptr when GL cannot allocate it (a capacity problem, not the scene's).
    ColorTarget* color(int width, int height, int samples, GLenum format);
    IdTarget& ids(int width, int height, bool normals);
    void releaseLargeColor();
    void releaseLargeIds();

private:
    std::unique_ptr<ColorTarget> color_;
    std::unique_ptr<IdTarget> ids_;
};

} // namespace trompe::gl
