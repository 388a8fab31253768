// The one shape of an expected failure across the tree: a value, or the reason there is none.
// std::expected's interface, as far as Trompe uses it: GCC 12 has std::expected under C++23, but
// the clang of clang-tidy 14 cannot compile libstdc++'s <expected>, so this is the small
// equivalent (swap the alias for std::expected when the tools allow). Failures that carry more than
// a reason keep their own result type, each with the one Problem (protocol/Problem.h): Parsed<T>
// (every problem, in document order, and where invalid JSON went wrong), RenderResult and
// JobResult (timings and counts beside the problem). Exceptions are for bugs
// and exhausted memory, never for what a client sent.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

namespace trompe {

template <class E> struct Unexpected { E error; };

// The failure, as a value any Expected<T, E> converts from: `return unexpected("why");`.
template <class E> Unexpected<std::decay_t<E>> unexpected(E&& error) {
    return {std::forward<E>(error)};
}
inline Unexpected<std::string> unexpected(const char* error) {
    return {std::string(error)};
}

template <class T, class E = std::string> class [[nodiscard]] Expected {
public:
    Expected(const T& value) : v_(std::in_place_index<0>, value) {}
    Expected(T&& value) : v_(std::in_place_index<0>, std::move(value)) {}
    template <class G> Expected(Unexpected<G> failure) : v_(std::in_place_index<1>, std::move(failure.error)) {}

    // NOLINTNEXTLINE(readability-identifier-naming): std::expected's names, so that it can replace this
    bool has_value() const noexcept { return v_.index() == 0; }
    explicit operator bool() const noexcept { return has_value(); }

    // Precondition: has_value() (std::bad_variant_access otherwise, as std::expected throws).
    T& value() & { return std::get<0>(v_); }
    const T& value() const& { return std::get<0>(v_); }
    T&& value() && { return std::get<0>(std::move(v_)); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T&& operator*() && { return std::move(*this).value(); }
    // NOLINTNEXTLINE(readability-identifier-naming): as std::expected
    template <class U> T value_or(U&& fallback) const& { return has_value() ? value() : T(std::forward<U>(fallback)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

    // Precondition: !has_value().
    const E& error() const& { return std::get<1>(v_); }
    E&& error() && { return std::get<1>(std::move(v_)); }

private:
    std::variant<T, E> v_;
};

// Success with no value, or the failure.
template <class E> class [[nodiscard]] Expected<void, E> {
public:
    Expected() = default;
    template <class G> Expected(Unexpected<G> failure) : error_(std::move(failure.error)) {}

    // NOLINTNEXTLINE(readability-identifier-naming): as std::expected
    bool has_value() const noexcept { return !error_.has_value(); }
    explicit operator bool() const noexcept { return has_value(); }
    const E& error() const& {
        assert(error_.has_value());
        return *error_;
    }

private:
    std::optional<E> error_;
};

} // namespace trompe
