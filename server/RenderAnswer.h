// The answer to a finished render: its representation, ETag, conditional request and timings.
#pragma once

#include "RenderRequest.h"
#include "Services.h"

#include <string>
#include <string_view>

namespace trompe {

// The answer to a finished render.
Response renderResponse(const RenderRequest& request, const JobOutcome& outcome, const Services& services);

// The ETag of a scene's render in a representation, quoted (hash of build, scene, representation).
std::string renderEtag(const std::string& buildId, const std::string& sceneHash, Representation representation);

// Whether an If-None-Match field value matches `etag` (quoted): "*", or one of its entity tags by
// the weak comparison (RFC 9110 §13.1.2).
bool ifNoneMatchMatches(std::string_view field, std::string_view etag);

// A POST whose If-None-Match matches the render it would get: RFC 9110 §13.1.2 says 412.
Response preconditionFailed(const std::string& etag);

} // namespace trompe
