#include "RenderTargets.h"

namespace trompe::gl {

ColorTarget* RenderTargets::color(int width, int height, int samples, GLenum format) {
    if (color_ && color_->width == width && color_->height == height && color_->samples == samples && color_->format == format) return color_.get();
    color_.reset(); // free the old one first: both at once may not fit
    auto t = std::make_unique<ColorTarget>();
    t->width = width, t->height = height, t->samples = samples, t->format = format;
    const bool msaa = samples > 1;
    t->fbo = createFramebuffer();
    t->color = createRenderbuffer(), t->depth = createRenderbuffer();
    glNamedRenderbufferStorageMultisample(t->color.get(), msaa ? samples : 0, format, width, height);
    glNamedRenderbufferStorageMultisample(t->depth.get(), msaa ? samples : 0, GL_DEPTH_COMPONENT32F, width, height);
    glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->color.get());
    glNamedFramebufferRenderbuffer(t->fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->depth.get());
    if (msaa) {
        t->resolved = createFramebuffer();
        t->resolvedColor = createRenderbuffer();
        glNamedRenderbufferStorage(t->resolvedColor.get(), format, width, height);
        glNamedFramebufferRenderbuffer(t->resolved.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->resolvedColor.get());
    }
    if (glGetError() == GL_OUT_OF_MEMORY || glCheckNamedFramebufferStatus(t->fbo.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE ||
        (msaa && glCheckNamedFramebufferStatus(t->resolved.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE))
        return nullptr;
    color_ = std::move(t);
    return color_.get();
}

IdTarget& RenderTargets::ids(int width, int height, bool normals) {
    if (!ids_ || ids_->width != width || ids_->height != height || (normals && !ids_->normals)) {
        ids_.reset();
        auto t = std::make_unique<IdTarget>();
        t->width = width, t->height = height, t->normals = normals;
        t->fbo = createFramebuffer();
        t->depthColor = createRenderbuffer(), t->idColor = createRenderbuffer(), t->depth = createRenderbuffer();
        glNamedRenderbufferStorage(t->depthColor.get(), GL_R32F, width, height);
        glNamedRenderbufferStorage(t->idColor.get(), GL_R32I, width, height);
        glNamedRenderbufferStorage(t->depth.get(), GL_DEPTH_COMPONENT32F, width, height);
        glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->depthColor.get());
        glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, t->idColor.get());
        glNamedFramebufferRenderbuffer(t->fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->depth.get());
        if (normals) {
            t->normalColor = createRenderbuffer();
            glNamedRenderbufferStorage(t->normalColor.get(), GL_RGBA16, width, height);
            glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT2, GL_RENDERBUFFER, t->normalColor.get());
        }
        ids_ = std::move(t);
    }
    return *ids_;
}

void RenderTargets::releaseLargeColor() {
    if (color_ && color_->bytes() > keptBytes) color_.reset();
}

void RenderTargets::releaseLargeIds() {
    if (ids_ && ids_->bytes() > keptBytes) ids_.reset();
}

} // namespace trompe::gl
