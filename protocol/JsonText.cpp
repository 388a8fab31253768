#include "JsonText.h"

#include <cstdint>
#include <cstdio>

namespace trompe {

namespace {

// The length of the valid UTF-8 sequence at s[i] (RFC 3629: no overlongs, no surrogates, at most
// U+10FFFF), or 0 when the byte there does not start one.
size_t sequenceAt(std::string_view s, size_t i) {
    auto byte = [&](size_t k) { return i + k < s.size() ? uint8_t(s[i + k]) : uint8_t(0); };
    uint8_t b0 = byte(0);
    if (b0 < 0x80) return 1;
    auto cont = [&](size_t k) { return (byte(k) & 0xC0) == 0x80; };
    if (b0 >= 0xC2 && b0 <= 0xDF) return cont(1) ? 2 : 0;
    if (b0 >= 0xE0 && b0 <= 0xEF) {
        uint8_t b1 = byte(1);
        bool ok = (b0 == 0xE0 ? b1 >= 0xA0 && b1 <= 0xBF : b0 == 0xED ? b1 >= 0x80 && b1 <= 0x9F : cont(1)) && cont(2);
        return ok ? 3 : 0;
    }
    if (b0 >= 0xF0 && b0 <= 0xF4) {
        uint8_t b1 = byte(1);
        bool ok = (b0 == 0xF0 ? b1 >= 0x90 && b1 <= 0xBF : b0 == 0xF4 ? b1 >= 0x80 && b1 <= 0x8F : cont(1)) && cont(2) && cont(3);
        return ok ? 4 : 0;
    }
    return 0;
}

} // namespace

std::string validUtf8(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (size_t i = 0; i < text.size();) {
        size_t n = sequenceAt(text, i);
        if (n == 0) {
            out += "\xEF\xBF\xBD";
            ++i;
        } else {
            out.append(text.substr(i, n));
            i += n;
        }
    }
    return out;
}

std::string printable(std::string_view text, size_t limit) {
    std::string out;
    bool cut = text.size() > limit;
    std::string valid = validUtf8(cut ? text.substr(0, limit) : text);
    for (unsigned char c : valid) {
        if (c < 0x20 || c == 0x7F || c == '\\') {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02X", c);
            out += hex;
        } else {
            out += char(c);
        }
    }
    if (cut) out += "...";
    return out;
}

} // namespace trompe
