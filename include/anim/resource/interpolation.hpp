// SPDX-License-Identifier: MIT
#pragma once
// Interpolation modes and the evaluation of one channel of keys at a segment found by
// find_segment. Shared by transform and variant tracks so that every value type
// interpolates by the same rules (docs/resource.md).

#include <anim/resource/key_search.hpp>
#include <anim/resource/value_traits.hpp>

#include <cstdint>
#include <span>
#include <type_traits>

namespace anim {

enum class interpolation : std::uint8_t {
    step,            ///< value of the key at or before t
    linear,          ///< lerp; rotations: shortest-path fast_slerp (bounded error, no acos/sin)
    cubic,           ///< Hermite with explicit tangents, glTF 2.0 convention (tangent * key interval)
    tension_spline,  ///< Hermite with tangents derived from neighbours: tension * (next - prev)
    linear_exact,    ///< like linear, but rotations use exact slerp (acos/sin)
};

inline const char* to_string(interpolation mode) noexcept {
    switch (mode) {
    case interpolation::step: return "step";
    case interpolation::linear: return "linear";
    case interpolation::cubic: return "cubic";
    case interpolation::tension_spline: return "tension_spline";
    case interpolation::linear_exact: return "linear_exact";
    }
    return "unknown";
}

/// The mode a track of T really uses: types that cannot interpolate fall back to step, and
/// types without a meaningful cubic (integers) fall back to step for the cubic modes.
template <class T>
constexpr interpolation effective_interpolation(interpolation requested) noexcept {
    using traits = value_traits<T>;
    if (requested == interpolation::step || !traits::interpolable) return interpolation::step;
    if (requested == interpolation::linear) return interpolation::linear;
    if (requested == interpolation::linear_exact)
        return std::is_same_v<T, glm::quat> ? interpolation::linear_exact : interpolation::linear;
    return traits::cubic ? requested : interpolation::step;
}

namespace detail {

template <class T>
T align_hemisphere(const T& reference, const T& v) {
    if constexpr (std::is_same_v<T, glm::quat>)
        return glm::dot(reference, v) < 0.0f ? -v : v;
    else {
        (void)reference;
        return v;
    }
}

/// The tangent `m` of key `v`, for when `v` is moved into the hemisphere of `reference`: a
/// tangent belongs to its key's sign, so it flips with it (q and -q are the same rotation and
/// must give the same curve).
/// v * f without a silent float-to-double promotion when T is double.
template <class T>
T scaled(const T& v, float f) {
    if constexpr (std::is_floating_point_v<T>)
        return v * static_cast<T>(f);
    else
        return static_cast<T>(v * f);
}

template <class T>
T align_tangent(const T& reference, const T& v, const T& m) {
    if constexpr (std::is_same_v<T, glm::quat>)
        return glm::dot(reference, v) < 0.0f ? -m : m;
    else {
        (void)reference, (void)v;
        return m;
    }
}

/// Tension-spline tangent at key i, in units of "value per segment": tension * (next - prev).
/// Open (non-looped) curves get zero tangents at their end keys; looped curves use the keys
/// across the wrap as neighbours.
template <class T>
T spline_tangent(std::span<const T> values, std::size_t i, float tension, bool looped) {
    const std::size_t n = values.size();
    const T zero = static_cast<T>(values[i] - values[i]);
    std::size_t prev, next;
    if (i == 0) {
        if (!looped) return zero;
        prev = n - 1;
        next = 1 % n;
    } else if (i == n - 1) {
        if (!looped) return zero;
        prev = i - 1;
        next = 0;
    } else {
        prev = i - 1;
        next = i + 1;
    }
    // Neighbours in key i's hemisphere, so that the tangent does not depend on their signs.
    return scaled(static_cast<T>(align_hemisphere(values[i], values[next]) - align_hemisphere(values[i], values[prev])),
                  tension);
}

}  // namespace detail

/// Value of a channel at `seg`. `in_tangents`/`out_tangents` are only read for
/// interpolation::cubic and may be empty (then treated as zero tangents).
template <class T>
T sample_channel(std::span<const T> values, std::span<const T> in_tangents, std::span<const T> out_tangents,
                 interpolation mode, float tension, bool looped, const key_segment& seg) {
    using traits = value_traits<T>;
    const T& a = values[seg.first];
    if (seg.first == seg.second || mode == interpolation::step) return a;
    const T& b = values[seg.second];
    switch (mode) {
    case interpolation::linear: return traits::lerp(a, b, seg.factor);
    case interpolation::linear_exact:
        if constexpr (std::is_same_v<T, glm::quat>)
            return slerp_shortest(a, b, seg.factor);
        else
            return traits::lerp(a, b, seg.factor);
    case interpolation::cubic:
        if constexpr (traits::cubic) {
            if (in_tangents.empty() || out_tangents.empty()) {
                const T zero = static_cast<T>(a - a);
                return traits::hermite(a, zero, detail::align_hemisphere(a, b), zero, seg.factor);
            }
            // glTF 2.0: tangents are per second, so they are scaled by the key interval.
            return traits::hermite(
                a, detail::scaled(out_tangents[seg.first], seg.duration), detail::align_hemisphere(a, b),
                detail::scaled(detail::align_tangent(a, b, in_tangents[seg.second]), seg.duration), seg.factor);
        }
        break;
    case interpolation::tension_spline:
        if constexpr (traits::cubic) {
            return traits::hermite(
                a, detail::spline_tangent(values, seg.first, tension, looped), detail::align_hemisphere(a, b),
                detail::align_tangent(a, b, detail::spline_tangent(values, seg.second, tension, looped)), seg.factor);
        }
        break;
    case interpolation::step: break;
    }
    return a;
}

}  // namespace anim
