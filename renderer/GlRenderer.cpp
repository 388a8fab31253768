#include "GlRenderer.h"

#include "FramePlan.h"
#include "gl/Frame.h"
#include "gl/IdPass.h"
#include "gl/MeshUpload.h"
#include "gl/Readback.h"
#include "gl/ScenePass.h"
#include "gl/Shadows.h"
#include "gl/ViewState.h"

#include <cassert>
#include <chrono>

namespace trompe {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The first stage: the scene's meshes, tessellated or inline, from the cache or built.
MeshCache meshesOf(const Scene& scene, gl::RenderCache& cache) {
    return buildMeshes(scene, [&](const Mesh& mesh) {
        std::string key = gl::meshKey(mesh);
        if (key.empty() || cache.budget == 0) return buildMeshData(mesh);
        key.insert(0, "mesh ");
        if (gl::RenderCache::Entry* hit = cache.find(key)) {
            ++cache.stats.meshHits;
            return hit->mesh;
        }
        ++cache.stats.meshMisses;
        std::shared_ptr<const MeshData> built = buildMeshData(mesh);
        gl::RenderCache::Entry entry;
        entry.mesh = built;
        entry.bytes = gl::meshBytes(*built);
        cache.insert(std::move(key), std::move(entry));
        return built;
    });
}

// What a view asks of its passes (gl/ViewState.h): the ids where toon outlines or extra buffers
// need the single-sample view depth and object of every pixel, written by the colour pass itself
// where it has one sample, and each planned object's outline width where toon objects outline.
gl::ViewState viewStateOf(const gl::Frame& f, const FramePlan& plan, gl::ProgramCache& programs, gl::RenderTargets& targets, bool resolveDrawnOnly) {
    const Output& output = f.scene.output;
    const bool wantColor = output.wants(Buffer::Color);
    gl::ViewState view{.frame = f, .plan = plan, .programs = programs, .targets = targets};
    view.resolved = resolveDrawnOnly ? plan.drawn : PixelRect{0, 0, output.width, output.height};
    view.outlineWidthOf.assign(plan.objects.size() + 1, 0);
    for (size_t k = 0; k < plan.objects.size() && !plan.drawNothing && wantColor; ++k) {
        const ResolvedObject& object = f.resolved.objects[plan.objects[k].index];
        if (object.shading != ShadingMode::Toon) continue;
        view.outlineWidthOf[k + 1] = object.material->toon.outlineWidth;
        view.outlines |= view.outlineWidthOf[k + 1] > 0;
    }
    const bool extraBuffers = output.wants(Buffer::Depth) || output.wants(Buffer::Normal) || output.wants(Buffer::ObjectId) || output.wants(Buffer::Uv);
    view.idsWanted = view.outlines || extraBuffers;
    view.normals = output.wants(Buffer::Normal);
    view.uv = output.wants(Buffer::Uv);
    // The uv buffer's mappings are the object-depth pass's: the colour pass's programs and meshes
    // are not specialised for it (an untextured object has no uvs there).
    view.idsInColorPass = wantColor && !f.msaa && !plan.drawNothing && view.idsWanted && !view.uv;
    if (!plan.drawNothing) view.instances = gl::uploadInstances(plan);
    return view;
}

// The view's images in the order of output.buffers: the passes' colour, the extra buffers from the ids.
RenderedView renderedView(gl::ViewState& view, const View& asked) {
    const Output& output = view.frame.scene.output;
    const FramePlan& plan = view.plan;
    RenderedView rendered;
    rendered.name = asked.name;
    if (!plan.drawNothing || asked.camera.near) rendered.near = plan.near;
    if (!plan.drawNothing || asked.camera.far) rendered.far = plan.far;
    for (Buffer buffer : output.buffers) {
        Image image = buffer == Buffer::Color ? std::move(view.color) : gl::bufferImage(buffer, plan, view.ids, output.width, output.height);
        rendered.images.push_back(RenderedImage{buffer, std::move(image)});
    }
    return rendered;
}

// One view: its passes in order (gl/ViewState.h lists them, and where format 1.2's blend pass
// slots in), the drawing ones timed apart from the readback.
RenderedView renderView(gl::ViewState& view, const View& asked, StageTimings& timings) {
    Clock::time_point start = Clock::now();
    gl::opaquePass(view);
    gl::idsPass(view);
    gl::blendPass(view); // over the opaque colour, after the ids (which see opaque and mask objects only)
    glFinish();
    timings.drawMs += msSince(start);

    start = Clock::now();
    gl::resolvePass(view);
    gl::outlinePass(view);
    RenderedView rendered = renderedView(view, asked);
    timings.readbackMs += msSince(start);
    return rendered;
}

} // namespace

GlRenderer::GlRenderer() = default;
GlRenderer::~GlRenderer() = default;

bool GlRenderer::releaseIdle() {
    if (!targets_.releaseIdle()) return false;
    // Mesa frees a renderbuffer's memory once no framebuffer state refers to it: the last frame's
    // stays bound in the driver until another is drawn to. A clear of a 1×1 one lets it go.
    if (!idleTarget_) {
        idleTarget_ = std::make_unique<gl::ColorTarget>();
        idleTarget_->fbo = gl::createFramebuffer();
        idleTarget_->color = gl::createRenderbuffer();
        glNamedRenderbufferStorage(idleTarget_->color.get(), GL_RGBA8, 1, 1);
        glNamedFramebufferRenderbuffer(idleTarget_->fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, idleTarget_->color.get());
    }
    glBindFramebuffer(GL_FRAMEBUFFER, idleTarget_->fbo.get());
    glViewport(0, 0, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glFinish();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return true;
}

void GlRenderer::recycle(Image&& image) {
    targets_.recycle(std::move(image.pixels));
}

void GlRenderer::setCacheBudget(size_t bytes) {
    cache_.budget = bytes;
    cache_.trim();
}

std::string GlRenderer::description() const {
    return context_.renderer() + " via EGL " + context_.platform();
}

RenderResult GlRenderer::render(const Scene& scene) {
    assert(context_.onOwningThread() && "GL called off the thread that owns the context");
    RenderResult result;
    const Output& output = scene.output;
    const int width = output.width, height = output.height;
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
    if (width > maxSize || height > maxSize) {
        result.problem = Problem{"/output", "output is " + std::to_string(width) + "×" + std::to_string(height) + ", this GL allows at most " +
                                                std::to_string(maxSize) + " per side"};
        return result;
    }

    auto start = Clock::now();
    struct TrimAfter { // whatever this frame returns, the cache is brought back under its budget
        gl::RenderCache& cache;
        ~TrimAfter() { cache.trim(); }
    } trimAfter{cache_};
    // Targets beyond their budget are not kept for the next frame.
    struct ReleaseAfter {
        gl::RenderTargets& targets;
        ~ReleaseAfter() { targets.releaseOverBudget(); }
    } releaseAfter{targets_};

    // The colour target, first: a kept one of another size is freed before this frame's meshes
    // are built. It is 8-bit whatever the colour space (16 for format 1.2's bit_depth 16;
    // SCENE-FORMAT.md, Output): sRGB is encoded per sample by the colour pass, and every object
    // is opaque, so with one sample a pixel is covered or not, nothing to unpremultiply (a
    // background that is not opaque is cleared to 0 and painted on readback); with MSAA, a
    // shader resolves the samples where a blit's mean cannot (the mean of linear values before
    // the encode; unpremultiplied).
    const ResolvedScene resolved = resolve(scene);
    gl::Frame f{scene, resolved, autoCull_};
    const bool opaqueBackground = output.background[3] == 1.0;
    f.msaa = output.samples > 1;
    const bool wantColor = output.wants(Buffer::Color);
    f.composited = wantColor && scene.blends();
    f.coverageAlpha = !f.msaa && !opaqueBackground && !f.composited;
    f.shaderResolve = f.msaa && (!opaqueBackground || output.colorSpace == ColorSpace::Srgb) && !f.composited;
    f.packInvert = context_.packInvert();
    targets_.dropPixelsUnlike(wantColor ? size_t(width) * height * output.channels * (output.bitDepth / 8) : 0);
    if (wantColor) {
        f.target = targets_.color(width, height, output.samples, f.shaderResolve, output.bitDepth == 16, f.composited);
        if (!f.target) {
            result.problem = Problem{.pointer = "/output",
                                     .detail = "could not allocate a " + std::to_string(width) + "×" + std::to_string(height) +
                                               " framebuffer; the scene is valid, retry later",
                                     .status = 503,
                                     .type = "unavailable"};
            return result;
        }
        f.fbo = f.target->fbo.get();
    }

    // Meshes and one plan per view (format 1.1); everything below the plans is prepared once for all views.
    MeshCache meshes = meshesOf(scene, cache_);
    gl::MeshOwners owners;
    for (const auto& [name, data] : meshes) owners[data.get()] = data;
    const std::vector<View> views = scene.renderedViews();
    std::vector<FramePlan> plans;
    plans.reserve(views.size());
    for (const View& view : views) plans.push_back(planFrame(scene, meshes, view.camera));

    // The upload: GPU meshes and textures of the visible objects.
    Expected<void, Problem> prepared = gl::prepareFrame(f, plans, owners, cache_, wantColor);
    result.mipmappedTextures = f.mipmappedTextures;
    if (!prepared) {
        result.problem = prepared.error();
        return result;
    }
    // Format 1.2's shadows: the casting triangles' BVH, the same world for every view.
    if (wantColor) gl::prepareShadows(f, plans.front(), owners, cache_);
    glFinish();
    result.timings.uploadMs = msSince(start);

    // Per view, its passes.
    for (size_t v = 0; v < views.size(); ++v) {
        gl::ViewState view = viewStateOf(f, plans[v], programs_, targets_, resolveDrawnOnly_);
        result.views.push_back(renderView(view, views[v], result.timings));
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (glGetError() == GL_OUT_OF_MEMORY) result.problem = Problem{"/output", "the GL ran out of memory during the render"};
    if (!scene.severalImages()) {
        result.image = std::move(result.views.front().images.front().image);
        result.views.clear();
    }
    return result;
}

} // namespace trompe
