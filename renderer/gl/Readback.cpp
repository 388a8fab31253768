#include "Readback.h"

#include "ColorConversion.h"
#include "ViewState.h"
#include "renderer/Outline.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace trompe::gl {

namespace {

// Frame::shaderResolve: resolve.frag reads the samples of the multisample texture and writes each
// pixel's output colour into the single-sample target, within `drawn` (the rest is cleared to the
// background before).
void resolveSamples(const Frame& f, const PixelRect& drawn, ProgramCache& programs) {
    const Output& output = f.scene.output;
    const bool srgb = output.colorSpace == ColorSpace::Srgb;
    float bg[4];
    for (int c = 0; c < 4; ++c) bg[c] = float(outputValue(output.background[c], ColorSpace::Linear));
    const std::array<float, 4> bgOut = backgroundLevels(output);
    const std::array<float, 256>& decoded = srgbLevelsDecoded();
    glBindTextureUnit(0, f.target->sampledColor.get());
    glBindFramebuffer(GL_FRAMEBUFFER, f.target->resolved.get());
    glViewport(0, 0, output.width, output.height);
    glEnable(GL_SCISSOR_TEST);
    glScissor(drawn.x0, drawn.y0, drawn.x1 - drawn.x0, drawn.y1 - drawn.y0);
    glDisable(GL_CULL_FACE);
    glDisable(GL_MULTISAMPLE);
    glBindVertexArray(f.target->noVertices.get());
    // sRGB in two steps: every pixel, the edges marked (depth 1, written for every pixel: no
    // clear); then the edges alone, behind the depth test (the triangle at depth 0 passes LESS
    // where the mark is 1).
    const std::vector<int> steps = srgb ? std::vector<int>{1, 2} : std::vector<int>{0};
    for (int step : steps) {
        // (The uniforms are set per frame: a program serves every frame of its kind.)
        const ShaderProgram& p = programs.get(resolveFeatures(srgb, output.bitDepth == 16, step));
        GLuint id = p.program.get();
        glUseProgram(id);
        glProgramUniform4fv(id, p.background, 1, bg);
        glProgramUniform4fv(id, p.backgroundOut, 1, bgOut.data());
        if (p.decode >= 0) glProgramUniform1fv(id, p.decode, 256, decoded.data()); // 8 bits: a table of the levels'; 16: the curve
        glProgramUniform1i(id, p.samples, 0);
        if (step == 0) {
            glDisable(GL_DEPTH_TEST);
        } else {
            glEnable(GL_DEPTH_TEST);
            glDepthFunc(step == 1 ? GL_ALWAYS : GL_LESS);
            glDepthMask(step == 1 ? GL_TRUE : GL_FALSE);
        }
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_SCISSOR_TEST);
    glBindVertexArray(0);
    glBindTextureUnit(0, 0);
}

// Frame::composited: composite.frag resolves the premultiplied samples of the whole frame into the
// single-sample target, at the output's depth and colour space.
void compositeSamples(const Frame& f, ProgramCache& programs) {
    const Output& output = f.scene.output;
    float bg[4];
    for (int c = 0; c < 4; ++c) bg[c] = float(outputValue(output.background[c], ColorSpace::Linear));
    glBindTextureUnit(0, f.target->sampledColor.get());
    glBindFramebuffer(GL_FRAMEBUFFER, f.target->resolved.get());
    glViewport(0, 0, output.width, output.height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_MULTISAMPLE);
    glBindVertexArray(f.target->noVertices.get());
    const ShaderProgram& p = programs.get(compositeFeatures(f.msaa, output.colorSpace == ColorSpace::Srgb, output.bitDepth == 16));
    glUseProgram(p.program.get());
    glProgramUniform4fv(p.program.get(), p.background, 1, bg);
    glProgramUniform1i(p.program.get(), p.samples, 0);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glBindTextureUnit(0, 0);
}

// glReadPixels gives the bottom row first; PNG row 0 is the top. Read in strips of about 1 MiB:
// one buffer that big stays in the heap, where a whole frame's would be fresh pages (mmap) to
// fault in on every render.
template <class Texel, class Convert> void readRowsInStrips(int width, int height, GLenum type, const Convert& convert) {
    const size_t rowPixels = size_t(width);
    const int stripRows = int(std::clamp<size_t>((size_t(1) << 20) / (rowPixels * 4 * sizeof(Texel)), 1, size_t(height)));
    std::vector<Texel> strip(size_t(stripRows) * rowPixels * 4);
    for (int y0 = 0; y0 < height; y0 += stripRows) {
        const int rows = std::min(stripRows, height - y0);
        glReadPixels(0, y0, width, rows, GL_RGBA, type, strip.data());
        for (int r = 0; r < rows; ++r) convert(strip.data() + size_t(r) * rowPixels * 4, height - 1 - (y0 + r));
    }
}

// A 16-bit frame (format 1.2's bit_depth 16) into `image`: big-endian samples in the output's
// channels, the background painted where a transparent one-sample frame has no coverage.
void readShortRows(const Frame& f, Image& image) {
    const Output& output = f.scene.output;
    uint16_t background[4];
    for (int c = 0; c < 4; ++c) background[c] = outputLevel(output.background[c], c < 3 ? output.colorSpace : ColorSpace::Linear, 16);
    const uint16_t* paint = f.coverageAlpha ? background : nullptr;
    if (image.channels == 4 && f.packInvert) {
        // Top row first, straight into the image, then to big-endian in place.
        glPixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
        glReadPixels(0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_SHORT, image.pixels.data());
        glPixelStorei(GL_PACK_INVERT_MESA, GL_FALSE);
        shortsToBigEndian(image.pixels.data(), size_t(image.width) * image.height, paint);
        return;
    }
    const size_t rowBytes = size_t(image.width) * image.pixelBytes();
    readRowsInStrips<uint16_t>(image.width, image.height, GL_UNSIGNED_SHORT, [&](const uint16_t* row, int y) {
        convertShortRow(row, size_t(image.width), image.channels, paint, image.pixels.data() + size_t(y) * rowBytes);
    });
}

} // namespace

Image readColor(const Frame& f, const PixelRect& drawn, ProgramCache& programs, std::vector<uint8_t> storage) {
    const Output& output = f.scene.output;
    const int width = output.width, height = output.height;
    GLuint readFrom = f.fbo;
    if (f.composited) {
        compositeSamples(f, programs);
        readFrom = f.target->resolved.get();
    } else if (f.msaa) {
        // The resolve reads the pixels objects can reach (FramePlan::drawn); the others are the
        // background, cleared (S1: 25 % of the frame read).
        const GLuint resolved = f.target->resolved.get();
        const bool whole = drawn.x0 == 0 && drawn.y0 == 0 && drawn.x1 == width && drawn.y1 == height;
        if (!whole) {
            // An opaque background where the blit resolves (the scene pass cleared to its levels),
            // or the background resolve.frag writes.
            std::array<float, 4> clear = backgroundLevels(output);
            if (!f.shaderResolve) clear[3] = 1.0f;
            glClearNamedFramebufferfv(resolved, GL_COLOR, 0, clear.data());
        }
        if (!drawn.empty() && f.shaderResolve) resolveSamples(f, drawn, programs);
        if (!drawn.empty() && !f.shaderResolve)
            glBlitNamedFramebuffer(f.fbo, resolved, drawn.x0, drawn.y0, drawn.x1, drawn.y1, drawn.x0, drawn.y0, drawn.x1, drawn.y1, GL_COLOR_BUFFER_BIT,
                                   GL_NEAREST);
        readFrom = resolved;
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, readFrom);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    Image image;
    image.width = width;
    image.height = height;
    image.channels = output.channels;
    image.bitDepth = output.bitDepth;
    image.pixels = std::move(storage);
    image.pixels.resize(size_t(width) * height * image.pixelBytes());
    if (output.bitDepth == 16) {
        readShortRows(f, image);
        return image;
    }
    const size_t rowPixels = size_t(width);
    // Where nothing covers a transparent one-sample frame (Frame::coverageAlpha): the background,
    // its colour in the output's colour space, its alpha as it is.
    uint8_t background[4];
    for (int c = 0; c < 4; ++c) background[c] = outputLevel(output.background[c], c < 3 ? output.colorSpace : ColorSpace::Linear);
    if (output.channels == 4 && f.packInvert) {
        // The driver writes the rows top first, straight into the image: no strip, no copy.
        glPixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
        glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
        glPixelStorei(GL_PACK_INVERT_MESA, GL_FALSE);
        if (f.coverageAlpha) convertCoverageByteRow(image.pixels.data(), rowPixels * size_t(height), 4, background, image.pixels.data()); // in place
        return image;
    }
    readRowsInStrips<uint8_t>(width, height, GL_UNSIGNED_BYTE, [&](const uint8_t* row, int y) {
        uint8_t* dst = image.pixels.data() + size_t(y) * rowPixels * output.channels;
        if (f.coverageAlpha)
            convertCoverageByteRow(row, rowPixels, output.channels, background, dst);
        else
            convertByteRow(row, rowPixels, output.channels, dst);
    });
    return image;
}

void paintOutlines(const Scene& scene, const FramePlan& plan, const PixelIds& ids, const std::vector<int>& outlineWidthOf, Image& image) {
    const Output& output = scene.output;
    std::vector<int32_t> painted = toonOutline(output.width, output.height, ids.viewDepth, ids.object, outlineWidthOf);
    for (size_t i = 0; i < painted.size(); ++i) {
        if (!painted[i]) continue;
        const Vec3& c = scene.materialOf(scene.objects[plan.objects[size_t(painted[i] - 1)].index]).toon.outline;
        uint8_t* dst = image.pixels.data() + i * image.pixelBytes();
        for (size_t k = 0; k < size_t(output.channels); ++k) {
            const uint16_t level = k < 3 ? outputLevel(c[k], output.colorSpace, image.bitDepth) : uint16_t(image.bitDepth == 16 ? 65535 : 255);
            if (image.bitDepth == 16)
                dst[2 * k] = uint8_t(level >> 8), dst[2 * k + 1] = uint8_t(level);
            else
                dst[k] = uint8_t(level);
        }
    }
}

void resolvePass(ViewState& view) {
    const Output& output = view.frame.scene.output;
    if (!output.wants(trompe::Buffer::Color)) return;
    view.color = readColor(view.frame, view.resolved, view.programs,
                           view.targets.takePixels(size_t(output.width) * output.height * output.channels * (output.bitDepth / 8)));
}

void outlinePass(ViewState& view) {
    if (!view.outlines) return;
    const Output& output = view.frame.scene.output;
    view.ids.flip(output.width, output.height);
    paintOutlines(view.frame.scene, view.plan, view.ids, view.outlineWidthOf, view.color);
}

} // namespace trompe::gl
