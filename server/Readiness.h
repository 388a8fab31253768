// The probes: /healthz (the process answers) and /readyz (a render sent now would be taken).
#pragma once

#include "Responses.h"
#include "Services.h"

namespace trompe {

Response healthzResponse();

// 200 "ready", or 503 with Retry-After and why not: draining, no worker, starting, saturated.
Response readyzResponse(const Services& services);

} // namespace trompe
