#include "RenderAnswer.h"

#include "FieldText.h"
#include "assets/Base64.h"
#include "protocol/Hash.h"
#include "protocol/JsonText.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>

namespace trompe {

using nlohmann::json;

namespace {

std::string formatDouble(double v) { // the shortest text that reads back as v
    char text[32];
    auto end = std::to_chars(text, text + sizeof text, v).ptr;
    return std::string(text, end);
}

// An image of a several-image render: its address while the cache keeps the render.
std::string imageAddress(const std::string& folderHex, const EncodedView& view, Buffer buffer) {
    return "/v1/renders/" + folderHex + "/" + view.name + "." + bufferName(buffer) + ".png";
}

// Several images (format 1.1): JSON with data URIs, or multipart/mixed with one image/png part per
// view and buffer, in view order and buffers in the order asked. Byte-identical for the same
// scene and build: the boundary comes from the ETag.
Response severalImagesResponse(const JobResult& job, Representation representation, const std::string& renderer, const std::string& etag,
                               const std::string& folderHex) {
    if (representation == Representation::Json) {
        nlohmann::ordered_json views = nlohmann::ordered_json::array();
        for (const EncodedView& view : job.views) {
            nlohmann::ordered_json images = nlohmann::ordered_json::object();
            for (const auto& [buffer, png] : view.pngs) images[bufferName(buffer)] = "data:image/png;base64," + base64Encode(png);
            nlohmann::ordered_json stats = {{"width", job.width}, {"height", job.height}, {"renderer", renderer}};
            stats["near"] = view.near ? nlohmann::ordered_json(*view.near) : nlohmann::ordered_json();
            stats["far"] = view.far ? nlohmann::ordered_json(*view.far) : nlohmann::ordered_json();
            views.push_back({{"name", view.name}, {"images", std::move(images)}, {"stats", std::move(stats)}});
        }
        return makeResponse(http::status::ok, "application/json", jsonText(nlohmann::ordered_json{{"views", std::move(views)}}, 2) + "\n");
    }
    std::string boundary = "trompe-" + etag.substr(1, 32);
    auto contains = [&](const std::string& png) { return png.find(boundary) != std::string::npos; };
    for (int salt = 0;
         std::any_of(job.views.begin(), job.views.end(),
                     [&](const EncodedView& v) { return std::any_of(v.pngs.begin(), v.pngs.end(), [&](const auto& p) { return contains(p.second); }); });
         ++salt)
        boundary = "trompe-" + etag.substr(1, 32) + "-" + std::to_string(salt);
    std::string body;
    for (const EncodedView& view : job.views)
        for (const auto& [buffer, png] : view.pngs) {
            std::string name = view.name + "." + bufferName(buffer);
            body += "--" + boundary + "\r\nContent-Type: image/png\r\nContent-Disposition: inline; name=\"" + name + "\"; filename=\"" + name + ".png\"\r\n";
            if (view.near) body += "X-Near: " + formatDouble(*view.near) + "\r\n";
            if (view.far) body += "X-Far: " + formatDouble(*view.far) + "\r\n";
            body += "Content-Location: " + imageAddress(folderHex, view, buffer) + "\r\n\r\n";
            body += png;
            body += "\r\n";
        }
    body += "--" + boundary + "--\r\n";
    return makeResponse(http::status::ok, "multipart/mixed; boundary=\"" + boundary + "\"", std::move(body));
}

} // namespace

Response preconditionFailed(const std::string& etag) {
    Response res = problemResponse(412, "precondition-failed", "Precondition failed",
                                   {{"", "If-None-Match matches " + etag + ", the ETag of this render: the client has it already"}});
    res.set(http::field::etag, etag);
    return res;
}

Response renderResponse(const RenderRequest& request, const JobOutcome& outcome, const Services& services) {
    const JobResult& job = outcome.result;
    if (!job.ok()) {
        Response res = problemResponse(job.problems, job.byteOffset);
        if (job.status() == 503) res.set(http::field::retry_after, "1");
        return res;
    }
    if (request.kind == JobKind::Compare) {
        Response res = makeResponse(http::status::ok, "application/json", job.json);
        char timing[64];
        std::snprintf(timing, sizeof timing, "compare;dur=%.3f", job.parseMs + job.stages.uploadMs + job.stages.drawMs + job.stages.readbackMs);
        res.set("Server-Timing", timing);
        if (!job.referenceCache.empty()) res.set("X-Cache", job.referenceCache);
        return res;
    }
    char timing[256];
    std::snprintf(timing, sizeof timing, "parse;dur=%.3f, upload;dur=%.3f, draw;dur=%.3f, readback;dur=%.3f, encode;dur=%.3f", job.parseMs, job.stages.uploadMs,
                  job.stages.drawMs, job.stages.readbackMs, job.encodeMs);
    if (!job.views.empty()) {
        auto representation = negotiateSeveral(request.accept);
        if (!representation) return notAcceptableFor(true);
        std::string etag = renderEtag(services.buildId, outcome.sceneHash, *representation);
        if (!request.ifNoneMatch.empty() && ifNoneMatchMatches(request.ifNoneMatch, etag)) return preconditionFailed(etag);
        // The images stay at /v1/renders/<hex>/<view>.<buffer>.png while the cache keeps them.
        std::string folder = renderEtag(services.buildId, outcome.sceneHash, Representation::Png).substr(1, 32);
        Response res = severalImagesResponse(job, *representation, outcome.renderer, etag, folder);
        res.set(http::field::etag, etag);
        res.set(http::field::vary, "Accept");
        res.set("Server-Timing", timing);
        if (representation == Representation::Json) {
            std::string links;
            for (const EncodedView& view : job.views)
                for (const auto& [buffer, png] : view.pngs)
                    links += (links.empty() ? "<" : ", <") + imageAddress(folder, view, buffer) + ">; rel=\"item\"; type=\"image/png\"";
            res.set(http::field::link, links);
        }
        res.set("X-Cache", request.cacheHit ? "hit" : "miss");
        return res;
    }
    if (!negotiate(request.accept)) return notAcceptableFor(false);
    Response res;
    if (request.representation == Representation::Png) {
        res = makeResponse(http::status::ok, "image/png", job.png);
    } else {
        // No timings here: they vary, and the same scene on the same build must give the same bytes.
        json stats = {{"width", job.width}, {"height", job.height}, {"renderer", outcome.renderer}};
        res = jsonResponse(http::status::ok, {{"png", "data:image/png;base64," + base64Encode(job.png)}, {"stats", stats}});
    }
    std::string etag = renderEtag(services.buildId, outcome.sceneHash, request.representation);
    if (!request.ifNoneMatch.empty() && ifNoneMatchMatches(request.ifNoneMatch, etag)) return preconditionFailed(etag);
    res.set(http::field::etag, etag);
    res.set(http::field::vary, "Accept");
    res.set("Server-Timing", timing);
    // Where the PNG stays while the cache keeps it (GET it, with If-None-Match for a 304).
    std::string location = "/v1/renders/" + renderEtag(services.buildId, outcome.sceneHash, Representation::Png).substr(1, 32) + ".png";
    if (request.representation == Representation::Png)
        res.set(http::field::content_location, location);
    else
        res.set(http::field::link, "<" + location + ">; rel=\"alternate\"; type=\"image/png\"");
    res.set("X-Cache", request.cacheHit ? "hit" : "miss");
    return res;
}

std::string renderEtag(const std::string& buildId, const std::string& sceneHash, Representation representation) {
    const char* name = representation == Representation::Png ? "png" : representation == Representation::Json ? "json" : "multipart";
    return "\"" + hashHex(buildId + "\n" + sceneHash + "\n" + name) + "\"";
}

bool ifNoneMatchMatches(std::string_view field, std::string_view etag) {
    auto opaque = [](std::string_view tag) {
        if (tag.rfind("W/", 0) == 0) tag.remove_prefix(2);
        return tag;
    };
    size_t at = 0;
    while (at < field.size()) {
        size_t comma = field.find(',', at);
        std::string tag = trim(field.substr(at, comma == std::string_view::npos ? std::string_view::npos : comma - at));
        if (tag == "*" || (!tag.empty() && opaque(tag) == opaque(etag))) return true;
        if (comma == std::string_view::npos) break;
        at = comma + 1;
    }
    return false;
}

} // namespace trompe
