// SPDX-License-Identifier: MIT
#pragma once
// Quantisation of compact clips: rotations as smallest-three in 48 bits, vectors as 16 bits
// per component against a range (docs/compact_clips.md, "Quantised storage").

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace anim::compact {

/// Largest value of a 15-bit rotation component code, and of a 16-bit vector code.
inline constexpr std::uint16_t rotation_code_max = 32766;  // even: 0 is exact
inline constexpr std::uint16_t vector_code_max = 65535;
/// The three smallest components of a unit quaternion lie in [-1/sqrt2, 1/sqrt2].
inline constexpr float smallest_three_bound = 0.70710678f;

/// One rotation in three 16-bit words: words 0..2 hold the three smaller components in
/// 15 bits each (in x, y, z, w order, skipping the largest); bit 15 of words 0 and 1 holds
/// the index (0..3) of the largest component, high bit first; bit 15 of word 2 is 0. The
/// largest component is made positive (q and -q are the same rotation), so it needs no sign.
using packed_rotation = std::array<std::uint16_t, 3>;

ANIM_INLINE std::uint16_t encode_unit(float v, float lo, float extent, std::uint16_t code_max) noexcept {
    if (!(extent > 0.0f)) return 0;
    const float f = (v - lo) / extent * static_cast<float>(code_max);
    // NaN and out-of-range values land on the nearest end (written so NaN gives 0).
    const float c = f > 0.0f ? std::min(f, static_cast<float>(code_max)) : 0.0f;
    return static_cast<std::uint16_t>(c + 0.5f);
}
ANIM_INLINE float decode_unit(std::uint16_t code, float lo, float extent, std::uint16_t code_max) noexcept {
    return lo + static_cast<float>(code) * (extent / static_cast<float>(code_max));
}

inline packed_rotation encode_rotation(glm::quat q) noexcept {
    const float c[4] = {q.x, q.y, q.z, q.w};
    std::uint16_t largest = 0;
    for (std::uint16_t i = 1; i < 4; ++i)
        if (std::abs(c[i]) > std::abs(c[largest])) largest = i;
    const float sign = c[largest] < 0.0f ? -1.0f : 1.0f;
    packed_rotation out{};
    std::size_t w = 0;
    for (std::size_t i = 0; i < 4; ++i) {
        if (i == largest) continue;
        out[w++] = encode_unit(sign * c[i], -smallest_three_bound, 2.0f * smallest_three_bound, rotation_code_max);
    }
    out[0] = static_cast<std::uint16_t>(out[0] | ((largest >> 1) << 15));
    out[1] = static_cast<std::uint16_t>(out[1] | ((largest & 1u) << 15));
    return out;
}

/// Any three words decode to a unit quaternion: the largest component is rebuilt as
/// sqrt(1 - a^2 - b^2 - c^2), which makes the four unit-length by construction; only a sum of
/// squares above 1 (damaged words: the largest becomes 0) needs the normalisation, so a damaged
/// clip cannot produce NaN either (docs/compact_clips.md, "Quantised storage").
ANIM_INLINE glm::quat decode_rotation(const std::uint16_t* words) noexcept {
    const unsigned largest = (static_cast<unsigned>(words[0] >> 15) << 1) | static_cast<unsigned>(words[1] >> 15);
    constexpr float step = 2.0f * smallest_three_bound / static_cast<float>(rotation_code_max);
    const float a = static_cast<float>(words[0] & 0x7fffu) * step - smallest_three_bound;
    const float b = static_cast<float>(words[1] & 0x7fffu) * step - smallest_three_bound;
    const float c = static_cast<float>(words[2] & 0x7fffu) * step - smallest_three_bound;
    const float rest = 1.0f - (a * a + b * b + c * c);
    glm::quat q;
    if (rest > 0.0f) {
        const float big = std::sqrt(rest);
        switch (largest) {
        case 0: q = glm::quat(c, big, a, b); break;
        case 1: q = glm::quat(c, a, big, b); break;
        case 2: q = glm::quat(c, a, b, big); break;
        default: q = glm::quat(big, a, b, c); break;
        }
        return q;
    }
    // The sum of squares is at least 1 (never 0): normalise the three, the largest is 0.
    const float inv = 1.0f / std::sqrt(1.0f - rest);
    switch (largest) {
    case 0: q = glm::quat(c * inv, 0.0f, a * inv, b * inv); break;
    case 1: q = glm::quat(c * inv, a * inv, 0.0f, b * inv); break;
    case 2: q = glm::quat(c * inv, a * inv, b * inv, 0.0f); break;
    default: q = glm::quat(0.0f, a * inv, b * inv, c * inv); break;
    }
    return q;
}

/// Angle between two rotations in radians, accurate down to 1e-7 rad (an acos of the dot
/// product in float loses everything below ~7e-4 rad, where quantisation errors lie).
inline float rotation_error(const glm::quat& a, const glm::quat& b) noexcept {
    const glm::dquat d = glm::conjugate(glm::dquat(a)) * glm::dquat(b);
    const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    return static_cast<float>(2.0 * std::atan2(v, std::abs(d.w)));
}

}  // namespace anim::compact
