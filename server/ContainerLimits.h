// What the process may actually use, as a container sees it: CPUs from the affinity mask and the
// cgroup's CPU quota (v2 cpu.max, v1 cpu.cfs_quota_us / cpu.cfs_period_us), memory from the
// cgroup's limit (v2 memory.max, v1 memory.limit_in_bytes). `trompe serve` sizes its workers,
// llvmpipe threads and render budgets from these, not from the machine (a 2-CPU pod on a 64-core
// node must not start 32 workers).
#pragma once

#include <cstddef>
#include <string>

namespace trompe {

struct CpuLimit {
    int cpus = 1;       // usable CPUs: min(affinity, ⌈quota / period⌉), at least 1
    int affinity = 1;   // CPUs in the affinity mask
    double quota = 0;   // the cgroup's quota in CPUs; 0: none
    std::string source; // how it was decided, for the start-up line
};

struct MemoryLimit {
    size_t bytes = 0;
    std::string source;
};

// `cgroupFile` is /proc/self/cgroup's text, `root` where the cgroup file systems are mounted
// (/sys/fs/cgroup); both are parameters so that tests can give their own.
CpuLimit cpuLimit(const std::string& cgroupFile, const std::string& root, int affinity);
MemoryLimit memoryLimit(const std::string& cgroupFile, const std::string& root, size_t physical);

// How `trompe serve` splits the usable CPUs: worker processes, and llvmpipe's rasteriser threads
// in each (LP_NUM_THREADS). 0 for either given means the default. By default every worker
// rasterises on its own thread (LP_NUM_THREADS=0) and there is a worker per CPU, at least 2:
// with rasteriser threads, Mesa 22.3's llvmpipe frees a fence that one of them is still
// unlocking, about once in a million frames under load, and corrupts the worker's heap
// (bench/fence-race, docs/hardening.md). Asked-for threads get CPUs / threads workers.
struct WorkerShape {
    int workers = 2;
    int lpNumThreads = 0;
};
WorkerShape workerShape(int cpus, int workersGiven, int lpThreadsGiven);

// The same for this process.
CpuLimit processCpuLimit();
MemoryLimit processMemoryLimit();

} // namespace trompe
