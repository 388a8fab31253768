#include "CachedRenders.h"

#include "RenderAnswer.h"
#include "protocol/Hash.h"

#include <algorithm>
#include <cctype>
#include <string_view>

namespace trompe {

Response cachedAnswer(RenderRequest& render, const CachedRender& hit, Services& services) {
    ++services.metrics.cacheHits;
    render.cacheHit = true;
    JobOutcome outcome;
    outcome.result.png = hit.png;
    outcome.result.views = hit.views;
    outcome.result.width = hit.width;
    outcome.result.height = hit.height;
    outcome.sceneHash = hashHex(hit.canonicalScene);
    outcome.renderer = hit.renderer;
    Response res = renderResponse(render, outcome, services);
    if (res.result_int() == 200) res.set("Server-Timing", "cache;desc=hit");
    return res;
}

void cacheRender(const RenderRequest& request, const std::string& body, const JobOutcome& outcome, Services& services) {
    if (!services.cache || request.canonicalScene.empty() || !outcome.result.ok()) return;
    const JobResult& job = outcome.result;
    std::string etag = renderEtag(services.buildId, outcome.sceneHash, Representation::Png);
    services.cache->insert(body, CachedRender{request.canonicalScene, job.png, job.width, job.height, outcome.renderer, job.views}, etag.substr(1, 32));
}

Response cachedPng(const Request& request, const std::string& path, Services& services) {
    const std::string prefix = "/v1/renders/";
    std::string name = path.substr(prefix.size());
    auto hex = [](std::string_view s) {
        return s.size() == 32 && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) || (c >= 'a' && c <= 'f'); });
    };
    // <hex>.png, a single image; <hex>/<view>.<buffer>.png, one of several (format 1.1).
    bool single = name.size() == 36 && name.compare(32, 4, ".png") == 0 && hex(std::string_view(name).substr(0, 32));
    bool several = !single && name.size() > 37 && name[32] == '/' && hex(std::string_view(name).substr(0, 32)) && name.compare(name.size() - 4, 4, ".png") == 0;
    bool wellFormed = single || several;
    auto hit = wellFormed && services.cache ? services.cache->findEtag(name.substr(0, 32)) : nullptr;
    const std::string* png = hit && single && hit->views.empty() ? &hit->png : nullptr;
    std::string etag = "\"" + name.substr(0, 32) + "\"";
    if (hit && several) {
        std::string image = name.substr(33, name.size() - 33 - 4); // <view>.<buffer>
        for (const EncodedView& view : hit->views)
            for (const auto& [buffer, bytes] : view.pngs)
                if (image == view.name + "." + bufferName(buffer)) png = &bytes, etag = "\"" + hashHex(name.substr(0, 32) + "\n" + image) + "\"";
    }
    if (!png)
        return problemResponse(
            404, "not-found", "No such render",
            {{"", wellFormed ? "the render " + path + " is not cached here (evicted, or never rendered by this instance): POST its scene to /v1/render again"
                             : "a render's address is /v1/renders/<32 hex digits of its PNG ETag>.png, or /v1/renders/<hex>/<view>.<buffer>.png for one of "
                               "several images"}});
    auto none = request.find(http::field::if_none_match);
    Response res = none != request.end() && ifNoneMatchMatches(std::string_view(none->value().data(), none->value().size()), etag)
                       ? Response{http::status::not_modified, 11}
                       : makeResponse(http::status::ok, "image/png", *png);
    res.set(http::field::etag, etag);
    res.set(http::field::cache_control, "public, max-age=31536000, immutable");
    return res;
}

} // namespace trompe
