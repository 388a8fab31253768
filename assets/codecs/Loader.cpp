#include "Codecs.h"

#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <string>
#include <vector>

namespace trompe::codecs {

namespace {

std::atomic<bool> opened{false};

std::string executableDirectory() {
    char path[4096];
    ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
    if (n <= 0) return {};
    std::string p(path, size_t(n));
    return p.substr(0, p.rfind('/'));
}

struct Loaded {
    const Module* module = nullptr;
    std::string error;
};

Loaded load() {
    std::vector<std::string> candidates;
    if (const char* given = std::getenv("TROMPE_CODECS"); given && *given) {
        candidates.push_back(given);
    } else {
        std::string dir = executableDirectory();
        if (!dir.empty()) candidates.push_back(dir + "/libtrompe-codecs.so");
        candidates.push_back(TROMPE_CODECS_BUILD_PATH);
    }
    Loaded result;
    for (const std::string& path : candidates) {
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            result.error += (result.error.empty() ? "" : "; ") + std::string(dlerror());
            continue;
        }
        auto entry = reinterpret_cast<const Module* (*)()>(dlsym(handle, "trompeCodecs"));
        if (!entry) {
            result.error += "; " + path + " has no trompeCodecs entry";
            continue;
        }
        result.module = entry();
        opened = true;
        return result; // never closed: its libraries stay for the process's life
    }
    result.error = "the codec module libtrompe-codecs.so (Assimp) could not be opened: " + result.error;
    return result;
}

} // namespace

Expected<const Module*> module() {
    static const Loaded loaded = load();
    if (!loaded.module) return unexpected(loaded.error);
    return loaded.module;
}

bool loaded() {
    return opened;
}

} // namespace trompe::codecs
