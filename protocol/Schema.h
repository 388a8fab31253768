// The scene's JSON Schema (protocol/scene.schema.json), embedded at build time.
#pragma once

namespace trompe {
extern const char* const schemaText;
}
