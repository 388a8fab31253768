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

    struct Program; // a linked program with its uniform locations

private:
    const Program& program(const std::string& defines, bool objectDepth = false);

    EglContext context_;
    std::map<std::string, std::unique_ptr<Program>> programs_; // per-context program cache
};

} // namespace trompe
