// `trompe serve` once its flags are read (app/): defaults from the machine and the environment, then the server.
#include "ServeMain.h"

#include "server/ContainerLimits.h"
#include "server/Log.h"

#include <boost/asio/io_context.hpp>

#include <algorithm>
#include <cctype>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/resource.h>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace trompe;

namespace {

std::string selfExecutable() {
    char path[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
    if (n <= 0) return "trompe";
    path[n] = '\0';
    return path;
}

} // namespace

int trompe::runServe(ServerConfig config, const ServeOptions& options) {
    bool budgetGiven = options.maxSceneMemoryGiven;
    size_t renderCache = options.renderCacheBytes;
    // Workers log in the same format: they inherit the environment.
    setenv("TROMPE_LOG_FORMAT", logFormat() == LogFormat::Json ? "json" : "text", 1);
    const char* hooks = std::getenv("TROMPE_TEST_HOOKS");
    config.testHooks = hooks && std::string(hooks) == "1";

    // llvmpipe renders one job per process at a time; processes in parallel use the cores, each
    // rasterising on its own thread unless --lp-threads asks for more (workerShape says why). The
    // cores are those this process may use (affinity mask, cgroup CPU quota), not the machine's.
    CpuLimit cpu = processCpuLimit();
    int cores = cpu.cpus;
    WorkerPoolConfig pool;
    const WorkerShape shape = workerShape(cores, config.workers, config.lpNumThreads);
    pool.workers = shape.workers;
    pool.lpNumThreads = shape.lpNumThreads;
    logf("info", "trompe: %d usable CPUs (%s): %d workers, LP_NUM_THREADS=%d", cores, cpu.source.c_str(), pool.workers, pool.lpNumThreads);
    if (pool.lpNumThreads > 0)
        logf("warn",
             "trompe: --lp-threads %d: Mesa 22.3's llvmpipe can corrupt a worker's heap with rasteriser threads (about once in a million frames under "
             "load; the worker dies, its request gets 500, a new one starts); the default, 0, cannot",
             pool.lpNumThreads);
    pool.queueLimit = config.queueLimit;
    pool.deadline = std::chrono::milliseconds(config.deadlineMs);
    pool.queueDeadline = std::chrono::milliseconds(config.queueDeadlineMs);
    pool.executable = selfExecutable();
    // The default budget per render: two thirds of what each worker may have once 512 MiB are set
    // aside (the server, the workers' idle ~210 MB, a respawn), 128 MiB..2 GiB. Two workers in a
    // 2 GiB container get 512 MiB; bench/container-memory.sh showed 640 MiB OOM-killing a worker
    // there, 512 MiB peaking at 1525 MiB.
    if (!budgetGiven) {
        MemoryLimit memory = processMemoryLimit();
        size_t limit = memory.bytes;
        const std::string& source = memory.source;
        size_t reserve = size_t(512) << 20;
        size_t perWorker = limit > reserve ? (limit - reserve) / size_t(pool.workers) : 0;
        config.maxSceneMemory = std::clamp(perWorker / 3 * 2, size_t(128) << 20, size_t(2) << 30) >> 20 << 20;
        logf("info", "trompe: %zu MiB per render (--max-scene-memory) from %s, %zu MiB, and %d workers", config.maxSceneMemory >> 20, source.c_str(),
             limit >> 20, pool.workers);
    }
    pool.maxSceneMemory = config.maxSceneMemory;
    if (renderCache != SIZE_MAX) pool.renderCacheBytes = long(renderCache);
    pool.crashDir = config.crashDir;

    // Connections are capped below the file descriptor limit (HttpServer::connectionCap); raise the
    // soft limit to what the hard one allows first.
    rlimit files{};
    if (getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
        files.rlim_cur = std::min<rlim_t>(files.rlim_max, 65536);
        setrlimit(RLIMIT_NOFILE, &files);
    }

    std::signal(SIGPIPE, SIG_IGN);
    boost::asio::io_context io(1);
    HttpServer server(io, config, pool);
    server.run();
    return 0;
}
