// `trompe worker --fd N`: one process, one EGL context for its life, one job at a time.
#include "WorkerProtocol.h"

#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>

using namespace trompe;

int workerCommand(int argc, char** argv) {
    int fd = -1;
    for (int i = 2; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--help")) {
            std::puts("usage: trompe worker --fd N\nA render worker: started by `trompe serve`, talks frames over the Unix socket N.");
            return 0;
        }
        if (!std::strcmp(argv[i], "--fd") && i + 1 < argc) fd = std::atoi(argv[++i]);
    }
    if (fd < 0) return std::fprintf(stderr, "worker: --fd is required\n"), 2;
    std::signal(SIGPIPE, SIG_IGN);
    GlRenderer renderer; // eglInitialize is the slow part (~140 ms): paid once per worker
    std::fprintf(stderr, "trompe worker %d: GL_RENDERER %s\n", int(getpid()), renderer.description().c_str());
    if (!worker::writeFrame(fd, worker::Kind::Ready, renderer.description())) return 1;
    worker::Kind kind{};
    std::string payload;
    const uint64_t maxPayload = uint64_t(1) << 32;
    while (worker::readFrame(fd, kind, payload, maxPayload)) {
        if (kind == worker::Kind::Crash) std::abort();
        if (kind == worker::Kind::Hang) {
            for (;;) pause();
        }
        if (kind != worker::Kind::Render && kind != worker::Kind::Compare) return 1;
        bool render = kind == worker::Kind::Render;
        JobResult job = render ? runJob(renderer, payload) : runCompare(renderer, payload);
        std::string sceneHash = job.status == 200 && render ? job.sceneHash : "";
        if (!worker::writeFrame(fd, worker::Kind::Result, worker::encodeResult(job, sceneHash))) return 1;
    }
    return 0; // the server closed the socket
}
