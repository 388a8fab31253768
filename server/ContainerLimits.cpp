#include "ContainerLimits.h"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

namespace trompe {

namespace {

std::string readText(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return in ? s.str() : std::string();
}

// The cgroup files that apply to this process, most specific first: for v2 ("0::/a/b") the
// directory and each ancestor up to the root (a limit may be set on any of them); for v1 the
// hierarchy whose controller list contains `controller`, the same way.
std::vector<std::string> cgroupDirs(const std::string& cgroupFile, const std::string& root, const std::string& v1Controller) {
    std::vector<std::string> dirs;
    std::istringstream lines(cgroupFile);
    std::string line;
    auto addWithAncestors = [&](const std::string& mount, std::string path) {
        for (;;) {
            dirs.push_back(mount + (path == "/" ? "" : path));
            if (path.empty() || path == "/") break;
            size_t slash = path.rfind('/');
            path = slash == 0 ? "/" : path.substr(0, slash);
        }
    };
    while (std::getline(lines, line)) {
        size_t a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
        if (b == std::string::npos) continue;
        std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
        if (line.compare(0, 3, "0::") == 0) {
            addWithAncestors(root, path);
            continue;
        }
        std::istringstream names(controllers);
        std::string name;
        while (std::getline(names, name, ','))
            if (name == v1Controller) addWithAncestors(root + "/" + controllers, path);
    }
    return dirs;
}

} // namespace

CpuLimit cpuLimit(const std::string& cgroupFile, const std::string& root, int affinity) {
    CpuLimit out;
    out.affinity = std::max(1, affinity);
    double quota = 0;
    for (const std::string& dir : cgroupDirs(cgroupFile, root, "cpu")) {
        double q = 0;
        std::istringstream v2(readText(dir + "/cpu.max"));
        std::string max;
        double period = 0;
        if (v2 >> max >> period && max != "max" && period > 0) {
            q = std::stod(max) / period;
        } else {
            long long usec = 0, per = 0;
            std::istringstream v1q(readText(dir + "/cpu.cfs_quota_us")), v1p(readText(dir + "/cpu.cfs_period_us"));
            if (v1q >> usec && v1p >> per && usec > 0 && per > 0) q = double(usec) / double(per);
        }
        if (q > 0 && (quota == 0 || q < quota)) quota = q;
    }
    out.quota = quota;
    int fromQuota = quota > 0 ? std::max(1, int(std::ceil(quota - 1e-9))) : out.affinity;
    out.cpus = std::max(1, std::min(out.affinity, fromQuota));
    std::ostringstream why;
    why << out.affinity << " in the affinity mask";
    if (quota > 0) why << ", a cgroup quota of " << quota << " CPUs";
    out.source = why.str();
    return out;
}

MemoryLimit memoryLimit(const std::string& cgroupFile, const std::string& root, size_t physical) {
    MemoryLimit out{physical, "the machine's memory"};
    for (const std::string& dir : cgroupDirs(cgroupFile, root, "memory"))
        for (const char* file : {"/memory.max", "/memory.limit_in_bytes"}) {
            std::istringstream text(readText(dir + file));
            unsigned long long value = 0;
            if (text >> value && value > 0 && value < out.bytes) out.bytes = size_t(value), out.source = "its cgroup's limit";
        }
    return out;
}

CpuLimit processCpuLimit() {
    cpu_set_t set;
    CPU_ZERO(&set);
    int affinity = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : int(std::max(1u, std::thread::hardware_concurrency()));
    return cpuLimit(readText("/proc/self/cgroup"), "/sys/fs/cgroup", affinity);
}

MemoryLimit processMemoryLimit() {
    return memoryLimit(readText("/proc/self/cgroup"), "/sys/fs/cgroup", size_t(sysconf(_SC_PHYS_PAGES)) * size_t(sysconf(_SC_PAGESIZE)));
}

WorkerShape workerShape(int cpus, int workersGiven, int lpThreadsGiven) {
    WorkerShape shape;
    shape.lpNumThreads = std::max(0, lpThreadsGiven);
    shape.workers = workersGiven > 0 ? workersGiven : std::max(2, std::max(1, cpus) / std::max(1, shape.lpNumThreads));
    return shape;
}

} // namespace trompe
