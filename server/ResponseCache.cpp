#include "ResponseCache.h"

namespace trompe {

namespace {
// What an entry costs besides its PNG: the strings and the three index nodes, roughly.
constexpr size_t entryOverhead = 512;
} // namespace

std::shared_ptr<const CachedRender> ResponseCache::found(Lru::iterator it) {
    lru_.splice(lru_.begin(), lru_, it);
    return it->render;
}

std::shared_ptr<const CachedRender> ResponseCache::findBody(const std::string& body) {
    auto it = byBody_.find(body);
    if (it == byBody_.end()) return nullptr;
    return found(it->second);
}

std::shared_ptr<const CachedRender> ResponseCache::findScene(const std::string& canonicalScene) {
    auto it = byScene_.find(canonicalScene);
    if (it == byScene_.end()) return nullptr;
    return found(it->second);
}

std::shared_ptr<const CachedRender> ResponseCache::findEtag(const std::string& etagHex) {
    auto it = byEtag_.find(etagHex);
    if (it == byEtag_.end()) return nullptr;
    return found(it->second);
}

void ResponseCache::addBody(const std::string& body, const std::string& canonicalScene) {
    auto known = byScene_.find(canonicalScene);
    if (known == byScene_.end()) return;
    Entry& entry = *known->second;
    if (!byBody_.count(body) && body.size() + 64 <= budget_) {
        entry.bodies.push_back(body);
        entry.cost += body.size() + 64;
        bytes_ += body.size() + 64;
        byBody_[entry.bodies.back()] = known->second;
    }
    lru_.splice(lru_.begin(), lru_, known->second);
    evictPast(budget_);
}

void ResponseCache::insert(const std::string& body, CachedRender render, const std::string& etagHex) {
    if (byScene_.count(render.canonicalScene)) return addBody(body, render.canonicalScene); // the same scene spelled another way
    size_t images = 0;
    for (const EncodedView& view : render.views)
        for (const auto& [buffer, png] : view.pngs) images += png.size() + view.name.size() + 64;
    size_t cost = render.png.size() + images + render.canonicalScene.size() + render.renderer.size() + etagHex.size() + body.size() + entryOverhead;
    if (cost > budget_) return;
    evictPast(budget_ - cost);
    lru_.push_front(Entry{std::make_shared<const CachedRender>(std::move(render)), etagHex, {body}, cost});
    bytes_ += cost;
    // The indexes view the entry's own strings, which stay put until it is evicted.
    const Entry& entry = lru_.front();
    byScene_[entry.render->canonicalScene] = lru_.begin();
    byEtag_[entry.etagHex] = lru_.begin();
    byBody_[entry.bodies.front()] = lru_.begin();
}

void ResponseCache::evictPast(size_t budget) {
    while (bytes_ > budget && !lru_.empty()) {
        Entry& last = lru_.back();
        byScene_.erase(last.render->canonicalScene);
        byEtag_.erase(last.etagHex);
        for (const std::string& body : last.bodies) byBody_.erase(body);
        bytes_ -= last.cost;
        ++evictions;
        lru_.pop_back();
    }
}

} // namespace trompe
