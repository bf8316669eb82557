// SPDX-License-Identifier: MIT
#pragma once
// A 1D blend space: clips placed on a line (speed, say), blended by one parameter
// (docs/blend_spaces.md). An ordinary user of the controller's public calls: it plays one
// instance per clip and sets their weights.

#include <anim/blend/blend_weights.hpp>
#include <anim/blend/detail/basic_blend_space.hpp>
#include <anim/core/status.hpp>

#include <cmath>
#include <span>
#include <string>

namespace anim {

namespace detail {
/// Positions on a line: at least 2, finite, all different; the parameter is clamped into
/// their range (docs/blend_spaces.md, "How the weights are computed").
struct line_geometry {
    using position_type = float;
    static status check(std::span<const float> positions, const std::string& who) {
        return check_blend_positions_1d(positions, who);
    }
    static void weights(std::span<const float> positions, float x, std::span<float> out) noexcept {
        blend_weights_1d(positions, x, out);
    }
    static bool finite(float x) noexcept { return std::isfinite(x); }
};
}  // namespace detail

template <class Controller>
class blend_space_1d : public detail::basic_blend_space<Controller, detail::line_geometry> {
public:
    /// `name` appears in error messages and names the sync group of the clips.
    explicit blend_space_1d(std::string name = "blend_space_1d")
        : detail::basic_blend_space<Controller, detail::line_geometry>("blend_space_1d", std::move(name)) {}
};

}  // namespace anim
