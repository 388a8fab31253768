// The route table: every resource, the methods it answers and its handler; OPTIONS and 405 for the rest.
#pragma once

#include "RenderRequest.h"
#include "Services.h"

namespace trompe {

// Every endpoint but the render itself; for POST /v1/render, the checks before it (content type,
// Accept, draining, and the scene itself when small), giving either a RenderRequest or the error
// response.
// `bodyCounted`: the server counted the body's JSON values as it arrived, within the budget, so
// a large body need not be scanned again.
Routed route(Request& request, Services& services, bool bodyCounted = false);

} // namespace trompe
