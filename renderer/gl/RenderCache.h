// What the GL renderer keeps across renders (GlRenderer::setCacheBudget): meshes (tessellated or
// inline), their GPU buffers per vertex layout, textures uploaded per sampling. Keys are the full
// content, never a digest alone: a mesh's definition (its primitive parameters, or its arrays'
// bytes), a texture's source and sampling. One LRU list and byte budget for all, trimmed after
// each frame, so that a frame never loses what it is using.
#pragma once

#include "GpuShadows.h"
#include "MeshUpload.h"

#include <list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace trompe::gl {

struct CacheStats {
    uint64_t meshHits = 0, meshMisses = 0, textureHits = 0, textureMisses = 0, evictions = 0;
    size_t bytes = 0, budget = 0;
};

class RenderCache {
public:
    struct Entry {
        std::shared_ptr<const MeshData> mesh;                // mesh entries, and the mesh a GPU mesh was made from (kept alive: its address is in the key)
        std::optional<GpuMesh> gpu;                          // GPU mesh entries
        std::optional<Texture> texture;                      // texture entries
        int width = 0, height = 0;                           // texture size entries: the texels' size
        std::optional<GpuShadows> shadows;                   // shadow entries (Shadows.h)
        std::vector<std::shared_ptr<const MeshData>> meshes; // ...and the meshes whose addresses are in their key
        size_t bytes = 0;
    };

    size_t budget = size_t(128) << 20;
    CacheStats stats; // bytes and budget filled by statsNow()

    // The entry, now the most recently used; nullptr if absent.
    Entry* find(const std::string& key);
    // Adds or replaces the entry of `key` (one per key); its bytes are counted with the key's.
    Entry& insert(std::string key, Entry entry);
    // After a frame: what the frame used stays if it fits, oldest out first.
    void trim();
    size_t bytes() const { return bytes_; }
    size_t size() const { return lru_.size(); }
    CacheStats statsNow() const;

private:
    size_t bytes_ = 0;
    std::list<std::pair<std::string, Entry>> lru_;                         // most recent first
    std::unordered_map<std::string_view, decltype(lru_)::iterator> index_; // views the keys in `lru_`
};

// A mesh's definition as bytes; empty for a mesh file (read before rendering, never here).
std::string meshKey(const Mesh& mesh);
// A texture's source and sampling as bytes, for one output colour space and bit depth (`deep`: 16).
std::string textureKey(const trompe::Texture& texture, bool srgbOutput, bool deep);
size_t meshBytes(const MeshData& m);

} // namespace trompe::gl
