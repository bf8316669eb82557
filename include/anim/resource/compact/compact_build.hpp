// SPDX-License-Identifier: MIT
#pragma once
// Building a compact clip from a float clip: key reduction, then quantisation, within one
// model-space error budget (docs/compact_clips.md, "The error budget").

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/resource/animation.hpp>
#include <anim/resource/compact/compact_animation.hpp>
#include <anim/resource/compact/quantize.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/key_reduction.hpp>
#include <anim/resource/transform_plan.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace anim {

struct compact_settings {
    /// Largest position error allowed anywhere on the character, in scene units, for the
    /// reduction and the quantisation together.
    float tolerance = 0.001f;
    /// How far from a joint its skin reaches (as key_reduction_settings::joint_radius).
    float joint_radius = 0.1f;
    /// Key times are stored as frame indices at this rate; every key must lie on its grid.
    float frame_rate = 30.0f;
    /// As key_reduction_settings::max_span.
    std::size_t max_span = 512;
    /// Reduce the linear channels of each four-track block of the sampling plan together, so
    /// that they keep the same frames and share one frame group: one cursor and one key
    /// search per block when played, for somewhat more keys (docs/compact_clips.md, "Block
    /// frames"). The error bound is the same either way.
    bool share_block_frames = true;
};

namespace detail {

/// Range of one vector channel: per component min and max - min over its keys.
inline void compact_range(std::span<const glm::vec3> keys, compact_channel& c) noexcept {
    glm::vec3 lo(0.0f), hi(0.0f);
    if (!keys.empty()) lo = hi = keys[0];
    for (const glm::vec3& v : keys) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
    }
    c.min = lo;
    c.extent = hi - lo;
}

inline std::array<std::uint16_t, 3> compact_encode(const glm::vec3& v, const compact_channel& c) noexcept {
    return {compact::encode_unit(v.x, c.min.x, c.extent.x, compact::vector_code_max),
            compact::encode_unit(v.y, c.min.y, c.extent.y, compact::vector_code_max),
            compact::encode_unit(v.z, c.min.z, c.extent.z, compact::vector_code_max)};
}

inline glm::vec3 compact_decode(const std::array<std::uint16_t, 3>& w, const compact_channel& c) noexcept {
    return {compact::decode_unit(w[0], c.min.x, c.extent.x, compact::vector_code_max),
            compact::decode_unit(w[1], c.min.y, c.extent.y, compact::vector_code_max),
            compact::decode_unit(w[2], c.min.z, c.extent.z, compact::vector_code_max)};
}

/// The settings and the channels make_compact_animation (below) refuses; the message says what and where.
ANIM_COMPILED_INLINE status check_compactable(const std::deque<transform_track>& tracks, float length,
                                              const compact_settings& settings);

/// Each track's ranges into `layout`, and the quantisation's model-space bound; an error if
/// that alone reaches the tolerance.
ANIM_COMPILED_INLINE status measure_quantisation(const std::deque<transform_track>& tracks, const joint_reach& skeleton,
                                                 const compact_settings& settings, std::vector<compact_track>& layout,
                                                 float& quantisation);

/// With settings.share_block_frames: the linear channels of every block of four tracks that
/// the sampling plan makes of `tracks` (resource/transform_plan.hpp: runs of tracks on the
/// same key times) reduced again, together, into `kept` (the tracks as reduce_keys left
/// them): a frame is kept when any of the block's channels needs it, by reduce_keys' own
/// test with each channel's own budget, so the error bound holds as it did. A channel that
/// reduce_keys left with one key (constant within its budget) keeps it. `report`, when
/// given, counts the keys kept.
ANIM_COMPILED_INLINE status share_block_frames(const std::deque<transform_track>& tracks,
                                               std::deque<transform_track>& kept, const joint_reach& skeleton,
                                               float tolerance, const compact_settings& settings,
                                               key_reduction_report* report);

/// The compact form of the reduced tracks `kept`, laid out as `layout` says.
ANIM_COMPILED_INLINE result<compact_animation> assemble_compact(std::string name, float length,
                                                                const std::deque<transform_track>& kept,
                                                                std::vector<compact_track> layout, float quantisation,
                                                                float reduction_tolerance,
                                                                const compact_settings& settings);

}  // namespace detail

/// Builds the compact form of `clip` for the skeleton `joints` (records with `name`, `parent`
/// and `rest`, as reduce_keys takes). The quantisation error of every key is measured first
/// and its model-space bound set aside; the reduction gets the rest of the tolerance. Refused
/// with a status saying what and where: bad settings, an empty clip, cubic or tangent
/// channels, key times off the frame grid or beyond frame 65535, a quantisation error alone
/// above the tolerance. `report`, when given, receives the reduction's report.
template <class ValueTypes, class Joints>
result<compact_animation> make_compact_animation(const basic_animation<ValueTypes>& clip, const Joints& joints,
                                                 const compact_settings& settings = {},
                                                 key_reduction_report* report = nullptr) {
    const auto bad = [&clip](std::string what) {
        return status{errc::invalid_argument, "make_compact_animation('" + clip.name() + "'): " + std::move(what)};
    };
    if (status s = detail::check_compactable(clip.transform_tracks(), clip.length(), settings); !s)
        return bad(s.message());

    detail::joint_reach skeleton;
    if (status s = detail::measure_reach(clip, joints, settings.joint_radius, skeleton); !s) return bad(s.message());

    std::vector<compact_track> layout;
    float quantisation = 0.0f;
    if (status s = detail::measure_quantisation(clip.transform_tracks(), skeleton, settings, layout, quantisation); !s)
        return bad(s.message());

    basic_animation<ValueTypes> reduced = clip;
    key_reduction_settings reduction;
    reduction.tolerance = settings.tolerance - quantisation;
    reduction.joint_radius = settings.joint_radius;
    reduction.max_span = settings.max_span;
    auto reduced_report = reduce_keys(reduced, joints, reduction);
    if (!reduced_report) return bad(reduced_report.error().message());
    if (!settings.share_block_frames) {
        if (report) *report = std::move(*reduced_report);
        return detail::assemble_compact(clip.name(), clip.length(), reduced.transform_tracks(), std::move(layout),
                                        quantisation, reduction.tolerance, settings);
    }
    std::deque<transform_track> kept = reduced.transform_tracks();
    if (status s = detail::share_block_frames(clip.transform_tracks(), kept, skeleton, reduction.tolerance, settings,
                                              &*reduced_report);
        !s)
        return bad(s.message());
    if (report) *report = std::move(*reduced_report);
    return detail::assemble_compact(clip.name(), clip.length(), kept, std::move(layout), quantisation,
                                    reduction.tolerance, settings);
}

}  // namespace anim

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::detail {

/// The error of check_compactable and measure_quantisation; make_compact_animation names the clip.
ANIM_COMPILED_INLINE status detail_bad(std::string what) { return status{errc::invalid_argument, std::move(what)}; }

ANIM_COMPILED_INLINE status check_compactable(const std::deque<transform_track>& tracks, float length,
                                              const compact_settings& settings) {
    if (!(settings.tolerance > 0.0f) || !std::isfinite(settings.tolerance))
        return detail_bad("tolerance must be finite and positive");
    if (!(settings.joint_radius >= 0.0f) || !std::isfinite(settings.joint_radius))
        return detail_bad("joint radius must be finite and not negative");
    if (!(settings.frame_rate > 0.0f) || !std::isfinite(settings.frame_rate))
        return detail_bad("frame rate must be finite and positive");
    if (settings.max_span < 1) return detail_bad("max span must be at least 1");
    if (tracks.empty()) return detail_bad("the clip has no transform tracks");
    const float frames_long = length * settings.frame_rate;
    if (!(frames_long <= 65535.0f))
        return detail_bad(std::string("the clip is ")
                              .append(std::to_string(frames_long))
                              .append(" frames long at ")
                              .append(std::to_string(settings.frame_rate))
                              .append(" Hz; frame indices reach 65535"));

    // Every channel must be linear or step, on the frame grid (snapped within 1/1000 of a frame).
    static constexpr channel kinds[3] = {channel::position, channel::rotation, channel::scale};
    static constexpr const char* labels[3] = {"position", "rotation", "scale"};
    for (const transform_track& track : tracks)
        for (std::size_t c = 0; c < 3; ++c) {
            if (!has_channel(track.keyed_channels(), kinds[c])) continue;
            const std::string where = "track '" + track.name() + "' " + labels[c];
            const interpolation mode = track.mode(kinds[c]);
            if (track.has_tangents(kinds[c]) || (mode != interpolation::linear && mode != interpolation::step))
                return detail_bad(where + ": only linear and step channels without tangents can be compacted");
            const std::span<const float> times = track.times(kinds[c]);
            for (std::size_t k = 0; k < times.size(); ++k) {
                const float f = times[k] * settings.frame_rate;
                if (!(std::abs(f - std::round(f)) <= 0.001f) || !(f <= 65535.0f) || !(f >= 0.0f))
                    return detail_bad(where + " key " + std::to_string(k) + " at " + std::to_string(times[k]) +
                                      " s is not on the " + std::to_string(settings.frame_rate) + " Hz frame grid");
            }
        }

    return {};
}

ANIM_COMPILED_INLINE status measure_quantisation(const std::deque<transform_track>& tracks, const joint_reach& skeleton,
                                                 const compact_settings& settings, std::vector<compact_track>& layout,
                                                 float& quantisation) {
    // Ranges from every original key (the kept keys are among them), and the largest
    // quantisation error per track: position distance, rotation angle, scale component.
    layout.assign(tracks.size(), compact_track{});
    std::vector<float> contribution(tracks.size(), 0.0f);
    for (std::size_t t = 0; t < tracks.size(); ++t) {
        const transform_track& track = tracks[t];
        compact_track& out = layout[t];
        out.name = track.name();
        detail::compact_range(track.positions(), out.position);
        detail::compact_range(track.scales(), out.scale);
        float position_error = 0.0f, angle_error = 0.0f, scale_error = 0.0f;
        for (const glm::vec3& p : track.positions())
            position_error = std::max(
                position_error,
                glm::length(detail::compact_decode(detail::compact_encode(p, out.position), out.position) - p));
        for (const glm::vec3& v : track.scales())
            scale_error = std::max(
                scale_error,
                detail::max_abs_component(detail::compact_decode(detail::compact_encode(v, out.scale), out.scale) - v));
        for (const glm::quat& q : track.rotations()) {
            const compact::packed_rotation w = compact::encode_rotation(q);
            angle_error = std::max(angle_error, compact::rotation_error(compact::decode_rotation(w.data()), q));
        }
        // The distances each error moves points by, as the reduction counts them.
        const std::size_t j = skeleton.joint_of_track[t];
        const float reach = j == npos ? settings.joint_radius : skeleton.reach[j];
        const float scale = j == npos ? 1.0f : skeleton.scale[j];
        const float magnification = j == npos ? 1.0f : skeleton.magnification[j];
        contribution[t] = magnification * (position_error + angle_error * reach * scale + scale_error * reach);
    }
    // Errors add along a chain: the quantisation bound is the largest sum from a root down.
    quantisation = 0.0f;
    std::vector<float> along(skeleton.parents.size(), 0.0f);
    for (std::size_t j = 0; j < along.size(); ++j) {
        const std::size_t p = skeleton.parents[j];
        const std::size_t t = skeleton.track_of_joint[j];
        along[j] = (p == npos ? 0.0f : along[p]) + (t == npos ? 0.0f : contribution[t]);
        quantisation = std::max(quantisation, along[j]);
    }
    for (std::size_t t = 0; t < tracks.size(); ++t)
        if (skeleton.joint_of_track[t] == npos) quantisation = std::max(quantisation, contribution[t]);
    if (!(quantisation < settings.tolerance))
        return detail_bad("quantisation alone may move points by " + std::to_string(quantisation) +
                          ", not below the tolerance " + std::to_string(settings.tolerance));

    return {};
}

ANIM_COMPILED_INLINE status share_block_frames(const std::deque<transform_track>& tracks,
                                               std::deque<transform_track>& kept, const joint_reach& skeleton,
                                               float tolerance, const compact_settings& settings,
                                               key_reduction_report* report) {
    // The plan's blocks: runs of direct tracks on equal key times, cut into fours from each
    // run's start (transform_plan::make_blocks).
    std::vector<planned_track> planned;
    planned.reserve(tracks.size());
    for (const transform_track& t : tracks) planned.push_back(transform_plan::plan_one(t));
    const auto same_times = [&](std::size_t i, std::size_t j) {
        return planned[i].direct && planned[j].direct && planned[i].key_count == planned[j].key_count &&
               std::equal(planned[i].times, planned[i].times + planned[i].key_count, planned[j].times);
    };
    const float share = tolerance / static_cast<float>(std::max<std::size_t>(skeleton.chain, 1));
    // One channel of a block: its track and kind (0 position, 1 rotation, 2 scale) and the
    // error that counts as 1, as reduce_keys sets them.
    struct joint_channel {
        std::size_t track;
        int kind;
        float allowed;
    };
    std::vector<joint_channel> channels;
    std::vector<std::size_t> frames;
    static constexpr channel kinds[3] = {channel::position, channel::rotation, channel::scale};
    for (std::size_t first = 0; first < tracks.size();) {
        if (!planned[first].direct) {
            ++first;
            continue;
        }
        std::size_t end = first + 1;
        while (end < tracks.size() && same_times(first, end)) ++end;
        for (std::size_t b = first; b < end; b += 4) {
            const std::size_t lanes = std::min<std::size_t>(4, end - b);
            const std::span<const float> times(planned[b].times, planned[b].key_count);
            const std::size_t n = times.size();
            channels.clear();
            for (std::size_t t = b; t < b + lanes; ++t) {
                const std::size_t j = skeleton.joint_of_track[t];
                const float budget = share / (j == npos ? 1.0f : std::max(skeleton.magnification[j], 1e-30f));
                const float reach = j == npos ? settings.joint_radius : skeleton.reach[j];
                const float scale = j == npos ? 1.0f : skeleton.scale[j];
                for (int c = 0; c < 3; ++c) {
                    // Direct tracks are linear without tangents; one kept key: constant.
                    if (!has_channel(tracks[t].keyed_channels(), kinds[c]) || kept[t].size(kinds[c]) < 2) continue;
                    const float allowed = c == 0   ? budget
                                          : c == 1 ? budget / std::max(reach * scale, 1e-30f)
                                                   : budget / std::max(reach, 1e-30f);
                    channels.push_back({t, c, allowed});
                }
            }
            if (channels.size() < 2 || n < 2) continue;  // nothing to share
            const auto reproduced = [&](std::size_t a, std::size_t z) {
                for (const joint_channel& ch : channels) {
                    const transform_track& track = tracks[ch.track];
                    const float allowed = ch.allowed;
                    bool ok;
                    if (ch.kind == 1)
                        ok = segment_reproduces<glm::quat>(
                            times, track.rotations(), a, z,
                            [](const glm::quat& p, const glm::quat& q, float f) { return fast_slerp(p, q, f); },
                            [allowed](const glm::quat& p, const glm::quat& q) {
                                return rotation_angle(p, q) / allowed;
                            });
                    else
                        ok = segment_reproduces<glm::vec3>(
                            times, ch.kind == 0 ? track.positions() : track.scales(), a, z,
                            [](const glm::vec3& p, const glm::vec3& q, float f) { return p + (q - p) * f; },
                            [allowed, &ch](const glm::vec3& p, const glm::vec3& q) {
                                return (ch.kind == 0 ? glm::length(p - q) : max_abs_component(p - q)) / allowed;
                            });
                    if (!ok) return false;
                }
                return true;
            };
            // keep_linear_keys' greedy walk, every channel of the block at once.
            frames.assign(1, 0);
            for (std::size_t a = 0; a + 1 < n;) {
                std::size_t z = a + 1;
                while (z + 1 < n && z + 1 - a <= settings.max_span && reproduced(a, z + 1)) ++z;
                frames.push_back(z);
                a = z;
            }
            for (const joint_channel& ch : channels) {
                const transform_track& from = tracks[ch.track];
                transform_track& to = kept[ch.track];
                const auto picked_times = pick(times, frames);
                status s = ch.kind == 0   ? to.set_position_keys(picked_times, pick(from.positions(), frames))
                           : ch.kind == 1 ? to.set_rotation_keys(picked_times, pick(from.rotations(), frames))
                                          : to.set_scale_keys(picked_times, pick(from.scales(), frames));
                if (!s) return detail_bad("track '" + from.name() + "': " + s.message());
                if (report && ch.track < report->tracks.size()) {
                    std::size_t& after = report->tracks[ch.track].keys_after[static_cast<std::size_t>(ch.kind)];
                    report->keys_after = report->keys_after - after + frames.size();
                    after = frames.size();
                }
            }
        }
        first = end;
    }
    return {};
}

ANIM_COMPILED_INLINE result<compact_animation> assemble_compact(std::string name, float length,
                                                                const std::deque<transform_track>& kept,
                                                                std::vector<compact_track> layout, float quantisation,
                                                                float reduction_tolerance,
                                                                const compact_settings& settings) {
    compact_parts parts;
    parts.name = std::move(name);
    parts.length = length;
    parts.frame_rate = settings.frame_rate;
    parts.quantisation_error = quantisation;
    parts.error_bound = reduction_tolerance + quantisation;
    const auto frame = [&settings](float time) {
        return static_cast<std::uint16_t>(std::lround(time * settings.frame_rate));
    };
    // Channels that kept the same frames share one frame list and one key search per sample
    // (docs/compact_clips.md, "Frame groups"); groups are numbered in the order playback meets
    // them.
    std::map<std::vector<std::uint16_t>, std::uint32_t> group_of;
    std::vector<std::uint16_t> frames;
    const auto group_for = [&](std::span<const float> times) {
        frames.clear();
        for (float time : times) frames.push_back(frame(time));
        const auto [it, added] = group_of.try_emplace(frames, static_cast<std::uint32_t>(parts.groups.size()));
        if (added) {
            parts.groups.push_back(
                {static_cast<std::uint32_t>(parts.frames.size()), static_cast<std::uint32_t>(frames.size())});
            parts.frames.insert(parts.frames.end(), frames.begin(), frames.end());
        }
        return it->second;
    };
    for (std::size_t t = 0; t < kept.size(); ++t) {
        const transform_track& track = kept[t];
        compact_track& out = layout[t];
        const channel keyed = track.keyed_channels();
        if (has_channel(keyed, channel::position) && !track.positions().empty()) {
            out.position.group = group_for(track.position_times());
            out.position.first = static_cast<std::uint32_t>(parts.positions.size() / 3);
            out.position.step = track.mode(channel::position) == interpolation::step;
            for (const glm::vec3& v : track.positions())
                for (std::uint16_t w : detail::compact_encode(v, out.position)) parts.positions.push_back(w);
        }
        if (has_channel(keyed, channel::rotation) && !track.rotations().empty()) {
            out.rotation.group = group_for(track.rotation_times());
            out.rotation.first = static_cast<std::uint32_t>(parts.rotations.size() / 3);
            out.rotation.step = track.mode(channel::rotation) == interpolation::step;
            for (const glm::quat& q : track.rotations())
                for (std::uint16_t w : compact::encode_rotation(q)) parts.rotations.push_back(w);
        }
        if (has_channel(keyed, channel::scale) && !track.scales().empty()) {
            out.scale.group = group_for(track.scale_times());
            out.scale.first = static_cast<std::uint32_t>(parts.scales.size() / 3);
            out.scale.step = track.mode(channel::scale) == interpolation::step;
            for (const glm::vec3& v : track.scales())
                for (std::uint16_t w : detail::compact_encode(v, out.scale)) parts.scales.push_back(w);
        }
    }
    parts.tracks = std::move(layout);
    return compact_animation::from_parts(std::move(parts));
}

}  // namespace anim::detail
#endif
