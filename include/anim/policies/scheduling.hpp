// SPDX-License-Identifier: MIT
#pragma once
// Scheduling policy: how one instance's time advances in update(dt) (docs/controller_api.md, "One update", step 1).
// A replacement provides the same static `advance` and `order` functions.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace anim {

/// What one time step did; the controller uses it for completion, auto fade-out and triggers.
struct time_step {
    float from = 0.0f;        ///< time before the step
    float to = 0.0f;          ///< time after the step
    bool moved = false;       ///< time changed or wrapped
    bool forward = true;      ///< direction of travel
    bool wrapped = false;     ///< crossed the loop seam
    bool full_cycle = false;  ///< travelled at least one whole loop
    bool completed = false;   ///< non-looped instance reached its end in this step
    float overtime = 0.0f;    ///< real seconds past the end (unscaled by speed)
    /// How often a looped step crossed the seam (0 when not wrapped); root motion adds a
    /// whole cycle for each crossing after the first (docs/root_motion.md, "Loops").
    std::uint64_t wraps = 0;
    /// Ping-pong (docs/sync.md, "Ping-pong"): how many ends the step bounced off (0, 1, or 2
    /// for two or more, which also sets full_cycle) and the end it first bounced off. With
    /// one bounce the step travelled from -> bounce_at in `forward`'s direction, then back
    /// to `to`; `wrapped` stays false.
    unsigned bounces = 0;
    float bounce_at = 0.0f;
};

struct default_scheduling {
    /// Advances the time of `p` by dt * speed. Looped time wraps in O(1) with fmod in double
    /// precision, so huge steps neither loop nor lose the fractional part.
    template <class Params>
    static time_step advance(Params& p, float dt) {
        time_step step;
        const double now = p.get_time_precise();
        step.from = step.to = static_cast<float>(now);
        const double s = static_cast<double>(dt) * static_cast<double>(p.speed);
        if (s == 0.0) return step;
        step.forward = s > 0.0;
        const double min = static_cast<double>(p.time_min()), max = static_cast<double>(p.time_max());
        const double range = max - min;
        const double t = now + s;
        // The end is reached when the result, as the float get_time() reports, is at the end:
        // a step that lands on max up to float rounding wraps or completes in that step.
        const bool past_max = s > 0.0 && static_cast<float>(t) >= p.time_max();
        const bool past_min = s < 0.0 && static_cast<float>(t) <= p.time_min();
        if constexpr (requires { p.ping_pong; }) {
            if (p.looped && p.ping_pong) return bounce(p, step, s, min, range);
        }
        if (p.looped) {
            if (range <= 1e-6) return step;  // degenerate range: time stays
            double next = t;
            // Crossings: the one at the end, then one per whole range beyond it (as fmod
            // counts them), capped where a double stops counting exactly.
            const auto crossings = [range](double past) {
                return static_cast<std::uint64_t>(1.0 + std::min(std::floor(past / range), 9.0e15));
            };
            if (past_max) {
                next = min + std::fmod(std::max(0.0, t - max), range);
                step.wrapped = true;
                step.wraps = crossings(std::max(0.0, t - max));
            } else if (past_min) {
                next = max - std::fmod(std::max(0.0, min - t), range);
                step.wrapped = true;
                step.wraps = crossings(std::max(0.0, min - t));
            }
            step.full_cycle = std::abs(s) >= range;
            p.set_time_precise(next);
        } else {
            const double rate = std::abs(static_cast<double>(p.speed));
            // Seconds past the end; a tiny speed could make it exceed the float range.
            const auto overtime = [rate](double past) {
                return static_cast<float>(
                    std::min(past / rate, static_cast<double>(std::numeric_limits<float>::max())));
            };
            if (past_max) {
                step.completed = true;
                step.overtime = overtime(std::max(0.0, t - max));
                p.set_time_precise(max);
            } else if (past_min) {
                step.completed = true;
                step.overtime = overtime(std::max(0.0, min - t));
                p.set_time_precise(min);
            } else {
                p.set_time_precise(std::clamp(t, min, max));
            }
        }
        step.to = p.get_time();
        step.moved = step.wrapped || p.get_time_precise() != now;
        return step;
    }

    /// Ping-pong: the time moves on a sawtooth unfolded to [0, 2 range): u in [0, range] is
    /// travelling towards max, u in [range, 2 range] back towards min. One fmod keeps any
    /// step O(1); landing exactly on an end counts as bouncing off it (docs/sync.md).
    template <class Params>
    static time_step bounce(Params& p, time_step step, double s, double min, double range) {
        if (range <= 1e-6) return step;  // degenerate range: time stays, as for looping
        const double now = p.get_time_precise();
        const double x = std::clamp(now - min, 0.0, range);
        // At an end the direction is already the one away from it (an end is never a start).
        const double u0 = std::fmod((s > 0.0) != p.ping_pong_reversed ? x : 2.0 * range - x, 2.0 * range);
        const bool up = u0 < range;  // travelling towards max
        const double u1 = u0 + std::abs(s);
        const double ends = std::floor(u1 / range) - std::floor(u0 / range);  // multiples of range in (u0, u1]
        const double u = std::fmod(u1, 2.0 * range);
        const bool up_after = u < range;
        step.forward = up;
        step.bounces = ends >= 2.0 ? 2u : (ends >= 1.0 ? 1u : 0u);
        step.bounce_at = static_cast<float>(up ? min + range : min);
        step.full_cycle = step.bounces >= 2;
        p.ping_pong_reversed = up_after != (s > 0.0);
        p.set_time_precise(min + (up_after ? u : 2.0 * range - u));
        step.to = p.get_time();
        step.moved = step.bounces > 0 || p.get_time_precise() != now;
        return step;
    }

    /// Application order: sorts `order` (the controller passes positions into its instance
    /// list, which itself is never reordered) stably by layer_of(element), so insertion
    /// order is kept within a layer. Insertion sort by rotation: stable, in place and
    /// allocation-free (std::stable_sort may allocate), and O(n) for an already-sorted range.
    template <class Order, class LayerOf>
    static void order(Order& order, LayerOf layer_of) {
        const auto less = [&](const auto& a, const auto& b) { return layer_of(a) < layer_of(b); };
        for (auto it = order.begin(); it != order.end(); ++it) {
            const auto pos = std::upper_bound(order.begin(), it, *it, less);
            if (pos != it) std::rotate(pos, it, it + 1);
        }
    }
};

}  // namespace anim
