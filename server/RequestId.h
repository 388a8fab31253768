// Request ids: the client's X-Request-Id when it is usable, else a fresh one, for the log and the answer.
#pragma once

#include "Responses.h"

#include <string>

namespace trompe {

// A client's X-Request-Id if it is well-formed (1..128 of [A-Za-z0-9._:-]), else a fresh one.
std::string requestIdFor(const Request& request);
std::string newRequestId(); // 16 hex digits

} // namespace trompe
