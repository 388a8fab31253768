#include "Admission.h"

#include "assets/Base64.h"
#include "assets/MeshImport.h"
#include "assets/TextureImage.h"
#include "protocol/Resolve.h"

#include <algorithm>
#include <cstdio>
#include <set>

namespace trompe {

namespace {

std::string meshPointer(const std::string& name) {
    return "/meshes/" + escapePointerToken(name);
}

// The decoded size an image source declares in its header (PNG IHDR, JPEG SOF), without
// decoding; 0 where it declares none (the decoder then refuses it).
double imageTexels(const ImageSource& image) {
    std::string bytes = image.bytes;
    if (bytes.empty()) {
        Expected<std::string> decoded = decodeDataUri(image.dataUri);
        if (!decoded) return 0;
        bytes = std::move(decoded).value();
    }
    std::optional<DeclaredImage> declared = declaredImage(bytes);
    return declared ? double(declared->width) * double(declared->height) : 0;
}

} // namespace

SceneCost estimateCost(const Scene& scene) {
    SceneCost cost;
    const Output& out = scene.output;
    const double pixels = double(out.width) * double(out.height);
    double frame = pixels * (CostModel::perPixelBase + out.samples * CostModel::perSample8Bit);
    if (out.bitDepth == 16) frame += pixels * (CostModel::perPixel16BitExtra + out.samples * CostModel::perSample16BitExtra);
    if (out.wants(Buffer::Color) && scene.blends()) frame += pixels * (CostModel::perPixelCompositedExtra + out.samples * CostModel::perCompositedSampleExtra);
    bool toon = false;
    for (const Object& o : scene.objects) toon = toon || (o.visible && resolveShading(scene, o) == ShadingMode::Toon);
    const bool extra = out.wants(Buffer::Depth) || out.wants(Buffer::Normal) || out.wants(Buffer::ObjectId) || out.wants(Buffer::Uv);
    if (toon || extra) frame += pixels * CostModel::perPixelOutline;
    if (out.wants(Buffer::Normal)) frame += pixels * CostModel::perPixelNormalPass;
    if (out.wants(Buffer::Uv)) frame += pixels * CostModel::perPixelNormalPass;
    cost.items.push_back({"/output", frame});
    if (scene.severalImages()) {
        // Each view's images stay until the answer goes: samples per pixel over the buffers asked.
        double samples = 0;
        for (Buffer b : out.buffers) samples += b == Buffer::Color ? out.channels * out.bitDepth / 8 : b == Buffer::Normal || b == Buffer::Uv ? 6 : 2;
        double views = double(std::max<size_t>(1, scene.views.size()));
        cost.items.push_back({scene.views.size() > 1 ? "/views" : "/output/buffers", views * pixels * samples * CostModel::perImageSampleByte});
    }

    std::set<std::string> meshes, textures;
    for (const Object& o : scene.objects) {
        if (!o.visible) continue;
        meshes.insert(o.mesh);
        const Material& m = scene.materialOf(o);
        if (m.texture) textures.insert(*m.texture);
    }
    for (const std::string& name : meshes) {
        auto it = scene.meshes.find(name);
        if (it == scene.meshes.end()) continue;
        double bytes = double(resolveMesh(it->second).triangles) * CostModel::perTriangle;
        if (auto* in = std::get_if<InlineMesh>(&it->second.source))
            bytes += CostModel::perInlineVertexByte * double(in->positions.size() * sizeof(double) + in->indices.size() * sizeof(uint32_t) +
                                                             (in->normals.size() + in->uvs.size() + in->colors.size()) * sizeof(float));
        cost.items.push_back({meshPointer(name), bytes});
    }
    // Format 1.2's instances: each a transform in the scene, a planned object and its GPU copy.
    for (size_t k = 0; k < scene.objects.size(); ++k)
        if (const Object& o = scene.objects[k]; o.visible && !o.instances.empty())
            cost.items.push_back({"/objects/" + std::to_string(k) + "/instances", double(o.instances.size()) * CostModel::perInstance});
    // Shadows: one BVH over every casting object's triangles (an object, not a mesh: 100,000
    // cubes are 1.2 M triangles), counted at the first shadowed light.
    int first = -1, shadowed = 0;
    for (size_t i = 0; i < scene.lights.size(); ++i)
        if (scene.lights[i].enabled && scene.lights[i].shadows && scene.lights[i].type != LightType::Ambient) first = first < 0 ? int(i) : first, ++shadowed;
    if (first >= 0) {
        double triangles = 0;
        for (const Object& o : scene.objects)
            if (auto it = scene.meshes.find(o.mesh); o.visible && o.castShadows && it != scene.meshes.end())
                triangles += double(resolveMesh(it->second).triangles) * double(o.instanceCount());
        const double side = triangles <= 8000 ? 128 : triangles <= 32000 ? 256 : 512; // renderer/ShadowCells.cpp, shadowCellSize
        const double perLight =
            (6 * side * side + std::min(CostModel::maxCellEntries, CostModel::cellEntriesPerTriangle * triangles)) * CostModel::perCellEntry;
        const double cells = std::min(CostModel::maxCellBytes, shadowed * perLight);
        cost.items.push_back({"/lights/" + std::to_string(first) + "/shadows", triangles * CostModel::perShadowTriangle + cells});
    }
    for (const std::string& name : textures) {
        auto it = scene.textures.find(name);
        if (it == scene.textures.end()) continue;
        const Texture& t = it->second;
        double texels = 0, perTexel = CostModel::perEncodedTexel;
        if (auto* c = std::get_if<CheckerSource>(&t.source)) {
            texels = double(c->width) * c->height;
            perTexel = CostModel::perProceduralTexel;
        } else if (auto* g = std::get_if<UvGridSource>(&t.source)) {
            texels = double(g->width) * g->height;
            perTexel = CostModel::perProceduralTexel;
        } else if (auto* x = std::get_if<TexelSource>(&t.source)) {
            texels = double(x->width) * x->height;
        } else if (auto* image = std::get_if<ImageSource>(&t.source)) {
            // An image that is not readable is refused when decoded, with its own problem.
            texels = imageTexels(*image);
        } else {
            // An embedded source's size is unknown until its mesh file is read, in the worker: it
            // is counted then, by the size its image declares, when the worker admits the scene
            // again after the import and before anything is decoded (RenderJob, CompareJob). The
            // worst case here (Limits::maxTextureBytes, 256 MiB of estimate) refused the example
            // mesh-textures.json in a 2 GiB container, whose textures are 64².
            continue;
        }
        const bool procedural = perTexel == CostModel::perProceduralTexel;
        if (out.bitDepth == 16 && (procedural || out.colorSpace == ColorSpace::Srgb)) perTexel += CostModel::perDeepTexelExtra;
        if (t.filter == Filter::Trilinear) perTexel *= CostModel::mipFactor;
        cost.items.push_back({"/textures/" + escapePointerToken(name), texels * perTexel});
    }
    for (const CostItem& item : cost.items) cost.total += item.bytes;
    std::stable_sort(cost.items.begin(), cost.items.end(), [](const CostItem& a, const CostItem& b) { return a.bytes > b.bytes; });
    return cost;
}

std::string formatBytes(double bytes) {
    char text[32];
    if (bytes >= double(1u << 30))
        std::snprintf(text, sizeof text, "%.2f GiB", bytes / double(1u << 30));
    else if (bytes >= double(1u << 20))
        std::snprintf(text, sizeof text, "%.0f MiB", bytes / double(1u << 20));
    else
        std::snprintf(text, sizeof text, "%.0f KiB", bytes / 1024);
    return text;
}

std::optional<Problem> admit(const Scene& scene, size_t budgetBytes) {
    SceneCost cost = estimateCost(scene);
    if (cost.total <= double(budgetBytes)) return std::nullopt;
    const CostItem& biggest = cost.items.front();
    std::string what = biggest.pointer == "/output"                              ? "the framebuffers (width × height × samples)"
                       : biggest.pointer == "/views"                             ? "the images of every view (views × buffers × width × height)"
                       : biggest.pointer == "/output/buffers"                    ? "the images asked for (buffers × width × height)"
                       : biggest.pointer.find("/shadows") != std::string::npos   ? "the shadow rays' BVH over every casting object's triangles"
                       : biggest.pointer.find("/instances") != std::string::npos ? "the instances of " + biggest.pointer.substr(1, biggest.pointer.size() - 11)
                                                                                 : biggest.pointer.substr(1);
    return overBudgetProblem(biggest.pointer, "the scene needs about " + formatBytes(cost.total) + " of memory to render, more than this service's budget of " +
                                                  formatBytes(double(budgetBytes)) + " per render (--max-scene-memory); the biggest part is " + what +
                                                  " at about " + formatBytes(biggest.bytes));
}

} // namespace trompe
