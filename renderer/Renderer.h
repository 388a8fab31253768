// The seam between the service and a rendering backend: a scene in, pixels and stage timings out.
#pragma once

#include "assets/Image.h"
#include "protocol/Problem.h"
#include "protocol/Scene.h"

#include <optional>
#include <string>
#include <vector>

namespace trompe {

struct StageTimings {
    double uploadMs = 0;   // meshes built and sent to the GPU
    double drawMs = 0;     // draw calls until the frame is finished
    double readbackMs = 0; // resolve, read back, convert to 8 bits
};

// One image of a view: colour (8-bit) or an extra buffer (16-bit), format 1.1.
struct RenderedImage {
    Buffer buffer = Buffer::Color;
    Image image;
};

// A view's images in the order of output.buffers, and the near and far its depth buffer used
// (nullopt where "auto" found nothing to draw).
struct RenderedView {
    std::string name;
    std::optional<double> near, far;
    std::vector<RenderedImage> images;
};

struct RenderResult {
    // An expected failure (size limits, a bad texture: 422; out of memory where the scene is valid
    // but this worker lacks the capacity: 503, type "unavailable").
    std::optional<Problem> problem;
    Image image;                     // the colour image, when the scene asks for one image (Scene::severalImages false)
    std::vector<RenderedView> views; // every view's images otherwise, in view order
    StageTimings timings;            // summed over the views
    size_t mipmappedTextures = 0;    // trilinear textures minified somewhere, which got mipmaps
};

class Renderer {
public:
    virtual ~Renderer() = default;
    // Precondition: `scene` passed parseScene (no unsupported features).
    [[nodiscard]] virtual RenderResult render(const Scene& scene) = 0;
    virtual std::string description() const = 0;
    // An image of a render, once its bytes are used (encoded): its buffer may serve the next
    // render's readback. Renderers that keep nothing ignore it.
    virtual void recycle(Image&& image) { (void)image; }
};

} // namespace trompe
