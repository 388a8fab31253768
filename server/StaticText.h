// Files served as they are, embedded at build time: server/static/openapi.json and index.html, and
// the contract, docs/scene-format.md.
#pragma once

namespace trompe {
extern const char* const openapiText;     // GET /v1/openapi.json
extern const char* const indexHtml;       // GET /
extern const char* const sceneFormatText; // GET /v1/docs/scene-format
} // namespace trompe
