// Render worker processes, driven from the server's Asio loop: a bounded queue, a deadline per job,
// and replacement of any worker that crashes or overruns.
#pragma once

#include "RenderJob.h"

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/steady_timer.hpp>

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace trompe {

struct WorkerPoolConfig {
    int workers = 2;
    int lpNumThreads = 0;   // LP_NUM_THREADS of each worker (0: no rasteriser threads; workerShape)
    size_t queueLimit = 64; // jobs waiting beyond those in flight
    std::chrono::milliseconds deadline{30000};
    std::string executable;     // the trompe binary, exec'd as `trompe worker --fd 3`
    size_t maxSceneMemory = 0;  // each worker's budget per render (server/Admission.h); 0: none
    long renderCacheBytes = -1; // each worker's mesh and texture caches; -1: the worker's default
    // Where a worker that dies by itself (a signal the pool did not send) leaves the bodies of its
    // last jobs (at most 8, each up to 1 MiB), newest last, for reproducing the crash; empty: off.
    std::string crashDir;
    // A job that no worker has taken after this long is answered 503 (0: twice the render deadline, at least 30 s).
    std::chrono::milliseconds queueDeadline{0};
    // A ready worker not heard from for this long (no heartbeat: worker::heartbeatInterval) is
    // stopped and replaced, idle or not, and its job answered 503: its process is stopped or
    // frozen. A worker rendering within its deadline keeps beating, so this never cuts a render.
    std::chrono::milliseconds unresponsiveAfter{3000};
};

// What a job came to, as the HTTP layer needs it.
struct JobOutcome {
    JobResult result;      // status 200..599
    std::string sceneHash; // 200 only
    std::string renderer;  // the worker's GL_RENDERER
    int workerPid = 0;     // the worker that ran it (for the log), 0 if none did
};

enum class JobKind { Render, Compare, TestCrash, TestHang };

class WorkerPool {
public:
    using Callback = std::function<void(JobOutcome)>;

    WorkerPool(boost::asio::io_context& io, WorkerPoolConfig config);
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    enum class Submitted { Queued, QueueFull, NoWorkers };
    // Queues a job, or says why not (the caller answers 503). The callback runs on the loop.
    [[nodiscard]] Submitted submit(std::string scene, JobKind kind, Callback done);
    bool ready() const; // some worker has its GL context up
    size_t readyWorkers() const;
    // No worker is up and none is starting: every slot is waiting out a back-off after failed starts.
    bool unavailable() const;
    size_t crashLooping() const; // slots whose last starts all failed (3 or more in a row)
    size_t inFlight() const;     // jobs queued or running
    size_t queued() const { return queue_.size(); }
    // (slot, pid) of every worker process now running, for per-worker process metrics.
    std::vector<std::pair<size_t, int>> workerPids() const;
    bool queueFull() const { return queue_.size() >= config_.queueLimit; }
    void shutdown(); // stop all workers; pending jobs get 503

    struct Counters {
        uint64_t started = 0, crashed = 0, timedOut = 0, completed = 0;
        uint64_t spawnFailures = 0; // starts that failed: no socket, no exec, or died before ready
        uint64_t expired = 0;       // jobs that waited past the queue deadline
        uint64_t unresponsive = 0;  // workers replaced for a missed heartbeat
    };
    const Counters& counters() const { return counters_; }
    const WorkerPoolConfig& config() const { return config_; }

private:
    struct Job {
        std::string scene;
        JobKind kind;
        Callback done;
        std::chrono::steady_clock::time_point queuedAt;
    };
    struct Worker;

    void spawn(size_t slot);
    void spawnFailed(size_t slot); // schedule the next try, with back-off
    void expireQueued();           // the queue deadline, and no queue when no worker can start
    void failQueued(const std::string& detail);
    void keepForensics(const Worker& w, int pid, int signal);
    void readHeader(const std::shared_ptr<Worker>& w);
    void ended(const std::shared_ptr<Worker>& w, int polls = 0);
    void onFrame(const std::shared_ptr<Worker>& w, uint32_t kind, const std::string& payload);
    // Retires the worker, starts its replacement and answers its job; `type` empty: by status.
    void fail(const std::shared_ptr<Worker>& w, int status, const std::string& title, const std::string& detail, int pid = 0, std::string type = {});
    void retire(const std::shared_ptr<Worker>& w);
    void dispatch();
    void watch(); // the heartbeat watchdog: replaces ready workers gone quiet

    boost::asio::io_context& io_;
    WorkerPoolConfig config_;
    std::vector<std::shared_ptr<Worker>> workers_; // one slot per worker
    std::deque<Job> queue_;
    std::vector<int> failures_; // per slot: starts failed in a row
    boost::asio::steady_timer sweep_;
    boost::asio::steady_timer watchdog_;
    std::chrono::steady_clock::time_point lastWatch_ = std::chrono::steady_clock::now();
    bool sweeping_ = false;
    Counters counters_;
    bool stopping_ = false;
};

} // namespace trompe
