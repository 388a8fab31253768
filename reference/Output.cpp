#include "Output.h"
#include "Lighting.h"
#include "Texturing.h"
#include "Ties.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace trompe::reference {

using glm::dvec3;
using glm::dvec4;

namespace {

// A result of the scene's size with every buffer allocated, the background's values in place.
Result emptyResult(const Scene& scene, const Frame& frame) {
    const int W = scene.output.width, H = scene.output.height;
    Result result;
    result.image.width = W;
    result.image.height = H;
    result.image.channels = scene.output.channels;
    result.image.pixels.resize(size_t(W) * H * scene.output.channels);
    result.linear.resize(size_t(W) * H * 4);
    result.triangle.assign(size_t(W) * H, -1);
    result.viewDepth.assign(size_t(W) * H, 0.0);
    result.object.assign(size_t(W) * H, -1);
    result.normal.assign(size_t(W) * H * 3, 0.0);
    result.near = frame.near, result.far = frame.far;
    result.outline.assign(size_t(W) * H, false);
    result.low.resize(result.image.pixels.size());
    result.high.resize(result.image.pixels.size());
    result.tie.assign(size_t(W) * H, false);
    result.shadowed.assign(size_t(W) * H, 0);
    return result;
}

// The output rule's quantisation: clamp, encode, ⌊255·c + ½⌋.
void quantise(const Scene& scene, const dvec4& color, bool normalsMode, uint8_t* out) {
    for (int k = 0; k < 3; ++k) {
        double v = std::clamp(color[k], 0.0, 1.0);
        if (scene.output.colorSpace == ColorSpace::Srgb && !normalsMode) v = srgbEncode(v);
        out[k] = uint8_t(std::floor(255 * v + 0.5));
    }
    if (scene.output.channels == 4) out[3] = uint8_t(std::floor(255 * std::clamp(color[3], 0.0, 1.0) + 0.5));
}

// The centre's sample into the per-pixel buffers (the normal buffer's normal in view space).
void recordCentre(Result& result, size_t pixel, const Sample& s, const RayCamera& cam) {
    for (int k = 0; k < 4; ++k) result.linear[4 * pixel + k] = s.color[k];
    if (s.object < 0) return;
    result.viewDepth[pixel] = s.depth;
    result.object[pixel] = s.object;
    result.triangle[pixel] = s.triangle;
    dvec3 view(glm::dot(s.normal, cam.right), glm::dot(s.normal, cam.up), -glm::dot(s.normal, cam.forward));
    std::copy_n(&glm::normalize(view)[0], 3, result.normal.data() + 3 * pixel);
}

// The Conformance rule's "any point within 0.02 pixel of the centre": the range of the quantised
// values at the centre (already in low and high) and four points at that distance. Returns whether
// another object, or another surface of this one (a fold's silhouette: a depth jump), lies there.
bool widenToJitter(const Scene& scene, const Tracer& tracer, int i, int j, double jitter, const Sample& centre, uint8_t* low, uint8_t* high) {
    bool uncertain = false;
    for (auto [dx, dy] : {std::pair{jitter, 0.0}, {-jitter, 0.0}, {0.0, jitter}, {0.0, -jitter}}) {
        Sample s = tracer.sample(i, j, dx, dy);
        if (s.object != centre.object || std::fabs(s.depth - centre.depth) > 0.01 * std::fabs(centre.depth)) uncertain = true;
        uint8_t q[4];
        quantise(scene, s.color, s.normalsMode, q);
        for (int k = 0; k < scene.output.channels; ++k) low[k] = std::min(low[k], q[k]), high[k] = std::max(high[k], q[k]);
    }
    return uncertain;
}

} // namespace

Result renderPixels(const Scene& scene, const Tracer& tracer, const Options& options, std::vector<bool>& uncertainCover) {
    const int W = scene.output.width, H = scene.output.height, channels = scene.output.channels;
    Result result = emptyResult(scene, tracer.frame);
    uncertainCover.assign(size_t(W) * H, false);
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            size_t pixel = size_t(j) * W + i;
            tieSeen = false;
            lightsShadowed = 0;
            Sample centre = tracer.sample(i, j, 0, 0);
            result.shadowed[pixel] = lightsShadowed;
            recordCentre(result, pixel, centre, tracer.camera);
            uint8_t* out = result.image.pixels.data() + pixel * channels;
            quantise(scene, centre.color, centre.normalsMode, out);
            uint8_t *low = result.low.data() + pixel * channels, *high = result.high.data() + pixel * channels;
            std::copy_n(out, channels, low);
            std::copy_n(out, channels, high);
            if (options.jitter > 0 && widenToJitter(scene, tracer, i, j, options.jitter, centre, low, high)) uncertainCover[pixel] = true;
            result.tie[pixel] = tieSeen;
        }
    return result;
}

Image bufferImage(const Result& result, Buffer buffer, int width, int height) {
    Image image;
    image.width = width, image.height = height, image.bitDepth = 16;
    image.channels = buffer == Buffer::Normal ? 3 : 1;
    image.pixels.resize(size_t(width) * height * image.pixelBytes());
    auto level = [](double x) { return uint16_t(std::clamp(std::floor(65535 * x + 0.5), 0.0, 65535.0)); };
    uint8_t* out = image.pixels.data();
    auto put = [&out](uint16_t v) { *out++ = uint8_t(v >> 8), *out++ = uint8_t(v); };
    for (size_t p = 0; p < size_t(width) * height; ++p) {
        bool covered = result.object[p] >= 0;
        if (buffer == Buffer::Depth) put(covered ? level((result.viewDepth[p] - result.near) / (result.far - result.near)) : 65535);
        if (buffer == Buffer::ObjectId) put(covered ? uint16_t(result.object[p] + 1) : 0);
        if (buffer == Buffer::Normal)
            for (int c = 0; c < 3; ++c) put(covered ? level(0.5 + 0.5 * result.normal[3 * p + size_t(c)]) : 0);
    }
    return image;
}

} // namespace trompe::reference
