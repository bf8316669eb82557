#pragma once
// Compile-time list of value types that variant tracks, node variables and attributes use.

#include <boost/hana/contains.hpp>
#include <boost/hana/index_if.hpp>
#include <boost/hana/length.hpp>
#include <boost/hana/equal.hpp>
#include <boost/hana/type.hpp>
#include <boost/hana/tuple.hpp>
#include <boost/hana/unique.hpp>
#include <boost/hana/sort.hpp>

#include <cstddef>
#include <variant>

namespace anim {

template <class... Ts>
struct type_list {
    static constexpr auto types = boost::hana::tuple_t<Ts...>;
    static constexpr std::size_t size = sizeof...(Ts);

    using variant = std::variant<Ts...>;

    template <class T>
    static constexpr bool contains = (std::is_same_v<T, Ts> || ...);

    /// Position of T in the list; only valid when contains<T>.
    template <class T>
    static constexpr std::size_t index_of =
        boost::hana::index_if(types, boost::hana::equal.to(boost::hana::type_c<T>)).value_or(
            boost::hana::size_c<sizeof...(Ts)>);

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
