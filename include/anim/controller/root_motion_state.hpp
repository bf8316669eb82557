// SPDX-License-Identifier: MIT
#pragma once
// The controller's side of root motion: per instance, the root track found at bind time and
// the delta of its last step (across loop wraps); per controller, the settings and the
// blended delta of the last update (docs/root_motion.md).

#include <anim/controller/compact_sampling.hpp>
#include <anim/controller/target_handle.hpp>
#include <anim/core/hash.hpp>
#include <anim/core/math.hpp>
#include <anim/parameters/blend_mode.hpp>
#include <anim/policies/channel_tag.hpp>
#include <anim/policies/root_motion.hpp>
#include <anim/policies/scheduling.hpp>
#include <anim/resource/transform_track.hpp>

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace anim::detail {

/// The bundle's root-motion policy; bundles written before it existed get the stock one.
template <class Policies>
struct root_motion_policy_of {
    using type = default_root_motion;
};
template <class Policies>
requires requires { typename Policies::root_motion; }
struct root_motion_policy_of<Policies> {
    using type = typename Policies::root_motion;
};
template <class Policies>
using root_motion_policy_t = typename root_motion_policy_of<Policies>::type;

/// One instance's root track and last delta. `generation` says for which settings the track
/// was looked up (0: never), `track_count` for which length of the animation's track list: a
/// track added later may be the root, so the lookup runs again then — never per frame.
struct root_motion_cache {
    const transform_track* track = nullptr;
    std::uint32_t track_index = 0;
    std::uint64_t generation = 0;
    std::size_t track_count = 0;
    root_motion_delta delta;
    bool translates = false;  ///< the delta's translation takes part in blending
    bool rotates = false;     ///< the delta's rotation takes part in blending
    /// The extracted sample at the end of the last step, which is where the next one starts
    /// unless the time, the track, the length or the loop flag changed in between: one sample
    /// per step instead of two, with a hint that makes forward playback O(1).
    transform_hint hint;
    bool has_sample = false;
    bool sampled_looped = false;
    float sampled_at = 0.0f, sampled_length = 0.0f;
    std::uint64_t sampled_revision = 0;
    root_motion_delta sampled;
    /// A sync member's scheduled step, kept until the group is aligned (docs/root_motion.md,
    /// "Sync groups").
    time_step pending;
};

/// A sync member's step as the pose plays it: the scheduled step `ts` ends where align() put
/// the instance (docs/root_motion.md, "Sync groups"). Align moves are taken as the shorter way
/// round a cyclic loop, so one that carries the time across the seam adds or removes a wrap.
/// Ping-pong and non-looped motion is sample(to) - sample(from) whatever the path, so only
/// `to` changes there.
template <class Params>
time_step aligned_step(const Params& p, time_step ts) noexcept {
    const double now = p.get_time_precise();
    const double shift = now - static_cast<double>(ts.to);
    ts.to = static_cast<float>(now);
    if (shift == 0.0) return ts;
    ts.moved = true;
    const double range = static_cast<double>(p.time_max()) - static_cast<double>(p.time_min());
    if (!p.looped || p.ping_pong || !(range > 0.0)) return ts;
    auto wraps = static_cast<long long>(ts.wrapped ? std::max<std::uint64_t>(ts.wraps, 1) : 0);
    if (shift > 0.5 * range)
        wraps += ts.forward ? -1 : 1;  // pulled back across the seam
    else if (shift < -0.5 * range)
        wraps += ts.forward ? 1 : -1;  // pushed on across the seam
    if (wraps < 0) {                   // a tiny step pulled back across the seam: it travelled backwards
        ts.forward = !ts.forward;
        wraps = 1;
    }
    ts.wraps = static_cast<std::uint64_t>(wraps);
    ts.wrapped = wraps > 0;
    return ts;
}

/// Counts wraps for scheduling policies that only say whether a step wrapped.
inline std::uint64_t wraps_of(const time_step& step) noexcept {
    return step.wrapped ? std::max<std::uint64_t>(step.wraps, 1) : 0;
}

/// `d` repeated `k` times, by squaring: O(log k) for the huge steps the scheduler allows.
inline root_motion_delta repeat(root_motion_delta d, std::uint64_t k) noexcept {
    root_motion_delta result;
    while (k != 0) {
        if (k & 1u) result = result.then(d);
        k >>= 1;
        if (k != 0) d = d.then(d);
    }
    return result;
}

/// The settings and the blended delta of one controller.
template <class Policies>
class root_motion_state {
public:
    using policy = root_motion_policy_t<Policies>;
    using blending = typename Policies::blending;
    static_assert(
        requires(const transform& t, transform& m, const root_motion_settings& s) {
            { policy::extract(t, s) } -> std::convertible_to<root_motion_delta>;
            policy::keep_in_place(m, s);
        },
        "anim: root motion policy needs 'static root_motion_delta extract(const transform&, const "
        "root_motion_settings&)' and 'static void keep_in_place(transform&, const root_motion_settings&)'");

    bool enabled() const noexcept { return enabled_; }
    const root_motion_settings& settings() const noexcept { return settings_; }
    const root_motion_delta& delta() const noexcept { return delta_; }

    /// `s` was validated by the controller (its up axis is normalised).
    void set(root_motion_settings s) {
        settings_ = std::move(s);
        hash_ = hash_name(settings_.bone);
        enabled_ = true;
        ++generation_;
        delta_ = {};
    }
    void clear() noexcept {
        enabled_ = false;
        ++generation_;
        delta_ = {};
    }

    /// Looks the root track up when the settings or the animation's track list changed.
    template <class Instance>
    void resolve(Instance& inst) const {
        auto& c = inst.root_motion;
        const auto& tracks = inst.params.animation()->transform_tracks();
        if (c.generation == generation_ && c.track_count == tracks.size()) return;
        c.generation = generation_;
        c.track_count = tracks.size();
        c.has_sample = false;
        c.track = inst.params.animation()->find_transform_track(hash_);
        c.track_index = 0;
        if (c.track == nullptr) return;
        std::uint32_t j = 0;
        for (const auto& t : tracks) {
            if (&t == c.track) break;
            ++j;
        }
        c.track_index = j;
    }

    /// The instance's motion over `step`: from the sample at the step's start to the one at its
    /// end, through the loop seam as often as the step crossed it (docs/root_motion.md, "Loops").
    template <class Instance>
    void step(Instance& inst, const time_step& ts) const {
        auto& c = inst.root_motion;
        resolve(inst);
        c.delta = {};
        c.translates = c.rotates = false;
        if (c.track == nullptr) return;
        const transform_track& track = *c.track;
        const channel keyed = track.keyed_channels();
        c.translates =
            has_channel(keyed, channel::position) && has_mode(settings_.mode, root_motion_mode::full_translation);
        c.rotates = has_channel(keyed, channel::rotation) &&
                    has_mode(settings_.mode, root_motion_mode::yaw | root_motion_mode::full_rotation);
        // An instance whose time stands still still blends, with no motion, as it still poses.
        if (!ts.moved || (!c.translates && !c.rotates)) return;
        const auto& p = inst.params;
        const float length = p.animation()->length();
        const bool looped = p.looped;
        // A clip with a compact form moves the root as its pose does (docs/compact_clips.md).
        const compact_animation* form = compact_of(inst);
        const auto sample = [&](float t, transform_hint& hint) {
            transform local;
            if (!(form && sample_compact_track(inst.compact, *form, c.track_index, t, looped, local)))
                track.sample(t, length, looped, hint, local, channel::position | channel::rotation);
            return policy::extract(local, settings_);
        };
        const auto at = [&](float t) {
            transform_hint hint;
            return sample(t, hint);
        };
        // Motion from frame a to frame b, in a's frame.
        const auto between = [](const root_motion_delta& a, const root_motion_delta& b) {
            const glm::quat back = glm::conjugate(a.rotation);
            return root_motion_delta{back * (b.translation - a.translation), glm::normalize(back * b.rotation)};
        };
        const std::uint64_t revision = track.revision();
        const bool reuse = c.has_sample && c.sampled_at == ts.from && c.sampled_revision == revision &&
                           c.sampled_length == length && c.sampled_looped == looped;
        const root_motion_delta from = reuse ? c.sampled : sample(ts.from, c.hint);
        const root_motion_delta to = sample(ts.to, c.hint);
        c.has_sample = true;
        c.sampled = to;
        c.sampled_at = ts.to;
        c.sampled_revision = revision;
        c.sampled_length = length;
        c.sampled_looped = looped;
        const std::uint64_t wraps = looped ? wraps_of(ts) : 0;
        if (wraps == 0) {
            c.delta = between(from, to);
            return;
        }
        // Forward: from -> max, (wraps - 1) whole cycles min -> max, min -> to; backward the
        // mirror. The seam itself is a jump of the clip, not motion.
        const root_motion_delta lo = at(p.time_min()), hi = at(p.time_max());
        const root_motion_delta& leave = ts.forward ? hi : lo;
        const root_motion_delta& enter = ts.forward ? lo : hi;
        c.delta = between(from, leave).then(repeat(between(enter, leave), wraps - 1)).then(between(enter, to));
    }

    /// Blends the instances' deltas in application order as the pose blends the root's
    /// channels: lerp instances move toward their delta by their weight (the first one sets
    /// it), additive ones add theirs on top of what is there (docs/root_motion.md, "Blending").
    template <class Instances, class Order>
    void blend(const Instances& instances, const Order& order) {
        delta_ = {};
        bool moved = false, turned = false;
        const glm::vec3 no_translation(0.0f);
        const glm::quat no_rotation(1.0f, 0.0f, 0.0f, 0.0f);
        for (const std::size_t i : order) {
            const auto& inst = instances[i];
            const auto& c = inst.root_motion;
            if (c.track == nullptr || c.generation != generation_) continue;
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f)) continue;
            const bool additive = inst.params.blend_mode == blend_mode::additive;
            const float wp = c.translates ? w * c.track->weight(channel::position) : 0.0f;
            const float wr = c.rotates ? w * c.track->weight(channel::rotation) : 0.0f;
            if (wp > 0.0f) {
                if (additive) {
                    if (moved)
                        blending::add(delta_.translation, c.delta.translation, no_translation, wp, position_tag{});
                } else if (!moved) {
                    delta_.translation = c.delta.translation;
                    moved = true;
                } else {
                    blending::lerp(delta_.translation, c.delta.translation, wp, false, position_tag{});
                }
            }
            if (wr > 0.0f) {
                if (additive) {
                    if (turned) blending::add(delta_.rotation, c.delta.rotation, no_rotation, wr, rotation_tag{});
                } else if (!turned) {
                    delta_.rotation = c.delta.rotation;
                    turned = true;
                } else {
                    blending::lerp(delta_.rotation, c.delta.rotation, wr, false, rotation_tag{});
                }
            }
        }
        // The final guard of the pose, for the same reason: huge keys may overflow.
        if (!is_finite(delta_.translation)) delta_.translation = no_translation;
        if (!is_finite(delta_.rotation) || !(glm::dot(delta_.rotation, delta_.rotation) > 1e-12f))
            delta_.rotation = no_rotation;
        else
            delta_.rotation = glm::normalize(delta_.rotation);
    }

    /// The target of the root track of the first instance in application order that writes
    /// the root this frame; none if no instance does.
    template <class Instances, class Order>
    target_handle root_target(Instances& instances, const Order& order) const {
        for (const std::size_t i : order) {
            if (i >= instances.size()) continue;
            auto& inst = instances[i];
            if (!inst.is_bound() || !(inst.params.weight > 0.0f)) continue;
            resolve(inst);
            const auto& c = inst.root_motion;
            if (c.track != nullptr && c.track_index < inst.transform_targets.size()) {
                const target_handle t = inst.transform_targets[c.track_index];
                if (t.kind == target_kind::node || t.kind == target_kind::bone) return t;
            }
        }
        return {};
    }

private:
    root_motion_settings settings_;
    name_hash hash_ = 0;
    bool enabled_ = false;
    std::uint64_t generation_ = 1;
    root_motion_delta delta_;
};

}  // namespace anim::detail
