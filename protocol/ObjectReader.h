// Reads the fields of one JSON object (internal to protocol/): each with its type and range
// checked, each problem at its pointer; unknown keys are reported once, at construction.
#pragma once

#include "Problems.h"

#include <array>
#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>

namespace trompe::parsing {

constexpr double inf = HUGE_VAL;

const char* typeName(const json& v);
std::string formatNumber(double x);
bool isInteger(const json& v);

// An enumeration's names, as the format spells them.
template <class E> using EnumTable = std::initializer_list<std::pair<const char*, E>>;

template <class E> std::string enumChoices(EnumTable<E> table) {
    std::string out;
    for (auto& [name, value] : table) {
        if (!out.empty()) out += ", ";
        out += '"';
        out += name;
        out += '"';
    }
    return out;
}

// Why an unknown key is not a typo: the names the format reserves for later versions
// (SCENE-FORMAT.md, Conformance), by where they stand; "" when it is not one of them.
std::string laterVersionNote(const std::string& pointer, const std::string& key);

class ObjectReader {
public:
    ObjectReader(Problems& problems, const json& value, std::string pointer, std::initializer_list<const char*> allowed)
        : problems_(problems), value_(value), pointer_(std::move(pointer)) {
        ok_ = value.is_object();
        if (!ok_) {
            problems_.add(pointer_, place(pointer_) + " must be an object, not " + typeName(value));
            return;
        }
        for (auto& member : value.items()) {
            const std::string& key = member.key();
            if (key == "$schema" || key == "extras") continue;
            bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return key == k; });
            if (!known && !laterVersionNote(pointer_, key).empty()) {
                problems_.add(join(pointer_, key), place(pointer_) + ": " + laterVersionNote(pointer_, key));
            } else if (!known) {
                std::string choices;
                for (const char* k : allowed) choices += std::string(choices.empty() ? "" : ", ") + k;
                problems_.add(join(pointer_, key), place(pointer_) + ": unknown key \"" + key + "\" (expected one of: " + choices + ")");
            }
        }
    }

    bool ok() const { return ok_; }
    const std::string& pointer() const { return pointer_; }
    std::string at(std::string_view key) const { return join(pointer_, key); }
    bool has(const char* key) const { return ok_ && value_.contains(key); }
    const json& get(const char* key) const { return value_.at(key); }

    bool require(const char* key) {
        if (!ok_) return false;
        if (value_.contains(key)) return true;
        problems_.add(pointer_, place(pointer_) + ": missing required key \"" + key + "\"");
        return false;
    }

    bool number(const char* key, double& out, double lo, double hi, bool loExclusive = false) {
        if (!has(key)) return false;
        return readNumber(get(key), at(key), out, lo, hi, loExclusive);
    }

    bool integer(const char* key, int& out, int lo, int hi) {
        if (!has(key)) return false;
        return readInteger(problems_, get(key), at(key), out, lo, hi);
    }

    bool boolean(const char* key, bool& out) {
        if (!has(key)) return false;
        const json& v = get(key);
        if (!v.is_boolean()) {
            problems_.add(at(key), place(at(key)) + " must be true or false, not " + typeName(v));
            return false;
        }
        out = v.get<bool>();
        return true;
    }

    bool string(const char* key, std::string& out) {
        if (!has(key)) return false;
        const json& v = get(key);
        if (!v.is_string()) {
            problems_.add(at(key), place(at(key)) + " must be a string, not " + typeName(v));
            return false;
        }
        out = v.get<std::string>();
        return true;
    }

    template <class E> bool enumeration(const char* key, E& out, EnumTable<E> table) {
        if (!has(key)) return false;
        return readEnum(problems_, get(key), at(key), out, table);
    }

    template <size_t N> bool vector(const char* key, std::array<double, N>& out, double lo = -HUGE_VAL, double hi = HUGE_VAL) {
        if (!has(key)) return false;
        return readVector(get(key), at(key), out, lo, hi);
    }

    template <size_t N> bool readVector(const json& v, const std::string& ptr, std::array<double, N>& out, double lo, double hi) {
        if (!v.is_array() || v.size() != N) {
            problems_.add(ptr, place(ptr) + " must be an array of " + std::to_string(N) + " numbers, not " +
                                   (v.is_array() ? "one of " + std::to_string(v.size()) : std::string(typeName(v))));
            return false;
        }
        bool good = true;
        std::array<double, N> tmp{};
        for (size_t i = 0; i < N; ++i) good &= readNumber(v[i], join(ptr, i), tmp[i], lo, hi, false);
        if (good) out = tmp;
        return good;
    }

    bool readNumber(const json& v, const std::string& ptr, double& out, double lo, double hi, bool loExclusive) {
        if (!v.is_number()) {
            problems_.add(ptr, place(ptr) + " must be a number, not " + typeName(v));
            return false;
        }
        double d = v.get<double>();
        if (!std::isfinite(d)) {
            problems_.add(ptr, place(ptr) + " must be finite");
            return false;
        }
        if (d < lo || d > hi || (loExclusive && d == lo)) {
            std::string range = std::isinf(hi)   ? (loExclusive ? "> " : "≥ ") + formatNumber(lo)
                                : std::isinf(lo) ? "≤ " + formatNumber(hi)
                                                 : std::string(loExclusive ? "in (" : "in [") + formatNumber(lo) + ", " + formatNumber(hi) + "]";
            problems_.add(ptr, place(ptr) + " is " + formatNumber(d) + ", must be " + range);
            return false;
        }
        out = d;
        return true;
    }

    static bool readInteger(Problems& problems, const json& v, const std::string& ptr, int& out, int lo, int hi) {
        if (!v.is_number()) {
            problems.add(ptr, place(ptr) + " must be an integer, not " + typeName(v));
            return false;
        }
        if (!isInteger(v)) {
            problems.add(ptr, place(ptr) + " must be an integer, not " + formatNumber(v.get<double>()));
            return false;
        }
        double d = v.get<double>();
        if (d < lo || d > hi) {
            problems.add(ptr, place(ptr) + " is " + formatNumber(d) + ", must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
            return false;
        }
        out = int(d);
        return true;
    }

    template <class E> static bool readEnum(Problems& problems, const json& v, const std::string& ptr, E& out, EnumTable<E> table) {
        if (v.is_string()) {
            for (auto& [name, value] : table) {
                if (v.get<std::string>() == name) {
                    out = value;
                    return true;
                }
            }
            problems.add(ptr, place(ptr) + ": unknown value \"" + v.get<std::string>() + "\" (expected one of: " + enumChoices(table) + ")");
            return false;
        }
        problems.add(ptr, place(ptr) + " must be one of " + enumChoices(table) + ", not " + typeName(v));
        return false;
    }

    Problems& problems() { return problems_; }

private:
    Problems& problems_;
    const json& value_;
    std::string pointer_;
    bool ok_ = false;
};

} // namespace trompe::parsing
