#include "JsonScan.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

namespace trompe {

namespace {

// The bytes that end a number or a literal.
constexpr auto delimiter = [] {
    std::array<bool, 256> table{};
    for (char c : std::string_view(",]}: \n\r\t\"[{")) table[uint8_t(c)] = true;
    return table;
}();

} // namespace

ValueCount countJsonValues(std::string_view text) {
    ValueCount count;
    std::vector<char> open; // '{' or '[' per level
    open.reserve(64);
    bool expectKey = false;
    std::string_view key; // the current top-level key
    bool haveKey = false;
    size_t keyStart = 0; // total when it began
    auto closeKey = [&] {
        if (haveKey) {
            size_t held = count.total - keyStart;
            if (held > count.biggest) count.biggest = held, count.biggestKey = std::string(key);
        }
    };
    const char* p = text.data();
    const char* end = p + text.size();
    while (p < end) {
        char c = *p;
        switch (c) {
        case ' ':
        case '\t':
        case '\n':
        case '\r':
            ++p;
            break;
        case ':':
            expectKey = false;
            ++p;
            break;
        case ',':
            expectKey = !open.empty() && open.back() == '{';
            ++p;
            break;
        case '{':
        case '[':
            ++count.total;
            open.push_back(c);
            expectKey = c == '{';
            ++p;
            break;
        case '}':
        case ']':
            if (!open.empty()) open.pop_back();
            expectKey = false;
            ++p;
            break;
        case '"': {
            const char* s = ++p;
            // To the closing quote, past escaped ones.
            while (p < end) {
                const void* q = std::memchr(p, '"', size_t(end - p));
                if (!q) {
                    p = end;
                    break;
                }
                const char* quote = static_cast<const char*>(q);
                size_t backslashes = 0;
                for (const char* b = quote; b > s && b[-1] == '\\'; --b) ++backslashes;
                p = quote + 1;
                if (backslashes % 2 == 0) break;
            }
            if (expectKey) {
                if (open.size() == 1 && open.back() == '{') {
                    closeKey();
                    key = std::string_view(s, size_t(std::max(p - 1, s) - s));
                    keyStart = count.total;
                    haveKey = true;
                }
                expectKey = false;
            } else {
                ++count.total;
            }
            break;
        }
        default:
            // A number or a literal: one value, to its end.
            ++count.total;
            ++p;
            while (p < end && !delimiter[uint8_t(*p)]) ++p;
            break;
        }
    }
    closeKey();
    return count;
}

} // namespace trompe
