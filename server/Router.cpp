#include "Router.h"

#include "Admission.h"
#include "Examples.h"
#include "ProcessStats.h"
#include "assets/Base64.h"
#include "protocol/CanonicalScene.h"
#include "protocol/Hash.h"
#include "protocol/JsonText.h"
#include "protocol/Schema.h"
#include "server/StaticText.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <functional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace trompe {

using nlohmann::json;

namespace {

Response makeResponse(http::status status, std::string_view contentType, std::string body) {
    Response res{status, 11};
    res.set(http::field::content_type, boost::beast::string_view(contentType.data(), contentType.size()));
    res.body() = std::move(body);
    return res;
}

Response jsonResponse(http::status status, const json& body) {
    return makeResponse(status, "application/json", jsonText(body, 2) + "\n");
}

// GET /v1/openapi.json: server/static/openapi.json with the scene's JSON Schema in
// components/schemas/Scene (its "#/$defs/..." references pointed there, and the document's
// "/v1/schema" ones at it), so that a saved copy resolves offline. Built once.
const std::string& openapiDocument() {
    static const std::string text = [] {
        json scene = json::parse(schemaText);
        scene.erase("$schema"); // the OpenAPI 3.1 dialect is 2020-12 already
        scene.erase("$id");     // its $defs are reached by JSON Pointer from the document's root
        std::function<void(json&)> point = [&](json& j) {
            if (j.is_array())
                for (json& v : j) point(v);
            if (!j.is_object()) return;
            for (auto& [key, value] : j.items()) {
                if (key == "$ref" && value.is_string()) {
                    const std::string& ref = value.get_ref<const std::string&>();
                    if (ref.rfind("#/$defs/", 0) == 0)
                        value = "#/components/schemas/Scene/$defs/" + ref.substr(8);
                    else if (ref == "/v1/schema")
                        value = "#/components/schemas/Scene";
                } else {
                    point(value);
                }
            }
        };
        json doc = json::parse(openapiText);
        point(doc);
        point(scene);
        doc["components"]["schemas"]["Scene"] = std::move(scene);
        return jsonText(doc, 2) + "\n";
    }();
    return text;
}

std::string trim(std::string_view s) {
    size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    return std::string(s.substr(b, e - b));
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// The media type of a Content-Type, without parameters, lower-cased.
std::string mediaType(std::string_view contentType) {
    return lower(trim(contentType.substr(0, contentType.find(';'))));
}

// A POST whose If-None-Match matches the render it would get: RFC 9110 §13.1.2 says 412.
Response preconditionFailed(const std::string& etag) {
    Response res = problemResponse(412, "precondition-failed", "Precondition failed",
                                   {{"", "If-None-Match matches " + etag + ", the ETag of this render: the client has it already"}});
    res.set(http::field::etag, etag);
    return res;
}

// A render answered from the response cache: the bytes a worker would give.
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

// GET /v1/renders/<etag>.png: a cached render's PNG, immutable; 304 on a matching If-None-Match;
// 404 once evicted (the client POSTs the scene again).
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

Response metricsResponse(const Services& s) {
    std::ostringstream out;
    out << "# HELP trompe_build_info The build serving, as a label.\n# TYPE trompe_build_info gauge\n";
    out << "trompe_build_info{version=\"" << s.buildId << "\"} 1\n";
    if (auto self = processStats(::getpid())) {
        out << "# HELP process_resident_memory_bytes The server process's resident memory.\n# TYPE process_resident_memory_bytes gauge\n";
        out << "process_resident_memory_bytes " << self->residentBytes << "\n";
        out << "# HELP process_open_fds The server process's open file descriptors.\n# TYPE process_open_fds gauge\n";
        out << "process_open_fds " << self->openFds << "\n";
        out << "# HELP process_cpu_seconds_total The server process's user and system CPU time.\n# TYPE process_cpu_seconds_total counter\n";
        out << "process_cpu_seconds_total " << self->cpuSeconds << "\n";
    }
    if (s.pool) {
        std::ostringstream rss, fds, cpu;
        for (auto [slot, pid] : s.pool->workerPids())
            if (auto w = processStats(pid)) {
                std::string labels = "{slot=\"" + std::to_string(slot) + "\",pid=\"" + std::to_string(pid) + "\"}";
                rss << "trompe_worker_resident_memory_bytes" << labels << " " << w->residentBytes << "\n";
                fds << "trompe_worker_open_fds" << labels << " " << w->openFds << "\n";
                cpu << "trompe_worker_cpu_seconds_total" << labels << " " << w->cpuSeconds << "\n";
            }
        out << "# HELP trompe_worker_resident_memory_bytes Each worker process's resident memory.\n# TYPE trompe_worker_resident_memory_bytes gauge\n"
            << rss.str();
        // Each worker's mesh and texture caches (GlRenderer), as of its last job; workers gone are dropped.
        std::ostringstream hits, misses, evictions, bytes, budget, fbBytes, fbBudget;
        std::set<int> alive;
        for (auto [slot, pid] : s.pool->workerPids()) {
            alive.insert(pid);
            auto it = s.metrics.workerRenderCaches.find(pid);
            if (it == s.metrics.workerRenderCaches.end()) continue;
            const JobResult::CacheCounters& c = it->second;
            std::string labels = "slot=\"" + std::to_string(slot) + "\",pid=\"" + std::to_string(pid) + "\"";
            hits << "trompe_worker_render_cache_hits_total{" << labels << ",kind=\"mesh\"} " << c.meshHits << "\n";
            hits << "trompe_worker_render_cache_hits_total{" << labels << ",kind=\"texture\"} " << c.textureHits << "\n";
            misses << "trompe_worker_render_cache_misses_total{" << labels << ",kind=\"mesh\"} " << c.meshMisses << "\n";
            misses << "trompe_worker_render_cache_misses_total{" << labels << ",kind=\"texture\"} " << c.textureMisses << "\n";
            hits << "trompe_worker_render_cache_hits_total{" << labels << ",kind=\"framebuffer\"} " << c.framebufferHits << "\n";
            misses << "trompe_worker_render_cache_misses_total{" << labels << ",kind=\"framebuffer\"} " << c.framebufferAllocations << "\n";
            fbBytes << "trompe_worker_framebuffer_bytes{" << labels << "} " << c.framebufferBytes << "\n";
            fbBudget << "trompe_worker_framebuffer_budget_bytes{" << labels << "} " << c.framebufferBudget << "\n";
            evictions << "trompe_worker_render_cache_evictions_total{" << labels << "} " << c.evictions << "\n";
            bytes << "trompe_worker_render_cache_bytes{" << labels << "} " << c.bytes << "\n";
            budget << "trompe_worker_render_cache_budget_bytes{" << labels << "} " << c.budget << "\n";
        }
        for (auto it = s.metrics.workerRenderCaches.begin(); it != s.metrics.workerRenderCaches.end();)
            it = alive.count(it->first) ? std::next(it) : s.metrics.workerRenderCaches.erase(it);
        out << "# HELP trompe_worker_render_cache_hits_total Meshes, textures and framebuffers a worker found in its caches.\n"
               "# TYPE trompe_worker_render_cache_hits_total counter\n"
            << hits.str();
        out << "# HELP trompe_worker_render_cache_misses_total Meshes, textures and framebuffers a worker built, decoded or allocated anew.\n"
               "# TYPE trompe_worker_render_cache_misses_total counter\n"
            << misses.str();
        out << "# HELP trompe_worker_render_cache_evictions_total Entries a worker's caches let go to stay in budget.\n"
               "# TYPE trompe_worker_render_cache_evictions_total counter\n"
            << evictions.str();
        out << "# HELP trompe_worker_render_cache_bytes What a worker's caches hold.\n# TYPE trompe_worker_render_cache_bytes gauge\n" << bytes.str();
        out << "# HELP trompe_worker_render_cache_budget_bytes A worker's cache budget.\n# TYPE trompe_worker_render_cache_budget_bytes gauge\n"
            << budget.str();
        out << "# HELP trompe_worker_framebuffer_bytes The framebuffers and readback buffer a worker keeps for its next frame (as of its last "
               "job; above 32 MiB they go after 1 s idle).\n# TYPE trompe_worker_framebuffer_bytes gauge\n"
            << fbBytes.str();
        out << "# HELP trompe_worker_framebuffer_budget_bytes What a worker may keep of framebuffers.\n# TYPE trompe_worker_framebuffer_budget_bytes gauge\n"
            << fbBudget.str();
        out << "# HELP trompe_worker_open_fds Each worker process's open file descriptors.\n# TYPE trompe_worker_open_fds gauge\n" << fds.str();
        out << "# HELP trompe_worker_cpu_seconds_total Each worker process's user and system CPU time (from its start).\n"
               "# TYPE trompe_worker_cpu_seconds_total counter\n"
            << cpu.str();
    }
    out << "# HELP trompe_responses_total HTTP responses by status.\n# TYPE trompe_responses_total counter\n";
    for (auto& [status, count] : s.metrics.responsesByStatus) out << "trompe_responses_total{status=\"" << status << "\"} " << count << "\n";
    if (s.cache) {
        out << "# HELP trompe_response_cache_hits_total Renders answered from the response cache.\n# TYPE trompe_response_cache_hits_total counter\n";
        out << "trompe_response_cache_hits_total " << s.metrics.cacheHits << "\n";
        out << "# HELP trompe_response_cache_misses_total Cacheable renders not in the cache.\n# TYPE trompe_response_cache_misses_total counter\n";
        out << "trompe_response_cache_misses_total " << s.metrics.cacheMisses << "\n";
        out << "# HELP trompe_response_cache_evictions_total Renders evicted from the response cache.\n# TYPE trompe_response_cache_evictions_total counter\n";
        out << "trompe_response_cache_evictions_total " << s.cache->evictions << "\n";
        out << "# HELP trompe_response_cache_bytes Bytes the response cache holds.\n# TYPE trompe_response_cache_bytes gauge\n";
        out << "trompe_response_cache_bytes " << s.cache->bytes() << "\n";
        out << "# HELP trompe_response_cache_budget_bytes The response cache's budget (--response-cache).\n# TYPE trompe_response_cache_budget_bytes gauge\n";
        out << "trompe_response_cache_budget_bytes " << s.cache->budget() << "\n";
        out << "# HELP trompe_response_cache_entries Renders the response cache holds.\n# TYPE trompe_response_cache_entries gauge\n";
        out << "trompe_response_cache_entries " << s.cache->entries() << "\n";
    }
    out << "# HELP trompe_renders_total Renders completed by a worker.\n# TYPE trompe_renders_total counter\n";
    out << "trompe_renders_total " << s.metrics.renders << "\n";
    out << "# HELP trompe_render_seconds_total Time workers spent on completed renders.\n# TYPE trompe_render_seconds_total counter\n";
    out << "trompe_render_seconds_total " << s.metrics.renderSecondsTotal << "\n";
    if (s.pool) {
        const auto& c = s.pool->counters();
        out << "# HELP trompe_workers_started_total Worker processes started.\n# TYPE trompe_workers_started_total counter\n";
        out << "trompe_workers_started_total " << c.started << "\n";
        out << "# HELP trompe_worker_crashes_total Workers that died during a job.\n# TYPE trompe_worker_crashes_total counter\n";
        out << "trompe_worker_crashes_total " << c.crashed << "\n";
        out << "# HELP trompe_worker_timeouts_total Workers stopped at a render deadline.\n# TYPE trompe_worker_timeouts_total counter\n";
        out << "trompe_worker_timeouts_total " << c.timedOut << "\n";
        out << "# HELP trompe_jobs_in_flight Jobs queued or running.\n# TYPE trompe_jobs_in_flight gauge\n";
        out << "trompe_jobs_in_flight " << s.pool->inFlight() << "\n";
        out << "# HELP trompe_queue_depth Jobs waiting for a worker.\n# TYPE trompe_queue_depth gauge\n";
        out << "trompe_queue_depth " << s.pool->queued() << "\n";
        out << "# HELP trompe_workers_ready Workers with a GL context up.\n# TYPE trompe_workers_ready gauge\n";
        out << "trompe_workers_ready " << s.pool->readyWorkers() << "\n";
        out << "# HELP trompe_workers_crash_looping Worker slots whose last three or more starts failed.\n"
               "# TYPE trompe_workers_crash_looping gauge\n";
        out << "trompe_workers_crash_looping " << s.pool->crashLooping() << "\n";
        out << "# HELP trompe_worker_spawn_failures_total Worker starts that failed (retried with back-off).\n"
               "# TYPE trompe_worker_spawn_failures_total counter\n";
        out << "trompe_worker_spawn_failures_total " << c.spawnFailures << "\n";
        out << "# HELP trompe_jobs_expired_total Jobs answered 503 after waiting past the queue deadline.\n"
               "# TYPE trompe_jobs_expired_total counter\n";
        out << "trompe_jobs_expired_total " << c.expired << "\n";
    }
    out << "# HELP trompe_internal_errors_total Exceptions caught by a last-resort handler; the service carried on.\n"
           "# TYPE trompe_internal_errors_total counter\n";
    out << "trompe_internal_errors_total " << s.metrics.internalErrors << "\n";
    out << "# HELP trompe_connections_open Open client connections.\n# TYPE trompe_connections_open gauge\n";
    out << "trompe_connections_open " << s.metrics.connectionsOpen << "\n";
    out << "# HELP trompe_connections_refused_total Connections answered 503 and closed past --max-connections.\n"
           "# TYPE trompe_connections_refused_total counter\n";
    out << "trompe_connections_refused_total " << s.metrics.connectionsRefused << "\n";
    out << "# HELP trompe_accept_backoffs_total Pauses of the listener after accept failed (file descriptors exhausted).\n"
           "# TYPE trompe_accept_backoffs_total counter\n";
    out << "trompe_accept_backoffs_total " << s.metrics.acceptBackoffs << "\n";
    out << "# HELP trompe_job_duration_seconds Render and compare jobs from submission to the worker's answer, queueing included.\n"
           "# TYPE trompe_job_duration_seconds histogram\n";
    for (auto [kind, h] : {std::pair{"render", &s.metrics.renderJobSeconds}, std::pair{"compare", &s.metrics.compareJobSeconds}}) {
        uint64_t cumulative = 0;
        for (size_t i = 0; i < std::size(Histogram::bounds); ++i) {
            cumulative += h->counts[i];
            out << "trompe_job_duration_seconds_bucket{kind=\"" << kind << "\",le=\"" << Histogram::bounds[i] << "\"} " << cumulative << "\n";
        }
        out << "trompe_job_duration_seconds_bucket{kind=\"" << kind << "\",le=\"+Inf\"} " << h->count << "\n";
        out << "trompe_job_duration_seconds_sum{kind=\"" << kind << "\"} " << h->sum << "\n";
        out << "trompe_job_duration_seconds_count{kind=\"" << kind << "\"} " << h->count << "\n";
    }
    return makeResponse(http::status::ok, "text/plain; version=0.0.4", out.str());
}

} // namespace

Response problemResponse(int status, const std::string& slug, const std::string& title, const std::vector<Problem>& problems,
                         std::optional<size_t> byteOffset) {
    json body;
    body["type"] = "urn:trompe:problem:" + slug;
    body["title"] = title;
    body["status"] = status;
    body["detail"] = problems.empty() ? title : problems.front().detail;
    body["pointer"] = problems.empty() ? "" : problems.front().pointer;
    if (byteOffset) body["offset"] = *byteOffset;
    body["errors"] = json::array();
    for (const Problem& p : problems) body["errors"].push_back({{"pointer", p.pointer}, {"detail", p.detail}});
    return makeResponse(http::status(status), "application/problem+json", jsonText(body, 2) + "\n");
}

namespace {

// The q of the most specific range of `accept` matching type/subtype (RFC 9110 §12.5.1).
double qualityOf(std::string_view accept, std::string_view type, std::string_view subtype) {
    double q = 0;
    int specificity = -1;
    std::string_view rest = accept;
    while (!rest.empty()) {
        size_t comma = rest.find(',');
        std::string item(rest.substr(0, comma));
        rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
        std::string range = mediaType(item);
        double itemQ = 1;
        size_t qPos = lower(item).find(";q=");
        if (qPos == std::string::npos) qPos = lower(item).find("; q=");
        if (qPos != std::string::npos) {
            std::string value = item.substr(item.find('=', qPos) + 1);
            try {
                itemQ = std::clamp(std::stod(value), 0.0, 1.0);
            } catch (...) {
                itemQ = 0;
            }
        }
        size_t slash = range.find('/');
        if (slash == std::string::npos) continue;
        std::string t = range.substr(0, slash), st = range.substr(slash + 1);
        int spec = -1;
        if (t == type && st == subtype)
            spec = 2;
        else if (t == type && st == "*")
            spec = 1;
        else if (t == "*" && st == "*")
            spec = 0;
        if (spec > specificity) specificity = spec, q = itemQ;
    }
    return q;
}

} // namespace

std::optional<Representation> negotiate(std::string_view accept) {
    if (trim(accept).empty()) return Representation::Png;
    double png = qualityOf(accept, "image", "png"), js = qualityOf(accept, "application", "json");
    if (png <= 0 && js <= 0) return std::nullopt;
    return js > png ? Representation::Json : Representation::Png;
}

std::optional<Representation> negotiateSeveral(std::string_view accept) {
    if (trim(accept).empty()) return Representation::Json;
    double js = qualityOf(accept, "application", "json"), multipart = qualityOf(accept, "multipart", "mixed");
    if (js <= 0 && multipart <= 0) return std::nullopt;
    return multipart > js ? Representation::Multipart : Representation::Json;
}

std::string requestIdFor(const Request& request) {
    auto it = request.find("X-Request-Id");
    if (it != request.end()) {
        std::string_view id(it->value().data(), it->value().size());
        bool wellFormed = !id.empty() && id.size() <= 128 && std::all_of(id.begin(), id.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == ':' || c == '-';
        });
        if (wellFormed) return std::string(id);
    }
    return newRequestId();
}

std::string newRequestId() {
    static std::mt19937_64 random{std::random_device{}()};
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(random()));
    return buffer;
}

namespace {

bool corsAllows(std::string_view origin, const ServerConfig& config) {
    if (origin.empty()) return false;
    for (const std::string& allowed : config.corsOrigins)
        if (allowed == "*" || allowed == origin) return true;
    return false;
}

} // namespace

void addCorsHeaders(std::string_view origin, const ServerConfig& config, Response& res) {
    if (!corsAllows(origin, config)) return;
    bool any = std::find(config.corsOrigins.begin(), config.corsOrigins.end(), "*") != config.corsOrigins.end();
    res.set(http::field::access_control_allow_origin, any ? std::string("*") : std::string(origin));
    res.set(http::field::access_control_expose_headers, "X-Request-Id, ETag, Server-Timing, Retry-After, Content-Location, Link, X-Cache");
    if (!any) {
        // The answer depends on the Origin: caches must keep one per origin.
        auto vary = res.find(http::field::vary);
        res.set(http::field::vary, vary == res.end() ? std::string("Origin") : std::string(vary->value()) + ", Origin");
    }
}

namespace {

Response notAcceptableFor(bool severalImages) {
    return problemResponse(406, "not-acceptable", "No acceptable representation",
                           {{"", severalImages ? "this scene gives several images (views or output.buffers), answered as application/json or multipart/mixed; "
                                                 "image/png is offered only for a single colour image"
                                               : "this scene gives one image, answered as image/png or application/json"}});
}

Response notAcceptable(const Scene& scene) {
    return notAcceptableFor(scene.severalImages());
}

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

using Routed = std::variant<Response, RenderRequest>;

// POST /v1/render and /v1/compare: checked here as far as the body allows without a worker.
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
        auto chosen = parsed.scene->severalImages() ? negotiateSeveral(render.accept) : negotiate(render.accept);
        if (!chosen) return notAcceptable(*parsed.scene);
        render.representation = *chosen;
        // A small body can still ask for GiBs (16 checker textures of 4096²): refused here, at once.
        if (auto refused = admissionFailure(*parsed.scene, JobLimits{services.config.maxSceneMemory}))
            return renderResponse(render, JobOutcome{*refused, "", ""}, services);
        // The same scene spelled otherwise is in the cache; a client that has it gets 412.
        if (cacheable || !render.ifNoneMatch.empty()) {
            std::string canonical = canonicalSceneJson(*parsed.scene);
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
        if (parsed.request->expectedScene)
            if (auto refused = admissionFailure(*parsed.request->expectedScene, JobLimits{services.config.maxSceneMemory}, "/expected"))
                return renderResponse(render, JobOutcome{*refused, "", ""}, services);
    }
    return render;
    return render;
}

Routed getReadyz(Request&, Services& services, const std::string&, bool) {
    // Ready means a render sent now would be taken: not draining, a worker up, room in the queue.
    const WorkerPool* pool = services.pool;
    const char* status = services.draining              ? "draining"
                         : !pool || pool->unavailable() ? "unavailable"
                         : !pool->ready()               ? "starting"
                         : pool->queueFull()            ? "saturated"
                                                        : "ready";
    bool ready = std::string_view(status) == "ready";
    json body = {{"status", status}};
    if (pool) body["workers_ready"] = pool->readyWorkers(), body["queued"] = pool->queued();
    Response res = jsonResponse(ready ? http::status::ok : http::status::service_unavailable, body);
    if (!ready) res.set(http::field::retry_after, "1");
    return res;
}

Routed getPage(Request&, Services&, const std::string&, bool) {
    // The page talks to this service only: no script, style, font or image from elsewhere.
    Response res = makeResponse(http::status::ok, "text/html; charset=utf-8", indexHtml);
    res.set("Content-Security-Policy", "default-src 'none'; connect-src 'self'; img-src 'self' data: blob:; style-src 'unsafe-inline'; "
                                       "script-src 'unsafe-inline'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'");
    return res;
}

Routed getExamples(Request&, Services&, const std::string&, bool) {
    json list = json::array();
    for (const Example& e : examples()) list.push_back({{"name", e.name}, {"href", "/v1/examples/" + e.name}});
    return jsonResponse(http::status::ok, list);
}

Routed getExample(Request&, Services&, const std::string& path, bool) {
    std::string name = path.substr(std::string_view("/v1/examples/").size());
    for (const Example& e : examples())
        if (e.name == name) return makeResponse(http::status::ok, "application/json", e.json);
    return problemResponse(404, "not-found", "No such example", {{"", "there is no example named \"" + name + "\"; GET /v1/examples lists them"}});
}

// Every resource: its path (or, ending in '/', the prefix of its paths), the methods it answers
// and its handler. GET routes answer HEAD too; every route answers OPTIONS, and 405 otherwise.
struct Route {
    std::string_view path;
    bool prefix;
    http::verb method; // post, or get (GET and HEAD)
    Routed (*handler)(Request&, Services&, const std::string& path, bool bodyCounted);
};

const Route routes[] = {
    {"/v1/render", false, http::verb::post, postRender},
    {"/v1/compare", false, http::verb::post, postRender},
    {"/v1/schema", false, http::verb::get,
     [](Request&, Services&, const std::string&, bool) -> Routed { return makeResponse(http::status::ok, "application/schema+json", schemaText); }},
    {"/v1/openapi.json", false, http::verb::get,
     [](Request&, Services&, const std::string&, bool) -> Routed { return makeResponse(http::status::ok, "application/json", openapiDocument()); }},
    {"/v1/docs/scene-format", false, http::verb::get,
     [](Request&, Services&, const std::string&, bool) -> Routed { return makeResponse(http::status::ok, "text/markdown; charset=utf-8", sceneFormatText); }},
    {"/v1/examples", false, http::verb::get, getExamples},
    {"/v1/examples/", true, http::verb::get, getExample},
    {"/v1/renders/", true, http::verb::get,
     [](Request& request, Services& services, const std::string& path, bool) -> Routed { return cachedPng(request, path, services); }},
    {"/healthz", false, http::verb::get,
     [](Request&, Services&, const std::string&, bool) -> Routed {
         return jsonResponse(http::status::ok, {{"status", "ok"}});
     }},
    {"/readyz", false, http::verb::get, getReadyz},
    {"/metrics", false, http::verb::get, [](Request&, Services& services, const std::string&, bool) -> Routed { return metricsResponse(services); }},
    {"/", false, http::verb::get, getPage},
};

} // namespace

Routed route(Request& request, Services& services, bool bodyCounted) {
    std::string target(request.target());
    std::string path = target.substr(0, target.find('?'));
    http::verb method = request.method();
    auto found = std::find_if(std::begin(routes), std::end(routes), [&](const Route& r) { return r.prefix ? path.rfind(r.path, 0) == 0 : path == r.path; });
    if (found == std::end(routes)) return problemResponse(404, "not-found", "Not found", {{"", "no resource at " + path}});
    const Route& r = *found;
    bool get = method == http::verb::get || method == http::verb::head;
    if (r.method == http::verb::get ? get : method == r.method) return r.handler(request, services, path, bodyCounted);
    // OPTIONS (RFC 9110 §9.3.7, and the CORS preflight when the origin is allowed), else 405.
    const std::string allow = r.method == http::verb::get ? "GET, HEAD, OPTIONS" : "POST, OPTIONS";
    if (method != http::verb::options) {
        Response res = problemResponse(405, "method-not-allowed", "Method not allowed",
                                       {{"", std::string(http::to_string(method)) + " is not allowed on " + path + " (allowed: " + allow + ")"}});
        res.set(http::field::allow, allow);
        return res;
    }
    Response res{http::status::no_content, 11};
    res.set(http::field::allow, allow);
    auto origin = request.find(http::field::origin);
    if (origin != request.end() && corsAllows(std::string_view(origin->value().data(), origin->value().size()), services.config)) {
        res.set(http::field::access_control_allow_methods, allow);
        res.set(http::field::access_control_allow_headers, "Content-Type, Accept, X-Request-Id, X-Trompe-Scene-Hash, traceparent");
        res.set(http::field::access_control_max_age, "600");
    }
    return res;
}

Response renderResponse(const RenderRequest& request, const JobOutcome& outcome, const Services& services) {
    const JobResult& job = outcome.result;
    if (job.status != 200) {
        std::string slug = job.status == 400                                   ? "invalid-json"
                           : job.status == 422 && job.title == overBudgetTitle ? "over-budget"
                           : job.status == 422                                 ? "invalid-scene"
                           : job.status == 504                                 ? "deadline-exceeded"
                           : job.status == 503                                 ? "unavailable"
                                                                               : "render-failed";
        Response res = problemResponse(job.status, slug, job.title, job.problems, job.byteOffset);
        if (job.status == 503) res.set(http::field::retry_after, "1");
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

void cacheRender(const RenderRequest& request, const std::string& body, const JobOutcome& outcome, Services& services) {
    if (!services.cache || request.canonicalScene.empty() || outcome.result.status != 200) return;
    const JobResult& job = outcome.result;
    std::string etag = renderEtag(services.buildId, outcome.sceneHash, Representation::Png);
    services.cache->insert(body, CachedRender{request.canonicalScene, job.png, job.width, job.height, outcome.renderer, job.views}, etag.substr(1, 32));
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
