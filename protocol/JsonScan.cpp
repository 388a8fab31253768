#include "JsonScan.h"

#include <array>
#include <cstdint>
#include <cstring>

namespace trompe {

namespace {

// The bytes that end a number or a literal.
constexpr auto delimiter = [] {
    std::array<bool, 256> table{};
    for (char c : std::string_view(",]}: \n\r\t\"[{")) table[uint8_t(c)] = true;
    return table;
}();

} // namespace

void JsonValueCounter::closeKey(ValueCount& count) const {
    if (!haveKey_) return;
    size_t held = count.total - keyStart_;
    if (held > count.biggest) count.biggest = held, count.biggestKey = key_;
}

ValueCount JsonValueCounter::count() const {
    ValueCount c = count_;
    closeKey(c);
    return c;
}

void JsonValueCounter::feed(std::string_view bytes) {
    const char* p = bytes.data();
    const char* end = p + bytes.size();
    while (p < end) {
        if (inString_) {
            // To the closing quote, past escaped ones; a piece may end anywhere, even after a backslash.
            // The next quote is searched for again only once p has passed it (it was escaped):
            // each byte is looked at a bounded number of times, however many escapes a string has.
            const char* s = p;
            const char* stop = nullptr;
            while (p < end) {
                if (escaped_) {
                    escaped_ = false;
                    ++p;
                    continue;
                }
                if (!stop || stop < p) {
                    const void* q = std::memchr(p, '"', size_t(end - p));
                    stop = q ? static_cast<const char*>(q) : end;
                }
                const void* b = std::memchr(p, '\\', size_t(stop - p));
                if (b) {
                    p = static_cast<const char*>(b) + 1;
                    escaped_ = true;
                    continue;
                }
                p = stop;
                break;
            }
            if (stringIsKey_) key_.append(s, size_t(p - s));
            if (p == end) return;
            ++p; // the closing quote
            inString_ = false;
            continue;
        }
        if (inScalar_) {
            while (p < end && !delimiter[uint8_t(*p)]) ++p;
            if (p == end) return;
            inScalar_ = false;
            continue;
        }
        char c = *p;
        switch (c) {
        case ' ':
        case '\t':
        case '\n':
        case '\r':
            ++p;
            break;
        case ':':
            expectKey_ = false;
            ++p;
            break;
        case ',':
            expectKey_ = !open_.empty() && open_.back() == '{';
            ++p;
            break;
        case '{':
        case '[':
            ++count_.total;
            open_.push_back(c);
            expectKey_ = c == '{';
            ++p;
            break;
        case '}':
        case ']':
            if (!open_.empty()) open_.pop_back();
            expectKey_ = false;
            ++p;
            break;
        case '"':
            ++p;
            inString_ = true;
            stringIsKey_ = false;
            if (expectKey_) {
                if (open_.size() == 1 && open_.back() == '{') {
                    closeKey(count_);
                    key_.clear();
                    keyStart_ = count_.total;
                    haveKey_ = true;
                    stringIsKey_ = true;
                }
                expectKey_ = false;
            } else {
                ++count_.total;
            }
            break;
        default:
            // A number or a literal: one value, to its end.
            ++count_.total;
            ++p;
            inScalar_ = true;
            break;
        }
    }
}

ValueCount countJsonValues(std::string_view text) {
    JsonValueCounter counter;
    counter.feed(text);
    return counter.count();
}

} // namespace trompe
