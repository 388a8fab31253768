#include "Shadows.h"

#include <algorithm>
#include <string>

namespace trompe::gl {

namespace {

// Entries a light's cells may hold before it walks the BVH instead (16 B each: 64 MiB), and the
// most all lights' cells may take (the admission counts the same: server/Admission.cpp).
constexpr size_t kMaxCellEntries = size_t(4) << 20;
constexpr size_t kMaxCellBytes = size_t(256) << 20;

// A buffer texture over `bytes` of `data` (at least one texel: GL refuses an empty buffer).
void bufferTexture(Buffer& buffer, Texture& texture, GLenum format, const void* data, size_t bytes) {
    static const glm::ivec4 zero(0);
    buffer = createBuffer();
    glNamedBufferStorage(buffer.get(), GLsizeiptr(bytes ? bytes : sizeof zero), bytes ? data : &zero, 0);
    GLuint t = 0;
    glCreateTextures(GL_TEXTURE_BUFFER, 1, &t);
    texture = Texture(t);
    glTextureBuffer(texture.get(), format, buffer.get());
}

GpuShadows uploadShadows(const ShadowBvh& bvh, const ShadowCells& cells) {
    GpuShadows gpu;
    bufferTexture(gpu.nodes, gpu.nodeTexture, GL_RGBA32I, bvh.nodes.data(), bvh.nodes.size() * sizeof(glm::vec4));
    bufferTexture(gpu.triangles, gpu.triangleTexture, GL_RGBA32F, bvh.triangles.data(), bvh.triangles.size() * sizeof(glm::vec4));
    bufferTexture(gpu.headers, gpu.headerTexture, GL_RGBA32I, cells.headers.data(), cells.headers.size() * sizeof(glm::ivec4));
    bufferTexture(gpu.entries, gpu.entryTexture, GL_RGBA32I, cells.entries.data(), cells.entries.size() * sizeof(glm::ivec4));
    gpu.grids = cells.grids;
    gpu.planes = cells.planes;
    gpu.nodeCount = GLint(bvh.nodeCount());
    gpu.centre = bvh.centre;
    gpu.scale = bvh.scale;
    gpu.bytes = bvh.bytes() + cells.bytes();
    return gpu;
}

// The BVH, and the cells of every shadowed plan light (an unshadowed one gets an empty grid).
GpuShadows buildShadows(const Scene& scene, const FramePlan& plan) {
    ShadowBvh bvh = buildShadowBvh(scene, plan);
    GpuShadows frame;
    frame.centre = bvh.centre, frame.scale = bvh.scale;
    std::vector<ShadowLight> lights;
    for (const PlannedLight& l : plan.lights)
        if (l.shadows) lights.push_back(shadowLightOf(frame, plan, l));
    ShadowCells cells = buildShadowCells(bvh, plan.objects.size(), lights, kMaxCellEntries, kMaxCellBytes);
    std::vector<ShadowGrid> perLight(plan.lights.size()); // aligned with the plan's lights
    for (size_t i = 0, k = 0; i < plan.lights.size(); ++i)
        if (plan.lights[i].shadows) perLight[i] = cells.grids[k++];
    cells.grids = std::move(perLight);
    return uploadShadows(bvh, cells);
}

// What decides the BVH and the cells, as bytes: each visible object's mesh (its address: the entry
// keeps the mesh alive, so no other can take it), model matrix and whether it casts, and each
// shadowed light's world position or direction.
std::string shadowKey(const Scene& scene, const FramePlan& plan) {
    std::string key = "shadows ";
    auto append = [&](const void* data, size_t n) { key.append(static_cast<const char*>(data), n); };
    for (const PlannedLight& l : plan.lights) {
        glm::dvec3 world = l.type == LightType::Directional ? l.direction : plan.eye + l.position;
        append(&l.shadows, sizeof l.shadows);
        append(&world, sizeof world);
    }
    for (const PlannedObject& o : plan.objects) {
        const bool casts = scene.objects[o.index].castShadows;
        const uintptr_t mesh = reinterpret_cast<uintptr_t>(o.mesh);
        append(&casts, sizeof casts);
        append(&mesh, sizeof mesh);
        append(&o.model, sizeof o.model);
    }
    return key;
}

} // namespace

void prepareShadows(Frame& f, const FramePlan& plan, const MeshOwners& owners, RenderCache& cache) {
    f.shadows = nullptr;
    if (!sceneHasShadows(f.scene) || plan.objects.empty()) return;
    const bool anyCaster = std::any_of(plan.objects.begin(), plan.objects.end(), [&](const PlannedObject& o) { return f.scene.objects[o.index].castShadows; });
    if (!anyCaster) return;
    if (cache.budget == 0) {
        f.uncachedShadows.push_back(buildShadows(f.scene, plan));
        f.shadows = &f.uncachedShadows.back();
        return;
    }
    std::string key = shadowKey(f.scene, plan);
    RenderCache::Entry* entry = cache.find(key);
    if (!entry) {
        RenderCache::Entry fresh;
        for (const PlannedObject& o : plan.objects) fresh.meshes.push_back(owners.at(o.mesh));
        fresh.shadows = buildShadows(f.scene, plan);
        fresh.bytes = fresh.shadows->bytes;
        entry = &cache.insert(std::move(key), std::move(fresh));
    }
    f.shadows = &*entry->shadows;
}

void bindShadows(const GpuShadows& shadows) {
    glBindTextureUnit(kShadowNodeUnit, shadows.nodeTexture.get());
    glBindTextureUnit(kShadowTriangleUnit, shadows.triangleTexture.get());
    glBindTextureUnit(kShadowHeaderUnit, shadows.headerTexture.get());
    glBindTextureUnit(kShadowEntryUnit, shadows.entryTexture.get());
}

bool usesCells(const GpuShadows& shadows, const FramePlan& plan, size_t i) {
    const ShadowGrid& grid = shadows.grids[i];
    return grid.size > 0 && grid.light == shadowLightOf(shadows, plan, plan.lights[i]);
}

ShadowLight shadowLightOf(const GpuShadows& shadows, const FramePlan& plan, const PlannedLight& l) {
    if (l.type == LightType::Directional) return {true, l.direction};
    return {false, (plan.eye + l.position - shadows.centre) * shadows.scale};
}

glm::dmat4 shadowFromObject(const GpuShadows& shadows, const PlannedObject& o) {
    glm::dmat4 m = o.model;
    m[3] = glm::dvec4(glm::dvec3(o.model[3]) - shadows.centre, 1.0); // the translation subtracted directly: large offsets cancel
    for (int c = 0; c < 4; ++c) m[c] = glm::dvec4(glm::dvec3(m[c]) * shadows.scale, m[c].w);
    return m;
}

glm::dvec4 shadowLight(const GpuShadows& shadows, const FramePlan& plan, const PlannedLight& l) {
    const ShadowLight light = shadowLightOf(shadows, plan, l);
    return light.directional ? glm::dvec4(-3.0 * light.vector, 0.0) : glm::dvec4(light.vector, 1.0);
}

} // namespace trompe::gl
