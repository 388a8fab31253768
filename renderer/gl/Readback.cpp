#include "Readback.h"

#include "ColorConversion.h"
#include "renderer/Outline.h"

#include <algorithm>

namespace trompe::gl {

Image readColor(const Frame& f, size_t& nonFinitePixels, std::vector<uint8_t> storage) {
    const Output& output = f.scene.output;
    const int width = output.width, height = output.height;
    const bool eightBit = f.eightBit;
    GLuint readFrom = f.fbo;
    if (f.msaa) {
        glBlitNamedFramebuffer(f.fbo, f.target->resolved.get(), 0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        readFrom = f.target->resolved.get();
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, readFrom);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    Image image;
    image.width = width;
    image.height = height;
    image.channels = output.channels;
    image.pixels = std::move(storage);
    image.pixels.resize(size_t(width) * height * output.channels);
    const size_t rowPixels = size_t(width);
    // Where nothing covers a transparent one-sample frame (Frame::coverageAlpha): the background.
    uint8_t background[4];
    for (int c = 0; c < 4; ++c) background[c] = outputLevel(std::clamp(output.background[c], 0.0, 1.0), ColorSpace::Linear);
    if (eightBit && output.channels == 4 && f.packInvert) {
        // The driver writes the rows top first, straight into the image: no strip, no copy.
        glPixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
        glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
        glPixelStorei(GL_PACK_INVERT_MESA, GL_FALSE);
        if (f.coverageAlpha) convertCoverageByteRow(image.pixels.data(), rowPixels * size_t(height), 4, background, image.pixels.data()); // in place
        return image;
    }
    // glReadPixels gives the bottom row first; PNG row 0 is the top. Read in strips of about
    // 1 MiB: one buffer that big stays in the heap, where a whole frame's would be fresh pages
    // (mmap) to fault in on every render.
    const size_t texelBytes = eightBit ? 4 : 4 * sizeof(uint16_t);
    const int stripRows = int(std::clamp<size_t>((size_t(1) << 20) / (rowPixels * texelBytes), 1, size_t(height)));
    std::vector<uint8_t> strip(size_t(stripRows) * rowPixels * texelBytes);
    // Half floats are read as stored (no conversion in the driver), then converted by table.
    const HalfRowConverter convertHalfRow(output.channels, output.colorSpace, output.background);
    for (int y0 = 0; y0 < height; y0 += stripRows) {
        const int rows = std::min(stripRows, height - y0);
        glReadPixels(0, y0, width, rows, GL_RGBA, eightBit ? GL_UNSIGNED_BYTE : GL_HALF_FLOAT, strip.data());
        for (int r = 0; r < rows; ++r) {
            uint8_t* dst = image.pixels.data() + size_t(height - 1 - (y0 + r)) * rowPixels * output.channels;
            if (eightBit && f.coverageAlpha)
                convertCoverageByteRow(strip.data() + size_t(r) * rowPixels * 4, rowPixels, output.channels, background, dst);
            else if (eightBit)
                convertByteRow(strip.data() + size_t(r) * rowPixels * 4, rowPixels, output.channels, dst);
            else
                nonFinitePixels += convertHalfRow(reinterpret_cast<const uint16_t*>(strip.data()) + size_t(r) * rowPixels * 4, rowPixels, dst);
        }
    }
    return image;
}

void paintOutlines(const Scene& scene, const FramePlan& plan, const PixelIds& ids, const std::vector<int>& outlineWidthOf, Image& image) {
    const Output& output = scene.output;
    std::vector<int32_t> painted = toonOutline(output.width, output.height, ids.viewDepth, ids.object, outlineWidthOf);
    for (size_t i = 0; i < painted.size(); ++i) {
        if (!painted[i]) continue;
        const Vec3& c = scene.materialOf(scene.objects[plan.objects[size_t(painted[i] - 1)].index]).toon.outline;
        uint8_t* dst = image.pixels.data() + i * output.channels;
        for (int k = 0; k < 3; ++k) dst[k] = outputLevel(c[k], output.colorSpace);
        if (output.channels == 4) dst[3] = 255;
    }
}

} // namespace trompe::gl
