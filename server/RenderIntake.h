// POST /v1/render and /v1/compare: a request checked as far as the server can before a worker
// takes it (draining, content type, Accept, the response cache, and a small body's scene itself).
#pragma once

#include "RenderRequest.h"
#include "Services.h"

#include <string>

namespace trompe {

// The render for the pool, or the answer that makes one needless (an error, a cached render, a
// 412). `bodyCounted`: the server counted the body's JSON values as it arrived, within the
// budget, so a large body need not be scanned again.
Routed postRender(Request& request, Services& services, const std::string& path, bool bodyCounted);

} // namespace trompe
