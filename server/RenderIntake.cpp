#include "RenderIntake.h"

#include "Admission.h"
#include "CachedRenders.h"
#include "FieldText.h"
#include "RenderAnswer.h"
#include "protocol/CanonicalScene.h"
#include "protocol/Hash.h"

#include <optional>
#include <stdexcept>
#include <utility>

namespace trompe {

namespace {

// The body of a render or comparison, checked as far as it can be without a worker: a large one's
// budget, a small one parsed (its problems, its representation, its cost, its cache entry).
Routed checkBody(RenderRequest& render, Services& services, bool bodyCounted, bool cacheable) {
    // The worker parses again (and reads mesh files and textures, which only it may do).
    // A large body is not parsed here (that is a worker's), but its values are counted: a
    // document over the budget is refused at once (60 MB of "0," in ~70 ms of scanning)
    // instead of being copied to a worker first.
    if (!bodyCounted && (render.kind == JobKind::Render || render.kind == JobKind::Compare) && render.body.size() > services.config.preParseBytes) {
        if (Expected<void, Problem> within = checkParseBudget(render.body, JobLimits{services.config.maxSceneMemory}.parseBudget()); !within)
            return renderResponse(render, JobOutcome{overBudgetFailure(within.error()), "", ""}, services);
    }
    if (render.kind == JobKind::Render && render.body.size() <= services.config.preParseBytes) {
        ParseResult parsed = parseScene(render.body);
        if (!parsed.ok()) return renderResponse(render, JobOutcome{failureOf(parsed), "", ""}, services);
        auto chosen = parsed.value->severalImages() ? negotiateSeveral(render.accept) : negotiate(render.accept);
        if (!chosen) return notAcceptableFor(parsed.value->severalImages());
        render.representation = *chosen;
        // A small body can still ask for GiBs (16 checker textures of 4096²): refused here, at once.
        if (auto refused = admissionFailure(*parsed.value, JobLimits{services.config.maxSceneMemory}))
            return renderResponse(render, JobOutcome{*refused, "", ""}, services);
        // The same scene spelled otherwise is in the cache; a client that has it gets 412.
        if (cacheable || !render.ifNoneMatch.empty()) {
            std::string canonical = canonicalSceneJson(*parsed.value);
            if (cacheable) {
                if (auto hit = services.cache->findScene(canonical)) {
                    services.cache->addBody(render.body, canonical);
                    return cachedAnswer(render, *hit, services);
                }
                ++services.metrics.cacheMisses;
                render.canonicalScene = canonical;
            }
            std::string etag = renderEtag(services.buildId, hashHex(canonical), render.representation);
            if (!render.ifNoneMatch.empty() && ifNoneMatchMatches(render.ifNoneMatch, etag)) return preconditionFailed(etag);
        }
    }
    if (render.kind == JobKind::Compare && render.body.size() <= services.config.preParseBytes) {
        CompareParseResult parsed = parseCompareRequest(render.body);
        if (!parsed.ok()) return renderResponse(render, JobOutcome{failureOf(parsed), "", ""}, services);
        if (parsed.value->expectedScene)
            if (auto refused = admissionFailure(*parsed.value->expectedScene, JobLimits{services.config.maxSceneMemory}, "/expected"))
                return renderResponse(render, JobOutcome{*refused, "", ""}, services);
    }
    return std::move(render);
}

} // namespace

Routed postRender(Request& request, Services& services, const std::string& path, bool bodyCounted) {
    bool compare = path == "/v1/compare";
    if (services.draining) {
        Response res = problemResponse(503, "draining", "The service is shutting down",
                                       {{"", "the service is draining and takes no new renders; retry on another instance"}});
        res.set(http::field::retry_after, "1");
        return res;
    }
    auto type = request.find(http::field::content_type);
    std::string media = type == request.end() ? "" : mediaType(std::string_view(type->value().data(), type->value().size()));
    if (media != "application/json")
        return problemResponse(
            415, "unsupported-media-type", "The body must be application/json",
            {{"", "Content-Type is \"" + (type == request.end() ? std::string() : std::string(type->value())) + "\", expected application/json"}});
    auto accept = request.find(http::field::accept);
    std::string acceptText = accept == request.end() ? "" : std::string(accept->value());
    // A comparison answers JSON only.
    // A render's answer depends on the scene too (several images are never image/png), so
    // only an Accept that allows none of the three is refused before the scene is read.
    std::optional<Representation> representation;
    if (!compare) {
        representation = negotiate(acceptText);
        if (!representation && negotiateSeveral(acceptText)) representation = Representation::Json; // decided once the scene is known
    } else if (trim(acceptText).empty() || qualityOf(acceptText, "application", "json") > 0) {
        representation = Representation::Json;
    }
    if (!representation)
        return problemResponse(406, "not-acceptable", "No acceptable representation",
                               {{"", compare ? "Accept does not allow application/json, the only answer of /v1/compare"
                                             : "Accept allows none of image/png, application/json and multipart/mixed"}});
    RenderRequest render{std::move(request.body()), *representation, compare ? JobKind::Compare : JobKind::Render};
    render.accept = acceptText;
    if (services.config.testHooks) {
        auto hook = request.find("X-Trompe-Test");
        if (hook != request.end() && hook->value() == "throw") throw std::runtime_error("X-Trompe-Test: throw");
        if (hook != request.end() && hook->value() == "crash") render.kind = JobKind::TestCrash;
        if (hook != request.end() && hook->value() == "hang") render.kind = JobKind::TestHang;
    }
    if (auto none = request.find(http::field::if_none_match); none != request.end()) render.ifNoneMatch = std::string(none->value());
    // A body seen before is answered from the cache, unparsed: the same bytes give the same image.
    bool small = render.body.size() <= services.config.preParseBytes;
    bool cacheable = services.cache && render.kind == JobKind::Render && small;
    if (cacheable)
        if (auto hit = services.cache->findBody(render.body)) return cachedAnswer(render, *hit, services);
    return checkBody(render, services, bodyCounted, cacheable);
}

} // namespace trompe
