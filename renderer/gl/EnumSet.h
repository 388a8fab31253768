// A set of the values of a flag enum (each value one bit), as Magnum's Containers::EnumSet: the
// type names which flags exist where a mask of ints would not, and it is ordered, so it keys a map.
#pragma once

#include <compare>
#include <initializer_list>
#include <type_traits>

namespace trompe::gl {

template <class Enum> class EnumSet {
public:
    using Bits = std::underlying_type_t<Enum>;

    constexpr EnumSet() = default;
    constexpr EnumSet(Enum value) : bits_(Bits(value)) {} // NOLINT(google-explicit-constructor): one flag is a set of one
    constexpr EnumSet(std::initializer_list<Enum> values) {
        for (Enum value : values) bits_ |= Bits(value);
    }

    constexpr bool contains(Enum value) const { return (bits_ & Bits(value)) != 0; }
    constexpr bool empty() const { return bits_ == 0; }
    constexpr Bits bits() const { return bits_; }
    // Adds `value` where `on`, removes it otherwise: `flags.set(Flag::Textured, t.textured)`.
    constexpr EnumSet& set(Enum value, bool on = true) {
        bits_ = on ? Bits(bits_ | Bits(value)) : Bits(bits_ & ~Bits(value));
        return *this;
    }
    constexpr EnumSet operator|(EnumSet other) const { return fromBits(Bits(bits_ | other.bits_)); }
    constexpr EnumSet& operator|=(EnumSet other) { return bits_ |= other.bits_, *this; }

    auto operator<=>(const EnumSet&) const = default; // NOLINT(modernize-use-nullptr): clang-tidy 14 reads the 0 of the defaulted <=> as a null pointer

private:
    static constexpr EnumSet fromBits(Bits bits) {
        EnumSet set;
        set.bits_ = bits;
        return set;
    }
    Bits bits_ = 0;
};

} // namespace trompe::gl
