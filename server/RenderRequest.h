// A render the session must hand to the pool, and what a route gives: an answer or such a render.
#pragma once

#include "Negotiation.h"
#include "RenderJob.h"
#include "Responses.h"
#include "WorkerPool.h"

#include <string>
#include <variant>

namespace trompe {

struct RenderRequest {
    std::string body;
    Representation representation; // one image's; several images negotiate again from `accept` (renderResponse)
    JobKind kind = JobKind::Render;
    std::string accept;         // the request's Accept
    std::string canonicalScene; // when the server parsed it and the cache may keep the answer
    std::string ifNoneMatch;    // the request's If-None-Match, evaluated on the answer (412)
    bool cacheHit = false;      // answered from the response cache (X-Cache)
};

using Routed = std::variant<Response, RenderRequest>;

} // namespace trompe
