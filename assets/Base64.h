// Base64 and data URIs, both ways: the one codec for the bytes a scene or a comparison carries as
// text (mesh files, images) and for the PNGs the service answers in JSON.
#pragma once

#include "protocol/Expected.h"

#include <string>
#include <string_view>

namespace trompe {

// Decodes a `data:...;base64,` URI's payload (the standard and the URL-safe alphabets, line breaks
// and spaces skipped, padding optional), or returns the text itself when it is no data URI.
// A malformed data URI is an error saying what is wrong.
Expected<std::string> decodeDataUri(const std::string& data);

// Standard base64 with padding (RFC 4648 §4).
std::string base64Encode(std::string_view data);

} // namespace trompe
