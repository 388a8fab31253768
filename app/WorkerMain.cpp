// `trompe worker --fd N`: one process, one EGL context for its life, one job at a time.
#include "WorkerMain.h"

#include "server/Log.h"
#include "server/WorkerProtocol.h"

#include "assets/MeshImport.h"
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <malloc.h>
#include <mutex>
#include <new>
#include <poll.h>
#include <string>
#include <thread>
#include <unistd.h>

using namespace trompe;

namespace {

// Before its first job a worker renders the default scene once in each shading mode at 32², then
// the default 512² frame, encoded: the programs llvmpipe compiles on a first draw (30-50 ms each),
// the framebuffer and the encoder's buffers are then ready, so a fresh worker's first render of a
// plain scene costs about what a warm one does. Other programs compile on first use (each ~1 MB
// of JIT code: warming all the examples' 27 took 0.5 s and ~27 MB per worker). Returns the
// programs compiled.
size_t warmUp(GlRenderer& renderer) {
    size_t before = renderer.programCount();
    // The default lights and material, and S1's (one point light, a specular material).
    const std::string lit[] = {"", R"("lights": [{"type": "point", "position": [3, 3, 5]}],
        "materials": {"m": {"ambient": [0, 0, 0], "diffuse": [0.8, 0.3, 0.3], "specular": [1, 1, 1], "shininess": 32}},)"};
    for (const std::string& lights : lit)
        for (const char* shading : {"phong", "gouraud", "flat", "toon", "unlit"}) {
            std::string material = lights.empty() ? "" : R"(, "material": "m")";
            ParseResult parsed = parseScene(std::string(R"({"version": 1, "output": {"width": 32, "height": 32}, "shading": ")") + shading + "\", " + lights +
                                            R"("meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s")" + material + "}]}");
            if (parsed.ok()) (void)renderer.render(*parsed.value);
        }
    ParseResult s1 = parseScene(R"({"version": 1, "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s"}]})");
    if (s1.ok()) (void)encodePng(renderer.render(*s1.value).image, PngCompression::Fast);
    return renderer.programCount() - before;
}

// Frames to the server, from the job loop and the heartbeat, one whole frame at a time.
class FrameWriter {
public:
    explicit FrameWriter(int fd) : fd_(fd) {}
    bool write(worker::Kind kind, const std::string& payload) {
        std::lock_guard<std::mutex> lock(mutex_);
        return worker::writeFrame(fd_, kind, payload);
    }

private:
    int fd_;
    std::mutex mutex_;
};

// The heartbeat: Alive every worker::heartbeatInterval from a thread of its own, so that the
// server tells a stopped or frozen worker (every thread stopped) from one busy rendering (this
// thread still runs) well before the render deadline. Ends with the process, or when the socket
// is closed. A render's answer being written holds it back: the server counts that as life.
void startHeartbeat(FrameWriter& writer) {
    std::thread([&writer] {
        while (writer.write(worker::Kind::Alive, {})) std::this_thread::sleep_for(worker::heartbeatInterval);
    }).detach();
}

// The process's resident set, from /proc/self/statm.
size_t residentBytes() {
    FILE* statm = std::fopen("/proc/self/statm", "r");
    if (!statm) return 0;
    unsigned long pages = 0, resident = 0;
    int n = std::fscanf(statm, "%lu %lu", &pages, &resident);
    std::fclose(statm);
    return n == 2 ? size_t(resident) * size_t(sysconf(_SC_PAGESIZE)) : 0;
}

} // namespace

int trompe::runWorker(int fd, const JobLimits& limits, long cacheBytes) {
    logFormatFromEnvironment(); // the server's --log-format
    std::signal(SIGPIPE, SIG_IGN);
    // For the crash-loop tests: a worker that can never start (as without EGL).
    const char* hooks = std::getenv("TROMPE_TEST_HOOKS");
    const char* fails = std::getenv("TROMPE_TEST_WORKER_FAILS");
    if (hooks && fails && std::string(hooks) == "1" && std::string(fails) == "1") return std::fprintf(stderr, "worker: failing to start (test hook)\n"), 1;
    // A frame's buffers (the image, the PNG's filtered rows and stream: ~1 MiB each at 512²) are
    // reused from the heap, not mapped afresh and faulted in on every job: by glibc's defaults
    // they came and went by mmap or heap trimming, which cost S1 3 ms of readback and 4 ms of
    // encoding in page faults. Big renders still give their memory back (malloc_trim below).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    GlRenderer renderer; // eglInitialize is the slow part (~140 ms): paid once per worker
    // Meshes and textures kept across jobs (--render-cache): by default a quarter of the per-render
    // budget (inside the headroom the server leaves beside it, server/ServeMain.cpp), at most 256 MiB.
    size_t cacheBudget =
        cacheBytes >= 0 ? size_t(cacheBytes) : std::min(limits.maxSceneMemory ? limits.maxSceneMemory / 4 : size_t(128) << 20, size_t(256) << 20);
    renderer.setCacheBudget(cacheBudget);
    setImportCacheBudget(std::min(cacheBudget / 4, size_t(64) << 20)); // mesh files read, beside it

    auto warmStart = std::chrono::steady_clock::now();
    size_t programs = warmUp(renderer);
    double warmMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - warmStart).count();
    logf("info", "trompe worker %d: GL_RENDERER %s; warmed %zu programs in %.0f ms", int(getpid()), renderer.description().c_str(), programs, warmMs);
    // Never freed: the detached heartbeat uses it until the process exits.
    FrameWriter& writer = *new FrameWriter(fd); // NOLINT(cppcoreguidelines-owning-memory)
    if (!writer.write(worker::Kind::Ready, renderer.description())) return 1;
    startHeartbeat(writer);
    // What the worker holds between jobs: at first its idle set, then whatever the last trim left
    // (the render and import caches' contents, within their budgets).
    size_t steadyBytes = residentBytes();
    worker::Kind kind{};
    std::string payload;
    const uint64_t maxPayload = uint64_t(1) << 32;
    // The framebuffers and readback buffer of the last frame are kept for the next of its size,
    // within the per-render budget (an admitted frame fits it); what is above 32 MiB goes once the
    // worker has been idle for a second, so that back-to-back large renders reuse it and an idle
    // worker holds little.
    if (limits.maxSceneMemory) renderer.setTargetBudget(std::min(limits.maxSceneMemory, size_t(1) << 30));
    for (;;) {
        if (renderer.targetStats().bytes > gl::RenderTargets::idleKeptBytes) {
            pollfd ready{fd, POLLIN, 0};
            int n = 0;
            while ((n = poll(&ready, 1, 1000)) < 0 && errno == EINTR) {
            }
            if (n == 0 && renderer.releaseIdle()) {
                malloc_trim(0);
                steadyBytes = residentBytes();
            }
        }
        if (!worker::readFrame(fd, kind, payload, maxPayload)) break;
        if (kind == worker::Kind::Crash) std::abort();
        if (kind == worker::Kind::Hang) {
            for (;;) pause();
        }
        if (kind != worker::Kind::Render && kind != worker::Kind::Compare) return 1;
        bool render = kind == worker::Kind::Render;
        JobResult job;
        // Whatever a job throws costs that job, never the worker and its warm context.
        try {
            job = render ? runJob(renderer, payload, limits) : runCompare(renderer, payload, limits);
        } catch (const std::bad_alloc&) {
            job = JobResult{};
            job.problems.push_back({.pointer = "",
                                    .detail = "the worker ran out of memory for this scene (its estimate was within --max-scene-memory); retry later",
                                    .status = 503,
                                    .type = "unavailable",
                                    .title = "The service cannot render this scene now"});
        } catch (const std::exception& e) {
            job = JobResult{};
            job.problems.push_back({.pointer = "",
                                    .detail = std::string("the worker met an internal error: ") + e.what(),
                                    .status = 500,
                                    .type = "render-failed",
                                    .title = "The render failed"});
        }
        std::string sceneHash = job.ok() && render ? job.sceneHash : "";
        GlRenderer::CacheStats cache = renderer.cacheStats();
        gl::TargetStats targets = renderer.targetStats();
        job.renderCache = {true,        cache.meshHits, cache.meshMisses, cache.textureHits,   cache.textureMisses, cache.evictions,
                           cache.bytes, cache.budget,   targets.hits,     targets.allocations, targets.bytes,       targets.budget};
        // A big render's memory goes back to the system, not to malloc's free lists: an idle
        // worker that kept it would leave the next big render less than its budget
        // (bench/container-memory.sh: the third 8192×2048 4× MSAA render in a 2 GiB cgroup was
        // OOM-killed before this).
        // Only a job that grew the worker past what it holds trims: trimming after every job, once
        // the caches held 64 MiB, gave the next frame's buffers back too, and S1 paid 6 ms of
        // readback and 5 ms of encoding in page faults after one 65k-triangle mesh file (bench/views.py).
        // After the answer is on its way, so that it waits for neither (and the job's PNG is freed first).
        if (!writer.write(worker::Kind::Result, worker::encodeResult(job, sceneHash))) return 1;
        job = JobResult{};
        if (residentBytes() > steadyBytes + (size_t(64) << 20)) {
            malloc_trim(0);
            steadyBytes = residentBytes();
        }
    }
    return 0; // the server closed the socket
}
