// What a parse of a request gives: the value, or every problem found, in document order.
#pragma once

#include "Problem.h"

#include <cstddef>
#include <optional>
#include <vector>

namespace trompe {

template <class T> struct Parsed {
    std::optional<T> value;
    // Without a value, every problem, in document order; all of one answer's kind (Problem::status):
    // 400 (not JSON), or 422 (JSON, but not a valid request, or over the ParseBudget).
    std::vector<Problem> problems;
    std::optional<size_t> byteOffset; // 400 only: where the JSON went wrong

    bool ok() const { return value.has_value(); }
    int status() const { return ok() ? 0 : problems.front().status; } // 0 when `value` is set
};

} // namespace trompe
