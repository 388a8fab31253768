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

class GlRenderer final : public Renderer {
public:
    GlRenderer(); // creates the context on the calling thread; throws std::runtime_error without GL
    ~GlRenderer() override;

    RenderResult render(const Scene& scene) override;
    std::string description() const override;

    // Back faces of closed meshes culled where no pixel can change (PlannedObject::autoCull); on by
    // default, off for the test that proves it changes nothing.
    void setAutoCull(bool on) { autoCull_ = on; }

    struct Program; // a linked program with its uniform locations
    struct Target;  // the frame's framebuffers: colour and depth, and the MSAA resolve

private:
    const Program& program(const std::string& defines, bool objectDepth = false);
    Target* target(int width, int height, int samples, unsigned format);

    EglContext context_;
    std::map<std::string, std::unique_ptr<Program>> programs_; // per-context program cache
    // The last frame's target, kept for the next frame of the same size and format (a worker's
    // frames mostly are): allocating and zeroing renderbuffers costs more than drawing small scenes.
    std::unique_ptr<Target> target_;
    bool autoCull_ = true;
};

} // namespace trompe
