// SPDX-License-Identifier: MIT
#pragma once
// The errors the controller's calls return for bad arguments, each naming the call. Plain
// inline functions rather than members of the controller template, so they are compiled once
// per program instead of once per controller type (docs/benchmarks.md, "Compile time").

#include <anim/core/status.hpp>

#include <cmath>
#include <cstddef>
#include <string>

namespace anim::detail {

/// `s` with "where: " in front of its message.
inline status prefixed(const char* where, const status& s) {
    return {s.code(), std::string(where) + ": " + s.message()};
}

inline status out_of_range(const char* where, std::size_t index) {
    return {errc::out_of_range, std::string(where) + ": index " + std::to_string(index) + " is out of range"};
}

/// A non_finite error "where: what is not finite" unless `value` is finite.
inline status check_finite(const char* where, const char* what, float value) {
    if (std::isfinite(value)) return {};
    return {errc::non_finite, std::string(where) + ": " + what + " is not finite"};
}

/// Fade times must be finite and >= 0.
inline status check_fade(const char* where, float fade) {
    if (!std::isfinite(fade)) return {errc::non_finite, std::string(where) + ": fade time is not finite"};
    if (fade < 0.0f)
        return {errc::invalid_argument, std::string(where) + ": fade time " + std::to_string(fade) + " is negative"};
    return {};
}

}  // namespace anim::detail
