// The service's OpenAPI document, with the scene's JSON Schema inside it.
#pragma once

#include <string>

namespace trompe {

// GET /v1/openapi.json: server/static/openapi.json with the scene's JSON Schema in
// components/schemas/Scene (its "#/$defs/..." references pointed there, and the document's
// "/v1/schema" ones at it), so that a saved copy resolves offline. Built once.
const std::string& openapiDocument();

} // namespace trompe
