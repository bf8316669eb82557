// SPDX-License-Identifier: MIT
#pragma once
// The customisation point for value types. Sampling and blending ask value_traits<T> how to
// interpolate, blend and add values of T. Specialise anim::value_traits for your own type to
// change how it animates; nothing in the library has to be edited.
//
// Members every specialisation provides:
//   static constexpr bool interpolable;  // linear interpolation is meaningful
//   static constexpr bool cubic;         // Hermite (cubic) interpolation is meaningful
//   static constexpr bool additive;      // additive blending is meaningful
//   static T lerp(const T& a, const T& b, float t);
//   static T hermite(const T& p0, const T& m0, const T& p1, const T& m1, float s);  // if cubic
//   static T add_difference(const T& base, const T& sample, const T& reference, float w);
//       // base + (sample - reference) * w; only called when additive
//   static bool finite(const T&);
//   static constexpr const char* name;

#include <anim/core/integer_blend.hpp>
#include <anim/core/math.hpp>
#include <anim/core/type_list.hpp>
#include <anim/resource/fast_slerp.hpp>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <string>
#include <type_traits>

namespace anim {

/// Largest magnitude of a key time or animation length, in seconds. With it, key intervals
/// and wrap durations stay far from overflow (docs/resource.md, "Limits").
inline constexpr float max_key_time = 1e9f;
/// Largest magnitude of each component of a floating-point key value (except rotations,
/// which are normalised) and of every tangent. Tangent x interval stays below 2e27 and
/// blends of any practical number of layers stay finite.
inline constexpr float max_key_magnitude = 1e18f;

namespace detail {

inline bool within_time_bound(float t) noexcept { return std::fabs(t) <= max_key_time; }

/// Whether every floating-point component of v lies within +-max_key_magnitude. Types the
/// library does not know (user types, integers, strings) have no bound.
template <class T>
bool within_key_bound(const T& v) noexcept {
    constexpr auto ok = [](auto x) { return std::fabs(x) <= static_cast<decltype(x)>(max_key_magnitude); };
    if constexpr (std::is_floating_point_v<T>)
        return ok(v);
    else if constexpr (std::is_same_v<T, glm::quat>)
        return ok(v.w) && ok(v.x) && ok(v.y) && ok(v.z);
    else if constexpr (std::is_same_v<T, colour>)
        return ok(v.r) && ok(v.g) && ok(v.b) && ok(v.a);
    else if constexpr (requires {
                           typename T::value_type;
                           T::length();
                       }) {
        if constexpr (std::is_floating_point_v<typename T::value_type>) {
            for (glm::length_t i = 0; i < T::length(); ++i)
                if (!ok(v[i])) return false;
        }
        return true;
    } else {
        return true;
    }
}

template <class T>
concept linear_space = requires(const T& a, const T& b, float s) {
    { a + b } -> std::convertible_to<T>;
    { a - b } -> std::convertible_to<T>;
    { a* s } -> std::convertible_to<T>;
};

template <class T>
constexpr void hermite_weights(T s, T& h00, T& h10, T& h01, T& h11) {
    const T s2 = s * s;
    const T s3 = s2 * s;
    h00 = T(2) * s3 - T(3) * s2 + T(1);
    h10 = s3 - T(2) * s2 + s;
    h01 = T(-2) * s3 + T(3) * s2;
    h11 = s3 - s2;
}

/// q scaled to unit length; q must be finite and non-zero. Quaternions whose squared length
/// overflows or underflows (components near 3e38 or 1e-20) are first scaled by their largest
/// component, so (3e38, 0, 0, 0) becomes (1, 0, 0, 0) instead of 0 / inf.
inline glm::quat normalize_rotation(const glm::quat& q) noexcept {
    const float len2 = glm::dot(q, q);
    if (std::isfinite(len2) && len2 > 1e-30f) return q / std::sqrt(len2);
    const float m = std::max(std::max(std::fabs(q.w), std::fabs(q.x)), std::max(std::fabs(q.y), std::fabs(q.z)));
    const glm::quat s = q / m;  // largest component now +-1, so the length lies in [1, 2]
    return s / glm::length(s);
}

template <class T>
bool finite_value(const T& v) {
    if constexpr (requires { anim::is_finite(v); })
        return anim::is_finite(v);
    else
        return true;
}

}  // namespace detail

/// Primary template: types with +, - and * float (vectors, colours, user math types) get
/// full interpolation and additive blending; anything else is step-only and not additive.
template <class T>
struct value_traits {
    static constexpr bool interpolable = detail::linear_space<T>;
    static constexpr bool cubic = interpolable;
    static constexpr bool additive = interpolable;
    static constexpr const char* name = "user type";

    static T lerp(const T& a, const T& b, float t) {
        if constexpr (interpolable)
            return static_cast<T>(a + (b - a) * t);
        else
            return t < 1.0f ? a : b;
    }
    static T hermite(const T& p0, const T& m0, const T& p1, const T& m1, float s) {
        if constexpr (cubic) {
            float h00, h10, h01, h11;
            detail::hermite_weights(s, h00, h10, h01, h11);
            return static_cast<T>(p0 * h00 + m0 * h10 + p1 * h01 + m1 * h11);
        } else {
            (void)m0, (void)p1, (void)m1, (void)s;
            return p0;
        }
    }
    static T add_difference(const T& base, const T& sample, const T& reference, float w) {
        if constexpr (additive)
            return static_cast<T>(base + (sample - reference) * w);
        else {
            (void)sample, (void)reference, (void)w;
            return base;
        }
    }
    static bool finite(const T& v) { return detail::finite_value(v); }
};

/// float and double: everything, in their own precision.
template <std::floating_point T>
struct value_traits<T> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = true;
    static constexpr bool additive = true;
    static constexpr const char* name = sizeof(T) == sizeof(float) ? "float" : "double";

    static T lerp(T a, T b, float t) { return a + (b - a) * static_cast<T>(t); }
    static T hermite(T p0, T m0, T p1, T m1, float s) {
        T h00, h10, h01, h11;
        detail::hermite_weights(static_cast<T>(s), h00, h10, h01, h11);
        return p0 * h00 + m0 * h10 + p1 * h01 + m1 * h11;
    }
    static T add_difference(T base, T sample, T reference, float w) {
        return base + (sample - reference) * static_cast<T>(w);
    }
    static bool finite(T v) { return std::isfinite(v); }
};

/// Integers interpolate linearly and round half away from zero; additive blending saturates
/// to the type's range; cubic falls back to step. Exact wherever the result is (whole steps
/// never go through double, see core/integer_blend.hpp).
template <class T>
requires(std::integral<T> && !std::same_as<T, bool>) struct value_traits<T> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = false;
    static constexpr bool additive = true;
    static constexpr const char* name = sizeof(T) == 8 ? "int64" : "int";

    static T lerp(T a, T b, float t) { return detail::integer_lerp(a, b, t); }
    static T hermite(T p0, T, T, T, float) { return p0; }
    static T add_difference(T base, T sample, T reference, float w) {
        return detail::integer_add_difference(base, sample, reference, w);
    }
    static bool finite(T) { return true; }
};

/// Integer vectors: like integers, per component.
template <glm::length_t L, glm::qualifier Q>
struct value_traits<glm::vec<L, int, Q>> {
    using V = glm::vec<L, int, Q>;
    static constexpr bool interpolable = true;
    static constexpr bool cubic = false;
    static constexpr bool additive = true;
    static constexpr const char* name = L == 2 ? "ivec2" : L == 3 ? "ivec3" : "ivec4";

    static V lerp(const V& a, const V& b, float t) {
        V r;
        for (glm::length_t i = 0; i < L; ++i) r[i] = value_traits<int>::lerp(a[i], b[i], t);
        return r;
    }
    static V hermite(const V& p0, const V&, const V&, const V&, float) { return p0; }
    static V add_difference(const V& base, const V& sample, const V& reference, float w) {
        V r;
        for (glm::length_t i = 0; i < L; ++i)
            r[i] = value_traits<int>::add_difference(base[i], sample[i], reference[i], w);
        return r;
    }
    static bool finite(const V&) { return true; }
};

/// Rotations: shortest-path fast_slerp (within fast_slerp_max_error_degrees of exact slerp),
/// normalised Hermite, additive as slerp(identity, sample * inverse(reference), w) * base.
/// exact_lerp / exact_add_difference are the acos/sin versions (interpolation::linear_exact,
/// anim::exact_rotation_blending).
template <>
struct value_traits<glm::quat> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = true;
    static constexpr bool additive = true;
    static constexpr const char* name = "quat";

    ANIM_INLINE static glm::quat lerp(const glm::quat& a, const glm::quat& b, float t) { return fast_slerp(a, b, t); }
    static glm::quat exact_lerp(const glm::quat& a, const glm::quat& b, float t) { return slerp_shortest(a, b, t); }
    static glm::quat hermite(const glm::quat& p0, const glm::quat& m0, const glm::quat& p1, const glm::quat& m1,
                             float s) {
        float h00, h10, h01, h11;
        detail::hermite_weights(s, h00, h10, h01, h11);
        const glm::quat q = p0 * h00 + m0 * h10 + p1 * h01 + m1 * h11;
        // Large tangents make |q|^2 overflow; normalize_rotation scales first.
        if (!is_finite(q) || q == glm::quat(0.0f, 0.0f, 0.0f, 0.0f)) return p0;
        return detail::normalize_rotation(q);
    }
    static glm::quat add_difference(const glm::quat& base, const glm::quat& sample, const glm::quat& reference,
                                    float w) {
        const glm::quat delta = sample * glm::inverse(reference);
        return glm::normalize(fast_slerp(identity_rotation(), delta, w) * base);
    }
    static glm::quat exact_add_difference(const glm::quat& base, const glm::quat& sample, const glm::quat& reference,
                                          float w) {
        const glm::quat delta = sample * glm::inverse(reference);
        return glm::normalize(slerp_shortest(identity_rotation(), delta, w) * base);
    }
    static bool finite(const glm::quat& q) { return is_finite(q); }
};

template <>
struct value_traits<bool> {
    static constexpr bool interpolable = false;
    static constexpr bool cubic = false;
    static constexpr bool additive = false;
    static constexpr const char* name = "bool";
    static bool lerp(bool a, bool b, float t) { return t < 1.0f ? a : b; }
    static bool hermite(bool p0, bool, bool, bool, float) { return p0; }
    static bool add_difference(bool base, bool, bool, float) { return base; }
    static bool finite(bool) { return true; }
};

template <>
struct value_traits<std::string> {
    static constexpr bool interpolable = false;
    static constexpr bool cubic = false;
    static constexpr bool additive = false;
    static constexpr const char* name = "string";
    static const std::string& lerp(const std::string& a, const std::string& b, float t) { return t < 1.0f ? a : b; }
    static const std::string& hermite(const std::string& p0, const std::string&, const std::string&, const std::string&,
                                      float) {
        return p0;
    }
    static const std::string& add_difference(const std::string& base, const std::string&, const std::string&, float) {
        return base;
    }
    static bool finite(const std::string&) { return true; }
};

namespace detail {
template <class T>
inline constexpr const char* glm_name = nullptr;
template <>
inline constexpr const char* glm_name<glm::vec2> = "vec2";
template <>
inline constexpr const char* glm_name<glm::vec3> = "vec3";
template <>
inline constexpr const char* glm_name<glm::vec4> = "vec4";
template <>
inline constexpr const char* glm_name<colour> = "colour";
}  // namespace detail

/// Human-readable type name for error messages.
template <class T>
constexpr const char* value_type_name() {
    if constexpr (detail::glm_name<T> != nullptr)
        return detail::glm_name<T>;
    else
        return value_traits<T>::name;
}

/// Name of the type at `index` of a type list, for error messages.
template <class... Ts>
const char* value_type_name_at(const type_list<Ts...>*, std::size_t index) noexcept {
    static constexpr const char* names[] = {value_type_name<Ts>()...};
    return index < sizeof...(Ts) ? names[index] : "invalid type";
}

}  // namespace anim
