// One pass over a JSON text's bytes that counts its values without building anything, so that a
// document too big for the memory budget is refused before its DOM is allocated (60 MB of "0,"
// in `extras` would otherwise cost ~1.4 GiB as nlohmann values).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace trompe {

struct ValueCount {
    size_t total = 0;       // scalars, arrays and objects; exact for valid JSON
    std::string biggestKey; // the top-level member holding the most values (raw key text)
    size_t biggest = 0;     // how many it holds
};

ValueCount countJsonValues(std::string_view text);

// nlohmann's DOM costs about this much per value (the value, its slot, growth slack), measured
// on a 3M-value document (32 B) and a 30M-value one (47 B).
constexpr size_t bytesPerJsonValue = 48;

} // namespace trompe
