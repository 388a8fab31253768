#include "Cors.h"

#include <algorithm>

namespace trompe {

namespace {

bool corsAllows(std::string_view origin, const ServerConfig& config) {
    if (origin.empty()) return false;
    for (const std::string& allowed : config.corsOrigins)
        if (allowed == "*" || allowed == origin) return true;
    return false;
}

} // namespace

void addCorsHeaders(std::string_view origin, const ServerConfig& config, Response& res) {
    if (!corsAllows(origin, config)) return;
    bool any = std::find(config.corsOrigins.begin(), config.corsOrigins.end(), "*") != config.corsOrigins.end();
    res.set(http::field::access_control_allow_origin, any ? std::string("*") : std::string(origin));
    res.set(http::field::access_control_expose_headers, "X-Request-Id, ETag, Server-Timing, Retry-After, Content-Location, Link, X-Cache");
    if (!any) {
        // The answer depends on the Origin: caches must keep one per origin.
        auto vary = res.find(http::field::vary);
        res.set(http::field::vary, vary == res.end() ? std::string("Origin") : std::string(vary->value()) + ", Origin");
    }
}

void addCorsPreflightHeaders(std::string_view origin, const ServerConfig& config, const std::string& allow, Response& res) {
    if (!corsAllows(origin, config)) return;
    res.set(http::field::access_control_allow_methods, allow);
    res.set(http::field::access_control_allow_headers, "Content-Type, Accept, X-Request-Id, X-Trompe-Scene-Hash, traceparent");
    res.set(http::field::access_control_max_age, "600");
}

} // namespace trompe
