// Files served as they are, embedded at build time: server/static/openapi.json and index.html.
#pragma once

namespace trompe {
extern const char* const openapiText; // GET /v1/openapi.json
extern const char* const indexHtml;   // GET /
} // namespace trompe
