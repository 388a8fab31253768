#include "MetricsExposition.h"

#include "ProcessStats.h"

#include <cstdint>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include <unistd.h>

namespace trompe {

namespace {

// The build, and the server process itself.
void writeServer(std::ostringstream& out, const Services& s) {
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
}

// Each worker's mesh, texture and framebuffer caches (GlRenderer), as of its last job; workers
// gone are dropped.
void writeWorkerRenderCaches(std::ostringstream& out, const Services& s) {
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
    out << "# HELP trompe_worker_render_cache_budget_bytes A worker's cache budget.\n# TYPE trompe_worker_render_cache_budget_bytes gauge\n" << budget.str();
    out << "# HELP trompe_worker_framebuffer_bytes The framebuffers and readback buffer a worker keeps for its next frame (as of its last "
           "job; above 32 MiB they go after 1 s idle).\n# TYPE trompe_worker_framebuffer_bytes gauge\n"
        << fbBytes.str();
    out << "# HELP trompe_worker_framebuffer_budget_bytes What a worker may keep of framebuffers.\n# TYPE trompe_worker_framebuffer_budget_bytes gauge\n"
        << fbBudget.str();
}

// Each worker process: its memory, its caches, its file descriptors and CPU time.
void writeWorkers(std::ostringstream& out, const Services& s) {
    std::ostringstream rss, fds, cpu;
    for (auto [slot, pid] : s.pool->workerPids())
        if (auto w = processStats(pid)) {
            std::string labels = "{slot=\"" + std::to_string(slot) + "\",pid=\"" + std::to_string(pid) + "\"}";
            rss << "trompe_worker_resident_memory_bytes" << labels << " " << w->residentBytes << "\n";
            fds << "trompe_worker_open_fds" << labels << " " << w->openFds << "\n";
            cpu << "trompe_worker_cpu_seconds_total" << labels << " " << w->cpuSeconds << "\n";
        }
    out << "# HELP trompe_worker_resident_memory_bytes Each worker process's resident memory.\n# TYPE trompe_worker_resident_memory_bytes gauge\n" << rss.str();
    writeWorkerRenderCaches(out, s);
    out << "# HELP trompe_worker_open_fds Each worker process's open file descriptors.\n# TYPE trompe_worker_open_fds gauge\n" << fds.str();
    out << "# HELP trompe_worker_cpu_seconds_total Each worker process's user and system CPU time (from its start).\n"
           "# TYPE trompe_worker_cpu_seconds_total counter\n"
        << cpu.str();
}

// The answers by status, and the response cache's share of them.
void writeResponses(std::ostringstream& out, const Services& s) {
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
}

// The renders done, and the worker pool's life: starts, crashes, timeouts, the queue.
void writeRenders(std::ostringstream& out, const Services& s) {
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
        out << "# HELP trompe_worker_unresponsive_total Workers replaced for a missed heartbeat (stopped or frozen).\n"
               "# TYPE trompe_worker_unresponsive_total counter\n";
        out << "trompe_worker_unresponsive_total " << c.unresponsive << "\n";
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
}

// The connections, and the errors the service carried on after.
void writeConnections(std::ostringstream& out, const Services& s) {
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
}

// The job duration histogram, by job kind (cumulative buckets, as Prometheus reads them).
void writeJobDurations(std::ostringstream& out, const Services& s) {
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
}

} // namespace

Response metricsResponse(const Services& services) {
    std::ostringstream out;
    writeServer(out, services);
    if (services.pool) writeWorkers(out, services);
    writeResponses(out, services);
    writeRenders(out, services);
    writeConnections(out, services);
    writeJobDurations(out, services);
    return makeResponse(http::status::ok, "text/plain; version=0.0.4", out.str());
}

} // namespace trompe
