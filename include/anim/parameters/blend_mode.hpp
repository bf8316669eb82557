// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <iosfwd>

namespace anim {

/// How an instance combines with what earlier instances produced (docs/controller.md, "Applying to the scene").
enum class blend_mode : std::uint8_t {
    lerp,      ///< move toward the sample by the weight; the first writer sets the value
    additive,  ///< add (sample - first key) * weight; no effect without an earlier writer
};

inline const char* to_string(blend_mode mode) noexcept { return mode == blend_mode::lerp ? "lerp" : "additive"; }
// A template on the stream so that <iosfwd> suffices here (docs/benchmarks.md, "Compile time").
template <class Char, class Traits>
std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, blend_mode mode) {
    return os << to_string(mode);
}

}  // namespace anim
