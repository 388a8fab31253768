#include "ProcessStats.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace trompe {

std::optional<ProcessStats> processStats(pid_t pid) {
    const std::string dir = "/proc/" + std::to_string(pid);
    ProcessStats s;
    std::ifstream statm(dir + "/statm");
    size_t size = 0, resident = 0;
    if (!(statm >> size >> resident)) return std::nullopt;
    s.residentBytes = resident * size_t(sysconf(_SC_PAGESIZE));
    // /proc/PID/stat: the command sits in parentheses and may hold spaces; utime and stime are the
    // 12th and 13th fields after it.
    std::ifstream statFile(dir + "/stat");
    std::string stat((std::istreambuf_iterator<char>(statFile)), std::istreambuf_iterator<char>());
    size_t close = stat.rfind(')');
    if (close == std::string::npos) return std::nullopt;
    std::istringstream fields(stat.substr(close + 1));
    std::string field;
    unsigned long long utime = 0, stime = 0;
    for (int i = 1; i <= 13 && fields >> field; ++i) {
        if (i == 12) utime = std::stoull(field);
        if (i == 13) stime = std::stoull(field);
    }
    s.cpuSeconds = double(utime + stime) / double(sysconf(_SC_CLK_TCK));
    std::error_code ec;
    for (auto it = std::filesystem::directory_iterator(dir + "/fd", ec); !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) ++s.openFds;
    return s;
}

} // namespace trompe
