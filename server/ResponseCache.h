// Finished renders kept by the server, so that a repeated scene is answered without a worker:
// found by the exact bytes of its body, by its canonical scene (defaults applied, so another
// spelling of the same scene hits too) and by its PNG's ETag (GET /v1/renders/<etag>.png). Keys
// are compared in full, never by a digest alone, so no crafted body can be served another's
// image. Only bodies the server parses itself are kept (the canonical scene is known before the
// render). A budget in bytes, least recently used out first. The loop thread owns it.
#pragma once

#include "RenderJob.h"
#include "protocol/CanonicalScene.h"

#include <cstddef>
#include <cstdint>
#include <list>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>

namespace trompe {

struct CachedRender {
    std::string canonicalScene; // canonicalSceneJson of the scene
    std::string png;
    int width = 0, height = 0;
    std::string renderer;
    std::vector<EncodedView> views; // several images (format 1.1); png is then empty
};

class ResponseCache {
public:
    explicit ResponseCache(size_t budgetBytes) : budget_(budgetBytes) {}

    // The render of a body seen before, of a canonical scene, or of a PNG ETag (its hex, no
    // quotes); null when absent. Each makes the entry the most recent.
    std::shared_ptr<const CachedRender> findBody(const std::string& body);
    std::shared_ptr<const CachedRender> findScene(const std::string& canonicalScene);
    std::shared_ptr<const CachedRender> findEtag(const std::string& etagHex);

    // Keeps a render under its body too, evicting the least recently used past the budget; one
    // larger than the budget is not kept.
    void insert(const std::string& body, CachedRender render, const std::string& etagHex);
    // One more body for a scene already kept (another spelling of it); nothing when it is not.
    void addBody(const std::string& body, const std::string& canonicalScene);

    size_t bytes() const { return bytes_; }
    size_t budget() const { return budget_; }
    size_t entries() const { return lru_.size(); }
    uint64_t evictions = 0;

private:
    struct Entry {
        std::shared_ptr<const CachedRender> render;
        std::string etagHex;
        std::list<std::string> bodies; // the bodies that gave this scene
        size_t cost = 0;
    };
    using Lru = std::list<Entry>; // most recent first
    std::shared_ptr<const CachedRender> found(Lru::iterator it);
    void evictPast(size_t budget);

    size_t budget_, bytes_ = 0;
    Lru lru_;
    std::unordered_map<std::string_view, Lru::iterator> byScene_, byEtag_, byBody_;
};

} // namespace trompe
