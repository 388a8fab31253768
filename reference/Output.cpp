#include "Output.h"
#include "Lighting.h"
#include "Texturing.h"
#include "Ties.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <utility>

namespace trompe::reference {

using glm::dvec3;
using glm::dvec4;

// The output rule's quantisation: clamp, encode, ⌊m·c + ½⌋ with m = 255 or 65535 by bit_depth.
void quantise(const Scene& scene, const dvec4& color, bool normalsMode, uint16_t* out) {
    const double m = scene.output.bitDepth == 16 ? 65535 : 255;
    for (int k = 0; k < 3; ++k) {
        double v = std::clamp(color[k], 0.0, 1.0);
        if (scene.output.colorSpace == ColorSpace::Srgb && !normalsMode) v = srgbEncode(v);
        out[k] = uint16_t(std::floor(m * v + 0.5));
    }
    if (scene.output.channels == 4) out[3] = uint16_t(std::floor(m * std::clamp(color[3], 0.0, 1.0) + 0.5));
}

void storePixel(Image& image, size_t pixel, const uint16_t* q) {
    uint8_t* out = image.pixels.data() + pixel * image.pixelBytes();
    for (int k = 0; k < image.channels; ++k) {
        if (image.bitDepth == 8) *out++ = uint8_t(q[k]);
        if (image.bitDepth == 16) *out++ = uint8_t(q[k] >> 8), *out++ = uint8_t(q[k]);
    }
}

namespace {

// A result of the scene's size with every buffer allocated, the background's values in place.
Result emptyResult(const Scene& scene, const Tracer& tracer) {
    const int W = scene.output.width, H = scene.output.height;
    const size_t pixels = size_t(W) * H;
    Result result;
    result.image.width = W;
    result.image.height = H;
    result.image.channels = scene.output.channels;
    result.image.bitDepth = scene.output.bitDepth;
    result.image.pixels.resize(pixels * result.image.pixelBytes());
    result.linear.resize(pixels * 4);
    result.triangle.assign(pixels, -1);
    result.viewDepth.assign(pixels, 0.0);
    result.object.assign(pixels, -1);
    if (tracer.frame.instanced) result.instance.assign(pixels, -1);
    result.normal.assign(pixels * 3, 0.0);
    if (scene.output.wants(Buffer::Uv)) result.uv.assign(pixels * 2, 0.0);
    result.near = tracer.frame.near, result.far = tracer.frame.far;
    result.outline.assign(pixels, false);
    result.low.resize(pixels * size_t(scene.output.channels));
    result.high.resize(pixels * size_t(scene.output.channels));
    result.tie.assign(pixels, false);
    result.shadowed.assign(pixels, 0);
    if (tracer.transparency.blends()) result.layers.assign(pixels, 0);
    return result;
}

// The centre's sample into the per-pixel buffers (the normal buffer's normal in view space).
void recordCentre(Result& result, size_t pixel, const Sample& s, const RayCamera& cam) {
    for (int k = 0; k < 4; ++k) result.linear[4 * pixel + k] = s.color[k];
    if (!result.layers.empty()) result.layers[pixel] = s.layers;
    if (s.object < 0) return;
    result.viewDepth[pixel] = s.depth;
    result.object[pixel] = s.object;
    if (!result.instance.empty()) result.instance[pixel] = s.instance;
    result.triangle[pixel] = s.triangle;
    dvec3 view(glm::dot(s.normal, cam.right), glm::dot(s.normal, cam.up), -glm::dot(s.normal, cam.forward));
    std::copy_n(&glm::normalize(view)[0], 3, result.normal.data() + 3 * pixel);
    if (!result.uv.empty()) result.uv[2 * pixel] = s.uv.x, result.uv[2 * pixel + 1] = s.uv.y;
}

// The Conformance rule's "any point within 0.02 pixel of the centre": the range of the quantised
// values at the centre (already in low and high) and four points at that distance. Returns whether
// another object, or another surface of this one (a fold's silhouette: a depth jump), lies there.
bool widenToJitter(const Scene& scene, const Tracer& tracer, int i, int j, double jitter, const Sample& centre, uint16_t* low, uint16_t* high) {
    bool uncertain = false;
    for (auto [dx, dy] : {std::pair{jitter, 0.0}, {-jitter, 0.0}, {0.0, jitter}, {0.0, -jitter}}) {
        Sample s = tracer.sample(i, j, dx, dy);
        if (s.object != centre.object || std::fabs(s.depth - centre.depth) > 0.01 * std::fabs(centre.depth)) uncertain = true;
        uint16_t q[4];
        quantise(scene, s.color, s.normalsMode, q);
        for (int k = 0; k < scene.output.channels; ++k) low[k] = std::min(low[k], q[k]), high[k] = std::max(high[k], q[k]);
    }
    return uncertain;
}

} // namespace

Result renderPixels(const Scene& scene, const Tracer& tracer, const Options& options, std::vector<bool>& uncertainCover) {
    const int W = scene.output.width, H = scene.output.height, channels = scene.output.channels;
    Result result = emptyResult(scene, tracer);
    uncertainCover.assign(size_t(W) * H, false);
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            size_t pixel = size_t(j) * W + i;
            tieSeen = false;
            lightsShadowed = 0;
            Sample centre = tracer.sample(i, j, 0, 0);
            result.shadowed[pixel] = lightsShadowed;
            recordCentre(result, pixel, centre, tracer.camera);
            uint16_t q[4];
            quantise(scene, centre.color, centre.normalsMode, q);
            storePixel(result.image, pixel, q);
            uint16_t *low = result.low.data() + pixel * channels, *high = result.high.data() + pixel * channels;
            std::copy_n(q, channels, low);
            std::copy_n(q, channels, high);
            if (options.jitter > 0 && widenToJitter(scene, tracer, i, j, options.jitter, centre, low, high)) uncertainCover[pixel] = true;
            result.tie[pixel] = tieSeen;
        }
    return result;
}

namespace {

// ⌊65535·x + ½⌋, kept in 0..65535 (a fract that rounds to 1 included).
uint16_t level16(double x) {
    return uint16_t(std::clamp(std::floor(65535 * x + 0.5), 0.0, 65535.0));
}

// Format 1.2's uv buffer at one pixel: fract(u′), fract(v′), 65535 on objects; 0 on the background.
std::array<uint16_t, 3> uvLevels(const Result& result, size_t p) {
    if (result.object[p] < 0) return {0, 0, 0};
    double u = result.uv[2 * p], v = result.uv[2 * p + 1];
    return {level16(u - std::floor(u)), level16(v - std::floor(v)), 65535};
}

} // namespace

Image bufferImage(const Result& result, Buffer buffer, int width, int height) {
    assert((buffer != Buffer::Uv || !result.uv.empty()) && "the uv buffer needs a render of a scene that asks for it");
    Image image;
    image.width = width, image.height = height, image.bitDepth = 16;
    image.channels = buffer == Buffer::Normal || buffer == Buffer::Uv ? 3 : 1;
    image.pixels.resize(size_t(width) * height * image.pixelBytes());
    uint8_t* out = image.pixels.data();
    auto put = [&out](uint16_t v) { *out++ = uint8_t(v >> 8), *out++ = uint8_t(v); };
    for (size_t p = 0; p < size_t(width) * height; ++p) {
        bool covered = result.object[p] >= 0;
        if (buffer == Buffer::Depth) put(covered ? level16((result.viewDepth[p] - result.near) / (result.far - result.near)) : 65535);
        if (buffer == Buffer::ObjectId) put(covered ? uint16_t(result.object[p] + 1) : 0);
        if (buffer == Buffer::Normal)
            for (int c = 0; c < 3; ++c) put(covered ? level16(0.5 + 0.5 * result.normal[3 * p + size_t(c)]) : 0);
        if (buffer == Buffer::Uv)
            for (uint16_t v : uvLevels(result, p)) put(v);
    }
    return image;
}

} // namespace trompe::reference
