// SPDX-License-Identifier: MIT
#pragma once
// A 2D blend space: clips placed on a plane (sideways and forward speed, say), blended by a
// 2D parameter with gradient band interpolation (docs/blend_spaces.md). An ordinary user of
// the controller's public calls: it plays one instance per clip and sets their weights.

#include <anim/blend/blend_weights.hpp>
#include <anim/blend/detail/basic_blend_space.hpp>
#include <anim/core/status.hpp>

#include <glm/vec2.hpp>

#include <cmath>
#include <span>
#include <string>

namespace anim {

namespace detail {
/// Positions on a plane: at least 3, finite, no two equal; any parameter on the plane
/// (docs/blend_spaces.md, "Outside the samples").
struct plane_geometry {
    using position_type = glm::vec2;
    static status check(std::span<const glm::vec2> positions, const std::string& who) {
        return check_blend_positions_2d(positions, who);
    }
    static void weights(std::span<const glm::vec2> positions, glm::vec2 p, std::span<float> out) noexcept {
        gradient_band_weights(positions, p, out);
    }
    static bool finite(glm::vec2 v) noexcept { return std::isfinite(v.x) && std::isfinite(v.y); }
};
}  // namespace detail

template <class Controller>
class blend_space_2d : public detail::basic_blend_space<Controller, detail::plane_geometry> {
public:
    /// `name` appears in error messages and names the sync group of the clips.
    explicit blend_space_2d(std::string name = "blend_space_2d")
        : detail::basic_blend_space<Controller, detail::plane_geometry>("blend_space_2d", std::move(name)) {}
};

}  // namespace anim
