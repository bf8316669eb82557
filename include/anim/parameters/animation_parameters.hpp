// SPDX-License-Identifier: MIT
#pragma once
// How one instance of an animation plays (docs/parameters.md). Plain data with chainable builders; the
// controller validates it when it is added or updated.

#include <anim/core/config.hpp>
#include <anim/core/hash.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/blend_mode.hpp>
#include <anim/parameters/bone_mask.hpp>
#include <anim/resource/animation.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <iosfwd>
#include <string>
#include <string_view>

namespace anim {

template <class Animation>
class basic_animation_parameters {
public:
    using animation_type = Animation;
    using animation_ptr = std::shared_ptr<const Animation>;

    basic_animation_parameters() = default;
    /// Plays `animation` with the defaults of docs/parameters.md; the time range is [0, length].
    explicit basic_animation_parameters(animation_ptr animation)
        : animation_(std::move(animation)),
          animation_name_hash_(animation_ ? animation_->hash() : hash_name("")),
          time_max_(animation_ ? animation_->length() : 0.0f) {}

    const animation_ptr& animation() const noexcept { return animation_; }
    name_hash animation_name_hash() const noexcept { return animation_name_hash_; }

    // --- fields (docs/parameters.md; defaults in the initialisers) ----------------------------------
    std::size_t instance_index = 0;  ///< assigned by the controller
    bool looped = false;
    bool remove_on_completion = true;
    unsigned layer = 0;
    anim::blend_mode blend_mode = anim::blend_mode::lerp;
    std::string start_bone;
    float auto_fade_out_time = 0.0f;
    float speed = 1.0f;
    bool remove_on_zero_weight = true;
    float weight = 1.0f;
    float target_weight = 1.0f;
    float target_weight_delay = 0.0f;
    /// Per-bone weights on top of `weight`, shared and compared by content; none by default
    /// (docs/masks.md).
    bone_mask_ref mask;
    // --- synchronised playback (docs/sync.md) ---------------------------------------------------
    /// When looped, bounce at the ends instead of wrapping (docs/sync.md, "Ping-pong").
    bool ping_pong = false;
    /// Ping-pong direction state: true while travelling against the sign of `speed`. Flipped
    /// by the scheduling policy at each bounce; snapshots and replication carry it.
    bool ping_pong_reversed = false;
    /// Name of the sync group this instance follows; empty = not synchronised (docs/sync.md).
    std::string sync_group;

    // --- time, always inside [time_min, time_max] ------------------------------------------
    // Kept in double so that hours of playback in small steps advance exactly; get_time()
    // rounds to float, get_time_precise() is the stored value (docs/controller.md, "Time").
    float get_time() const noexcept { return static_cast<float>(time_); }
    double get_time_precise() const noexcept { return time_; }
    float time_min() const noexcept { return time_min_; }
    float time_max() const noexcept { return time_max_; }

    /// Sets the time clamped into [time_min, time_max]. A non-finite time is kept as given,
    /// not clamped, so that the controller rejects the parameters (validate() names it).
    basic_animation_parameters& set_time(float t) noexcept { return set_time_precise(static_cast<double>(t)); }
    /// Same, keeping double precision (what the scheduling policy and snapshots use).
    basic_animation_parameters& set_time_precise(double t) noexcept {
        const bool clamp = std::isfinite(t) && time_min_ <= time_max_;  // else validate() rejects
        time_ = clamp ? std::clamp(t, static_cast<double>(time_min_), static_cast<double>(time_max_)) : t;
        return *this;
    }
    /// Sets the range and clamps the time into it. A range the animation cannot play (not
    /// within [0, length], min > max, not finite) is kept as given and the time is left
    /// alone, so that the call that later receives the parameters rejects them, naming itself
    /// (docs/parameters.md, "Validation"); builders cannot fail.
    basic_animation_parameters& set_time_range(float min, float max) noexcept {
        time_min_ = min;
        time_max_ = max;
        if (min <= max) return set_time_precise(time_);  // false for NaN too: clamp needs order
        return *this;
    }

    // --- chainable builders (docs/parameters.md, "Builders") ----------------------------------------------------
    basic_animation_parameters& set_looped(bool value = true) noexcept { return looped = value, *this; }
    basic_animation_parameters& set_layer(unsigned value) noexcept { return layer = value, *this; }
    basic_animation_parameters& set_additive(bool value = true) noexcept {
        return blend_mode = value ? anim::blend_mode::additive : anim::blend_mode::lerp, *this;
    }
    /// Sets both the weight and the target weight.
    basic_animation_parameters& set_weight(float value) noexcept {
        weight = target_weight = value;
        return *this;
    }
    basic_animation_parameters& set_speed(float value) noexcept { return speed = value, *this; }
    basic_animation_parameters& set_start_bone(std::string name) { return start_bone = std::move(name), *this; }
    /// Masks the instance's transform tracks (docs/masks.md); an empty reference clears it.
    basic_animation_parameters& set_mask(bone_mask_ref value) noexcept { return mask = std::move(value), *this; }
    basic_animation_parameters& clear_mask() noexcept { return mask = {}, *this; }
    basic_animation_parameters& set_auto_fade_out(float seconds) noexcept {
        return auto_fade_out_time = seconds, *this;
    }
    basic_animation_parameters& set_keep_on_completion(bool value = true) noexcept {
        return remove_on_completion = !value, *this;
    }
    basic_animation_parameters& set_keep_on_zero_weight(bool value = true) noexcept {
        return remove_on_zero_weight = !value, *this;
    }
    /// Bounce at the ends when looped (docs/sync.md, "Ping-pong"); clears the direction state.
    basic_animation_parameters& set_ping_pong(bool value = true) noexcept {
        ping_pong = value;
        ping_pong_reversed = false;
        return *this;
    }
    basic_animation_parameters& set_sync_group(std::string name) { return sync_group = std::move(name), *this; }

    /// Checks every field; the controller calls it before accepting parameters.
    status validate() const {
        // The message is built only on failure, in one out-of-line join (detail::join_text).
        const std::string_view name = animation_ ? std::string_view(animation_->name()) : std::string_view();
        const auto fail = [name](errc code, std::string_view what, std::string_view more = {},
                                 std::string_view tail = {}) -> status {
            return {code, detail::join_text({"animation parameters of '", name, "': ", what, more, tail})};
        };
        if (!animation_) return fail(errc::invalid_argument, "animation is null");
        if (!std::isfinite(time_)) return fail(errc::non_finite, "time is not finite");
        for (auto [v, field] : {std::pair{time_min_, "time min"},
                                {time_max_, "time max"},
                                {speed, "speed"},
                                {weight, "weight"},
                                {target_weight, "target weight"},
                                {target_weight_delay, "target weight delay"},
                                {auto_fade_out_time, "auto fade-out time"}})
            if (!std::isfinite(v)) return fail(errc::non_finite, field, " is not finite");
        if (time_min_ > time_max_ || time_min_ < 0.0f || time_max_ > animation_->length()) {
            const std::string range =
                detail::join_text({"time range [", std::to_string(time_min_), ", ", std::to_string(time_max_), "] "});
            if (time_min_ > time_max_) return fail(errc::invalid_argument, range, "has its minimum above its maximum");
            return fail(errc::out_of_range, range, "lies outside the animation's [0, ",
                        detail::join_text({std::to_string(animation_->length()), "]"}));
        }
        if (target_weight_delay < 0.0f) return fail(errc::invalid_argument, "target weight delay is negative");
        if (auto_fade_out_time < 0.0f) return fail(errc::invalid_argument, "auto fade-out time is negative");
        if (mask)
            if (auto s = mask->validate(); !s) return fail(s.code(), s.message());
        return {};
    }

    friend bool operator==(const basic_animation_parameters&, const basic_animation_parameters&) = default;

    template <class Char, class Traits>
    friend std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os,
                                                        const basic_animation_parameters& p) {
        os << "{animation=" << (p.animation_ ? "'" + p.animation_->name() + "'" : std::string("null"))
           << " instance_index=" << p.instance_index << " looped=" << p.looped
           << " remove_on_completion=" << p.remove_on_completion << " layer=" << p.layer
           << " blend_mode=" << p.blend_mode << " start_bone='" << p.start_bone << "'"
           << " auto_fade_out_time=" << p.auto_fade_out_time << " time=" << p.time_ << " [" << p.time_min_ << ", "
           << p.time_max_ << "] speed=" << p.speed << " remove_on_zero_weight=" << p.remove_on_zero_weight
           << " weight=" << p.weight << " target_weight=" << p.target_weight
           << " target_weight_delay=" << p.target_weight_delay << " mask=" << p.mask << " ping_pong=" << p.ping_pong
           << " ping_pong_reversed=" << p.ping_pong_reversed << " sync_group='" << p.sync_group << "'}";
        return os;
    }

private:
    template <class, class>
    friend class basic_animation_controller;

    animation_ptr animation_;
    name_hash animation_name_hash_ = hash_name("");
    double time_ = 0.0;
    float time_min_ = 0.0f;
    float time_max_ = 0.0f;
};

using animation_parameters = basic_animation_parameters<animation>;

}  // namespace anim
