#pragma once
// Expected values for the importer tests, computed here independently of the library:
// interpolation by hand and comparisons with tolerances that say why they exist.

#include <anim/core/math.hpp>

#include <cmath>
#include <string>

namespace io_test {

// Shortest-path slerp written from its definition.
inline glm::quat slerp_by_hand(glm::quat a, glm::quat b, float f) {
    float d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
    if (d < 0.0f) b = -b, d = -d;
    if (d > 0.9995f) return glm::normalize(a * (1.0f - f) + b * f);
    const float theta = std::acos(d);
    const float s = std::sin(theta);
    return a * (std::sin((1.0f - f) * theta) / s) + b * (std::sin(f * theta) / s);
}

// Rotations are equal up to sign (q and -q are the same rotation); 1e-5 covers the
// normalisation on entry and float rounding in slerp.
inline bool same_rotation(const glm::quat& a, const glm::quat& b, float tolerance = 1e-5f) {
    return std::abs(std::abs(glm::dot(glm::normalize(a), glm::normalize(b))) - 1.0f) <= tolerance;
}

inline bool near(const glm::vec3& a, const glm::vec3& b, float tolerance) {
    return glm::length(a - b) <= tolerance * std::max(1.0f, glm::length(b));
}

inline std::string models_dir() {
#ifdef ANIM_ASSIMP_MODELS_DIR
    return ANIM_ASSIMP_MODELS_DIR;
#else
    return {};
#endif
}

}  // namespace io_test
