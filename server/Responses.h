// The shapes of an answer: a body with its media type, a JSON document, a problem+json.
#pragma once

#include "protocol/Problem.h"

#include <boost/beast/http.hpp>
#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace trompe {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

Response makeResponse(http::status status, std::string_view contentType, std::string body);

// Indented by 2, with a final newline.
Response jsonResponse(http::status status, const nlohmann::json& body);

// Every problem+json answer goes through here (RFC 9457, with a JSON Pointer per problem).
Response problemResponse(int status, const std::string& slug, const std::string& title, const std::vector<Problem>& problems,
                         std::optional<size_t> byteOffset = std::nullopt);
// The answer the problems lead to: the first one's status, type and title. Precondition: some.
Response problemResponse(const std::vector<Problem>& problems, std::optional<size_t> byteOffset = std::nullopt);

} // namespace trompe
