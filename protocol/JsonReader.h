// JSON text → DOM (internal to protocol/): nlohmann's SAX parser with a depth limit and
// duplicate-key detection, each failure with the byte offset where it was found.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace trompe::parsing {

// ordered_json keeps members in document order, so problems are listed in the order a reader meets them.
using json = nlohmann::ordered_json;

constexpr int maxDepth = 64;

struct JsonSyntaxError {
    std::string detail;
    size_t offset;
};

std::variant<json, JsonSyntaxError> parseJson(std::string_view text);

// Format 1.2's instances, read as they stream: a million of them as DOM values would hold ~400 MB
// at once. Each element of /objects/k/instances is built alone, handed to `read` when it ends and
// dropped; the array stands in the document as a binary value (which JSON text cannot give) whose
// subtype is its index in `tables`. Where `read` refuses an element (any problem), or the array is
// empty or too long, the text is parsed again without this, so that the readers report the
// problem where it stands.
struct InstanceStream {
    std::function<bool(const json& element, std::array<double, 16>& out)> read;
    size_t maxCount = 0;
    std::vector<std::vector<std::array<double, 16>>> tables;
};
std::variant<json, JsonSyntaxError> parseJson(std::string_view text, InstanceStream* instances);

} // namespace trompe::parsing
