#include "IdPass.h"

#include "ScenePass.h"
#include "ViewState.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>

namespace trompe::gl {

PixelIds readPixelIds(GLuint fbo, GLenum first, bool normals, int width, int height, bool uv) {
    const size_t pixels = size_t(width) * height;
    PixelIds ids;
    ids.viewDepth.resize(pixels);
    ids.object.resize(pixels);
    if (normals) ids.normal.resize(4 * pixels);
    if (uv) ids.uv.resize(4 * pixels);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    // As glReadPixels gives them, bottom row first: bufferImage reads the rows in the PNG's order,
    // and only outlines flip them (PixelIds::flip).
    auto read = [&](GLenum attachment, GLenum format, GLenum type, auto& out) {
        glNamedFramebufferReadBuffer(fbo, attachment);
        glReadPixels(0, 0, width, height, format, type, out.data());
    };
    read(first, GL_RED, GL_FLOAT, ids.viewDepth);
    read(first + 1, GL_RED_INTEGER, GL_INT, ids.object);
    if (normals) read(first + 2, GL_RGBA, GL_UNSIGNED_SHORT, ids.normal);
    if (uv) read(first + 3, GL_RGBA, GL_UNSIGNED_SHORT, ids.uv);
    ids.bottomFirst = true;
    return ids;
}

void PixelIds::flip(int width, int height) {
    if (!bottomFirst) return;
    auto flipRows = [&](auto& v, size_t perPixel) {
        if (v.empty()) return;
        const std::ptrdiff_t row = std::ptrdiff_t(size_t(width) * perPixel);
        for (int y = 0; y < height / 2; ++y) std::swap_ranges(v.begin() + y * row, v.begin() + (y + 1) * row, v.begin() + (height - 1 - y) * row);
    };
    flipRows(viewDepth, 1), flipRows(object, 1), flipRows(normal, 4), flipRows(uv, 4);
    bottomFirst = false;
}

PixelIds drawPixelIds(const Frame& f, const FramePlan& plan, ProgramCache& programs, RenderTargets& targets, bool normals, bool uv, GLuint instances) {
    const int width = f.scene.output.width, height = f.scene.output.height;
    if (plan.drawNothing) {
        const size_t pixels = size_t(width) * height;
        PixelIds ids;
        ids.viewDepth.assign(pixels, 0.0f);
        ids.object.assign(pixels, 0);
        if (normals) ids.normal.assign(4 * pixels, 0);
        if (uv) ids.uv.assign(4 * pixels, 0);
        return ids;
    }
    const Framebuffer& idFbo = targets.ids(width, height, normals, uv).fbo;
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, normals ? GLenum(GL_COLOR_ATTACHMENT2) : GLenum(GL_NONE), GL_COLOR_ATTACHMENT3};
    glNamedFramebufferDrawBuffers(idFbo.get(), uv ? 4 : normals ? 3 : 2, buffers);
    glBindFramebuffer(GL_FRAMEBUFFER, idFbo.get());
    glViewport(0, 0, width, height);
    const GLint background[] = {0, 0, 0, 0};
    glClearBufferiv(GL_COLOR, 1, background);
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glClearBufferfi(GL_DEPTH_STENCIL, 0, 0.0f, 0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    glDisable(GL_MULTISAMPLE);
    glm::mat4 viewProjectionF(plan.projection * plan.viewRotation);
    glm::mat3 viewRotationF(glm::dmat3(plan.viewRotation));
    for (size_t k = 0; k < plan.objects.size();) {
        const PlannedObject& o = plan.objects[k];
        const Material& material = *f.resolved.objects[o.index].material;
        if (material.alphaMode == AlphaMode::Blend) { // the ids say what is opaque
            ++k;
            continue;
        }
        const InstanceRun run = f.instanceRun(plan, k, instances, false);
        k += run.count;
        // Flat objects give their face normal; the de-indexed layout they are uploaded in carries it.
        bool face = normals && f.resolved.objects[o.index].shading == ShadingMode::Flat;
        ShaderFeatures features = objectDepthFeatures(normals, face, uv ? &f.uvTexturing[o.index] : nullptr);
        const bool mask = material.alphaMode == AlphaMode::Mask;
        if (mask) addMask(features, f.texturingOf(o), material.combine, !o.mesh->colors.empty() && material.vertexColors == VertexColors::Multiply);
        features.flags.set(ShaderFlag::Instanced, run.instanced());
        const ShaderProgram& p = programs.get(features);
        GLuint id = p.program.get();
        glUseProgram(id);
        glProgramUniformMatrix4fv(id, p.viewProjection, 1, GL_FALSE, glm::value_ptr(viewProjectionF));
        if (p.viewDirection >= 0)
            glProgramUniform3f(id, p.viewDirection, float(plan.viewDirection.x), float(plan.viewDirection.y), float(plan.viewDirection.z));
        if (normals) {
            glm::mat3 normalMatrix(o.normalMatrix);
            if (!run.instanced()) glProgramUniformMatrix3fv(id, p.normalMatrix, 1, GL_FALSE, glm::value_ptr(normalMatrix));
            glProgramUniformMatrix3fv(id, p.viewRotation, 1, GL_FALSE, glm::value_ptr(viewRotationF));
        }
        glm::mat4 modelFromEye(o.modelFromEye);
        if (!run.instanced()) glProgramUniformMatrix4fv(id, p.modelFromEye, 1, GL_FALSE, glm::value_ptr(modelFromEye));
        glProgramUniform1i(id, p.object, GLint(o.first + 1)); // every instance is its object
        if (uv) setUvMapping(p, f.uvTexturing[o.index].mapping, *o.mesh);
        if (mask) {
            glProgramUniform1f(id, p.opacity, float(material.opacity));
            glProgramUniform1f(id, p.alphaCutoff, float(material.alphaCutoff));
            if (features.has(ShaderFlag::Textured)) {
                glBindTextureUnit(0, f.textures.at(*material.texture));
                setUvMapping(p, f.texturingOf(o).mapping, *o.mesh);
            }
        }
        draw(uv ? f.uvMeshOf(o) : f.gpuOf(o), f.cullOf(o), o.mirrored, run);
    }
    glBindVertexArray(0);
    PixelIds ids = readPixelIds(idFbo.get(), GL_COLOR_ATTACHMENT0, normals, width, height, uv);
    glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
    targets.releaseLargeIds();
    return ids;
}

Image bufferImage(trompe::Buffer buffer, const FramePlan& plan, const PixelIds& ids, int width, int height) {
    Image image;
    image.width = width;
    image.height = height;
    image.bitDepth = 16;
    image.channels = buffer == trompe::Buffer::Normal || buffer == trompe::Buffer::Uv ? 3 : 1;
    const size_t pixels = size_t(width) * height;
    image.pixels.resize(pixels * image.pixelBytes());
    auto level = [](double x) { return uint16_t(std::clamp(std::floor(65535.0 * x + 0.5), 0.0, 65535.0)); };
    uint8_t* out = image.pixels.data();
    auto put = [&out](uint16_t v) { *out++ = uint8_t(v >> 8), *out++ = uint8_t(v); };
    // The output is top row first; the ids may be bottom first.
    for (int y = 0; y < height; ++y) {
        const size_t row = size_t(ids.bottomFirst ? height - 1 - y : y) * size_t(width);
        for (size_t i = row; i < row + size_t(width); ++i) {
            const int32_t k = ids.object[i];
            switch (buffer) {
            case trompe::Buffer::Depth:
                put(k == 0 ? 65535 : level((double(ids.viewDepth[i]) - plan.near) / (plan.far - plan.near)));
                break;
            case trompe::Buffer::ObjectId:
                put(k == 0 ? 0 : uint16_t(plan.objects[size_t(k - 1)].index + 1));
                break;
            case trompe::Buffer::Normal:
            case trompe::Buffer::Uv: {
                const std::vector<uint16_t>& levels = buffer == trompe::Buffer::Normal ? ids.normal : ids.uv;
                for (int c = 0; c < 3; ++c) put(k == 0 ? 0 : levels[4 * i + size_t(c)]);
                break;
            }
            case trompe::Buffer::Color:
                break;
            }
        }
    }
    return image;
}

void idsPass(ViewState& view) {
    const Frame& f = view.frame;
    const int width = f.scene.output.width, height = f.scene.output.height;
    if (view.idsInColorPass) {
        view.ids = readPixelIds(f.fbo, GL_COLOR_ATTACHMENT1, view.normals, width, height);
        // Back to the colour alone, for the resolve pass and the next frame.
        for (GLenum a : {GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3}) glNamedFramebufferRenderbuffer(f.fbo, a, GL_RENDERBUFFER, 0);
        glNamedFramebufferDrawBuffer(f.fbo, GL_COLOR_ATTACHMENT0);
        glNamedFramebufferReadBuffer(f.fbo, GL_COLOR_ATTACHMENT0);
        view.targets.releaseLargeIds();
        return;
    }
    if (view.idsWanted) view.ids = drawPixelIds(f, view.plan, view.programs, view.targets, view.normals, view.uv, view.instances.get());
}

} // namespace trompe::gl
