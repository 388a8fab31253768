#include "RequestId.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <random>
#include <string_view>

namespace trompe {

std::string requestIdFor(const Request& request) {
    auto it = request.find("X-Request-Id");
    if (it != request.end()) {
        std::string_view id(it->value().data(), it->value().size());
        bool wellFormed = !id.empty() && id.size() <= 128 && std::all_of(id.begin(), id.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == ':' || c == '-';
        });
        if (wellFormed) return std::string(id);
    }
    return newRequestId();
}

std::string newRequestId() {
    static std::mt19937_64 random{std::random_device{}()};
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(random()));
    return buffer;
}

} // namespace trompe
