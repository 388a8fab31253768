// The two long-running commands, once app/ has read their flags: `trompe serve` and `trompe worker`.
#pragma once

#include "HttpServer.h"
#include "RenderJob.h"

#include <cstddef>
#include <cstdint>

namespace trompe {

// What serve's flags give beyond ServerConfig: whether a per-render budget was given (else it is
// derived from the memory limit) and the workers' render cache (SIZE_MAX: their default).
struct ServeOptions {
    bool maxSceneMemoryGiven = false;
    size_t renderCacheBytes = SIZE_MAX;
};

// Runs the service until it is stopped (SIGTERM, SIGINT, SIGHUP); the exit status.
int runServe(ServerConfig config, const ServeOptions& options);

// A render worker on the Unix socket `fd` (started by serve); cacheBytes < 0: the default budget.
int runWorker(int fd, const JobLimits& limits, long cacheBytes);

} // namespace trompe
