// One pass over a JSON text's bytes that counts its values without building anything, so that a
// document too big for the memory budget is refused before its DOM is allocated (60 MB of "0,"
// in `extras` would otherwise cost ~1.4 GiB as nlohmann values). The count can be fed the text
// piece by piece as it arrives (the server counts a body while reading it).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace trompe {

struct ValueCount {
    size_t total = 0;       // scalars, arrays and objects; exact for valid JSON
    std::string biggestKey; // the top-level member holding the most values (raw key text)
    size_t biggest = 0;     // how many it holds
};

class JsonValueCounter {
public:
    // The next bytes of the text; any split gives the same count as the whole text at once.
    void feed(std::string_view bytes);
    // The count so far (the member being read counted as if it ended here).
    ValueCount count() const;
    size_t total() const { return count_.total; }

private:
    void closeKey(ValueCount& count) const;

    ValueCount count_;
    std::vector<char> open_; // '{' or '[' per level
    bool expectKey_ = false;
    bool inString_ = false, escaped_ = false, stringIsKey_ = false;
    bool inScalar_ = false;
    std::string key_; // the current top-level key (complete once its string ends)
    bool haveKey_ = false;
    size_t keyStart_ = 0; // total when it began
};

ValueCount countJsonValues(std::string_view text);

// nlohmann's DOM costs about this much per value (the value, its slot, growth slack), measured
// on a 3M-value document (32 B) and a 30M-value one (47 B).
constexpr size_t bytesPerJsonValue = 48;

} // namespace trompe
