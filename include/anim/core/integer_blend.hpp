// SPDX-License-Identifier: MIT
#pragma once
// Interpolating and adding integers of any width exactly where the result is exact: the
// integer part of every step is integer arithmetic, only the fraction goes through double.
// A round trip through double would lose the low bits of 64-bit values above 2^53, and a
// plain sum would wrap (docs/resource.md, "Interpolation").

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <type_traits>

namespace anim::detail {

/// |a - b| as the unsigned type of the same width: exact for every pair of values.
template <std::integral T>
constexpr std::make_unsigned_t<T> integer_distance(T a, T b) noexcept {
    using U = std::make_unsigned_t<T>;
    return a < b ? static_cast<U>(static_cast<U>(b) - static_cast<U>(a))
                 : static_cast<U>(static_cast<U>(a) - static_cast<U>(b));
}

/// `from` moved by `steps` upward (`up`) or downward, saturated to T's range.
template <std::integral T>
constexpr T integer_move(T from, std::make_unsigned_t<T> steps, bool up) noexcept {
    using U = std::make_unsigned_t<T>;
    if (up) {
        if (steps > integer_distance(std::numeric_limits<T>::max(), from)) return std::numeric_limits<T>::max();
        return static_cast<T>(static_cast<U>(static_cast<U>(from) + steps));  // modular, in range
    }
    if (steps > integer_distance(from, std::numeric_limits<T>::min())) return std::numeric_limits<T>::min();
    return static_cast<T>(static_cast<U>(static_cast<U>(from) - steps));
}

template <std::integral T>
constexpr bool integer_negative(T v) noexcept {
    if constexpr (std::is_signed_v<T>)
        return v < 0;
    else
        return (void)v, false;
}

/// `from` moved by `distance` (>= 0, in units of T) upward or downward, rounded half away
/// from zero and saturated to T's range. Whole steps are counted in the unsigned type, so a
/// whole `distance` (weight 1) moves exactly.
template <std::integral T>
T integer_move_rounded(T from, double distance, bool up) noexcept {
    using U = std::make_unsigned_t<T>;
    const double whole = std::floor(distance);
    const double fraction = distance - whole;  // exact: whole and distance share their exponent
    // 2^bits of U as a double (exact); U's maximum itself may round up to it.
    constexpr double limit = static_cast<double>(std::numeric_limits<U>::max() / 2 + 1) * 2.0;
    if (!(whole < limit)) return up ? std::numeric_limits<T>::max() : std::numeric_limits<T>::min();
    const T moved = integer_move(from, static_cast<U>(whole), up);
    // Half away from zero: the value lies at moved +- 0.5; the neighbour in the direction of
    // travel is farther from zero when `moved` is on that side of zero (or is zero).
    const bool next = fraction > 0.5 ||
                      (fraction == 0.5 && (up ? !integer_negative(moved) : moved == T{0} || integer_negative(moved)));
    return next ? integer_move(moved, U{1}, up) : moved;
}

/// a + (b - a) * t for t in [0, 1], rounded half away from zero; a at t <= 0 and b at t >= 1
/// exactly. The result always lies between a and b.
template <std::integral T>
T integer_lerp(T a, T b, float t) noexcept {
    if (!(t > 0.0f)) return a;
    if (t >= 1.0f) return b;
    const auto span = integer_distance(a, b);
    // span * t < span, so the result stays between a and b; it only needs the clamp below
    // when span does not fit a double exactly and rounds up.
    const double distance = std::min(static_cast<double>(span) * static_cast<double>(t), static_cast<double>(span));
    const T r = integer_move_rounded(a, distance, a < b);
    return a < b ? std::min(r, b) : std::max(r, b);
}

/// base + (sample - reference) * w, rounded half away from zero and saturated to T's range;
/// exact whenever w is 1 (or 0).
template <std::integral T>
T integer_add_difference(T base, T sample, T reference, float w) noexcept {
    if (w == 0.0f || std::isnan(w) || sample == reference) return base;
    const auto difference = integer_distance(sample, reference);
    const bool up = (sample > reference) == (w > 0.0f);
    if (w == 1.0f || w == -1.0f) return integer_move(base, difference, up);
    return integer_move_rounded(base, static_cast<double>(difference) * static_cast<double>(std::fabs(w)), up);
}

}  // namespace anim::detail
