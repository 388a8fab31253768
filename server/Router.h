// Routing as pure functions of a request, testable without sockets or GL.
#pragma once

#include "RenderJob.h"
#include "ResponseCache.h"
#include "WorkerPool.h"

#include <boost/beast/http.hpp>

#include <atomic>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace trompe {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

struct ServerConfig {
    std::string host = "127.0.0.1";
    unsigned short port = 8080;
    int workers = 0;      // 0: one per usable CPU, at least 2 (workerShape)
    int lpNumThreads = 0; // LP_NUM_THREADS of each worker: 0 rasterises on the worker's own thread
    size_t maxBodyBytes = 64u << 20;
    size_t queueLimit = 64;
    int deadlineMs = 30000;
    int readTimeoutMs = 30000;   // the body, from the end of the header
    int headerTimeoutMs = 10000; // a request's header, and the idle time between keep-alive requests
    int queueDeadlineMs = 0;     // a job no worker has taken by then gets 503; 0: twice deadlineMs, at least 30 s
    // Open connections at most; past it a connection gets 503 and is closed. 0: fit the file
    // descriptor limit, keeping a reserve for workers (HttpServer).
    size_t maxConnections = 0;
    // SIGTERM/SIGHUP: /readyz says "draining" at once and renders get 503, while the listener
    // stays open this long for probes and balancers; then in-flight work finishes and it exits 0.
    int drainGraceMs = 5000;
    std::string crashDir;                      // --crash-dir: a crashed worker's last jobs (WorkerPoolConfig::crashDir)
    size_t maxSceneMemory = size_t(512) << 20; // per render (server/Admission.h); `trompe serve` derives it from the memory limit
    // Bodies up to this size are parsed on the server before they queue, so an invalid scene is
    // answered at once (not after a busy worker, nor 503 on a full queue); ≤ 2 ms at 64 KiB. Larger
    // ones are parsed by their worker only, keeping the network thread free.
    size_t preParseBytes = 64u << 10;
    bool testHooks = false; // X-Trompe-Test: crash|hang|throw, for the integration tests only
    // Origins whose browser pages may call the API (CORS); "*" for any; empty: none.
    std::vector<std::string> corsOrigins;
    // Finished renders kept for repeats (server/ResponseCache.h); 0: none kept.
    size_t responseCacheBytes = size_t(128) << 20;
};

// A Prometheus histogram with fixed buckets (upper bounds in seconds; +Inf implied).
struct Histogram {
    static constexpr double bounds[] = {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30};
    uint64_t counts[std::size(bounds)] = {}; // per bucket, not cumulative
    uint64_t count = 0;
    double sum = 0;
    void observe(double seconds) {
        for (size_t i = 0; i < std::size(bounds); ++i)
            if (seconds <= bounds[i]) {
                ++counts[i];
                break;
            }
        ++count;
        sum += seconds;
    }
};

// Counters for /metrics; the loop thread owns them.
struct Metrics {
    std::map<int, uint64_t> responsesByStatus;
    uint64_t internalErrors = 0;     // exceptions caught by a last-resort handler (a bug, but not an outage)
    uint64_t connectionsRefused = 0; // past --max-connections
    uint64_t acceptBackoffs = 0;     // accept failed (no file descriptors): paused, not spun
    size_t connectionsOpen = 0;
    uint64_t renders = 0;
    double renderSecondsTotal = 0;
    // From submission to the worker's answer (queue wait included), every outcome, by job kind.
    Histogram renderJobSeconds, compareJobSeconds;
    uint64_t cacheHits = 0, cacheMisses = 0;                    // renders answered from the response cache, or not
    std::map<int, JobResult::CacheCounters> workerRenderCaches; // by worker pid, as of its last job
};

struct Services {
    const ServerConfig& config;
    const WorkerPool* pool = nullptr; // null in tests without workers
    Metrics& metrics;
    std::string buildId;
    bool draining = false;
    ResponseCache* cache = nullptr; // null: no response cache
};

// Every problem+json answer goes through here (RFC 9457, with a JSON Pointer per problem).
Response problemResponse(int status, const std::string& slug, const std::string& title, const std::vector<Problem>& problems,
                         std::optional<size_t> byteOffset = std::nullopt);

enum class Representation { Png, Json, Multipart };

// Content negotiation by q-values between image/png and application/json; ties go to PNG;
// nullopt when neither is acceptable (406).
std::optional<Representation> negotiate(std::string_view accept);
// For a scene with several images (format 1.1): application/json or multipart/mixed, ties to JSON;
// nullopt when neither is acceptable (image/png is not offered).
std::optional<Representation> negotiateSeveral(std::string_view accept);

// A render the session must hand to the pool.
struct RenderRequest {
    std::string body;
    Representation representation; // one image's; several images negotiate again from `accept` (renderResponse)
    JobKind kind = JobKind::Render;
    std::string accept;         // the request's Accept
    std::string canonicalScene; // when the server parsed it and the cache may keep the answer
    std::string ifNoneMatch;    // the request's If-None-Match, evaluated on the answer (412)
    bool cacheHit = false;      // answered from the response cache (X-Cache)
};

// Every endpoint but the render itself; for POST /v1/render, the checks before it (content type,
// Accept, draining, and the scene itself when small), giving either a RenderRequest or the error
// response.
// `bodyCounted`: the server counted the body's JSON values as it arrived, within the budget, so
// a large body need not be scanned again.
std::variant<Response, RenderRequest> route(Request& request, Services& services, bool bodyCounted = false);

// The answer to a finished render.
Response renderResponse(const RenderRequest& request, const JobOutcome& outcome, const Services& services);

// Keeps a successful render's answer in the response cache when the request allows it.
void cacheRender(const RenderRequest& request, const std::string& body, const JobOutcome& outcome, Services& services);

// The ETag of a scene's render in a representation, quoted (hash of build, scene, representation).
std::string renderEtag(const std::string& buildId, const std::string& sceneHash, Representation representation);

// Whether an If-None-Match field value matches `etag` (quoted): "*", or one of its entity tags by
// the weak comparison (RFC 9110 §13.1.2).
bool ifNoneMatchMatches(std::string_view field, std::string_view etag);

// CORS: when `origin` (the request's Origin header) is allowed, the headers that let its page read
// the answer (Access-Control-Allow-Origin, the exposed headers, Vary: Origin). Nothing otherwise.
void addCorsHeaders(std::string_view origin, const ServerConfig& config, Response& res);

// A client's X-Request-Id if it is well-formed (1..128 of [A-Za-z0-9._:-]), else a fresh one.
std::string requestIdFor(const Request& request);
std::string newRequestId(); // 16 hex digits

} // namespace trompe
