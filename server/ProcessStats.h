// A process's resident memory, open file descriptors and CPU time, from /proc: for /metrics (the
// server's own as process_*, each worker's as trompe_worker_*).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <optional>

namespace trompe {

struct ProcessStats {
    size_t residentBytes = 0;
    size_t openFds = 0;
    double cpuSeconds = 0; // user + system
};

// nullopt when the process is gone (or /proc is not readable).
std::optional<ProcessStats> processStats(pid_t pid);

} // namespace trompe
