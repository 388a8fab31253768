// JSON text → DOM (internal to protocol/): nlohmann's SAX parser with a depth limit and
// duplicate-key detection, each failure with the byte offset where it was found.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>
#include <variant>

namespace trompe::parsing {

// ordered_json keeps members in document order, so problems are listed in the order a reader meets them.
using json = nlohmann::ordered_json;

constexpr int maxDepth = 64;

struct JsonSyntaxError {
    std::string detail;
    size_t offset;
};

std::variant<json, JsonSyntaxError> parseJson(std::string_view text);

} // namespace trompe::parsing
