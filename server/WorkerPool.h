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
    int lpNumThreads = 1;   // LP_NUM_THREADS of each worker
    size_t queueLimit = 64; // jobs waiting beyond those in flight
    std::chrono::milliseconds deadline{30000};
    std::string executable; // the trompe binary, exec'd as `trompe worker --fd 3`
};

// What a job came to, as the HTTP layer needs it.
struct JobOutcome {
    JobResult result;      // status 200..599
    std::string sceneHash; // 200 only
    std::string renderer;  // the worker's GL_RENDERER
};

enum class JobKind { Render, Compare, TestCrash, TestHang };

class WorkerPool {
public:
    using Callback = std::function<void(JobOutcome)>;

    WorkerPool(boost::asio::io_context& io, WorkerPoolConfig config);
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    // Queues a job; false when the queue is full (the caller answers 503). The callback runs on the loop.
    [[nodiscard]] bool submit(std::string scene, JobKind kind, Callback done);
    bool ready() const;      // some worker has its GL context up
    size_t inFlight() const; // jobs queued or running
    void shutdown();         // stop all workers; pending jobs get 503

    struct Counters {
        uint64_t started = 0, crashed = 0, timedOut = 0, completed = 0;
    };
    const Counters& counters() const { return counters_; }
    const WorkerPoolConfig& config() const { return config_; }

private:
    struct Job {
        std::string scene;
        JobKind kind;
        Callback done;
    };
    struct Worker;

    void spawn(size_t slot);
    void readHeader(const std::shared_ptr<Worker>& w);
    void ended(const std::shared_ptr<Worker>& w, int polls = 0);
    void onFrame(const std::shared_ptr<Worker>& w, uint32_t kind, std::string payload);
    void fail(const std::shared_ptr<Worker>& w, int status, const std::string& title, const std::string& detail);
    void retire(const std::shared_ptr<Worker>& w);
    void dispatch();

    boost::asio::io_context& io_;
    WorkerPoolConfig config_;
    std::vector<std::shared_ptr<Worker>> workers_; // one slot per worker
    std::deque<Job> queue_;
    Counters counters_;
    bool stopping_ = false;
};

} // namespace trompe
