#include "Shadows.h"

#include <algorithm>
#include <string>

namespace trompe::gl {

namespace {

GpuShadows uploadShadows(const ShadowBvh& bvh) {
    GpuShadows gpu;
    gpu.nodes = createBuffer();
    gpu.triangles = createBuffer();
    glNamedBufferStorage(gpu.nodes.get(), GLsizeiptr(bvh.nodes.size() * sizeof(glm::vec4)), bvh.nodes.data(), 0);
    glNamedBufferStorage(gpu.triangles.get(), GLsizeiptr(bvh.triangles.size() * sizeof(glm::vec4)), bvh.triangles.data(), 0);
    GLuint textures[2];
    glCreateTextures(GL_TEXTURE_BUFFER, 2, textures);
    gpu.nodeTexture = Texture(textures[0]);
    gpu.triangleTexture = Texture(textures[1]);
    glTextureBuffer(gpu.nodeTexture.get(), GL_RGBA32I, gpu.nodes.get());
    glTextureBuffer(gpu.triangleTexture.get(), GL_RGBA32F, gpu.triangles.get());
    gpu.nodeCount = GLint(bvh.nodeCount());
    gpu.centre = bvh.centre;
    gpu.scale = bvh.scale;
    gpu.bytes = bvh.bytes();
    return gpu;
}

// What decides the BVH, as bytes: each casting object's mesh (its address: the entry keeps the
// mesh alive, so no other can take it) and model matrix, and the box of every visible object.
std::string shadowKey(const Scene& scene, const FramePlan& plan) {
    std::string key = "shadows ";
    auto append = [&](const void* data, size_t n) { key.append(static_cast<const char*>(data), n); };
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
        f.uncachedShadows.push_back(uploadShadows(buildShadowBvh(f.scene, plan)));
        f.shadows = &f.uncachedShadows.back();
        return;
    }
    std::string key = shadowKey(f.scene, plan);
    RenderCache::Entry* entry = cache.find(key);
    if (!entry) {
        RenderCache::Entry fresh;
        for (const PlannedObject& o : plan.objects) fresh.meshes.push_back(owners.at(o.mesh));
        fresh.shadows = uploadShadows(buildShadowBvh(f.scene, plan));
        fresh.bytes = fresh.shadows->bytes;
        entry = &cache.insert(std::move(key), std::move(fresh));
    }
    f.shadows = &*entry->shadows;
}

void bindShadows(const GpuShadows& shadows) {
    glBindTextureUnit(kShadowNodeUnit, shadows.nodeTexture.get());
    glBindTextureUnit(kShadowTriangleUnit, shadows.triangleTexture.get());
}

glm::dmat4 shadowFromObject(const GpuShadows& shadows, const PlannedObject& o) {
    glm::dmat4 m = o.model;
    m[3] = glm::dvec4(glm::dvec3(o.model[3]) - shadows.centre, 1.0); // the translation subtracted directly: large offsets cancel
    for (int c = 0; c < 4; ++c) m[c] = glm::dvec4(glm::dvec3(m[c]) * shadows.scale, m[c].w);
    return m;
}

glm::dvec4 shadowLight(const GpuShadows& shadows, const FramePlan& plan, const PlannedLight& l) {
    if (l.type == LightType::Directional) return glm::dvec4(-3.0 * l.direction, 0.0);
    return glm::dvec4((plan.eye + l.position - shadows.centre) * shadows.scale, 1.0);
}

} // namespace trompe::gl
