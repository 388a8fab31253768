#include "Frame.h"

#include "TextureUpload.h"

#include <algorithm>

namespace trompe::gl {

namespace {

// The texture `name` of the objects, from the cache or decoded and uploaded; a problem if its source does not decode.
Expected<void, Problem> prepareTexture(Frame& f, const std::vector<FramePlan>& plans, RenderCache& cache, const std::string& name) {
    const Scene& scene = f.scene;
    const Output& output = scene.output;
    const trompe::Texture& texture = scene.textures.at(name);
    const bool srgbOutput = output.colorSpace == ColorSpace::Srgb;
    // Cached by source and sampling; the mip decision needs only the texels' size, which the
    // cache keeps beside them. Mipmaps where any view minifies the texture.
    const bool deep = output.bitDepth == 16;
    std::string key = cache.budget ? textureKey(texture, srgbOutput, deep) : std::string();
    auto minifiedAt = [&](int w, int h) {
        TextureTexels size;
        size.width = w, size.height = h;
        return texture.filter == Filter::Trilinear && std::any_of(plans.begin(), plans.end(), [&](const FramePlan& plan) {
                   return !plan.drawNothing && isMinified(f.resolved, f.texturing, plan, name, size, output.width, output.height);
               });
    };
    if (!key.empty())
        if (RenderCache::Entry* size = cache.find("size " + key)) {
            bool minified = minifiedAt(size->width, size->height);
            if (RenderCache::Entry* hit = cache.find(std::string("texture ") + (minified ? "mipmapped " : "single ") + key)) {
                ++cache.stats.textureHits;
                f.mipmappedTextures += minified;
                f.textures.emplace(name, hit->texture->get());
                return {};
            }
        }
    if (!key.empty()) ++cache.stats.textureMisses;
    Expected<TextureTexels> decoded = decodeTexture(texture);
    if (!decoded)
        return unexpected(Problem{.pointer = "/textures/" + escapePointerToken(name) + "/source", .detail = "textures/" + name + ": " + decoded.error()});
    const TextureTexels& texels = *decoded;
    bool minified = minifiedAt(texels.width, texels.height);
    f.mipmappedTextures += minified;
    gl::Texture uploaded = uploadTexture(texture, texels, srgbOutput, minified, deep);
    if (key.empty()) {
        f.textures.emplace(name, uploaded.get());
        f.uncachedTextures.push_back(std::move(uploaded));
        return {};
    }
    RenderCache::Entry size;
    size.width = texels.width, size.height = texels.height;
    cache.insert("size " + key, std::move(size));
    RenderCache::Entry entry;
    size_t texel = deep && (!texels.encoded() || srgbOutput) ? 16 : texels.encoded() && (srgbOutput || texture.filter == Filter::Nearest) ? 4 : 8;
    entry.bytes = size_t(texels.width) * texels.height * texel * (minified ? 4 : 3) / 3;
    entry.texture = std::move(uploaded);
    f.textures.emplace(name, entry.texture->get());
    cache.insert(std::string("texture ") + (minified ? "mipmapped " : "single ") + key, std::move(entry));
    return {};
}

// The object's GPU mesh in the layout its texturing needs.
const GpuMesh& prepareMesh(Frame& f, const PlannedObject& o, const VertexLayout& layout, const MeshOwners& owners, RenderCache& cache) {
    Frame::MeshKey key{o.mesh, layout};
    if (auto it = f.gpuMeshes.find(key); it != f.gpuMeshes.end()) return *it->second;
    if (cache.budget == 0) {
        f.uncachedMeshes.push_back(upload(*o.mesh, layout));
        return *f.gpuMeshes.emplace(key, &f.uncachedMeshes.back()).first->second;
    }
    // The mesh's address is part of the key: the entry keeps the mesh alive, so no other can take it.
    std::string gpuKey = "gpu " + std::to_string(reinterpret_cast<uintptr_t>(o.mesh)) + " " + layout.cacheKey();
    RenderCache::Entry* entry = cache.find(gpuKey);
    if (!entry) {
        RenderCache::Entry fresh;
        fresh.mesh = owners.at(o.mesh);
        fresh.gpu = upload(*o.mesh, layout);
        fresh.bytes = meshBytes(*o.mesh) * (layout.faceAttributes ? 3 : 1);
        entry = &cache.insert(std::move(gpuKey), std::move(fresh));
    }
    return *f.gpuMeshes.emplace(key, &*entry->gpu).first->second;
}

} // namespace

InstanceRun Frame::instanceRun(const FramePlan& plan, size_t k, GLuint instances, bool shadowed) const {
    const PlannedObject& o = plan.objects[k];
    // Rays cast per instance take its own shadow-space transform (a uniform): one draw each.
    if (!instances || !plan.instanced || (shadowed && shadows && scene.objects[o.index].receiveShadows)) return {instances, k, 1};
    const Cull cull = cullOf(o);
    size_t end = k + 1;
    while (end < plan.objects.size() && plan.objects[end].index == o.index && plan.objects[end].mirrored == o.mirrored && cullOf(plan.objects[end]) == cull)
        ++end;
    return {instances, k, end - k};
}

Expected<void, Problem> prepareFrame(Frame& f, const std::vector<FramePlan>& plans, const MeshOwners& owners, RenderCache& cache, bool wantColor) {
    const Scene& scene = f.scene;
    const bool drawAny = std::any_of(plans.begin(), plans.end(), [](const FramePlan& p) { return !p.drawNothing; });
    if (!drawAny) return {};
    // The visible objects are the same in every view; only the camera differs. Their texturing
    // first, the one place it is computed: whether a texture is minified reads every object's.
    const std::vector<PlannedObject>& visible = plans.front().objects;
    f.texturing.assign(scene.objects.size(), Texturing{});
    f.gpuMesh.assign(scene.objects.size(), nullptr);
    for (const PlannedObject& o : visible) f.texturing[o.index] = texturingOf(f.resolved.objects[o.index]);
    const bool wantUv = scene.output.wants(trompe::Buffer::Uv);
    f.uvTexturing.assign(wantUv ? scene.objects.size() : 0, Texturing{});
    f.uvMesh.assign(wantUv ? scene.objects.size() : 0, nullptr);
    for (const PlannedObject& o : visible) {
        if (o.instance > 0) continue; // its object's first instance prepared it
        const Object& object = scene.objects[o.index];
        const Texturing& t = f.texturingOf(o);
        auto noUvs = [&](const char* why) {
            return Problem{.pointer = "/objects/" + std::to_string(o.index) + (object.uvMapping ? "/uv_mapping/type" : "/mesh"),
                           .detail = "objects/" + std::to_string(o.index) + ": uv_mapping \"given\", but mesh \"" + object.mesh + "\" has no uvs" + why};
        };
        const bool missingUvs = t.mapping.type == UvMappingType::Given && o.mesh->uvs.empty();
        if (t.textured && missingUvs) return unexpected(noUvs(""));
        if (wantUv && missingUvs) return unexpected(noUvs(" for the uv buffer"));
        if (wantUv) {
            f.uvTexturing[o.index] = uvTexturingOf(f.resolved.objects[o.index]);
            f.uvMesh[o.index] = &prepareMesh(f, o, f.uvTexturing[o.index].layout, owners, cache);
        }
        const std::optional<std::string>& name = scene.materialOf(object).texture;
        // A mask object's texture gives its alpha in the object-depth pass too, colour or not.
        const bool masked = scene.materialOf(object).alphaMode == AlphaMode::Mask;
        if ((wantColor || masked) && t.textured && !f.textures.count(*name))
            if (Expected<void, Problem> texture = prepareTexture(f, plans, cache, *name); !texture) return texture;
        f.gpuMesh[o.index] = &prepareMesh(f, o, t.layout, owners, cache);
    }
    return {};
}

} // namespace trompe::gl
