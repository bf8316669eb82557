// SPDX-License-Identifier: MIT
#pragma once
// Math types (GLM) plus the few helpers every part of the library shares.

// Only the GLM parts the library uses (vectors, 3x3/4x4 matrices and their functions,
// quaternions), not all of <glm/glm.hpp>: see docs/benchmarks.md, "Compile time".
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cmath>
#include <iosfwd>

namespace anim {

/// Linear RGBA colour; a distinct type so that variant tracks can tell it from glm::vec4.
struct colour {
    float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;

    friend constexpr colour operator+(colour x, colour y) noexcept {
        return {x.r + y.r, x.g + y.g, x.b + y.b, x.a + y.a};
    }
    friend constexpr colour operator-(colour x, colour y) noexcept {
        return {x.r - y.r, x.g - y.g, x.b - y.b, x.a - y.a};
    }
    friend constexpr colour operator*(colour x, float s) noexcept { return {x.r * s, x.g * s, x.b * s, x.a * s}; }
    friend constexpr colour operator*(float s, colour x) noexcept { return x * s; }
    friend constexpr bool operator==(colour, colour) noexcept = default;
    // A template on the stream so that only <iosfwd> is needed here; the body is compiled
    // where a program prints, which has <ostream> by then.
    template <class Char, class Traits>
    friend std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, colour c) {
        return os << "colour(" << c.r << ", " << c.g << ", " << c.b << ", " << c.a << ")";
    }
};

/// Local transform of a node or bone.
struct transform {
    glm::vec3 position{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 scale{1.0f};

    friend bool operator==(const transform&, const transform&) = default;
};

inline bool is_finite(float v) noexcept { return std::isfinite(v); }
inline bool is_finite(double v) noexcept { return std::isfinite(v); }
template <glm::length_t L, class T, glm::qualifier Q>
bool is_finite(const glm::vec<L, T, Q>& v) noexcept {
    for (glm::length_t i = 0; i < L; ++i)
        if (!std::isfinite(static_cast<double>(v[i]))) return false;
    return true;
}
inline bool is_finite(const glm::quat& q) noexcept {
    return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}
inline bool is_finite(const colour& c) noexcept {
    return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a);
}

/// Shortest-path spherical interpolation. Chosen over nlerp because it keeps constant angular
/// velocity, so sampled rotations match keyed motion exactly; falls back to nlerp when the
/// quaternions are nearly parallel, where slerp's division becomes unstable.
/// Both operands by reference: passing a glm::quat by value here made sampling 2x slower
/// with g++ 12 (measured in benchmarks/sampling_bench.cpp).
inline glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b_in, float t) {
    glm::quat b = b_in;
    float cos_theta = glm::dot(a, b);
    if (cos_theta < 0.0f) {
        b = -b;
        cos_theta = -cos_theta;
    }
    if (cos_theta > 0.9995f) return glm::normalize(a + (b - a) * t);
    const float theta = std::acos(cos_theta);
    return (a * std::sin((1.0f - t) * theta) + b * std::sin(t * theta)) / std::sin(theta);
}

/// The identity rotation.
inline constexpr glm::quat identity_rotation() noexcept { return glm::quat(1.0f, 0.0f, 0.0f, 0.0f); }

}  // namespace anim

namespace glm {
// doctest and iostream-based diagnostics print GLM values through these.
template <class Char, class Traits, length_t L, class T, qualifier Q>
std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, const vec<L, T, Q>& v) {
    os << "vec" << L << "(";
    for (length_t i = 0; i < L; ++i) os << (i ? ", " : "") << v[i];
    return os << ")";
}
template <class Char, class Traits, class T, qualifier Q>
std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, const qua<T, Q>& q) {
    return os << "quat(w=" << q.w << ", " << q.x << ", " << q.y << ", " << q.z << ")";
}
}  // namespace glm
