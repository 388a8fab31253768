// The OpenGL 4.5 implementation of Renderer, on an EGL context it owns (Mesa llvmpipe in production).
#pragma once

#include "EglContext.h"
#include "Gl.h"
#include "Renderer.h"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace trompe {

struct FramePlan;

class GlRenderer final : public Renderer {
public:
    GlRenderer(); // creates the context on the calling thread; throws std::runtime_error without GL
    ~GlRenderer() override;

    RenderResult render(const Scene& scene) override;
    std::string description() const override;
    const std::string& glVersion() const { return context_.version(); } // GL_VERSION, Mesa's version in it

    // Back faces of closed meshes culled where no pixel can change (PlannedObject::autoCull); on by
    // default, off for the test that proves it changes nothing.
    void setAutoCull(bool on) { autoCull_ = on; }

    // Meshes (tessellated or inline, and their GPU buffers) and textures (decoded and uploaded)
    // are kept across renders, found by their full content (never by a digest alone), within a
    // budget in bytes, least recently used out after each frame. 0 keeps nothing.
    void setCacheBudget(size_t bytes);
    struct CacheStats {
        uint64_t meshHits = 0, meshMisses = 0, textureHits = 0, textureMisses = 0, evictions = 0;
        size_t bytes = 0, budget = 0;
    };
    CacheStats cacheStats() const;
    size_t programCount() const { return programs_.size(); } // programs compiled so far

    struct Program;  // a linked program with its uniform locations
    struct Target;   // the frame's framebuffers: colour and depth, and the MSAA resolve
    struct Frame;    // what one render's views share: GPU meshes and textures
    struct PixelIds; // the single-sample pass's depth, object and normal per pixel
    struct IdTarget; // its framebuffer

private:
    // The stages of one view, on a Frame prepared once per render.
    // With `extras`, the colour pass also writes the pixel ids into them (single-sample frames).
    void drawColor(const Frame& frame, const FramePlan& plan, IdTarget* extras = nullptr, bool extraNormals = false);
    PixelIds drawPixelIds(const Frame& frame, const FramePlan& plan, bool normals);
    IdTarget& idTarget(int width, int height, bool normals);
    PixelIds readPixelIds(unsigned fbo, unsigned firstAttachment, bool normals, int width, int height);
    void releaseLargeIdTarget();
    Image readColor(const Frame& frame, RenderResult& result);
    static void paintOutlines(const Scene& scene, const FramePlan& plan, const PixelIds& ids, const std::vector<int>& outlineWidthOf, Image& image);
    static Image bufferImage(Buffer buffer, const FramePlan& plan, const PixelIds& ids, int width, int height);

    const Program& program(const std::string& defines, bool objectDepth = false);
    Target* target(int width, int height, int samples, unsigned format);

    EglContext context_;
    std::map<std::string, std::unique_ptr<Program>> programs_; // per-context program cache
    // The last frame's target, kept for the next frame of the same size and format (a worker's
    // frames mostly are): allocating and zeroing renderbuffers costs more than drawing small scenes.
    std::unique_ptr<Target> target_;
    std::unique_ptr<IdTarget> idTarget_; // the single-sample pass's, kept likewise
    bool autoCull_ = true;
    struct Caches;
    std::unique_ptr<Caches> caches_;
};

} // namespace trompe
