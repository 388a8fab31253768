// Turns a request body into a validated Scene, or into every problem found, each with its JSON Pointer.
#pragma once

#include "Expected.h"
#include "JsonScan.h"
#include "Parsed.h"
#include "Problem.h"
#include "Scene.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace trompe {

using ParseResult = Parsed<Scene>;

// What a document may cost before it is built: past `maxValues` JSON values it is a 422 (pointing
// at the top-level member that holds the most), found by one scan of the bytes, before any DOM
// is allocated. The service derives it from --max-scene-memory; the default is no limit.
struct ParseBudget {
    size_t maxValues = SIZE_MAX;
};

// The title of a 422 for a request over budget (its problem type is over-budget), whether by its
// JSON values (the ParseBudget) or by its scene's cost (server/Admission.h).
inline constexpr const char* overBudgetTitle = "The scene is too costly to render here";
Problem overBudgetProblem(std::string pointer, std::string detail);

[[nodiscard]] ParseResult parseScene(std::string_view body, const ParseBudget& budget = {});

// Whether a body is within the budget, or its problem (one scan of the bytes, no parse): what
// parseScene and parseCompareRequest check first, for a caller that must refuse a large body cheaply.
Expected<void, Problem> checkParseBudget(std::string_view body, const ParseBudget& budget);
// The same for a count already made (JsonScan.h); `partial`: made on the part of the body read so far.
Expected<void, Problem> checkParseBudget(const ValueCount& count, const ParseBudget& budget, bool partial);

} // namespace trompe
