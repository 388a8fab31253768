// CORS: which origins' pages may read the answers, and the headers that tell their browsers so.
#pragma once

#include "Responses.h"
#include "ServerConfig.h"

#include <string>
#include <string_view>

namespace trompe {

// When `origin` (the request's Origin header) is allowed, the headers that let its page read
// the answer (Access-Control-Allow-Origin, the exposed headers, Vary: Origin). Nothing otherwise.
void addCorsHeaders(std::string_view origin, const ServerConfig& config, Response& res);

// The preflight's answer to an OPTIONS from an allowed origin: the methods `allow` names, the
// request headers a page may send, and how long its browser may remember them. Nothing otherwise.
void addCorsPreflightHeaders(std::string_view origin, const ServerConfig& config, const std::string& allow, Response& res);

} // namespace trompe
