// The frame's framebuffers and its readback buffer, kept for the next frame of the same size and
// format (a worker's frames mostly are: allocating renderbuffers and faulting in their pages costs
// more than drawing small scenes, and ~110 ms at 4096²), within a budget; beyond 32 MiB of them, the largest go
// when the worker idles (releaseIdle), so that an idle worker holds little.
#pragma once

#include "renderer/Gl.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace trompe::gl {

// 8-bit colour and depth, at the frame's sample count, and the single-sample colour an MSAA frame
// resolves to. A `sampled` MSAA target's colour is a multisample texture, resolved by a shader
// (resolveSamples in Readback.cpp, the resolve pass) instead of a blit.
struct ColorTarget {
    int width = 0, height = 0, samples = 1;
    bool sampled = false;
    bool deep = false;       // RGBA16 colour (format 1.2's bit_depth 16), else RGBA8
    bool composited = false; // format 1.2's blend: linear premultiplied samples (RGBA32F), sampled, resolved
    Framebuffer fbo, resolved;
    Renderbuffer color, depth, resolvedColor;
    Renderbuffer resolvedDepth; // sampled: the resolve's mark of the pixels whose samples differ
    Texture sampledColor;
    VertexArray noVertices; // the resolve pass's draw reads no attribute, but core GL wants a VAO bound

    size_t bytes() const {
        size_t pixels = size_t(width) * height;
        const size_t color = deep ? 8 : 4, sample = composited ? 16 : color;
        return pixels * samples * (sample + 4) + (samples > 1 || composited ? pixels * color : 0) + (sampled ? pixels * 4 : 0);
    }
};

// The single-sample pass's framebuffer: view depth (R32F), object (R32I), depth, and the normal
// buffer's value (RGBA16: 0.5 + 0.5·N, quantised as the format says by GL's unorm conversion)
// when a frame asked for it, and format 1.2's uv buffer's (RGBA16) likewise.
struct IdTarget {
    int width = 0, height = 0;
    bool normals = false, uv = false;
    Framebuffer fbo;
    Renderbuffer depthColor, idColor, depth, normalColor, uvColor;

    size_t bytes() const { return size_t(width) * height * (12 + (normals ? 8 : 0) + (uv ? 8 : 0)); }
};

struct TargetStats {
    uint64_t hits = 0, allocations = 0; // colour and id targets asked for: found kept, or allocated
    size_t bytes = 0, budget = 0;       // kept now (targets and the spare readback buffer); the budget
};

// One colour target, one id target and one readback buffer are kept: the last frame's. A frame of
// another size, sample count or format gets new ones (the old freed first: both at once may not
// fit); after each frame whatever is beyond the budget goes.
class RenderTargets {
public:
    static constexpr size_t idleKeptBytes = size_t(32) << 20; // what releaseIdle leaves
    // Id targets above this go once their frame has read them (the colour readback after them then
    // peaks lower); so do colour targets when the budget is below it.
    static constexpr size_t largeIdBytes = size_t(64) << 20;

    void setBudget(size_t bytes) { budget_ = bytes; }
    size_t budget() const { return budget_; }

    // The colour target, RGBA16 where `deep`; nullptr when GL cannot allocate it (a capacity
    // problem, not the scene's).
    ColorTarget* color(int width, int height, int samples, bool sampled = false, bool deep = false, bool composited = false);
    IdTarget& ids(int width, int height, bool normals, bool uv = false);
    void releaseLargeIds();
    // A buffer for `bytes` of readback (the last frame's image, given back by recycle), or an empty
    // one; when it has that size already it keeps it, and the last frame's bytes: the caller
    // overwrites every one.
    std::vector<uint8_t> takePixels(size_t bytes);
    void recycle(std::vector<uint8_t>&& pixels);
    void dropPixelsUnlike(size_t bytes); // at a frame's start: a spare buffer it will not take goes before its meshes are built
    void releaseOverBudget();            // after each frame
    bool releaseIdle();                  // the largest first, until within idleKeptBytes; whether anything went
    size_t bytes() const;
    TargetStats stats() const;

private:
    size_t budget_ = size_t(1) << 30;
    std::unique_ptr<ColorTarget> color_;
    std::unique_ptr<IdTarget> ids_;
    std::vector<uint8_t> spare_;
    uint64_t hits_ = 0, allocations_ = 0;
};

} // namespace trompe::gl
