// SPDX-License-Identifier: MIT
#pragma once
// Sync groups: the instances that share a sync group name follow one leader's normalised
// phase, or its position between sync markers, and the group plays at the weight-blended rate
// of its members (docs/sync.md, "Rules"). The controller asks begin() once per update, steps
// each member through step() and finally calls align(). Group names are hashed when
// parameters enter the controller (controller_instance::refresh_sync_key), never per frame.

#include <anim/core/config.hpp>
#include <anim/core/hash.hpp>
#include <anim/resource/sync_marker.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace anim::detail {

class sync_groups {
public:
    /// A leader chosen by the user, remembered by identity (animation and instance index), so
    /// that it survives removals before it in the list.
    struct pin {
        name_hash group = 0;
        const void* animation = nullptr;
        std::size_t instance_index = 0;
    };

    void set_pin(name_hash group, const void* animation, std::size_t instance_index) {
        clear_pin(group);
        pins_.push_back({group, animation, instance_index});
    }
    void clear_pin(name_hash group) noexcept {
        std::erase_if(pins_, [group](const pin& p) { return p.group == group; });
    }
    std::span<const pin> pins() const noexcept { return pins_; }
    void clear_pins() noexcept { pins_.clear(); }

    /// Called before the instances are stepped. Finds each group's leader (the pinned one,
    /// else the highest weight, ties to the first in application order `order`), its rate
    /// and moves newcomers onto the leader (docs/sync.md, "Entering and leaving"). Returns
    /// false, having done nothing else, when no instance is in a group: sync costs one test
    /// per instance when unused.
    template <class Instances, class Order>
    bool begin(Instances& instances, const Order& order) {
        bool any = false;
        for (const auto& inst : instances) any = any || inst.sync_member;
        if (!any) return false;
        groups_.clear();
        if (groups_.capacity() < instances.size()) groups_.reserve(instances.size());  // grows with the list only
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            if (!inst.sync_member) continue;
            inst.sync_slot = slot_of(inst.sync_key);
            group_state& g = groups_[inst.sync_slot];
            const auto& p = inst.params;
            const float w = std::clamp(p.weight, 0.0f, 1.0f);
            if (is_pinned(g.key, p.animation().get(), p.instance_index)) {
                g.leader = i;
                g.pinned = true;
            } else if (!g.pinned && (g.leader == npos || w > g.leader_weight)) {
                g.leader = i;
                g.leader_weight = w;
            }
            const double range = static_cast<double>(p.time_max()) - static_cast<double>(p.time_min());
            if (p.speed != 0.0f && range > 1e-6) {
                g.weighted_duration += static_cast<double>(w) * range / std::abs(static_cast<double>(p.speed));
                g.weight_sum += static_cast<double>(w);
            }
        }
        drop_stale_pins();
        for (group_state& g : groups_) {
            const auto& lp = instances[g.leader].params;
            const double range = static_cast<double>(lp.time_max()) - static_cast<double>(lp.time_min());
            // Group cycle duration D = sum(w_i D_i) / sum(w_i); all weights 0: the leader's own.
            double duration = 0.0;
            if (g.weight_sum > 0.0)
                duration = g.weighted_duration / g.weight_sum;
            else if (lp.speed != 0.0f && range > 1e-6)
                duration = range / std::abs(static_cast<double>(lp.speed));
            g.phase_rate = duration > 0.0 ? (lp.speed > 0.0f ? 1.0 : -1.0) / duration : 0.0;
        }
        align(instances);
        return true;
    }

    /// Steps one instance through `step_fn(params)`; a member advances by the group's phase
    /// rate times its own time range, so that the whole group keeps one phase (the scheduling
    /// policy still decides wraps, bounces, completion and triggers).
    template <class Instance, class StepFn>
    auto step(Instance& inst, StepFn&& step_fn) {
        if (!inst.sync_member) return step_fn(inst.params);
        auto& p = inst.params;
        const group_state& g = groups_[inst.sync_slot];
        const float own_speed = p.speed;
        const bool own_up = own_speed > 0.0f;
        const double range = static_cast<double>(p.time_max()) - static_cast<double>(p.time_min());
        p.speed = static_cast<float>(g.phase_rate * range);
        // The ping-pong direction flag is relative to the sign of speed: keep the direction
        // of travel while the sign is borrowed from the leader.
        const bool group_up = p.speed > 0.0f;
        if (group_up != own_up && p.speed != 0.0f) p.ping_pong_reversed = !p.ping_pong_reversed;
        auto result = step_fn(p);
        if (group_up != own_up && p.speed != 0.0f) p.ping_pong_reversed = !p.ping_pong_reversed;
        p.speed = own_speed;
        return result;
    }

    /// Puts every follower at its leader's position: between the same pair of sync markers
    /// when both have it, else at the same normalised phase.
    template <class Instances>
    void align(Instances& instances) const {
        for (std::size_t i = 0; i < instances.size(); ++i) {
            auto& inst = instances[i];
            if (!inst.sync_member) continue;
            const std::size_t leader = groups_[inst.sync_slot].leader;
            if (leader != i) follow(instances[leader].params, inst.params);
        }
    }

private:
    struct group_state {
        name_hash key = 0;
        std::size_t leader = npos;
        float leader_weight = 0.0f;
        bool pinned = false;
        double weighted_duration = 0.0, weight_sum = 0.0;
        double phase_rate = 0.0;  ///< signed phase per second
    };

    std::uint32_t slot_of(name_hash key) {
        for (std::size_t k = 0; k < groups_.size(); ++k)
            if (groups_[k].key == key) return static_cast<std::uint32_t>(k);
        groups_.push_back(group_state{key});  // capacity reserved in begin()
        return static_cast<std::uint32_t>(groups_.size() - 1);
    }

    bool is_pinned(name_hash key, const void* animation, std::size_t instance_index) const noexcept {
        for (const pin& p : pins_)
            if (p.group == key && p.animation == animation && p.instance_index == instance_index) return true;
        return false;
    }

    /// A pin whose instance left the group or was removed is forgotten (docs/sync.md): the
    /// group falls back to the highest weight, and a later instance that happens to get the
    /// same identity does not inherit the pin.
    void drop_stale_pins() noexcept {
        std::erase_if(pins_, [this](const pin& p) {
            for (const group_state& g : groups_)
                if (g.key == p.group) return !g.pinned;
            return true;
        });
    }

    /// Whether the markers of a time range are read cyclically (looped, not ping-pong).
    template <class Params>
    static bool cyclic(const Params& p) noexcept {
        return p.looped && !p.ping_pong;
    }

    template <class Params>
    static void follow(const Params& leader, Params& follower) {
        const double lmin = static_cast<double>(leader.time_min()),
                     lrange = static_cast<double>(leader.time_max()) - lmin;
        const double fmin = static_cast<double>(follower.time_min()),
                     frange = static_cast<double>(follower.time_max()) - fmin;
        if (lrange <= 1e-6) return;  // the leader has no phase
        // A follower that does not loop stays at the end it reached, rather than following a
        // looping leader back to the start (docs/sync.md, "Rules").
        const bool forward = leader.speed >= 0.0f;
        if (!follower.looped &&
            follower.get_time_precise() == static_cast<double>(forward ? follower.time_max() : follower.time_min()))
            return;
        double target = 0.0;
        if (!by_markers(leader, follower, target))
            target = fmin + std::clamp((leader.get_time_precise() - lmin) / lrange, 0.0, 1.0) * frange;
        follower.set_time_precise(target);
        if (leader.ping_pong && follower.ping_pong) {
            // Same direction of travel as the leader, relative to the follower's own speed sign.
            const bool leader_up = (leader.speed > 0.0f) != leader.ping_pong_reversed;
            follower.ping_pong_reversed = leader_up != (follower.speed > 0.0f);
        }
    }

    /// The leader's position as (previous marker, fraction to the next); the follower goes to
    /// the first of its marker pairs with the same two names at the same fraction. False when
    /// either has no such pair (then phase is used).
    template <class Params>
    static bool by_markers(const Params& leader, const Params& follower, double& target) {
        if constexpr (!requires { leader.animation()->sync_markers(); }) {
            return false;
        } else {
            const auto lm = leader.animation()->sync_markers();
            const auto fm = follower.animation()->sync_markers();
            if (lm.empty() || fm.empty()) return false;
            const double t = leader.get_time_precise();
            const double lrange = static_cast<double>(leader.time_max()) - static_cast<double>(leader.time_min());
            auto after = static_cast<std::size_t>(
                std::upper_bound(lm.begin(), lm.end(), t,
                                 [](double x, const sync_marker& m) { return x < static_cast<double>(m.time); }) -
                lm.begin());
            std::size_t a = 0, b = 0;
            double ta = 0.0, tb = 0.0;
            if (after == 0 || after == lm.size()) {
                if (!cyclic(leader)) return false;  // before the first or after the last marker
                a = lm.size() - 1;
                b = 0;
                ta = static_cast<double>(lm[a].time);
                tb = static_cast<double>(lm[b].time) + lrange;
                if (after == 0) ta -= lrange, tb -= lrange;
            } else {
                a = after - 1;
                b = after;
                ta = static_cast<double>(lm[a].time);
                tb = static_cast<double>(lm[b].time);
            }
            if (tb - ta <= 0.0) return false;
            const double fraction = (t - ta) / (tb - ta);
            const double frange = static_cast<double>(follower.time_max()) - static_cast<double>(follower.time_min());
            for (std::size_t j = 0; j < fm.size(); ++j) {
                if (fm[j].hash != lm[a].hash) continue;
                double fa = static_cast<double>(fm[j].time), fb = 0.0;
                if (j + 1 < fm.size()) {
                    if (fm[j + 1].hash != lm[b].hash) continue;
                    fb = static_cast<double>(fm[j + 1].time);
                } else {
                    if (!cyclic(follower) || fm[0].hash != lm[b].hash) continue;
                    fb = static_cast<double>(fm[0].time) + frange;
                }
                if (fb - fa <= 0.0) continue;
                double at = fa + fraction * (fb - fa);
                if (at > static_cast<double>(follower.time_max())) at -= frange;  // wrapped past the seam
                target = at;
                return true;
            }
            return false;
        }
    }

    std::vector<group_state> groups_;  ///< rebuilt each update within reserved capacity
    std::vector<pin> pins_;
};

}  // namespace anim::detail
