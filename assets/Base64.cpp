#include "Base64.h"

#include <boost/beast/core/detail/base64.hpp>

#include <cstdint>

namespace trompe {

namespace {

int base64Value(unsigned char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
}

} // namespace

Expected<std::string> decodeDataUri(const std::string& data) {
    if (data.rfind("data:", 0) != 0) return data;
    size_t comma = data.find(',');
    if (comma == std::string::npos || data.substr(0, comma).find(";base64") == std::string::npos) return unexpected("a data URI without \";base64,\"");
    std::string bytes;
    bytes.reserve((data.size() - comma) * 3 / 4);
    uint32_t buffer = 0;
    int bits = 0;
    for (size_t i = comma + 1; i < data.size(); ++i) {
        unsigned char c = static_cast<unsigned char>(data[i]);
        if (c == '=') break;
        if (c == '\n' || c == '\r' || c == ' ') continue;
        int v = base64Value(c);
        if (v < 0) return unexpected("byte " + std::to_string(i) + " of the data URI is not base64");
        buffer = (buffer << 6) | uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            bytes += char((buffer >> bits) & 0xff);
        }
    }
    return bytes;
}

std::string base64Encode(std::string_view data) {
    namespace b64 = boost::beast::detail::base64;
    std::string out(b64::encoded_size(data.size()), '\0');
    out.resize(b64::encode(out.data(), data.data(), data.size()));
    return out;
}

} // namespace trompe
