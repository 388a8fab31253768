// RAII, move-only handles for GL objects, and the one place that includes the GL headers.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#ifndef GL_PACK_INVERT_MESA // GL_MESA_pack_invert, not in the core profile's header
#define GL_PACK_INVERT_MESA 0x8758
#endif

#include <utility>

namespace trompe::gl {

// A GL name with its deleter: copy deleted, move empties the source, destroyed in the destructor.
template <void (*Delete)(GLuint)> class Handle {
public:
    Handle() = default;
    explicit Handle(GLuint name) : name_(name) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& other) noexcept : name_(std::exchange(other.name_, 0)) {}
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) {
            reset();
            name_ = std::exchange(other.name_, 0);
        }
        return *this;
    }
    ~Handle() { reset(); }

    GLuint get() const { return name_; }
    explicit operator bool() const { return name_ != 0; }
    void reset() {
        if (name_) Delete(name_);
        name_ = 0;
    }

private:
    GLuint name_ = 0;
};

namespace detail {
inline void deleteBuffer(GLuint n) {
    glDeleteBuffers(1, &n);
}
inline void deleteVertexArray(GLuint n) {
    glDeleteVertexArrays(1, &n);
}
inline void deleteFramebuffer(GLuint n) {
    glDeleteFramebuffers(1, &n);
}
inline void deleteRenderbuffer(GLuint n) {
    glDeleteRenderbuffers(1, &n);
}
inline void deleteTexture(GLuint n) {
    glDeleteTextures(1, &n);
}
inline void deleteShader(GLuint n) {
    glDeleteShader(n);
}
inline void deleteProgram(GLuint n) {
    glDeleteProgram(n);
}
} // namespace detail

using Buffer = Handle<detail::deleteBuffer>;
using VertexArray = Handle<detail::deleteVertexArray>;
using Framebuffer = Handle<detail::deleteFramebuffer>;
using Renderbuffer = Handle<detail::deleteRenderbuffer>;
using Texture = Handle<detail::deleteTexture>;
using Shader = Handle<detail::deleteShader>;
using Program = Handle<detail::deleteProgram>;

inline Buffer createBuffer() {
    GLuint n = 0;
    glCreateBuffers(1, &n);
    return Buffer(n);
}
inline VertexArray createVertexArray() {
    GLuint n = 0;
    glCreateVertexArrays(1, &n);
    return VertexArray(n);
}
inline Framebuffer createFramebuffer() {
    GLuint n = 0;
    glCreateFramebuffers(1, &n);
    return Framebuffer(n);
}
inline Renderbuffer createRenderbuffer() {
    GLuint n = 0;
    glCreateRenderbuffers(1, &n);
    return Renderbuffer(n);
}

} // namespace trompe::gl
