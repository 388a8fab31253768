#include "Responses.h"

#include "protocol/JsonText.h"

#include <nlohmann/json.hpp>

#include <cassert>

namespace trompe {

using nlohmann::json;

Response makeResponse(http::status status, std::string_view contentType, std::string body) {
    Response res{status, 11};
    res.set(http::field::content_type, boost::beast::string_view(contentType.data(), contentType.size()));
    res.body() = std::move(body);
    return res;
}

Response jsonResponse(http::status status, const json& body) {
    return makeResponse(status, "application/json", jsonText(body, 2) + "\n");
}

Response problemResponse(int status, const std::string& slug, const std::string& title, const std::vector<Problem>& problems,
                         std::optional<size_t> byteOffset) {
    json body;
    body["type"] = "urn:trompe:problem:" + slug;
    body["title"] = title;
    body["status"] = status;
    body["detail"] = problems.empty() ? title : problems.front().detail;
    body["pointer"] = problems.empty() ? "" : problems.front().pointer;
    if (byteOffset) body["offset"] = *byteOffset;
    body["errors"] = json::array();
    for (const Problem& p : problems) body["errors"].push_back({{"pointer", p.pointer}, {"detail", p.detail}});
    return makeResponse(http::status(status), "application/problem+json", jsonText(body, 2) + "\n");
}

Response problemResponse(const std::vector<Problem>& problems, std::optional<size_t> byteOffset) {
    assert(!problems.empty() && "an answer of no problem");
    const Problem& first = problems.front();
    return problemResponse(first.status, first.type, first.title, problems, byteOffset);
}

} // namespace trompe
