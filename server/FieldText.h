// Reading header field values: whitespace, case, a Content-Type's media type.
#pragma once

#include <string>
#include <string_view>

namespace trompe {

std::string trim(std::string_view s);
std::string lower(std::string s);

// The media type of a Content-Type, without parameters, lower-cased.
std::string mediaType(std::string_view contentType);

} // namespace trompe
