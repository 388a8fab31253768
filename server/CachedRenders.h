// The response cache's side of routing: renders answered from it, kept in it, and served from it
// at their own addresses (GET /v1/renders/...).
#pragma once

#include "RenderRequest.h"
#include "ResponseCache.h"
#include "Services.h"

#include <string>

namespace trompe {

// A render answered from the response cache: the bytes a worker would give.
Response cachedAnswer(RenderRequest& render, const CachedRender& hit, Services& services);

// Keeps a successful render's answer in the response cache when the request allows it.
void cacheRender(const RenderRequest& request, const std::string& body, const JobOutcome& outcome, Services& services);

// GET /v1/renders/<etag>.png: a cached render's PNG, immutable; 304 on a matching If-None-Match;
// 404 once evicted (the client POSTs the scene again).
Response cachedPng(const Request& request, const std::string& path, Services& services);

} // namespace trompe
