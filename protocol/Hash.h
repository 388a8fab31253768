// A 128-bit FNV-1a digest as hex, for ETags (not for security).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace trompe {

inline std::string hashHex(std::string_view data) {
    uint64_t a = 0xcbf29ce484222325ull, b = 0x84222325cbf29ce4ull;
    for (unsigned char c : data) {
        a = (a ^ c) * 0x100000001b3ull;
        b = (b ^ c) * 0x100000001b3ull + 0x9e3779b97f4a7c15ull;
    }
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (uint64_t v : {a, b})
        for (int i = 60; i >= 0; i -= 4) out += digits[(v >> i) & 0xf];
    return out;
}

} // namespace trompe
