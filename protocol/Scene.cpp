// What the scene's own structs answer (protocol/Scene.h, SceneParser.h).
#include "SceneParser.h"

#include <algorithm>

namespace trompe {

// Triangles a mesh will have once built (SCENE-FORMAT.md's tessellations), without building it.
size_t triangleCountOf(const Mesh& mesh) {
    if (auto* in = std::get_if<InlineMesh>(&mesh.source)) return (in->indices.empty() ? in->positions.size() / 3 : in->indices.size()) / 3;
    auto* prim = std::get_if<Primitive>(&mesh.source);
    if (!prim) return 0;
    size_t slices = size_t(prim->slices), stacks = size_t(prim->stacks), n = size_t(prim->subdivisions);
    switch (prim->kind) {
    case PrimitiveKind::Sphere:
        return 2 * slices * stacks - 2 * slices;
    case PrimitiveKind::Cylinder:
        return 2 * slices + (prim->caps ? 2 * slices : 0);
    case PrimitiveKind::Cone:
        return slices + (prim->caps ? slices : 0);
    case PrimitiveKind::Cube:
        return 12;
    case PrimitiveKind::Plane:
        return 2 * n * n;
    case PrimitiveKind::Torus:
        return 2 * slices * stacks;
    case PrimitiveKind::House:
        return 16; // the format's list: 9 faces, 7 quads and 2 gables
    }
    return 0;
}

const Material& Scene::materialOf(const Object& object) const {
    static const Material defaults;
    if (!object.material) return defaults;
    auto it = materials.find(*object.material);
    return it == materials.end() ? defaults : it->second;
}

const char* bufferName(Buffer buffer) {
    switch (buffer) {
    case Buffer::Color:
        return "color";
    case Buffer::Depth:
        return "depth";
    case Buffer::Normal:
        return "normal";
    case Buffer::ObjectId:
        return "object_id";
    }
    return "color";
}

bool Output::wants(Buffer buffer) const {
    return std::find(buffers.begin(), buffers.end(), buffer) != buffers.end();
}

std::vector<View> Scene::renderedViews() const {
    if (!views.empty()) return views;
    return {View{"default", camera}};
}

bool Scene::severalImages() const {
    return views.size() > 1 || output.buffers.size() != 1 || output.buffers[0] != Buffer::Color;
}

} // namespace trompe
