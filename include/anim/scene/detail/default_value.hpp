// SPDX-License-Identifier: MIT
#pragma once
// The value a node variable starts with when a track creates it: the type's default, except
// identity for rotations.

#include <anim/core/math.hpp>
#include <anim/core/type_list.hpp>

#include <cstddef>
#include <type_traits>
#include <utility>
#include <variant>

namespace anim::detail {

template <class T>
T default_value() {
    // A zero quaternion is not a rotation; identity is the neutral default.
    if constexpr (std::is_same_v<T, glm::quat>)
        return identity_rotation();
    else
        return T{};
}

/// A value holding the default of the type at `index` (precondition: index < size).
template <class... Ts>
std::variant<Ts...> default_value_at(const type_list<Ts...>*, std::size_t index) {
    std::variant<Ts...> out;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((I == index ? (void)out.template emplace<I>(default_value<Ts>()) : (void)0), ...);
    }
    (std::index_sequence_for<Ts...>{});
    return out;
}

}  // namespace anim::detail
