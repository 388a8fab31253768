#include "WorkerPool.h"

#include "Log.h"

#include "WorkerProtocol.h"

#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace trompe {

namespace asio = boost::asio;
using Socket = asio::local::stream_protocol::socket;

struct WorkerPool::Worker {
    explicit Worker(asio::io_context& io) : socket(io), timer(io), restartTimer(io) {}
    size_t slot = 0;
    pid_t pid = -1;
    Socket socket;
    asio::steady_timer timer;        // the running job's deadline
    asio::steady_timer restartTimer; // back-off before respawning a worker that failed to start
    bool ready = false;
    bool retired = false;
    bool ending = false;                         // its socket closed; being reaped
    std::chrono::steady_clock::time_point heard; // its last frame (a heartbeat, its answer)
    std::string renderer;
    std::optional<Job> job;
    std::deque<std::string> recent; // the last jobs' bodies, with --crash-dir
    uint8_t header[worker::headerSize];
    std::string payload;
    std::string outgoing;
};

WorkerPool::WorkerPool(asio::io_context& io, WorkerPoolConfig config) : io_(io), config_(std::move(config)), sweep_(io), watchdog_(io) {
    workers_.resize(size_t(std::max(1, config_.workers)));
    failures_.assign(workers_.size(), 0);
    for (size_t i = 0; i < workers_.size(); ++i) spawn(i);
    watch();
}

// Every beat: a ready worker silent for unresponsiveAfter is stopped (SIGSTOP, a frozen cgroup, a
// host paging it out). It cannot answer, and a job sent to it would wait out the render deadline,
// so it is replaced at once and its job, if any, answered 503 to be retried.
void WorkerPool::watch() {
    if (stopping_) return;
    auto now = std::chrono::steady_clock::now();
    // A late tick means this loop did not run (the server itself was stopped, or starved): the
    // workers' beats are waiting unread in their sockets, so none is judged until they are read.
    bool late = now - lastWatch_ > 4 * worker::heartbeatInterval;
    lastWatch_ = now;
    for (size_t slot = 0; slot < workers_.size() && !late; ++slot) {
        std::shared_ptr<Worker> w = workers_[slot];
        if (!w || w->retired || w->ending || !w->ready || now - w->heard < config_.unresponsiveAfter) continue;
        ++counters_.unresponsive;
        auto silent = std::chrono::duration_cast<std::chrono::milliseconds>(now - w->heard).count();
        logf("error", "trompe: worker %d sent no heartbeat for %lld ms (stopped or frozen); replacing it%s", int(w->pid), (long long)silent,
             w->job ? ", its job answered 503" : "");
        fail(w, 503, "The render worker stopped responding",
             "the worker rendering this request stopped responding (no heartbeat for " + std::to_string(silent) + " ms); it has been replaced: retry", 0,
             "worker-unresponsive");
    }
    watchdog_.expires_after(worker::heartbeatInterval);
    watchdog_.async_wait([this](boost::system::error_code ec) {
        if (!ec) watch();
    });
}

WorkerPool::~WorkerPool() {
    try {
        shutdown();
    } catch (const std::exception& e) { // a destructor must not throw: the jobs' handlers may
        std::fprintf(stderr, "trompe: stopping the worker pool: %s\n", e.what());
    }
}

void WorkerPool::spawn(size_t slot) {
    auto w = std::make_shared<Worker>(io_);
    w->slot = slot;
    workers_[slot] = w;
    int fds[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
        logf("error", "trompe: cannot start worker: socketpair failed: %s", std::strerror(errno));
        return spawnFailed(slot);
    }
    // The child's end goes to fd 3 by dup2, which clears close-on-exec there; keep the source
    // above 3 so that dup2 is never a no-op that would leave the flag set.
    int childFd = fcntl(fds[1], F_DUPFD_CLOEXEC, 10);
    ::close(fds[1]);
    if (childFd < 0) {
        logf("error", "trompe: cannot start worker: %s", std::strerror(errno));
        ::close(fds[0]);
        return spawnFailed(slot);
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, childFd, 3);
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e)
        if (std::strncmp(*e, "LP_NUM_THREADS=", 15) != 0) env.emplace_back(*e);
    env.push_back("LP_NUM_THREADS=" + std::to_string(config_.lpNumThreads));
    std::vector<char*> envp;
    envp.reserve(env.size() + 1);
    for (auto& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    std::string exe = config_.executable, cmd = "worker", fdFlag = "--fd", fdValue = "3", budgetFlag = "--max-scene-memory",
                budgetValue = std::to_string(config_.maxSceneMemory);
    std::string cacheFlag = "--render-cache", cacheValue = std::to_string(config_.renderCacheBytes);
    char* argv[] = {exe.data(),
                    cmd.data(),
                    fdFlag.data(),
                    fdValue.data(),
                    budgetFlag.data(),
                    budgetValue.data(),
                    config_.renderCacheBytes >= 0 ? cacheFlag.data() : nullptr,
                    cacheValue.data(),
                    nullptr};
    // A fresh exec, never a bare fork: the worker initialises EGL in a clean process.
    int rc = posix_spawn(&w->pid, exe.c_str(), &actions, nullptr, argv, envp.data());
    posix_spawn_file_actions_destroy(&actions);
    ::close(childFd);
    if (rc != 0) {
        logf("error", "trompe: cannot start worker %s: %s", exe.c_str(), std::strerror(rc));
        ::close(fds[0]);
        w->pid = -1;
        return spawnFailed(slot);
    }
    ++counters_.started;
    // If a scene exhausts the machine's memory, the kernel is to stop a worker (the pool answers
    // 500 for that job and starts another), never the server. Set here, not by the worker itself,
    // so it holds from the moment posix_spawn returns (the exec is done): raising a child's score
    // needs no privilege.
    if (FILE* oom = std::fopen(("/proc/" + std::to_string(w->pid) + "/oom_score_adj").c_str(), "w")) {
        std::fputs("1000", oom);
        std::fclose(oom);
    }
    w->socket.assign(asio::local::stream_protocol(), fds[0]);
    readHeader(w);
}

namespace {

// Why a worker that has been reaped ended, for the 500's detail.
std::string endOf(int status) {
    if (WIFEXITED(status)) return "the worker process exited (status " + std::to_string(WEXITSTATUS(status)) + ") during the render";
    int sig = WTERMSIG(status);
    std::string name = sig == SIGKILL   ? "SIGKILL, most likely the kernel's out-of-memory killer: the scene needs more memory than the machine has"
                       : sig == SIGSEGV ? "SIGSEGV"
                       : sig == SIGABRT ? "SIGABRT"
                       : sig == SIGBUS  ? "SIGBUS"
                       : sig == SIGFPE  ? "SIGFPE"
                                        : "signal " + std::to_string(sig);
    return "the worker process was killed by " + name + " during the render";
}

} // namespace

void WorkerPool::readHeader(const std::shared_ptr<Worker>& w) {
    asio::async_read(w->socket, asio::buffer(w->header), [this, w](boost::system::error_code ec, size_t) {
        if (w->retired) return;
        if (ec) return ended(w);
        auto h = worker::decodeHeader(w->header);
        if (!h || h->length > (uint64_t(1) << 32)) return fail(w, 500, "The render worker misbehaved", "the worker sent a malformed frame");
        w->heard = std::chrono::steady_clock::now(); // a long answer's transfer is a sign of life too
        w->payload.resize(h->length);
        asio::async_read(w->socket, asio::buffer(w->payload), [this, w, kind = uint32_t(h->kind)](boost::system::error_code ec, size_t) {
            if (w->retired) return;
            if (ec) return ended(w);
            onFrame(w, kind, w->payload);
            std::string().swap(w->payload); // a PNG can be megabytes: not held until the next frame
        });
    });
}

// The worker closed its end of the socket, so it is exiting: reap it to say why, polling from
// the loop (a core dump can take a while) for at most two seconds, after which it is killed as
// any retired worker is. Its job, if any, is answered then.
void WorkerPool::ended(const std::shared_ptr<Worker>& w, int polls) {
    w->ending = true; // no new job meanwhile
    int status = 0;
    pid_t done = w->pid > 0 ? ::waitpid(w->pid, &status, WNOHANG) : -1;
    if (done == 0 && polls < 1000 && !stopping_) {
        w->timer.expires_after(std::chrono::milliseconds(2));
        w->timer.async_wait([this, w, polls](boost::system::error_code) {
            if (!w->retired) ended(w, polls + 1);
        });
        return;
    }
    std::string why = "the worker process ended during the render";
    const int pid = w->pid;
    if (done == w->pid && done > 0) {
        w->pid = -1; // reaped
        why = endOf(status);
        // SIGKILL comes from outside (the OOM killer, an operator); anything else is the worker's own.
        if (WIFSIGNALED(status) && WTERMSIG(status) != SIGKILL && !config_.crashDir.empty()) keepForensics(*w, done, WTERMSIG(status));
    }
    logf(w->job ? "error" : "info", "trompe: worker %d ended (%s)%s", pid, why.c_str(), w->job ? " with a job" : "");
    fail(w, 500, "The render worker crashed", why + "; it has been replaced", pid);
}

// The crashed worker's last jobs as files: DIR/<pid>-<signal>-<k>.json, k = 0 the oldest.
void WorkerPool::keepForensics(const Worker& w, int pid, int signal) {
    std::string prefix = config_.crashDir + "/" + std::to_string(pid) + "-" + (signal == SIGSEGV ? std::string("SIGSEGV") : std::to_string(signal));
    for (size_t k = 0; k < w.recent.size(); ++k) {
        std::string path = prefix + "-" + std::to_string(k) + ".json";
        if (FILE* f = std::fopen(path.c_str(), "wb")) {
            std::fwrite(w.recent[k].data(), 1, w.recent[k].size(), f);
            std::fclose(f);
        }
    }
    logf("error", "trompe: worker %d died by signal %d; its last %zu job(s) are in %s-*.json", pid, signal, w.recent.size(), prefix.c_str());
}

void WorkerPool::onFrame(const std::shared_ptr<Worker>& w, uint32_t kind, const std::string& payload) {
    w->heard = std::chrono::steady_clock::now();
    if (worker::Kind(kind) == worker::Kind::Alive) return readHeader(w);
    if (worker::Kind(kind) == worker::Kind::Ready) {
        w->ready = true;
        failures_[w->slot] = 0;
        w->renderer = payload;
        readHeader(w);
        dispatch();
        return;
    }
    if (worker::Kind(kind) != worker::Kind::Result || !w->job) return fail(w, 500, "The render worker misbehaved", "the worker sent an unexpected frame");
    w->timer.cancel();
    JobOutcome outcome;
    outcome.renderer = w->renderer;
    outcome.workerPid = w->pid;
    if (!worker::decodeResult(payload, outcome.result, outcome.sceneHash))
        return fail(w, 500, "The render worker misbehaved", "the worker sent a malformed result");
    ++counters_.completed;
    Job job = std::move(*w->job);
    w->job.reset();
    readHeader(w);
    job.done(std::move(outcome));
    dispatch();
}

void WorkerPool::fail(const std::shared_ptr<Worker>& w, int status, const std::string& title, const std::string& detail, int pid, std::string type) {
    if (pid == 0) pid = w->pid;
    if (type.empty()) type = status == 504 ? "deadline-exceeded" : "render-failed";
    if (status == 504)
        ++counters_.timedOut;
    else if (type != "worker-unresponsive") // counted by watch()
        ++counters_.crashed;
    std::optional<Job> job = std::move(w->job);
    w->job.reset();
    bool wasReady = w->ready;
    retire(w);
    if (!stopping_) {
        if (wasReady)
            spawn(w->slot);
        else
            spawnFailed(w->slot); // it died before its context was up (no EGL? no memory?)
    }
    if (job) {
        JobOutcome outcome;
        outcome.result.problems.push_back({.pointer = "", .detail = detail, .status = status, .type = std::move(type), .title = title});
        outcome.workerPid = pid;
        job->done(std::move(outcome));
    }
    dispatch();
}

void WorkerPool::retire(const std::shared_ptr<Worker>& w) {
    w->retired = true;
    w->ready = false;
    w->timer.cancel();
    boost::system::error_code ignored;
    w->socket.close(ignored);
    if (w->pid > 0) {
        ::kill(w->pid, SIGKILL);
        int status = 0;
        while (::waitpid(w->pid, &status, 0) < 0 && errno == EINTR) {
        }
        w->pid = -1;
    }
}

void WorkerPool::dispatch() {
    for (auto& w : workers_) {
        if (queue_.empty()) return;
        if (!w || w->retired || w->ending || !w->ready || w->job) continue;
        w->job = std::move(queue_.front());
        queue_.pop_front();
        worker::Kind kind = w->job->kind == JobKind::TestCrash  ? worker::Kind::Crash
                            : w->job->kind == JobKind::TestHang ? worker::Kind::Hang
                            : w->job->kind == JobKind::Compare  ? worker::Kind::Compare
                                                                : worker::Kind::Render;
        w->outgoing = worker::encodeHeader(kind, w->job->scene.size()) + w->job->scene;
        if (!config_.crashDir.empty() && w->job->scene.size() <= (size_t(1) << 20)) {
            w->recent.push_back(w->job->scene);
            if (w->recent.size() > 8) w->recent.pop_front();
        }
        w->job->scene.clear();
        w->job->scene.shrink_to_fit();
        asio::async_write(w->socket, asio::buffer(w->outgoing), [this, w](boost::system::error_code ec, size_t) {
            w->outgoing.clear();
            if (ec && !w->retired) fail(w, 500, "The render worker crashed", "the worker process ended before taking the job; it has been replaced");
        });
        w->timer.expires_after(config_.deadline);
        w->timer.async_wait([this, w](boost::system::error_code ec) {
            if (ec || w->retired || !w->job) return;
            // llvmpipe cannot be interrupted mid-draw: the only way to keep the deadline is to kill the process.
            fail(w, 504, "The render exceeded its deadline",
                 "the render took longer than " + std::to_string(config_.deadline.count()) + " ms; its worker was stopped and replaced");
        });
    }
}

void WorkerPool::spawnFailed(size_t slot) {
    ++counters_.spawnFailures;
    int failures = ++failures_[slot];
    // 100 ms, 200 ms, ... 6.4 s, then every 6.4 s: a pool that cannot start (no EGL, no file
    // descriptors, no memory) neither spins nor gives up.
    auto delay = std::chrono::milliseconds(100) * (1 << std::min(failures - 1, 6));
    auto next = std::make_shared<Worker>(io_);
    next->slot = slot;
    next->retired = true; // a placeholder until the timer fires
    workers_[slot] = next;
    next->restartTimer.expires_after(delay);
    next->restartTimer.async_wait([this, slot](boost::system::error_code ec) {
        if (!ec && !stopping_) spawn(slot);
    });
    if (unavailable()) failQueued("no render worker could be started (" + std::to_string(failures) + " failed starts in a row); retry shortly");
}

void WorkerPool::failQueued(const std::string& detail) {
    std::deque<Job> failed;
    failed.swap(queue_);
    for (Job& job : failed) {
        JobOutcome outcome;
        outcome.result.problems.push_back({.pointer = "", .detail = detail, .status = 503, .type = "unavailable", .title = "No render worker is available"});
        job.done(std::move(outcome));
    }
}

void WorkerPool::expireQueued() {
    // By default a job may wait out two renders at their deadline (the one before it, then a
    // replacement worker's start), and at least 30 s.
    auto limit =
        config_.queueDeadline.count() > 0 ? config_.queueDeadline : std::max<std::chrono::milliseconds>(2 * config_.deadline, std::chrono::seconds(30));
    auto now = std::chrono::steady_clock::now();
    std::vector<Job> expired;
    while (!queue_.empty() && now - queue_.front().queuedAt > limit) {
        expired.push_back(std::move(queue_.front()));
        queue_.pop_front();
    }
    counters_.expired += expired.size();
    for (Job& job : expired) {
        JobOutcome outcome;
        outcome.result.problems.push_back({.pointer = "",
                                           .detail = "the render waited " + std::to_string(limit.count()) + " ms for a worker; retry shortly",
                                           .status = 503,
                                           .type = "unavailable",
                                           .title = "No render worker took the job in time"});
        job.done(std::move(outcome));
    }
    if (queue_.empty() || stopping_) {
        sweeping_ = false;
        return;
    }
    sweeping_ = true;
    sweep_.expires_after(std::chrono::milliseconds(100));
    sweep_.async_wait([this](boost::system::error_code ec) {
        sweeping_ = false;
        if (!ec) expireQueued();
    });
}

WorkerPool::Submitted WorkerPool::submit(std::string scene, JobKind kind, Callback done) {
    if (stopping_) return Submitted::QueueFull;
    if (unavailable()) return Submitted::NoWorkers;
    if (queue_.size() >= config_.queueLimit) return Submitted::QueueFull;
    queue_.push_back({std::move(scene), kind, std::move(done), std::chrono::steady_clock::now()});
    dispatch();
    if (!queue_.empty() && !sweeping_) expireQueued();
    return Submitted::Queued;
}

bool WorkerPool::ready() const {
    return readyWorkers() > 0;
}

size_t WorkerPool::readyWorkers() const {
    size_t n = 0;
    for (auto& w : workers_)
        if (w && w->ready && !w->retired && !w->ending) ++n;
    return n;
}

bool WorkerPool::unavailable() const {
    for (auto& w : workers_)
        if (w && !w->retired && (w->ready || w->pid > 0)) return false;
    return true;
}

size_t WorkerPool::crashLooping() const {
    return size_t(std::count_if(failures_.begin(), failures_.end(), [](int f) { return f >= 3; }));
}

std::vector<std::pair<size_t, int>> WorkerPool::workerPids() const {
    std::vector<std::pair<size_t, int>> out;
    for (const auto& w : workers_)
        if (w && w->pid > 0 && !w->ending) out.emplace_back(w->slot, int(w->pid));
    return out;
}

size_t WorkerPool::inFlight() const {
    size_t n = queue_.size();
    for (auto& w : workers_)
        if (w && w->job) ++n;
    return n;
}

void WorkerPool::shutdown() {
    if (stopping_) return;
    stopping_ = true;
    sweep_.cancel();
    watchdog_.cancel();
    std::deque<Job> pending;
    for (auto& w : workers_) {
        if (!w) continue;
        w->restartTimer.cancel();
        if (w->job) pending.push_back(std::move(*w->job));
        w->job.reset();
        if (!w->retired) retire(w);
    }
    for (Job& job : queue_) pending.push_back(std::move(job));
    queue_.clear();
    for (Job& job : pending) {
        JobOutcome outcome;
        outcome.result.problems.push_back({.pointer = "",
                                           .detail = "the service stopped before the render could start",
                                           .status = 503,
                                           .type = "unavailable",
                                           .title = "The service is shutting down"});
        job.done(std::move(outcome));
    }
}

} // namespace trompe
