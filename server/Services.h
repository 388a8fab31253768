// What a route may use: the configuration, the worker pool, the counters, the response cache.
#pragma once

#include "Metrics.h"
#include "ResponseCache.h"
#include "ServerConfig.h"
#include "WorkerPool.h"

#include <string>

namespace trompe {

struct Services {
    const ServerConfig& config;
    const WorkerPool* pool = nullptr; // null in tests without workers
    Metrics& metrics;
    std::string buildId;
    bool draining = false;
    ResponseCache* cache = nullptr; // null: no response cache
};

} // namespace trompe
