// SPDX-License-Identifier: MIT
#pragma once
// The weight maths of blend spaces (docs/blend_spaces.md, "How the weights are computed"):
// linear interpolation between the two neighbours on a line, gradient band interpolation on a
// plane. Pure functions over positions, with no controller: testable alone, and usable to
// blend anything else by weights.

#include <anim/core/status.hpp>

#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>

namespace anim {

/// Checks positions for blend_weights_1d: at least 2, finite, no two equal (a duplicate would
/// leave the weight between them undefined). Any order. `who` starts the messages.
inline status check_blend_positions_1d(std::span<const float> positions, const std::string& who) {
    if (positions.size() < 2)
        return {errc::invalid_argument,
                who + ": a 1D blend space needs at least 2 samples, it has " + std::to_string(positions.size())};
    for (std::size_t i = 0; i < positions.size(); ++i) {
        if (!std::isfinite(positions[i]))
            return {errc::non_finite, who + ": the position of sample " + std::to_string(i) + " is not finite"};
        for (std::size_t j = 0; j < i; ++j)
            if (positions[j] == positions[i])
                return {errc::invalid_argument, who + ": samples " + std::to_string(j) + " and " + std::to_string(i) +
                                                    " have the same position " + std::to_string(positions[i])};
    }
    return {};
}

/// Weights of the samples at `positions` (checked by check_blend_positions_1d, any order) for
/// the parameter `x`, written to `out` (one per position): `x` is clamped into
/// [min, max]; the nearest sample at or below it gets 1 - f, the nearest above it gets f, with f
/// the fraction of the way between them; every other sample gets 0. A NaN `x` counts as the
/// minimum (the blend spaces reject it before calling). Allocation-free, O(n).
inline void blend_weights_1d(std::span<const float> positions, float x, std::span<float> out) noexcept {
    std::fill(out.begin(), out.end(), 0.0f);
    if (positions.empty() || out.size() < positions.size()) return;
    std::size_t lowest = 0, highest = 0;
    for (std::size_t i = 1; i < positions.size(); ++i) {
        if (positions[i] < positions[lowest]) lowest = i;
        if (positions[i] > positions[highest]) highest = i;
    }
    if (!(x > positions[lowest])) {  // below the range, or NaN
        out[lowest] = 1.0f;
        return;
    }
    if (x >= positions[highest]) {
        out[highest] = 1.0f;
        return;
    }
    // The neighbours: the greatest position <= x and the smallest position > x (both exist now).
    std::size_t below = lowest, above = highest;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        if (positions[i] <= x && positions[i] > positions[below]) below = i;
        if (positions[i] > x && positions[i] < positions[above]) above = i;
    }
    // In double: positions near +-3e38 would overflow the difference in float (and give NaN).
    const double lo = static_cast<double>(positions[below]);
    const double f = (static_cast<double>(x) - lo) / (static_cast<double>(positions[above]) - lo);
    out[below] = static_cast<float>(1.0 - f);
    out[above] = static_cast<float>(f);
}

/// Checks positions for gradient_band_weights: at least 3 (two samples make a line: use a 1D
/// blend space), finite, no two equal. Points on one line are allowed: gradient bands need
/// no triangle (docs/blend_spaces.md, "Rules").
inline status check_blend_positions_2d(std::span<const glm::vec2> positions, const std::string& who) {
    if (positions.size() < 3)
        return {errc::invalid_argument,
                who + ": a 2D blend space needs at least 3 samples, it has " + std::to_string(positions.size())};
    for (std::size_t i = 0; i < positions.size(); ++i) {
        if (!std::isfinite(positions[i].x) || !std::isfinite(positions[i].y))
            return {errc::non_finite, who + ": the position of sample " + std::to_string(i) + " is not finite"};
        for (std::size_t j = 0; j < i; ++j)
            if (positions[j] == positions[i])
                return {errc::invalid_argument, who + ": samples " + std::to_string(j) + " and " + std::to_string(i) +
                                                    " have the same position (" + std::to_string(positions[i].x) +
                                                    ", " + std::to_string(positions[i].y) + ")"};
    }
    return {};
}

/// Gradient band interpolation on the plane (Cartesian form; docs/blend_spaces.md, "How the
/// weights are computed"). For sample i and every other sample j,
///   h_ij = 1 - dot(p - p_i, p_j - p_i) / |p_j - p_i|^2,
/// the sample's influence is min over j of clamp(h_ij, 0, 1), and the weights are the
/// influences divided by their sum. The sample nearest to `p` always has influence >= 1/2,
/// so the sum is never 0. Positions checked by check_blend_positions_2d; `out` gets one weight
/// per position. Allocation-free, O(n^2).
inline void gradient_band_weights(std::span<const glm::vec2> positions, glm::vec2 p, std::span<float> out) noexcept {
    std::fill(out.begin(), out.end(), 0.0f);
    if (positions.empty() || out.size() < positions.size()) return;
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;  // the blend spaces reject it before calling
    // In double: differences and squares of finite floats stay finite there (no NaN from
    // inf / inf for samples near +-3e38).
    double sum = 0.0;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        const double xi = static_cast<double>(positions[i].x), yi = static_cast<double>(positions[i].y);
        const double to_x = static_cast<double>(p.x) - xi, to_y = static_cast<double>(p.y) - yi;
        double influence = 1.0;
        for (std::size_t j = 0; j < positions.size() && influence > 0.0; ++j) {
            if (j == i) continue;
            const double edge_x = static_cast<double>(positions[j].x) - xi;
            const double edge_y = static_cast<double>(positions[j].y) - yi;
            const double h = 1.0 - (to_x * edge_x + to_y * edge_y) / (edge_x * edge_x + edge_y * edge_y);
            influence = std::min(influence, std::clamp(h, 0.0, 1.0));
        }
        out[i] = static_cast<float>(influence);
        sum += influence;
    }
    if (!(sum > 0.0)) return;  // cannot happen for checked positions (see above)
    for (std::size_t i = 0; i < positions.size(); ++i) out[i] = static_cast<float>(static_cast<double>(out[i]) / sum);
}

/// The instance weights that make the controller's blend, which applies instances one after
/// another (the first writer sets a value, each later one lerps toward its own by its weight;
/// docs/controller.md, "Applying to the scene"), produce the weighted sum of `weights` (which
/// sum to 1) given in application order: out[k] = weights[k] / (weights[0] + ... + weights[k]),
/// 0 while that sum is 0 (docs/blend_spaces.md, "Instance weights"). The first non-zero one is 1,
/// so the set as a whole overrides what lower layers wrote.
inline void sequential_lerp_weights(std::span<const float> weights, std::span<float> out) noexcept {
    float sum = 0.0f;
    for (std::size_t k = 0; k < weights.size() && k < out.size(); ++k) {
        sum += weights[k];
        out[k] = sum > 0.0f ? weights[k] / sum : 0.0f;
    }
}

}  // namespace anim
