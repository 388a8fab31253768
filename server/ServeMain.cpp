// `trompe serve`: configuration from flags and environment, validated once, then the server.
#include "ContainerLimits.h"
#include "Log.h"
#include "HttpServer.h"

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

const char* serveUsage = "usage: trompe serve [--host H] [--port N] [--workers N] [--lp-threads N] [--deadline-ms N]\n"
                         "                    [--queue N] [--max-body BYTES] [--max-scene-memory BYTES] [--max-connections N]\n"
                         "                    [--header-timeout-ms N] [--read-timeout-ms N] [--queue-deadline-ms N]\n"
                         "                    [--drain-grace-ms N] [--crash-dir DIR] [--cors ORIGINS] [--log-format text|json]\n"
                         "                    [--response-cache BYTES] [--render-cache BYTES]\n"
                         "\n"
                         "  --host H          address to listen on (default 127.0.0.1)\n"
                         "  --port N          port (default 8080)\n"
                         "  --workers N       render worker processes (default: half the usable CPUs, at least 2; usable:\n"
                         "                    the affinity mask and the cgroup CPU quota, printed at start)\n"
                         "  --lp-threads N    LP_NUM_THREADS per worker (default: cores / workers, at least 1)\n"
                         "  --deadline-ms N   a render past this is stopped with 504 (default 30000)\n"
                         "  --queue N         renders that may wait for a worker; beyond, 503 (default 64)\n"
                         "  --max-body BYTES  request body limit; beyond, 413 (default 67108864)\n"
                         "  --max-scene-memory BYTES\n"
                         "                    each render's estimated peak memory (framebuffers, triangles, texels, the\n"
                         "                    JSON document); beyond, 422 naming the biggest part (default: 2/3 of\n"
                         "                    (memory - 512 MiB) / workers, 128 MiB..2 GiB, the memory being the\n"
                         "                    cgroup's limit where it has one: 512 MiB for 2 workers in 2 GiB);\n"
                         "                    K, M, G, KiB, MiB, GiB suffixes\n"
                         "  --max-connections N\n"
                         "                    open connections; beyond, 503 and close (default: the file descriptor\n"
                         "                    limit less a reserve for workers, at most 4096)\n"
                         "  --header-timeout-ms N\n"
                         "                    a request's header, and a keep-alive connection's idle time (default 10000)\n"
                         "  --read-timeout-ms N\n"
                         "                    a request's body, from the end of its header; beyond, 408 (default 30000)\n"
                         "  --queue-deadline-ms N\n"
                         "                    a render no worker has taken by then gets 503 (default: twice --deadline-ms,\n"
                         "                    at least 30000)\n"
                         "  --drain-grace-ms N\n"
                         "                    on SIGTERM/SIGHUP, /readyz is 503 \"draining\" and the listener stays open this\n"
                         "                    long before in-flight work finishes and the server exits 0 (default 5000;\n"
                         "                    SIGINT, or a second signal, skips it)\n"
                         "  --response-cache BYTES\n"
                         "                    finished renders of bodies up to 64 KiB kept for repeats, answered without a\n"
                         "                    worker and served at /v1/renders/<etag>.png (default 128 MiB; 0: none)\n"
                         "  --render-cache BYTES\n"
                         "                    each worker's meshes, textures and mesh files read, kept across renders and\n"
                         "                    found by their full content (default: a quarter of --max-scene-memory, at\n"
                         "                    most 256 MiB, of which mesh files a quarter, at most 64 MiB; 0: none)\n"
                         "  --crash-dir DIR   a worker that dies by itself (SIGSEGV, SIGABRT...) leaves the bodies of its\n"
                         "                    last 8 jobs there, for reproducing the crash (default: off)\n"
                         "  --log-format F    text (default: one line per request, as is) or json (one object per line:\n"
                         "                    time, level, request_id, method, path, status, ms, stages_ms, worker_pid,\n"
                         "                    trace_id from a W3C traceparent header; other events as time, level, msg)\n"
                         "  --cors ORIGINS    let browser pages from these origins call the API: comma-separated,\n"
                         "                    e.g. https://grader.example.edu, or * for any (default: none)\n"
                         "\n"
                         "Environment: TROMPE_TEST_HOOKS=1 enables X-Trompe-Test: crash|hang|throw, and TROMPE_TEST_WORKER_FAILS=1\n"
                         "makes every worker exit before its context is up (tests only).\n";

// "805306368", "768MiB", "768M", "2GiB", "2G", "64k"
bool parseBytes(const char* text, size_t& out) {
    char* end = nullptr;
    double v = std::strtod(text, &end);
    if (!text[0] || end == text || !(v > 0)) return false;
    std::string unit = end;
    for (char& c : unit) c = char(std::tolower(static_cast<unsigned char>(c)));
    double scale = unit.empty() || unit == "b"    ? 1
                   : unit == "k" || unit == "kib" ? 1024.0
                   : unit == "m" || unit == "mib" ? 1048576.0
                   : unit == "g" || unit == "gib" ? 1073741824.0
                   : unit == "kb"                 ? 1e3
                   : unit == "mb"                 ? 1e6
                   : unit == "gb"                 ? 1e9
                                                  : 0;
    if (scale == 0 || v * scale > 1e15) return false;
    out = size_t(v * scale);
    return out > 0;
}

bool parseInt(const char* text, long lo, long hi, long& out) {
    char* end = nullptr;
    long v = std::strtol(text, &end, 10);
    if (!text[0] || *end || v < lo || v > hi) return false;
    out = v;
    return true;
}

// "https://a.example, http://localhost:3000" or "*": each an origin as browsers send it
// (scheme://host[:port], no path), so that the match is a plain comparison.
bool parseCorsOrigins(const char* text, std::vector<std::string>& out) {
    std::string list = text;
    for (size_t start = 0; start <= list.size();) {
        size_t end = std::min(list.find(',', start), list.size());
        std::string origin = list.substr(start, end - start);
        origin.erase(0, origin.find_first_not_of(' '));
        origin.erase(origin.find_last_not_of(' ') + 1);
        size_t scheme = origin.find("://");
        bool wellFormed =
            origin == "*" || (scheme != std::string::npos && scheme > 0 && origin.size() > scheme + 3 && origin.find('/', scheme + 3) == std::string::npos);
        if (!wellFormed) return std::fprintf(stderr, "serve: --cors: \"%s\" is not an origin (scheme://host[:port]) or *\n", origin.c_str()), false;
        out.push_back(origin);
        start = end + 1;
    }
    return true;
}

std::string selfExecutable() {
    char path[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
    if (n <= 0) return "trompe";
    path[n] = '\0';
    return path;
}

} // namespace

int serveCommand(int argc, char** argv) {
    ServerConfig config;
    bool budgetGiven = false;
    size_t renderCache = SIZE_MAX; // SIZE_MAX: the workers' default
    for (int i = 2; i < argc; ++i) {
        std::string flag = argv[i];
        if (flag == "--help" || flag == "-h") return std::fputs(serveUsage, stdout), 0;
        if (i + 1 >= argc) return std::fprintf(stderr, "serve: %s needs a value\n\n%s", flag.c_str(), serveUsage), 2;
        const char* value = argv[++i];
        long v = 0;
        bool ok = true;
        if (flag == "--host")
            config.host = value;
        else if (flag == "--port")
            ok = parseInt(value, 0, 65535, v), config.port = (unsigned short)v;
        else if (flag == "--workers")
            ok = parseInt(value, 1, 256, v), config.workers = int(v);
        else if (flag == "--lp-threads")
            ok = parseInt(value, 0, 256, v), config.lpNumThreads = int(v);
        else if (flag == "--deadline-ms")
            ok = parseInt(value, 1, 3600000, v), config.deadlineMs = int(v);
        else if (flag == "--queue")
            ok = parseInt(value, 0, 100000, v), config.queueLimit = size_t(v);
        else if (flag == "--max-body")
            ok = parseInt(value, 1, LONG_MAX, v), config.maxBodyBytes = size_t(v);
        else if (flag == "--max-scene-memory")
            ok = parseBytes(value, config.maxSceneMemory) && config.maxSceneMemory >= (size_t(16) << 20), budgetGiven = true;
        else if (flag == "--max-connections")
            ok = parseInt(value, 1, 1000000, v), config.maxConnections = size_t(v);
        else if (flag == "--header-timeout-ms")
            ok = parseInt(value, 1, 3600000, v), config.headerTimeoutMs = int(v);
        else if (flag == "--read-timeout-ms")
            ok = parseInt(value, 1, 3600000, v), config.readTimeoutMs = int(v);
        else if (flag == "--queue-deadline-ms")
            ok = parseInt(value, 1, 3600000, v), config.queueDeadlineMs = int(v);
        else if (flag == "--crash-dir")
            config.crashDir = value;
        else if (flag == "--render-cache")
            ok = !std::strcmp(value, "0") ? (renderCache = 0, true) : parseBytes(value, renderCache);
        else if (flag == "--response-cache")
            ok = !std::strcmp(value, "0") ? (config.responseCacheBytes = 0, true) : parseBytes(value, config.responseCacheBytes);
        else if (flag == "--drain-grace-ms")
            ok = parseInt(value, 0, 3600000, v), config.drainGraceMs = int(v);
        else if (flag == "--log-format") {
            ok = !std::strcmp(value, "text") || !std::strcmp(value, "json");
            if (ok) setLogFormat(!std::strcmp(value, "json") ? LogFormat::Json : LogFormat::Text);
        } else if (flag == "--cors") {
            if (!parseCorsOrigins(value, config.corsOrigins)) return 2; // it says why
        } else
            return std::fprintf(stderr, "serve: unknown option %s\n\n%s", flag.c_str(), serveUsage), 2;
        if (!ok) return std::fprintf(stderr, "serve: bad value \"%s\" for %s\n", value, flag.c_str()), 2;
    }
    // Workers log in the same format: they inherit the environment.
    setenv("TROMPE_LOG_FORMAT", logFormat() == LogFormat::Json ? "json" : "text", 1);
    const char* hooks = std::getenv("TROMPE_TEST_HOOKS");
    config.testHooks = hooks && std::string(hooks) == "1";

    // llvmpipe renders one job per process at a time; processes in parallel use the cores, and
    // LP_NUM_THREADS splits each render over what is left. The cores are those this process may
    // use (affinity mask, cgroup CPU quota), not the machine's.
    CpuLimit cpu = processCpuLimit();
    int cores = cpu.cpus;
    WorkerPoolConfig pool;
    pool.workers = config.workers > 0 ? config.workers : std::max(2, cores / 2);
    pool.lpNumThreads = config.lpNumThreads > 0 ? config.lpNumThreads : std::max(1, cores / pool.workers);
    logf("info", "trompe: %d usable CPUs (%s): %d workers × %d llvmpipe threads", cores, cpu.source.c_str(), pool.workers, pool.lpNumThreads);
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
