// One EGL display and desktop GL 4.5 core context, current on the thread that created it, for its life.
#pragma once

#include <EGL/egl.h>

#include <string>
#include <thread>

namespace trompe {

class EglContext {
public:
    // Prefers EGL_EXT_platform_device with Mesa's software device, falls back to
    // EGL_MESA_platform_surfaceless. Throws std::runtime_error when neither gives a context.
    EglContext();
    ~EglContext();
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;

    const std::string& renderer() const { return renderer_; }
    const std::string& version() const { return version_; } // GL_VERSION
    const std::string& platform() const { return platform_; }
    // GL_MESA_pack_invert: glReadPixels can give the top row first (llvmpipe has it).
    bool packInvert() const { return packInvert_; }
    // GL is only ever called on the thread that owns the context.
    bool onOwningThread() const { return std::this_thread::get_id() == owner_; }

private:
    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    std::string renderer_;
    std::string version_;
    std::string platform_;
    bool packInvert_ = false;
    std::thread::id owner_;
};

} // namespace trompe
