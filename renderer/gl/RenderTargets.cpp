#include "RenderTargets.h"

#include <algorithm>

namespace trompe::gl {

ColorTarget* RenderTargets::color(int width, int height, int samples, bool sampled, bool deep, bool composited) {
    sampled = (sampled && samples > 1) || composited;
    if (color_ && color_->width == width && color_->height == height && color_->samples == samples && color_->sampled == sampled && color_->deep == deep &&
        color_->composited == composited) {
        ++hits_;
        return color_.get();
    }
    color_.reset(); // free the old one first: both at once may not fit
    ++allocations_;
    auto t = std::make_unique<ColorTarget>();
    t->width = width, t->height = height, t->samples = samples, t->sampled = sampled, t->deep = deep, t->composited = composited;
    const bool msaa = samples > 1;
    const GLenum format = deep ? GL_RGBA16 : GL_RGBA8;
    // Composited samples are linear and premultiplied, in floats: unpremultiplying divides by the
    // alpha, and 16-bit levels of a layer over a transparent background at alpha 10⁻³ put the
    // colour 136 levels off (differential seed 170).
    const GLenum sampleFormat = composited ? GL_RGBA32F : format;
    t->fbo = createFramebuffer();
    t->depth = createRenderbuffer();
    if (sampled) {
        GLuint texture = 0;
        glCreateTextures(msaa ? GL_TEXTURE_2D_MULTISAMPLE : GL_TEXTURE_2D, 1, &texture);
        t->sampledColor = Texture(texture);
        // Fixed sample locations: the depth renderbuffer beside it has them.
        if (msaa)
            glTextureStorage2DMultisample(texture, samples, sampleFormat, width, height, GL_TRUE);
        else
            glTextureStorage2D(texture, 1, sampleFormat, width, height);
        glNamedFramebufferTexture(t->fbo.get(), GL_COLOR_ATTACHMENT0, texture, 0);
        t->noVertices = createVertexArray();
    } else {
        t->color = createRenderbuffer();
        glNamedRenderbufferStorageMultisample(t->color.get(), msaa ? samples : 0, format, width, height);
        glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->color.get());
    }
    glNamedRenderbufferStorageMultisample(t->depth.get(), msaa ? samples : 0, GL_DEPTH_COMPONENT32F, width, height);
    glNamedFramebufferRenderbuffer(t->fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->depth.get());
    if (msaa || composited) {
        t->resolved = createFramebuffer();
        t->resolvedColor = createRenderbuffer();
        glNamedRenderbufferStorage(t->resolvedColor.get(), format, width, height);
        glNamedFramebufferRenderbuffer(t->resolved.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->resolvedColor.get());
        if (sampled && !composited) {
            t->resolvedDepth = createRenderbuffer();
            glNamedRenderbufferStorage(t->resolvedDepth.get(), GL_DEPTH_COMPONENT32F, width, height);
            glNamedFramebufferRenderbuffer(t->resolved.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->resolvedDepth.get());
        }
    }
    if (glGetError() == GL_OUT_OF_MEMORY || glCheckNamedFramebufferStatus(t->fbo.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE ||
        (t->resolved && glCheckNamedFramebufferStatus(t->resolved.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE))
        return nullptr;
    color_ = std::move(t);
    return color_.get();
}

IdTarget& RenderTargets::ids(int width, int height, bool normals, bool uv) {
    if (ids_ && ids_->width == width && ids_->height == height && (ids_->normals || !normals) && (ids_->uv || !uv)) {
        ++hits_;
    } else {
        ids_.reset();
        ++allocations_;
        auto t = std::make_unique<IdTarget>();
        t->width = width, t->height = height, t->normals = normals, t->uv = uv;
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
        if (uv) {
            t->uvColor = createRenderbuffer();
            glNamedRenderbufferStorage(t->uvColor.get(), GL_RGBA16, width, height);
            glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT3, GL_RENDERBUFFER, t->uvColor.get());
        }
        ids_ = std::move(t);
    }
    return *ids_;
}

void RenderTargets::releaseLargeIds() {
    if (ids_ && ids_->bytes() > std::min(largeIdBytes, budget_)) ids_.reset();
}

std::vector<uint8_t> RenderTargets::takePixels(size_t bytes) {
    dropPixelsUnlike(bytes); // not a far bigger one held for a small frame
    std::vector<uint8_t> pixels = std::move(spare_);
    std::vector<uint8_t>().swap(spare_);
    // Of the same size, it is given as it is: readColor writes every byte (zeroing 64 MiB first
    // cost a 4096² readback 5-7 ms); of another, its contents go.
    if (pixels.size() != bytes) pixels.clear();
    return pixels;
}

void RenderTargets::dropPixelsUnlike(size_t bytes) {
    if (!(spare_.capacity() >= bytes && spare_.capacity() <= 2 * bytes + (size_t(1) << 20))) std::vector<uint8_t>().swap(spare_);
}

void RenderTargets::recycle(std::vector<uint8_t>&& pixels) {
    if (pixels.capacity() > spare_.capacity()) spare_ = std::move(pixels);
    std::vector<uint8_t>().swap(pixels);
}

void RenderTargets::releaseOverBudget() {
    // The spare buffer goes first, then the id target, then the colour target.
    if (bytes() > budget_) std::vector<uint8_t>().swap(spare_);
    if (bytes() > budget_) ids_.reset();
    if (bytes() > budget_) color_.reset();
}

bool RenderTargets::releaseIdle() {
    // The largest first, until what is kept is within idleKeptBytes.
    bool released = false;
    while (bytes() > idleKeptBytes) {
        size_t spare = spare_.capacity(), ids = ids_ ? ids_->bytes() : 0, color = color_ ? color_->bytes() : 0;
        if (spare >= ids && spare >= color)
            std::vector<uint8_t>().swap(spare_);
        else if (ids >= color)
            ids_.reset();
        else
            color_.reset();
        released = true;
    }
    return released;
}

size_t RenderTargets::bytes() const {
    return (color_ ? color_->bytes() : 0) + (ids_ ? ids_->bytes() : 0) + spare_.capacity();
}

TargetStats RenderTargets::stats() const {
    return {hits_, allocations_, bytes(), budget_};
}

} // namespace trompe::gl
