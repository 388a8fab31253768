// fence-race [--seconds S] [--children C] [--threads LIST]: how often Mesa 22.3's llvmpipe corrupts
// the heap of a process that renders with rasteriser threads, against none with LP_NUM_THREADS=0.
//
// The race (src/gallium/drivers/llvmpipe, 22.3.6): a rasteriser thread ends a scene with
// lp_fence_signal, which increments fence->count under fence->mutex and then unlocks it. The
// context's thread reads fence->count without the lock (lp_fence_signalled, from
// llvmpipe_fence_finish and lp_setup_get_empty_scene), so once count == rank it may go on and
// drop the last reference (lp_fence_destroy: mtx_destroy, free) while the rasteriser thread has
// not yet returned from mtx_unlock. If that thread was preempted in between, its unlock then
// writes 0 into the first int of the freed mutex: 8 bytes into a freed 112-byte chunk, the low
// half of the chunk's `bk` in glibc's bins. That is the signature in every core of a worker that
// died by SIGSEGV in the soaks (docs/hardening.md, 2026-12-17 "the SIGSEGV found").
//
// Each setting of LP_NUM_THREADS gets the same number of child processes for the same time, more
// processes than cores so that threads are preempted. Each child renders tiny frames in a loop
// (clear, one triangle, a 1-pixel glReadPixels, a few small heap allocations), with glibc's
// tcache and fastbins off (GLIBC_TUNABLES) so that a write into a freed small chunk breaks a bin
// list and malloc aborts soon after. A child that dies by a signal is counted and replaced.
// Prints one JSON line per setting: frames, crashes, and crashes per million frames.
#include "renderer/EglContext.h"
#include "renderer/Gl.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <poll.h>
#include <spawn.h>
#include <string>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace {

double now() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

const char* const vertexSource = "#version 450 core\n"
                                 "void main() { vec2 p = vec2((gl_VertexID & 1) * 4 - 1, (gl_VertexID & 2) * 2 - 1); gl_Position = vec4(p, 0, 1); }\n";
const char* const fragmentSource = "#version 450 core\n"
                                   "uniform vec4 uColor; out vec4 color; void main() { color = uColor; }\n";

// One child: frames until `seconds` have passed; a byte on stdout per 256 frames.
int child(double seconds) {
    trompe::EglContext context;
    auto compile = [](GLenum stage, const char* source) {
        GLuint s = glCreateShader(stage);
        glShaderSource(s, 1, &source, nullptr);
        glCompileShader(s);
        return s;
    };
    GLuint program = glCreateProgram();
    glAttachShader(program, compile(GL_VERTEX_SHADER, vertexSource));
    glAttachShader(program, compile(GL_FRAGMENT_SHADER, fragmentSource));
    glLinkProgram(program);
    glUseProgram(program);
    GLint color = glGetUniformLocation(program, "uColor");
    trompe::gl::VertexArray vao = trompe::gl::createVertexArray();
    glBindVertexArray(vao.get());
    trompe::gl::Framebuffer fbo = trompe::gl::createFramebuffer();
    trompe::gl::Renderbuffer target = trompe::gl::createRenderbuffer();
    glNamedRenderbufferStorage(target.get(), GL_RGBA8, 64, 64);
    glNamedFramebufferRenderbuffer(fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, target.get());
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.get());
    glViewport(0, 0, 64, 64);
    const double end = now() + seconds;
    unsigned char pixel[4];
    std::vector<std::string> churn(16);
    for (unsigned frame = 1; now() < end; ++frame) {
        glClearColor(0, 0, float(frame & 255) / 255.0f, 1);
        glClear(GL_COLOR_BUFFER_BIT);
        glUniform4f(color, 1, float(frame & 127) / 127.0f, 0, 1);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glReadPixels(frame & 63, 7, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
        for (std::string& s : churn) s.assign(40 + (frame * 7 + s.size()) % 90, char('a' + pixel[1] % 26)); // small chunks, reused
        if (frame % 256 == 0 && write(1, "f", 1) != 1) return 1;
    }
    return 0;
}

struct Running {
    pid_t pid;
    int out;
};

Running spawnChild(const char* self, int threads, double seconds) {
    int pipeFds[2];
    if (pipe(pipeFds) != 0) std::exit(2);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipeFds[1], 1);
    posix_spawn_file_actions_addclose(&actions, pipeFds[0]);
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e)
        if (std::strncmp(*e, "LP_NUM_THREADS=", 15) && std::strncmp(*e, "GLIBC_TUNABLES=", 15)) env.emplace_back(*e);
    env.push_back("LP_NUM_THREADS=" + std::to_string(threads));
    env.push_back("GLIBC_TUNABLES=glibc.malloc.tcache_count=0:glibc.malloc.mxfast=0");
    std::vector<char*> envp;
    for (std::string& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    std::string secondsText = std::to_string(seconds);
    char* argv[] = {const_cast<char*>(self), const_cast<char*>("--child"), secondsText.data(), nullptr};
    pid_t pid = 0;
    if (posix_spawn(&pid, self, &actions, nullptr, argv, envp.data()) != 0) std::exit(2);
    posix_spawn_file_actions_destroy(&actions);
    close(pipeFds[1]);
    return {pid, pipeFds[0]};
}

} // namespace

int main(int argc, char** argv) {
    if (argc == 3 && !std::strcmp(argv[1], "--child")) return child(std::atof(argv[2]));
    double seconds = 60;
    int children = 2 * int(sysconf(_SC_NPROCESSORS_ONLN));
    std::vector<int> settings = {1, 0};
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--seconds"))
            seconds = std::atof(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--children"))
            children = std::max(1, std::atoi(argv[i + 1]));
        else if (!std::strcmp(argv[i], "--threads")) {
            settings.clear();
            for (char* t = std::strtok(argv[i + 1], ","); t; t = std::strtok(nullptr, ",")) settings.push_back(std::atoi(t));
        }
    }
    for (int threads : settings) {
        const double end = now() + seconds;
        std::vector<Running> running;
        for (int c = 0; c < children; ++c) running.push_back(spawnChild("/proc/self/exe", threads, seconds));
        unsigned long long frames = 0, crashes = 0;
        std::string signals;
        while (!running.empty()) {
            std::vector<pollfd> fds;
            for (const Running& r : running) fds.push_back({r.out, POLLIN, 0});
            poll(fds.data(), fds.size(), 1000);
            for (size_t i = 0; i < running.size();) {
                char buffer[256];
                ssize_t n = (fds[i].revents & (POLLIN | POLLHUP)) ? read(running[i].out, buffer, sizeof buffer) : -1;
                if (n > 0) frames += 256 * unsigned(n);
                if (n != 0) {
                    ++i;
                    continue;
                }
                int status = 0;
                waitpid(running[i].pid, &status, 0);
                close(running[i].out);
                if (WIFSIGNALED(status)) {
                    ++crashes;
                    signals += std::string(signals.empty() ? "" : ",") + sigabbrev_np(WTERMSIG(status));
                }
                const double left = end - now();
                if (WIFSIGNALED(status) && left > 1)
                    running[i] = spawnChild("/proc/self/exe", threads, left);
                else
                    running.erase(running.begin() + std::ptrdiff_t(i));
            }
        }
        std::printf("{\"lp_num_threads\": %d, \"children\": %d, \"seconds\": %.0f, \"frames\": %llu, \"crashes\": %llu, \"per_million_frames\": %.2f, "
                    "\"signals\": \"%s\"}\n",
                    threads, children, seconds, frames, crashes, frames ? 1e6 * double(crashes) / double(frames) : 0.0, signals.c_str());
        std::fflush(stdout);
    }
    return 0;
}
