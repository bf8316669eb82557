// SPDX-License-Identifier: MIT
#pragma once
// Matrix maths on anim::transform: the T * R * S matrix of a local transform and the
// component-wise composition of a parent's transform with a child's (docs/scene_adapter.md).

#include <anim/core/math.hpp>

namespace anim::detail {

/// T * R * S as a matrix.
inline glm::mat4 to_matrix(const transform& t) noexcept {
    glm::mat4 m = glm::mat4_cast(t.rotation);
    m[0] *= t.scale.x;
    m[1] *= t.scale.y;
    m[2] *= t.scale.z;
    m[3] = glm::vec4(t.position, 1.0f);
    return m;
}

/// `child` expressed in the space `parent` lives in, component-wise. Exact when the parent's
/// scale is uniform (otherwise a rotated child would need shear, which a transform cannot hold).
inline transform compose(const transform& parent, const transform& child) noexcept {
    transform out;
    out.position = parent.position + parent.rotation * (parent.scale * child.position);
    out.rotation = parent.rotation * child.rotation;
    out.scale = parent.scale * child.scale;
    return out;
}

}  // namespace anim::detail
