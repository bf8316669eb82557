// SPDX-License-Identifier: MIT
#pragma once
// Key reduction at build time: removes the keys of linear channels that the kept neighbours
// reproduce within a tolerance measured as position error in model space, for the joint and
// every point within a radius of it and of its descendants (docs/compact_clips.md, "Key
// reduction").

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/resource/animation.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/transform_track.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <deque>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim {

struct key_reduction_settings {
    /// Largest position error allowed anywhere on the character, in scene units (1 mm when
    /// the scene is in metres).
    float tolerance = 0.001f;
    /// How far from a joint its skin reaches: a leaf's rotation error moves points at this
    /// distance (ozz's optimiser calls it the joint's distance).
    float joint_radius = 0.1f;
    /// A kept key is never further than this many keys from the previous kept one: bounds
    /// the build cost at O(keys * max_span) for very long linear runs.
    std::size_t max_span = 512;
};

/// Keys of one track before and after, per channel (position, rotation, scale).
struct key_reduction_track {
    std::string name;
    std::array<std::size_t, 3> keys_before{};
    std::array<std::size_t, 3> keys_after{};
    /// The skeleton had no joint of this name: reduced as a leaf at the root (no
    /// descendants), which may understate the error of joints bound below it.
    bool unmatched = false;
};

struct key_reduction_report {
    std::vector<key_reduction_track> tracks;
    std::size_t keys_before = 0;
    std::size_t keys_after = 0;
    /// Animated joints on the longest chain: the tolerance is split evenly among them.
    std::size_t chain_length = 0;
};

namespace detail {

/// Angle between two rotations, in radians (0..pi).
inline float rotation_angle(const glm::quat& a, const glm::quat& b) noexcept {
    const float d = std::min(1.0f, std::abs(glm::dot(glm::normalize(a), glm::normalize(b))));
    return 2.0f * std::acos(d);
}

inline float max_abs_component(const glm::vec3& v) noexcept {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

/// What the model-space bound needs to know of the skeleton a clip plays on
/// (docs/compact_clips.md, "The error it bounds"): which joint each track drives, each
/// joint's reach, largest scale, magnification by its ancestors, and the longest chain of
/// animated joints.
struct joint_reach {
    std::vector<std::size_t> parents;
    std::vector<std::size_t> joint_of_track;  ///< npos: the track matches no joint
    std::vector<std::size_t> track_of_joint;  ///< npos: the joint has no track
    std::vector<float> reach, scale, magnification;
    std::vector<std::size_t> depth;  ///< animated joints from the root down to this one
    std::size_t chain = 0;
};

/// measure_reach once the joints' records are read: `parents` and `rests` are moved from.
ANIM_COMPILED_INLINE status measure_reach_of(const std::deque<transform_track>& tracks,
                                             std::span<const std::string_view> names, std::vector<std::size_t>& parents,
                                             std::vector<transform>& rests, float joint_radius,
                                             joint_reach& result_out);

/// The channels of one track reduced into `out` (reduce_keys, below); `entry` counts the keys.
ANIM_COMPILED_INLINE status reduce_track(const transform_track& track, transform_track& out, float budget,
                                         float own_reach, float own_scale, const key_reduction_settings& settings,
                                         key_reduction_track& entry);

template <class ValueTypes, class Joints>
status measure_reach(const basic_animation<ValueTypes>& clip, const Joints& joints, float joint_radius,
                     joint_reach& result_out) {
    const std::size_t count = static_cast<std::size_t>(std::size(joints));
    std::vector<std::string_view> names;
    std::vector<std::size_t> parents;
    std::vector<transform> rests;
    names.reserve(count);
    parents.reserve(count);
    rests.reserve(count);
    for (const auto& j : joints) {
        const std::size_t i = names.size();
        if (j.parent != npos && j.parent >= i)
            return status{errc::invalid_argument, "joint " + std::to_string(i) + " ('" + std::string(j.name) +
                                                      "') has a parent that is not an earlier joint"};
        names.emplace_back(j.name);
        parents.push_back(j.parent);
        rests.push_back(j.rest);
    }

    return measure_reach_of(clip.transform_tracks(), names, parents, rests, joint_radius, result_out);
}

}  // namespace detail

/// Reduces the keys of `clip` in place. `joints` is the skeleton the clip plays on: a range of
/// records with `name`, `parent` (index of an earlier record, or anim::npos) and `rest`
/// (anim::transform), such as io::file_skeleton::nodes. Only channels with linear
/// interpolation and no tangents lose keys (step channels lose repeated values; cubic and
/// spline channels are kept as they are). On an error nothing changes.
template <class ValueTypes, class Joints>
result<key_reduction_report> reduce_keys(basic_animation<ValueTypes>& clip, const Joints& joints,
                                         const key_reduction_settings& settings = {}) {
    const auto bad = [](std::string what) { return status{errc::invalid_argument, "reduce_keys: " + std::move(what)}; };
    if (!(settings.tolerance > 0.0f) || !std::isfinite(settings.tolerance))
        return bad("tolerance must be finite and positive");
    if (!(settings.joint_radius >= 0.0f) || !std::isfinite(settings.joint_radius))
        return bad("joint radius must be finite and not negative");
    if (settings.max_span < 1) return bad("max span must be at least 1");

    detail::joint_reach skeleton;
    if (status s = detail::measure_reach(clip, joints, settings.joint_radius, skeleton); !s) return bad(s.message());
    const auto& tracks = clip.transform_tracks();
    const std::vector<std::size_t>& joint_of_track = skeleton.joint_of_track;
    const std::vector<float>& reach = skeleton.reach;
    const std::vector<float>& scale = skeleton.scale;
    const std::vector<float>& magnification = skeleton.magnification;
    const std::size_t chain = skeleton.chain;
    const float share = settings.tolerance / static_cast<float>(std::max<std::size_t>(chain, 1));

    key_reduction_report report;
    report.chain_length = chain;
    basic_animation<ValueTypes> reduced = clip;  // on an error the clip stays as it was
    for (std::size_t t = 0; t < tracks.size(); ++t) {
        const transform_track& track = tracks[t];
        const std::size_t j = joint_of_track[t];
        key_reduction_track entry;
        entry.name = track.name();
        entry.unmatched = j == npos;
        // The error budget of this joint, and its distances (see above).
        const float budget = share / (j == npos ? 1.0f : std::max(magnification[j], 1e-30f));
        const float own_reach = j == npos ? settings.joint_radius : reach[j];
        const float own_scale = j == npos ? 1.0f : scale[j];
        transform_track& out = reduced.add_transform_track(track.name());
        if (status s = detail::reduce_track(track, out, budget, own_reach, own_scale, settings, entry); !s)
            return bad("track '" + track.name() + "': " + s.message());
        for (std::size_t k = 0; k < 3; ++k) {
            report.keys_before += entry.keys_before[k];
            report.keys_after += entry.keys_after[k];
        }
        report.tracks.push_back(std::move(entry));
    }
    clip = std::move(reduced);
    return report;
}

}  // namespace anim

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::detail {

/// Whether the linear channel `values` (on `times`) between keys a and b is reproduced by
/// interpolating them, within `error(value, reproduced) <= 1`: every key in between and the
/// half-way points between neighbouring keys (between two original keys the original is
/// itself interpolated). keep_linear_keys' test, and compact_build's for shared frames.
template <class T, class Interpolate, class Error>
bool segment_reproduces(std::span<const float> times, std::span<const T> values, std::size_t a, std::size_t b,
                        Interpolate interpolate, Error error) {
    const float span = times[b] - times[a];
    for (std::size_t k = a; k < b; ++k) {
        if (k > a) {
            const float f = span > 0.0f ? (times[k] - times[a]) / span : 0.0f;
            if (error(values[k], interpolate(values[a], values[b], f)) > 1.0f) return false;
        }
        const float mid = 0.5f * (times[k] + times[k + 1]);
        const T original = interpolate(values[k], values[k + 1], 0.5f);
        const float f = span > 0.0f ? (mid - times[a]) / span : 0.0f;
        if (error(original, interpolate(values[a], values[b], f)) > 1.0f) return false;
    }
    return true;
}

/// Indices of the keys to keep on one linear channel: greedy, from each kept key extend as
/// far as the straight (or slerped) line to a later key reproduces every key in between,
/// and the half-way points between them, within `error(value, reproduced) <= 1`.
template <class T, class Interpolate, class Error>
std::vector<std::size_t> keep_linear_keys(std::span<const float> times, std::span<const T> values, std::size_t max_span,
                                          Interpolate interpolate, Error error) {
    const std::size_t n = times.size();
    std::vector<std::size_t> kept;
    if (n == 0) return kept;
    // A channel whose every key matches the first needs only that one.
    bool constant = true;
    for (std::size_t k = 1; k < n && constant; ++k) constant = error(values[k], values[0]) <= 1.0f;
    kept.push_back(0);
    if (constant || n == 1) return kept;
    const auto reproduces = [&](std::size_t a, std::size_t b) {
        return segment_reproduces<T>(times, values, a, b, interpolate, error);
    };
    std::size_t a = 0;
    while (a + 1 < n) {
        std::size_t b = a + 1;
        while (b + 1 < n && b + 1 - a <= max_span && reproduces(a, b + 1)) ++b;
        kept.push_back(b);
        a = b;
    }
    return kept;
}

/// Step channels: a key equal to the one before it changes nothing.
template <class T>
std::vector<std::size_t> keep_step_keys(std::span<const T> values) {
    std::vector<std::size_t> kept;
    for (std::size_t k = 0; k < values.size(); ++k)
        if (k == 0 || !(values[k] == values[k - 1])) kept.push_back(k);
    return kept;
}

template <class T>
std::vector<T> pick(std::span<const T> all, const std::vector<std::size_t>& kept) {
    std::vector<T> out;
    out.reserve(kept.size());
    for (std::size_t i : kept) out.push_back(all[i]);
    return out;
}

ANIM_COMPILED_INLINE status measure_reach_of(const std::deque<transform_track>& tracks,
                                             std::span<const std::string_view> names, std::vector<std::size_t>& parents,
                                             std::vector<transform>& rests, float joint_radius,
                                             joint_reach& result_out) {
    const std::size_t count = names.size();
    // Which track drives which joint (first joint of the name, as binding does).
    std::vector<std::size_t> joint_of_track(tracks.size(), npos);
    std::vector<std::size_t> track_of_joint(count, npos);
    for (std::size_t t = 0; t < tracks.size(); ++t)
        for (std::size_t j = 0; j < count; ++j)
            if (track_of_joint[j] == npos && names[j] == tracks[t].name()) {
                joint_of_track[t] = j;
                track_of_joint[j] = t;
                break;
            }

    // Per joint: longest translation and largest scale over the rest pose and the keys.
    std::vector<float> length(count), scale(count);
    for (std::size_t j = 0; j < count; ++j) {
        length[j] = glm::length(rests[j].position);
        scale[j] = detail::max_abs_component(rests[j].scale);
        if (const std::size_t t = track_of_joint[j]; t != npos) {
            for (const glm::vec3& p : tracks[t].positions()) length[j] = std::max(length[j], glm::length(p));
            for (const glm::vec3& s : tracks[t].scales()) scale[j] = std::max(scale[j], detail::max_abs_component(s));
        }
    }
    // Reach: how far from a joint (in its own space, before its scale) the points it moves
    // can be; children come after parents, so one backward pass suffices.
    std::vector<float> reach(count, joint_radius);
    for (std::size_t j = count; j-- > 0;)
        if (parents[j] != npos) reach[parents[j]] = std::max(reach[parents[j]], length[j] + scale[j] * reach[j]);
    // Magnification by the ancestors' scales, and animated joints along the chains.
    const auto animated = [&](std::size_t j) {
        const std::size_t t = track_of_joint[j];
        if (t == npos) return false;
        for (channel c : {channel::position, channel::rotation, channel::scale})
            if (tracks[t].size(c) > 1) return true;
        return false;
    };
    std::vector<float> magnification(count, 1.0f);
    std::vector<std::size_t> depth(count, 0);
    std::size_t chain = 0;
    for (std::size_t j = 0; j < count; ++j) {
        const std::size_t p = parents[j];
        magnification[j] = p == npos ? 1.0f : magnification[p] * scale[p];
        depth[j] = (p == npos ? 0 : depth[p]) + (animated(j) ? 1 : 0);
        chain = std::max(chain, depth[j]);
    }
    for (std::size_t t = 0; t < tracks.size(); ++t)
        if (joint_of_track[t] == npos) chain = std::max<std::size_t>(chain, 1);

    result_out.parents = std::move(parents);
    result_out.joint_of_track = std::move(joint_of_track);
    result_out.track_of_joint = std::move(track_of_joint);
    result_out.reach = std::move(reach);
    result_out.scale = std::move(scale);
    result_out.magnification = std::move(magnification);
    result_out.depth = std::move(depth);
    result_out.chain = chain;
    return {};
}

ANIM_COMPILED_INLINE status reduce_track(const transform_track& track, transform_track& out, float budget,
                                         float own_reach, float own_scale, const key_reduction_settings& settings,
                                         key_reduction_track& entry) {
    for (channel c : {channel::position, channel::rotation, channel::scale}) {
        const std::size_t slot = c == channel::position ? 0 : c == channel::rotation ? 1 : 2;
        entry.keys_before[slot] = entry.keys_after[slot] = track.size(c);
        if (track.size(c) < 2 || track.has_tangents(c)) continue;
        const interpolation mode = track.mode(c);
        if (mode != interpolation::linear && mode != interpolation::step) continue;
        const std::span<const float> times = track.times(c);
        status s;
        if (c == channel::rotation) {
            const auto values = track.rotations();
            std::vector<std::size_t> kept;
            if (mode == interpolation::step) {
                kept = detail::keep_step_keys(values);
            } else {
                // Moves points at own_reach (times the joint's scale) by angle * distance.
                const float allowed = budget / std::max(own_reach * own_scale, 1e-30f);
                kept = detail::keep_linear_keys<glm::quat>(
                    times, values, settings.max_span,
                    [](const glm::quat& a, const glm::quat& b, float f) { return fast_slerp(a, b, f); },
                    [allowed](const glm::quat& a, const glm::quat& b) {
                        return detail::rotation_angle(a, b) / allowed;
                    });
            }
            entry.keys_after[slot] = kept.size();
            if (kept.size() != values.size())
                s = out.set_rotation_keys(detail::pick(times, kept), detail::pick(values, kept));
        } else {
            const auto values = c == channel::position ? track.positions() : track.scales();
            // A position error moves everything below by itself; a scale error moves
            // points at own_reach by its largest component times the distance.
            const float allowed = c == channel::position ? budget : budget / std::max(own_reach, 1e-30f);
            std::vector<std::size_t> kept;
            if (mode == interpolation::step)
                kept = detail::keep_step_keys(values);
            else
                kept = detail::keep_linear_keys<glm::vec3>(
                    times, values, settings.max_span,
                    [](const glm::vec3& a, const glm::vec3& b, float f) { return a + (b - a) * f; },
                    [allowed, c](const glm::vec3& a, const glm::vec3& b) {
                        return (c == channel::position ? glm::length(a - b) : detail::max_abs_component(a - b)) /
                               allowed;
                    });
            entry.keys_after[slot] = kept.size();
            if (kept.size() != values.size()) {
                const auto picked_times = detail::pick(times, kept);
                const auto picked_values = detail::pick(values, kept);
                s = c == channel::position ? out.set_position_keys(picked_times, picked_values)
                                           : out.set_scale_keys(picked_times, picked_values);
            }
        }
        if (!s) return s;
    }
    return {};
}

}  // namespace anim::detail
#endif
