// SPDX-License-Identifier: MIT
#pragma once
// Attaching a compact clip to the float clip it was built from, so that controllers sample the
// compact form of the transform tracks (docs/compact_clips.md, "Playing compact clips").

#include <anim/core/status.hpp>
#include <anim/resource/animation.hpp>
#include <anim/resource/compact/compact_animation.hpp>
#include <anim/resource/transform_track.hpp>

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace anim {

namespace detail {

/// The controller's calls into a compact form (resource/animation.hpp, compact_sampler),
/// which attach_compact gives the animation: defined here so that only units that attach a
/// form compile the decoding (docs/compact_clips.md, "Cost").
struct compact_decoder {
    static bool sample(const compact_animation& form, compact_context& context, std::span<transform> out, float time,
                       bool looped) {
        return form.sample(time, context, out, looped).ok();
    }
    static bool sample_track(const compact_animation& form, std::size_t track, float time, bool looped,
                             transform& out) {
        auto sampled = form.sample_track(track, time, looped);
        if (!sampled) return false;
        out = *sampled;
        return true;
    }
    static bool sample_lanes(const compact_animation& form, compact_context& context, const soa_block* blocks,
                             compact_lane_block* out, std::size_t count, float time, bool looped) {
        return form.sample_lanes(time, context, blocks, out, count, looped);
    }
    static bool make_lanes(const compact_animation& form, const transform_plan& plan, compact_context& context,
                           std::vector<compact_lane_block>& lanes) {
        for (const soa_block& b : plan.blocks)
            if (std::size_t{b.first_track} + b.lanes > form.track_count()) return false;
        lanes.assign(plan.blocks.size(), compact_lane_block{});
        form.block_groups(plan.blocks.data(), plan.blocks.size(), context.block_groups);
        context.blocks = plan.blocks.data();
        context.cursors.assign(form.group_count(), compact_cursor{});
        context.keys.clear();
        context.clip = nullptr;  // the first sample starts every cursor afresh
        return true;
    }
};
inline constexpr compact_sampler compact_decoding{&compact_decoder::sample, &compact_decoder::sample_track,
                                                  &compact_decoder::sample_lanes, &compact_decoder::make_lanes};

/// The one writer of basic_animation's compact form (a friend of it).
struct compact_form_access {
    template <class ValueTypes>
    static void set(basic_animation<ValueTypes>& clip, std::shared_ptr<const compact_animation> form) noexcept {
        clip.compact_sampler_ = form ? &compact_decoding : nullptr;
        clip.compact_ = std::move(form);
    }
};

/// The channels of a compact track that have keys, as transform_track::keyed_channels says it.
inline channel_mask compact_keyed_channels(const compact_track& t) noexcept {
    channel_mask out = channel::none;
    if (t.position.group != compact_no_group) out = out | channel::position;
    if (t.rotation.group != compact_no_group) out = out | channel::rotation;
    if (t.scale.group != compact_no_group) out = out | channel::scale;
    return out;
}

}  // namespace detail

/// Whether `form` can stand for the transform tracks of `clip`: the same length, the same
/// number of tracks with the same names in the same order and the same keyed channels
/// (docs/compact_clips.md, "Playing compact clips", "Rules"). The error names the first
/// difference.
template <class ValueTypes>
status check_compact(const basic_animation<ValueTypes>& clip, const compact_animation& form) {
    const std::string where = "attach_compact: animation '" + clip.name() + "'";
    const auto& tracks = clip.transform_tracks();
    if (form.track_count() != tracks.size())
        return {errc::invalid_argument, where + " has " + std::to_string(tracks.size()) +
                                            " transform tracks, the compact clip '" + form.name() + "' " +
                                            std::to_string(form.track_count())};
    if (form.length() != clip.length())
        return {errc::invalid_argument, where + " is " + std::to_string(clip.length()) + " s long, the compact clip '" +
                                            form.name() + "' " + std::to_string(form.length()) + " s"};
    for (std::size_t t = 0; t < tracks.size(); ++t) {
        const compact_track& c = form.track(t);
        if (c.name != tracks[t].name())
            return {errc::invalid_argument, where + ": transform track " + std::to_string(t) + " is '" +
                                                tracks[t].name() + "', in the compact clip '" + c.name + "'"};
        if (detail::compact_keyed_channels(c) != tracks[t].keyed_channels())
            return {errc::invalid_argument, where + ": transform track " + std::to_string(t) + " ('" + c.name +
                                                "') has other keyed channels than in the compact clip"};
    }
    return {};
}

/// Attaches `form` to `clip`: from the next binding on, controllers sample it instead of the
/// clip's transform tracks (variant tracks, triggers, sync markers and the tracks' weights
/// still come from `clip`). Checked with check_compact; on an error (or a null `form`)
/// nothing changes.
template <class ValueTypes>
status attach_compact(basic_animation<ValueTypes>& clip, std::shared_ptr<const compact_animation> form) {
    if (!form)
        return {errc::invalid_argument, "attach_compact: animation '" + clip.name() + "': no compact clip given"};
    if (status s = check_compact(clip, *form); !s) return s;
    detail::compact_form_access::set(clip, std::move(form));
    return {};
}
template <class ValueTypes>
status attach_compact(basic_animation<ValueTypes>& clip, compact_animation form) {
    if (status s = check_compact(clip, form); !s) return s;
    detail::compact_form_access::set(clip, std::make_shared<const compact_animation>(std::move(form)));
    return {};
}

/// Removes the compact form: controllers sample the float tracks again.
template <class ValueTypes>
void detach_compact(basic_animation<ValueTypes>& clip) noexcept {
    detail::compact_form_access::set(clip, nullptr);
}

}  // namespace anim
