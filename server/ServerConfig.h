// The service's configuration: a plain struct with defaults, filled from flags and the environment
// by `trompe serve` and validated once there.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace trompe {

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

} // namespace trompe
