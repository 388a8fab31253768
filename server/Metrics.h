// The counters behind /metrics (MetricsExposition.h writes them out).
#pragma once

#include "RenderJob.h"

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <map>

namespace trompe {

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

} // namespace trompe
