// A problem with a request: where it is (an RFC 6901 JSON Pointer), what is wrong there, and the
// answer it leads to (its HTTP status and RFC 9457 problem type and title).
#pragma once

#include <string>
#include <string_view>

namespace trompe {

struct Problem {
    std::string pointer; // RFC 6901
    std::string detail;
    // The answer's, shared by every problem of one answer. The defaults are a scene's content.
    int status = 422;
    std::string type = "invalid-scene"; // the problem+json type, urn:trompe:problem:<type>
    std::string title = "The scene is not valid";
};

// RFC 6901 escaping of one reference token.
std::string escapePointerToken(std::string_view token);

} // namespace trompe
