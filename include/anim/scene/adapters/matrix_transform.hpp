// SPDX-License-Identifier: MIT
#pragma once
// Local transform <-> 4x4 matrix, for adapters of scene graphs that store a node's transform
// as a matrix (assimp's aiNode, osg::MatrixTransform). Matrices are GLM's column-major,
// column-vector convention: M = T * R * S. Shear and projection are not representable in
// anim::transform and are dropped by decompose (docs/scene_adapter.md).

#include <anim/core/math.hpp>

#include <cmath>

namespace anim {

/// T * R * S of `t`.
inline glm::dmat4 compose_matrix(const transform& t) noexcept {
    const glm::dquat q(static_cast<double>(t.rotation.w), static_cast<double>(t.rotation.x),
                       static_cast<double>(t.rotation.y), static_cast<double>(t.rotation.z));
    glm::dmat4 m = glm::dmat4(glm::mat3_cast(q));
    for (int c = 0; c < 3; ++c) m[c] *= static_cast<double>(t.scale[c]);
    m[3] = glm::dvec4(glm::dvec3(t.position), 1.0);
    return m;
}

/// Splits an affine matrix into translation, rotation and per-axis scale. A mirrored matrix
/// (negative determinant) gets a negative x scale; a zero scale axis leaves the rotation
/// built from the remaining axes (identity if fewer than two are left).
inline transform decompose_matrix(const glm::dmat4& m) noexcept {
    transform t;
    t.position = glm::vec3(glm::dvec3(m[3]));
    glm::dvec3 axis[3] = {glm::dvec3(m[0]), glm::dvec3(m[1]), glm::dvec3(m[2])};
    double s[3] = {glm::length(axis[0]), glm::length(axis[1]), glm::length(axis[2])};
    if (glm::dot(glm::cross(axis[0], axis[1]), axis[2]) < 0.0) s[0] = -s[0];
    int zero = 0;
    for (int c = 0; c < 3; ++c) {
        if (s[c] != 0.0)
            axis[c] /= s[c];
        else
            ++zero;
    }
    if (zero == 0) {
        t.rotation = glm::quat(glm::normalize(glm::quat_cast(glm::dmat3(axis[0], axis[1], axis[2]))));
    } else if (zero == 1) {
        // Rebuild the missing axis from the other two so the rotation stays orthonormal.
        if (s[0] == 0.0)
            axis[0] = glm::cross(axis[1], axis[2]);
        else if (s[1] == 0.0)
            axis[1] = glm::cross(axis[2], axis[0]);
        else
            axis[2] = glm::cross(axis[0], axis[1]);
        t.rotation = glm::quat(glm::normalize(glm::quat_cast(glm::dmat3(axis[0], axis[1], axis[2]))));
    }
    t.scale = glm::vec3(static_cast<float>(s[0]), static_cast<float>(s[1]), static_cast<float>(s[2]));
    return t;
}

}  // namespace anim
