#include "JsonReader.h"

#include <algorithm>
#include <iterator>
#include <set>
#include <vector>

namespace trompe::parsing {

namespace {

// A char iterator that publishes how far the lexer has read, so that errors found by the
// parser callback (duplicate keys, depth) can name a byte offset too.
class CountingIterator {
public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = char;
    using difference_type = std::ptrdiff_t;
    using pointer = const char*;
    using reference = const char&;

    CountingIterator(const char* p, const char* base, size_t* position) : p_(p), base_(base), position_(position) {}
    reference operator*() const { return *p_; }
    CountingIterator& operator++() {
        ++p_;
        *position_ = size_t(p_ - base_);
        return *this;
    }
    CountingIterator operator++(int) {
        auto copy = *this;
        ++*this;
        return copy;
    }
    bool operator==(const CountingIterator& other) const { return p_ == other.p_; }
    bool operator!=(const CountingIterator& other) const { return p_ != other.p_; }

private:
    const char* p_;
    const char* base_;
    size_t* position_;
};

// The document, built from nlohmann's SAX events with a depth limit and duplicate-key detection.
// Not its parser callback: in 3.11 the callback parser's end_object scans the parent container
// each time (an array of 100,000 objects took ~6 s to parse). Nor its plain DOM builder: that
// inserts each key with ordered_map's linear find (100,000 meshes took 8 s). Keys are checked
// for duplicates here, in a set, and appended.
// NOLINTBEGIN(readability-identifier-naming): the member names are nlohmann's SAX interface.
class CheckedDomBuilder {
public:
    CheckedDomBuilder(json& root, const size_t& position, InstanceStream* instances) : root_(root), position_(position), instances_(instances) {}

    // Thrown where an instance element cannot be streamed: parseJson reads the text again without.
    struct Unstreamable {};

    bool null() { return value(nullptr); }
    bool boolean(bool v) { return value(v); }
    bool number_integer(json::number_integer_t v) { return value(v); }
    bool number_unsigned(json::number_unsigned_t v) { return value(v); }
    bool number_float(json::number_float_t v, const std::string&) { return value(v); }
    bool string(std::string& v) { return value(std::move(v)); }
    bool binary(json::binary_t& v) { return value(std::move(v)); }

    bool start_object(std::size_t) {
        enter();
        keys_.emplace_back();
        if (streaming()) { // an instance element: built alone, read when it ends
            scratch_ = json(json::value_t::object);
            open_.push_back(&scratch_);
            return true;
        }
        open_.push_back(place(json::value_t::object));
        return true;
    }
    bool key(std::string& k) {
        // ordered_map is a vector of pairs: append, once the key is known to be new. A small
        // object's keys are compared in place (a million instances need no set node each), a
        // large one's in its set.
        auto& members = static_cast<std::vector<std::pair<const std::string, json>>&>(*open_.back()->get_ptr<json::object_t*>());
        std::set<std::string>& seen = keys_.back();
        bool duplicate = false;
        if (members.size() < kSmallObject) {
            duplicate = std::any_of(members.begin(), members.end(), [&](const auto& m) { return m.first == k; });
        } else {
            if (seen.empty())
                for (const auto& m : members) seen.insert(m.first);
            duplicate = !seen.insert(k).second;
        }
        if (duplicate) fail("duplicate key \"" + k + "\"");
        if (open_.size() == 1) rootKey_ = k;
        if (open_.size() == 3) objectKey_ = k;
        members.emplace_back(std::move(k), nullptr);
        member_ = &members.back().second;
        return true;
    }
    bool end_object() {
        keys_.pop_back();
        return close();
    }
    bool start_array(std::size_t) {
        enter();
        if (streaming()) throw Unstreamable{};
        // /objects/k/instances: a binary stand-in, its elements streamed (InstanceStream).
        if (instances_ && open_.size() == 3 && rootKey_ == "objects" && objectKey_ == "instances" && open_[1]->is_array() && open_[2]->is_object()) {
            *member_ = json::binary(json::binary_t::container_type{}, uint64_t(instances_->tables.size()));
            instances_->tables.emplace_back();
            open_.push_back(&streamed_);
            return true;
        }
        open_.push_back(place(json::value_t::array));
        return true;
    }
    bool end_array() { return close(); }

    template <class Exception> bool parse_error(std::size_t, const std::string&, const Exception& e) {
        throw e; // the concrete parse_error or out_of_range, as json::parse throws them
    }

    std::optional<JsonSyntaxError> error;

private:
    // Where a new value goes: the root, the open array's end, or the member whose key came last.
    template <class V> json* place(V&& v) {
        if (open_.empty()) {
            root_ = json(std::forward<V>(v));
            return &root_;
        }
        json& container = *open_.back();
        if (container.is_array()) {
            auto& items = *container.get_ptr<json::array_t*>();
            items.emplace_back(std::forward<V>(v));
            return &items.back();
        }
        *member_ = json(std::forward<V>(v));
        return member_;
    }
    template <class V> bool value(V&& v) {
        if (streaming()) throw Unstreamable{}; // an instance that is not an object
        place(std::forward<V>(v));
        return true;
    }
    // Whether the next value is an element of a streamed instances array.
    bool streaming() const { return !open_.empty() && open_.back() == &streamed_; }
    void enter() {
        if (open_.size() >= size_t(maxDepth)) fail("nesting deeper than " + std::to_string(maxDepth) + " levels");
    }
    bool close() {
        const bool element = open_.back() == &scratch_, array = open_.back() == &streamed_;
        open_.pop_back();
        if (element) {
            std::vector<std::array<double, 16>>& table = instances_->tables.back();
            std::array<double, 16> m{};
            if (table.size() >= instances_->maxCount || !instances_->read(scratch_, m)) throw Unstreamable{};
            table.push_back(m);
            scratch_ = nullptr;
        } else if (array && instances_->tables.back().empty()) {
            throw Unstreamable{};
        }
        return true;
    }
    [[noreturn]] void fail(std::string detail) {
        error = JsonSyntaxError{std::move(detail), position_};
        throw std::runtime_error("checked parse");
    }

    static constexpr size_t kSmallObject = 16;
    json& root_;
    const size_t& position_;
    InstanceStream* instances_;
    std::string rootKey_, objectKey_; // the last keys of the root and of an object of /objects
    json streamed_;                   // stands in for a streamed instances array on the open stack; never filled
    json scratch_;                    // the instance element being read
    std::vector<json*> open_;         // the containers being filled, outermost first
    json* member_ = nullptr;
    std::vector<std::set<std::string>> keys_;
};
// NOLINTEND(readability-identifier-naming)

} // namespace

std::variant<json, JsonSyntaxError> parseJson(std::string_view text) {
    return parseJson(text, nullptr);
}

std::variant<json, JsonSyntaxError> parseJson(std::string_view text, InstanceStream* instances) {
    // The commonest mistake of a hand-made request (curl -X POST without -d) says what it is.
    if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
        return JsonSyntaxError{
            text.empty() ? "the body is empty: not JSON (send the document as the request's body)" : "the body holds only whitespace: not JSON", 0};
    // First over plain pointers; a problem the handler finds (a duplicate key, the depth) needs the
    // byte offset it was found at, which only the counting iterator knows: then once more with it.
    // Counting every byte cost a tenth of a large document's parse.
    for (const bool counted : {false, true}) {
        size_t position = 0;
        json result;
        if (instances) instances->tables.clear();
        CheckedDomBuilder handler(result, position, instances);
        const char* base = text.data();
        try {
            if (counted) {
                CountingIterator first(base, base, &position), last(base + text.size(), base, &position);
                json::sax_parse(first, last, &handler, nlohmann::detail::input_format_t::json, /*strict=*/true, /*ignore_comments=*/false);
            } else {
                json::sax_parse(base, base + text.size(), &handler, nlohmann::detail::input_format_t::json, /*strict=*/true, /*ignore_comments=*/false);
            }
            return result;
        } catch (const json::parse_error& e) {
            std::string what = e.what();
            // nlohmann prefixes "[json.exception.parse_error.101] parse error at line 1, column 2: "
            auto colon = what.find(": ");
            std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
            size_t offset = e.byte == 0 ? 0 : e.byte - 1;
            return JsonSyntaxError{"not valid JSON: " + detail, offset};
        } catch (const json::out_of_range& e) {
            if (counted) return JsonSyntaxError{"not valid JSON: a number is out of the range of a double", position};
        } catch (const CheckedDomBuilder::Unstreamable&) {
            instances->tables.clear();
            return parseJson(text, nullptr); // the readers find what is wrong with the instances
        } catch (const std::runtime_error&) {
            if (counted) return handler.error ? *handler.error : JsonSyntaxError{"not valid JSON", position};
        }
    }
    return JsonSyntaxError{"not valid JSON", 0}; // not reached: the counted pass returns
}

} // namespace trompe::parsing
