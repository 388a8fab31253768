// `trompe serve`, once main.cpp has read its flags: the HTTP service and its worker pool.
#pragma once

#include "server/HttpServer.h"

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

} // namespace trompe
