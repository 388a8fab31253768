#include "Isolated.h"

#include <ctime>
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <optional>
#include <string_view>

namespace trompe::codecs {

namespace {

// The child's answer on the pipe: 'E' and the error's text, or 'O' and the file's arrays and
// materials, each length-prefixed. Only this file writes and reads it, in one build.
class Writer {
public:
    std::string bytes;
    void put(uint64_t n) { bytes.append(reinterpret_cast<const char*>(&n), sizeof n); }
    void put(const std::string& s) { put(uint64_t(s.size())), bytes += s; }
    template <class T> void put(const std::vector<T>& v) {
        put(uint64_t(v.size()));
        if (!v.empty()) bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
};

class Reader {
public:
    explicit Reader(std::string_view bytes) : rest_(bytes) {}
    bool ok() const { return ok_; }
    bool take(void* out, size_t n) {
        if (!ok_ || rest_.size() < n) return ok_ = false;
        if (n) std::memcpy(out, rest_.data(), n); // an empty vector's data() may be null
        rest_.remove_prefix(n);
        return true;
    }
    uint64_t count() {
        uint64_t n = 0;
        take(&n, sizeof n);
        return n;
    }
    void get(std::string& s) {
        uint64_t n = count();
        if (!ok_ || rest_.size() < n) return void(ok_ = false);
        s.assign(rest_.data(), n);
        rest_.remove_prefix(n);
    }
    template <class T> void get(std::vector<T>& v) {
        uint64_t n = count();
        if (!ok_ || rest_.size() / sizeof(T) < n) return void(ok_ = false);
        v.resize(n);
        take(v.data(), n * sizeof(T));
    }

private:
    std::string_view rest_;
    bool ok_ = true;
};

std::string encode(const Expected<ImportedFile>& read) {
    Writer w;
    if (!read) {
        w.bytes = "E";
        w.put(read.error());
        return w.bytes;
    }
    w.bytes = "O";
    const InlineMesh& m = read->mesh;
    w.put(m.positions), w.put(m.indices), w.put(m.normals), w.put(m.uvs), w.put(m.colors);
    w.put(uint64_t(read->materials.size()));
    for (const FileMaterial& f : read->materials) w.put(f.name), w.put(uint64_t(f.textured)), w.put(f.image), w.put(f.problem);
    return w.bytes;
}

std::optional<Expected<ImportedFile>> decode(std::string_view bytes) {
    if (bytes.empty()) return std::nullopt;
    Reader r(bytes.substr(1));
    if (bytes[0] == 'E') {
        std::string error;
        r.get(error);
        if (!r.ok()) return std::nullopt;
        return Expected<ImportedFile>(unexpected(std::move(error)));
    }
    if (bytes[0] != 'O') return std::nullopt;
    ImportedFile out;
    InlineMesh& m = out.mesh;
    r.get(m.positions), r.get(m.indices), r.get(m.normals), r.get(m.uvs), r.get(m.colors);
    uint64_t materials = r.count();
    for (uint64_t i = 0; r.ok() && i < materials; ++i) {
        FileMaterial f;
        r.get(f.name);
        f.textured = r.count() != 0;
        r.get(f.image), r.get(f.problem);
        out.materials.push_back(std::move(f));
    }
    if (!r.ok()) return std::nullopt;
    return Expected<ImportedFile>(std::move(out));
}

bool writeAll(int fd, std::string_view bytes) {
    while (!bytes.empty()) {
        ssize_t n = write(fd, bytes.data(), bytes.size());
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        bytes.remove_prefix(size_t(n));
    }
    return true;
}

} // namespace

namespace {
std::chrono::milliseconds cpuBudget{20000};

// "20 s", "0.2 s": the budget as the problem names it.
std::string seconds(std::chrono::milliseconds budget) {
    std::string text = std::to_string(budget.count() / 1000);
    if (long rest = long(budget.count() % 1000); rest != 0) {
        std::string fraction = std::to_string(1000 + rest).substr(1);
        fraction.erase(fraction.find_last_not_of('0') + 1);
        text += "." + fraction;
    }
    return text + " s";
}

// In the child: SIGXCPU once the process has spent `budget` of CPU (a CPU-time timer, to the
// millisecond), and RLIMIT_CPU's SIGKILL a second or two later should the signal not end it.
void limitCpu(std::chrono::milliseconds budget) {
    timer_t timer;
    sigevent event{};
    event.sigev_notify = SIGEV_SIGNAL;
    event.sigev_signo = SIGXCPU;
    const long ms = long(budget.count());
    itimerspec when{};
    when.it_value.tv_sec = ms / 1000;
    when.it_value.tv_nsec = (ms % 1000) * 1000000;
    if (timer_create(CLOCK_PROCESS_CPUTIME_ID, &event, &timer) == 0) timer_settime(timer, 0, &when, nullptr);
    const rlim_t limit = rlim_t(ms / 1000 + 1);
    const rlimit cpu{limit, limit + 1}; // SIGXCPU at the soft limit, SIGKILL at the hard one
    setrlimit(RLIMIT_CPU, &cpu);
}
} // namespace

void setImportCpuBudget(std::chrono::milliseconds budget) {
    cpuBudget = std::max(budget, std::chrono::milliseconds(1));
}

Expected<ImportedFile> readMeshFileIsolated(const Module& module, const std::map<std::string, std::string>& files, const std::string& mainName,
                                            MeshFileFormat format, bool wantMaterials) {
    int pipeFds[2];
    if (pipe2(pipeFds, O_CLOEXEC) != 0)
        return unexpected("the file could not be read now: no pipe for the importer (" + std::string(std::strerror(errno)) + ")");
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) {
        int error = errno;
        close(pipeFds[0]), close(pipeFds[1]);
        return unexpected("the file could not be read now: the importer's process could not be started (" + std::string(std::strerror(error)) + ")");
    }
    if (pid == 0) {
        // The child: only this thread exists here (the GL's threads stay in the parent), and it
        // touches nothing but the files and the pipe; it ends by _exit, running no destructor of
        // the parent's (the GL context, the caches). It dies with its parent.
        close(pipeFds[0]);
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(3);
        // A crash is the kernel's to report, as a signal: no handler inherited from the parent (a
        // sanitizer's, say, which would turn Assimp's fault into an exit status) runs here.
        for (int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGXCPU}) std::signal(signal, SIG_DFL);
        limitCpu(cpuBudget);
        bool written = writeAll(pipeFds[1], encode(module.readMeshFile(files, mainName, format, wantMaterials)));
        _exit(written ? 0 : 2);
    }
    close(pipeFds[1]);
    std::string answer;
    char buffer[65536];
    for (;;) {
        ssize_t n = read(pipeFds[0], buffer, sizeof buffer);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        answer.append(buffer, size_t(n));
    }
    close(pipeFds[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFSIGNALED(status) && WTERMSIG(status) == SIGXCPU)
        return unexpected("the file could not be read: the importer (Assimp) did not finish it within " + seconds(cpuBudget) + " of CPU");
    if (WIFSIGNALED(status)) {
        const char* abbreviation = sigabbrev_np(WTERMSIG(status));
        std::string signal = abbreviation ? std::string("SIG") + abbreviation : "signal " + std::to_string(WTERMSIG(status));
        return unexpected("the file could not be read: the importer (Assimp) crashed on it (" + signal + ")");
    }
    std::optional<Expected<ImportedFile>> decoded = WIFEXITED(status) && WEXITSTATUS(status) == 0 ? decode(answer) : std::nullopt;
    if (!decoded) return unexpected(std::string("the file could not be read: the importer (Assimp) ended without an answer"));
    return std::move(*decoded);
}

} // namespace trompe::codecs
