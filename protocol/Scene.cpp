// What the scene's own structs answer (protocol/Scene.h, SceneParser.h).
#include "SceneParser.h"

#include <algorithm>

namespace trompe {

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
    case Buffer::Uv:
        return "uv";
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

bool Scene::blends() const {
    return std::any_of(objects.begin(), objects.end(), [&](const Object& o) { return o.visible && materialOf(o).alphaMode == AlphaMode::Blend; });
}

bool Scene::severalImages() const {
    return views.size() > 1 || output.buffers.size() != 1 || output.buffers[0] != Buffer::Color;
}

} // namespace trompe
