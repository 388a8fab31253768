// A problem with a request: where it is (an RFC 6901 JSON Pointer) and what is wrong there.
#pragma once

#include <string>
#include <string_view>

namespace trompe {

struct Problem {
    std::string pointer; // RFC 6901
    std::string detail;
};

// RFC 6901 escaping of one reference token.
std::string escapePointerToken(std::string_view token);

} // namespace trompe
