#include "RenderCache.h"

namespace trompe::gl {

RenderCache::Entry* RenderCache::find(const std::string& key) {
    auto it = index_.find(key);
    if (it == index_.end()) return nullptr;
    lru_.splice(lru_.begin(), lru_, it->second);
    return &it->second->second;
}

RenderCache::Entry& RenderCache::insert(std::string key, Entry entry) {
    if (auto it = index_.find(key); it != index_.end()) { // replaced: one entry per key
        bytes_ -= it->second->second.bytes;
        auto old = it->second;
        index_.erase(it);
        lru_.erase(old);
    }
    entry.bytes += key.size() + 128;
    bytes_ += entry.bytes;
    lru_.emplace_front(std::move(key), std::move(entry));
    index_[lru_.front().first] = lru_.begin();
    return lru_.front().second;
}

void RenderCache::trim() {
    while (bytes_ > budget && !lru_.empty()) {
        bytes_ -= lru_.back().second.bytes;
        index_.erase(std::string_view(lru_.back().first));
        lru_.pop_back();
        ++stats.evictions;
    }
}

CacheStats RenderCache::statsNow() const {
    CacheStats s = stats;
    s.bytes = bytes_;
    s.budget = budget;
    return s;
}

namespace {

template <class T> void appendBytes(std::string& key, const std::vector<T>& v) {
    size_t n = v.size();
    key.append(reinterpret_cast<const char*>(&n), sizeof n);
    key.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

template <class T> void appendValue(std::string& key, const T& value) {
    key.append(reinterpret_cast<const char*>(&value), sizeof value);
}

} // namespace

std::string meshKey(const Mesh& mesh) {
    std::string key;
    appendValue(key, mesh.computeNormals.has_value() ? int(*mesh.computeNormals) : -1);
    appendValue(key, mesh.normalWeighting);
    appendValue(key, mesh.creaseAngle);
    if (auto* p = std::get_if<Primitive>(&mesh.source)) {
        key += "primitive";
        appendValue(key, p->kind);
        for (double v : {p->radius, p->height, p->size, p->tube}) appendValue(key, v);
        for (int v : {p->slices, p->stacks, p->subdivisions, int(p->caps)}) appendValue(key, v);
    } else if (auto* m = std::get_if<InlineMesh>(&mesh.source)) {
        key += "inline";
        appendBytes(key, m->positions);
        appendBytes(key, m->indices);
        appendBytes(key, m->normals);
        appendBytes(key, m->uvs);
        appendBytes(key, m->colors);
    } else {
        return {};
    }
    return key;
}

std::string textureKey(const trompe::Texture& texture, bool srgbOutput, bool deep) {
    std::string key = "texture";
    appendValue(key, texture.source.index());
    if (auto* image = std::get_if<ImageSource>(&texture.source)) {
        appendValue(key, image->dataUri.size());
        key += image->dataUri;
        key += image->bytes;
    } else if (auto* texels = std::get_if<TexelSource>(&texture.source)) {
        appendValue(key, texels->width), appendValue(key, texels->height);
        appendBytes(key, texels->rgba8);
    } else if (auto* checker = std::get_if<CheckerSource>(&texture.source)) {
        for (int v : {checker->width, checker->height, checker->cellsX, checker->cellsY}) appendValue(key, v);
        appendValue(key, checker->color0), appendValue(key, checker->color1);
    } else if (auto* grid = std::get_if<UvGridSource>(&texture.source)) {
        appendValue(key, grid->width), appendValue(key, grid->height);
    } else {
        return {};
    }
    appendValue(key, texture.wrapS), appendValue(key, texture.wrapT), appendValue(key, texture.borderColor);
    appendValue(key, texture.filter), appendValue(key, texture.anisotropy), appendValue(key, srgbOutput), appendValue(key, deep);
    return key;
}

size_t meshBytes(const MeshData& m) {
    return (m.positions.size() + m.normals.size() + m.uvs.size() + m.colors.size()) * sizeof(float) + m.indices.size() * sizeof(uint32_t);
}

} // namespace trompe::gl
