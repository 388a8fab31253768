// GET /metrics: the counters, the worker pool and the processes, in Prometheus's text format 0.0.4.
#pragma once

#include "Responses.h"
#include "Services.h"

namespace trompe {

// Drops the cache counters of workers that are gone (Metrics::workerRenderCaches).
Response metricsResponse(const Services& services);

} // namespace trompe
