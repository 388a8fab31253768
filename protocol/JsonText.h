// JSON text that never throws. nlohmann's dump() throws type_error.316 on a string that is not
// valid UTF-8, and problems quote input (a request path, a lexer's token, a PLY keyword, an STL
// solid name): every answer and every worker frame is written through here, each invalid byte
// becoming U+FFFD.
#pragma once

#include <string>
#include <string_view>

namespace trompe {

template <class Json> std::string jsonText(const Json& value, int indent = -1) {
    return value.dump(indent, ' ', false, Json::error_handler_t::replace);
}

// `text` with every byte that is not part of valid UTF-8 replaced by U+FFFD (for text that is
// not serialised as JSON: log lines, plain-text details).
std::string validUtf8(std::string_view text);

// For a log line: valid UTF-8 with control characters written as \xNN, so a request path cannot
// forge lines; at most `limit` bytes of it, then "...".
std::string printable(std::string_view text, size_t limit = 256);

} // namespace trompe
