// The OpenGL 4.5 implementation of Renderer, on an EGL context it owns (Mesa llvmpipe in production).
// A frame is a list of stages, each in renderer/gl/: meshes and plans, the colour target
// (RenderTargets), the upload (Frame: each object's texturing and GPU mesh, its textures), then
// per view its passes, listed in gl/ViewState.h: opaque (ScenePass), ids (IdPass), resolve and
// outline (Readback, ColorConversion). Programs come from a cache keyed by their typed feature
// set (ProgramCache, ShaderFeatures).
#pragma once

#include "EglContext.h"
#include "Renderer.h"
#include "gl/ProgramCache.h"
#include "gl/RenderCache.h"
#include "gl/RenderTargets.h"

#include <memory>
#include <string>

namespace trompe {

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
    // The MSAA resolve reads only the pixels objects can reach (FramePlan::drawn), the rest cleared
    // to the background; on by default, off for the test that proves it changes nothing.
    void setResolveDrawnOnly(bool on) { resolveDrawnOnly_ = on; }

    // Meshes (tessellated or inline, and their GPU buffers) and textures (decoded and uploaded)
    // are kept across renders, found by their full content (never by a digest alone), within a
    // budget in bytes, least recently used out after each frame. 0 keeps nothing.
    void setCacheBudget(size_t bytes);
    using CacheStats = gl::CacheStats;
    // The framebuffers and the readback buffer of the last frame, kept for the next of the same
    // size within a budget (default 1 GiB; gl/RenderTargets.h). An image given back by recycle,
    // once encoded, is the next frame's readback buffer: a large frame's pages are not faulted in
    // anew. releaseIdle frees what is above 32 MiB (the worker calls it after 1 s idle).
    void setTargetBudget(size_t bytes) { targets_.setBudget(bytes); }
    void recycle(Image&& image) override;
    bool releaseIdle();
    gl::TargetStats targetStats() const { return targets_.stats(); }
    CacheStats cacheStats() const { return cache_.statsNow(); }
    size_t programCount() const { return programs_.size(); } // programs compiled so far

private:
    EglContext context_; // first: the GL objects below are deleted while it is current
    gl::ProgramCache programs_;
    gl::RenderTargets targets_;
    std::unique_ptr<gl::ColorTarget> idleTarget_; // releaseIdle's 1×1 framebuffer
    gl::RenderCache cache_;
    bool autoCull_ = true;
    bool resolveDrawnOnly_ = true;
};

} // namespace trompe
