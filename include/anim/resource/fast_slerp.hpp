#pragma once
// Fast shortest-path rotation interpolation: a normalised lerp whose factor is corrected so
// that the result follows slerp's constant angular velocity, without acos or sin. Its error
// against exact slerp is bounded for every pair of unit quaternions and factor in [0, 1];
// the bound, how it was found and how it is tested are in docs/resource.md.

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>

#include <cmath>

namespace anim {

/// Largest rotation error of fast_slerp against exact slerp over all pairs of unit
/// quaternions and factors in [0, 1], in degrees (measured; tests/resource_fast_slerp_test.cpp
/// checks it). The accuracy contract is 0.05 degrees.
inline constexpr float fast_slerp_max_error_degrees = 0.004f;

/// Shortest-path interpolation of unit quaternions a and b at t in [0, 1].
///
/// nlerp(a, b, t') equals slerp(a, b, t) when t' = sin(t th) / (sin(t th) + sin((1-t) th)),
/// th = acos|a.b|. That t' is approximated by t + t (t - 1/2)(t - 1) k(u^2, d), u = t - 1/2,
/// d = |a.b|: exact at t = 0, 1/2 and 1 and symmetric under t -> 1-t, with k a polynomial
/// of degree 3 in d and 2 in u^2 whose coefficients were fitted (weighted minimax) to the
/// rotation angle error over d in [0, 1]. Keys close together (d >= 0.995, rotations up to
/// 11.4 degrees apart, the usual case between neighbouring keys) skip the correction: plain
/// nlerp is within 0.0019 degrees there, inside the same bound (docs/resource.md).
ANIM_INLINE glm::quat fast_slerp(const glm::quat& a, const glm::quat& b_in, float t) noexcept {
    float d = glm::dot(a, b_in);
    const float sign = d < 0.0f ? -1.0f : 1.0f;
    d *= sign;
    float tc = t;
    if (d < 0.995f) {
        const float u = t - 0.5f;
        const float u2 = u * u;
        const float k0 = 0.85936787f + d * (-1.14297405f + d * (0.39747871f + d * -0.11704061f));
        const float k1 = 0.81026364f + d * (-1.94222283f + d * (1.40866326f + d * -0.26526471f));
        const float k2 = 1.21045540f + d * (-5.00042990f + d * (7.37278594f + d * -3.71430529f));
        const float k = k0 + u2 * (k1 + u2 * k2);
        tc = t + t * u * (t - 1.0f) * k;
    }
    const float wa = 1.0f - tc;
    const float wb = tc * sign;
    const glm::quat q(wa * a.w + wb * b_in.w, wa * a.x + wb * b_in.x, wa * a.y + wb * b_in.y, wa * a.z + wb * b_in.z);
    // |q| >= cos(45 deg) for unit inputs (the chord midpoint at the widest angle), so the
    // division is safe.
    return q * (1.0f / std::sqrt(glm::dot(q, q)));
}

}  // namespace anim
