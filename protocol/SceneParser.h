// Turns a request body into a validated Scene, or into every problem found, each with its JSON Pointer.
#pragma once

#include "Scene.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace trompe {

struct Problem {
    std::string pointer; // RFC 6901
    std::string detail;
};

struct ParseResult {
    // 0 when `scene` is set; 400 (not JSON) or 422 (JSON, but not a valid scene) otherwise.
    int status = 0;
    std::optional<Scene> scene;
    std::vector<Problem> problems;    // in document order
    std::optional<size_t> byteOffset; // 400 only: where the JSON went wrong

    bool ok() const { return status == 0; }
};

[[nodiscard]] ParseResult parseScene(std::string_view body);

// The scene with every default written out, as canonical JSON text (sorted keys): what the ETag hashes.
std::string canonicalSceneJson(std::string_view body);

// RFC 6901 escaping of one reference token.
std::string escapePointerToken(std::string_view token);

} // namespace trompe
