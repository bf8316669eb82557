// SPDX-License-Identifier: MIT
#pragma once
// Compile-time list of value types that variant tracks, node variables and attributes use.

// Plain folds rather than Boost.Hana: the list is on every translation unit's path, and Hana's
// headers cost about a quarter of a second per unit (docs/benchmarks.md, "Compile time").

#include <cstddef>
#include <type_traits>
#include <variant>

namespace anim {

namespace detail {
/// Position of the first `true` in `matches`, or the number of entries when there is none.
template <std::size_t N>
constexpr std::size_t first_match(const bool (&matches)[N]) noexcept {
    for (std::size_t i = 0; i < N; ++i)
        if (matches[i]) return i;
    return N;
}
}  // namespace detail

template <class... Ts>
struct type_list {
    static constexpr std::size_t size = sizeof...(Ts);

    using variant = std::variant<Ts...>;

    template <class T>
    static constexpr bool contains = (std::is_same_v<T, Ts> || ...);

    /// Position of T in the list (its first occurrence); the list's size when T is absent.
    template <class T>
    static constexpr std::size_t index_of = [] {
        if constexpr (sizeof...(Ts) == 0) {
            return std::size_t{0};
        } else {
            constexpr bool matches[] = {std::is_same_v<T, Ts>...};
            return detail::first_match(matches);
        }
    }();

    /// The list extended by user types: `anim::default_value_types::append<my_type>`.
    template <class... Us>
    using append = type_list<Ts..., Us...>;
};

template <class List>
struct is_type_list : std::false_type {};
template <class... Ts>
struct is_type_list<type_list<Ts...>> : std::true_type {};

/// A type list that std::variant can index unambiguously: no duplicates.
template <class List>
concept value_type_list = is_type_list<List>::value && [] {
    bool unique = true;
    [&]<class... Ts>(type_list<Ts...>*) {
        std::size_t i = 0;
        ((unique = unique && (List::template index_of<Ts> == i++)), ...);
    }(static_cast<List*>(nullptr));
    return unique;
}();

}  // namespace anim
