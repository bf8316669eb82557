// SPDX-License-Identifier: MIT
#pragma once
// A clip in quantised storage, sampled straight from its 16-bit codes: channels that kept the
// same frames share one frame list (a group) and one key search per sample, values are packed
// per channel kind, keys in forward order (docs/compact_clips.md, "Quantised storage" and
// "Sampling").

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/resource/compact/quantize.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/key_search.hpp>
#include <anim/resource/transform_plan.hpp>
#include <anim/resource/transform_track.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

/// One list of key frames, shared by every channel that kept exactly these frames:
/// `count` frame indices from `first` of compact_parts::frames, in time order.
struct compact_group {
    std::uint32_t first = 0;
    std::uint32_t count = 0;
};

/// Marks a channel without keys (compact_channel::group).
inline constexpr std::uint32_t compact_no_group = 0xffffffffu;

/// One channel of one compact track: the keys of frame group `group`, whose values are
/// `count` keys from index `first` of the clip's value array for that channel kind.
/// Positions and scales decode against `min` and `extent`.
struct compact_channel {
    std::uint32_t group = compact_no_group;  ///< compact_no_group: not keyed (sampling leaves it untouched)
    std::uint32_t first = 0;
    std::uint32_t count = 0;  ///< the group's key count (0 when not keyed); set by from_parts
    bool step = false;        ///< hold each key (interpolation::step) instead of interpolating
    glm::vec3 min{0.0f};
    glm::vec3 extent{0.0f};
    glm::vec3 unit{0.0f};  ///< extent / 65535, one code step; set by from_parts, not stored
};

struct compact_track {
    std::string name;
    compact_channel position, rotation, scale;
};

/// Everything a compact clip stores, as the binary form lays it out (docs/compact_clips.md,
/// "Binary form"). Frames are key times in frames of `frame_rate`, one list per group;
/// values are three 16-bit words per key (compact::encode_rotation, compact::encode_unit).
struct compact_parts {
    std::string name;
    float length = 0.0f;
    float frame_rate = 30.0f;
    float error_bound = 0.0f;
    float quantisation_error = 0.0f;
    std::vector<compact_track> tracks;
    std::vector<compact_group> groups;
    std::vector<std::uint16_t> frames;
    std::vector<std::uint16_t> positions, rotations, scales;
};

/// Where one instance stands in one frame group: the last key found (forward playback
/// continues from it) and the segment of the latest sample, which every channel of the
/// group reads; `fresh` when that segment differs from the sample before (its channels
/// decode their keys again), `shifted` when it starts at the key the one before ended at
/// (forward playback: the channels decode only the new second key).
struct compact_cursor {
    std::uint32_t index = 0;
    std::uint32_t a = 0xffffffffu, b = 0xffffffffu;  ///< no segment yet: the first sample decodes
    float factor = 0.0f;
    bool fresh = true;
    bool shifted = false;
    /// Frame positions in [start, next) stay in this segment, at factor (f - origin) *
    /// inv_span (an empty range for a wrap segment and before the first sample; a held key
    /// has inv_span 0 and an infinite end).
    float start = 0.0f, next = -1.0f, origin = 0.0f, inv_span = 0.0f;
};

/// The two decoded keys of the current segment of one track's channels.
struct compact_track_keys {
    glm::vec3 position[2]{};
    glm::quat rotation[2]{};
    glm::vec3 scale[2]{};
};

/// What one playing instance of one compact clip keeps between samples
/// (docs/compact_clips.md, "Sampling"): a cursor per frame group and the decoded keys of
/// every track's current segment, so that a sample in the same segment as the one before
/// only interpolates. compact_animation::make_context() sizes it; it belongs to that clip
/// (sampling another clip with it starts it afresh).
struct compact_context {
    std::vector<compact_cursor> cursors;
    std::vector<compact_track_keys> keys;
    const void* clip = nullptr;  ///< the clip the cached keys come from
    bool looped = false;         ///< the mode of the latest sample (a held key's shortcut depends on it)
    /// For sample_lanes: per block of `blocks`, the one frame group that all its channels of
    /// more than one key are in (compact_block_static: none has more than one key;
    /// compact_no_group: no such group), as compact_animation::block_groups gives it; empty:
    /// every block takes the lane-by-lane path (docs/compact_clips.md, "Block frames").
    std::vector<std::uint32_t> block_groups;
    const void* blocks = nullptr;  ///< the blocks block_groups was made for
    bool single_fresh = true;      ///< a group of one key moved this sample (its lanes decode)
};

/// compact_context::block_groups of a block whose channels all hold one key (or none).
inline constexpr std::uint32_t compact_block_static = 0xfffffffeu;

/// The decoded keys of the current segments of the four tracks of one sampling-plan block
/// (resource/transform_plan.hpp), lane l for the block's track l, in the block's row layout
/// (row r: float r of anim::transform), with each lane's factor per channel: what the
/// controller's four-wide paths interpolate instead of the plan's float keys
/// (docs/compact_clips.md, "Playing compact clips"). A lane without a track or a channel
/// without keys holds the identity at factor 0; `hold` is all ones where the rotation keeps
/// key 0 (a step channel or a held key), as compact_animation::sample does.
struct alignas(16) compact_lane_block {
    detail::soa_row key[2][10];
    detail::soa_row factor[3];  ///< position, rotation, scale
    alignas(16) std::int32_t hold[4];

    compact_lane_block() noexcept {
        const transform identity;
        float f[10];
        static_assert(sizeof(transform) == sizeof f);
        std::memcpy(f, &identity, sizeof f);
        for (int r = 0; r < 10; ++r)
            for (int l = 0; l < 4; ++l) key[0][r].lane[l] = key[1][r].lane[l] = f[r];
        for (auto& row : factor)
            for (float& x : row.lane) x = 0.0f;
        for (std::int32_t& h : hold) h = -1;
    }
};

class compact_animation {
public:
    compact_animation() = default;

    /// Checks every size, index and value of `parts` (so that sampling can trust them) and
    /// takes them over. An error says what and where.
    static result<compact_animation> from_parts(compact_parts parts) {
        const auto bad = [](std::string what) {
            return status{errc::invalid_argument, "compact clip: " + std::move(what)};
        };
        if (!(parts.length >= 0.0f) || !std::isfinite(parts.length)) return bad("length is not finite and >= 0");
        if (!(parts.frame_rate > 0.0f) || !std::isfinite(parts.frame_rate))
            return bad("frame rate is not finite and positive");
        // Frame positions up to the length must stay finite and within the 16-bit index.
        if (!(parts.length * parts.frame_rate <= 65535.0f)) return bad("length exceeds frame index 65535");
        if (!(parts.error_bound >= 0.0f) || !std::isfinite(parts.error_bound) || !(parts.quantisation_error >= 0.0f) ||
            !std::isfinite(parts.quantisation_error))
            return bad("error bound is not finite and >= 0");
        const std::vector<std::uint16_t>* values[3] = {&parts.positions, &parts.rotations, &parts.scales};
        static constexpr const char* kinds[3] = {"position", "rotation", "scale"};
        for (std::size_t c = 0; c < 3; ++c)
            if (values[c]->size() % 3 != 0) return bad(std::string(kinds[c]) + " values are not three words per key");
        for (std::size_t k = 0; k < parts.rotations.size() / 3; ++k)
            if (parts.rotations[3 * k + 2] & 0x8000u)
                return bad(std::string("rotation key ").append(std::to_string(k)).append(" has its spare bit set"));
        for (std::size_t g = 0; g < parts.groups.size(); ++g) {
            const compact_group& group = parts.groups[g];
            const std::string where = std::string("frame group ").append(std::to_string(g));
            if (std::uint64_t{group.first} + group.count > parts.frames.size())
                return bad(where + ": frames " + std::to_string(group.first) + ".." +
                           std::to_string(std::uint64_t{group.first} + group.count) + " beyond the " +
                           std::to_string(parts.frames.size()) + " stored");
            if (group.count == 0) return bad(where + " has no frames");
            for (std::size_t k = 1; k < group.count; ++k)
                if (parts.frames[group.first + k] < parts.frames[group.first + k - 1])
                    return bad(where + ": key " + std::to_string(k) + " precedes the key before it");
        }
        for (std::size_t t = 0; t < parts.tracks.size(); ++t) {
            compact_track& track = parts.tracks[t];
            compact_channel* channels[3] = {&track.position, &track.rotation, &track.scale};
            for (std::size_t c = 0; c < 3; ++c) {
                compact_channel& ch = *channels[c];
                const std::string where = std::string("track ")
                                              .append(std::to_string(t))
                                              .append(" ('")
                                              .append(track.name)
                                              .append("') ")
                                              .append(kinds[c]);
                if (ch.group == compact_no_group) {
                    ch.count = 0;
                } else {
                    if (ch.group >= parts.groups.size())
                        return bad(where + ": frame group " + std::to_string(ch.group) + " of " +
                                   std::to_string(parts.groups.size()));
                    ch.count = parts.groups[ch.group].count;
                }
                const std::size_t stored = values[c]->size() / 3;
                if (std::uint64_t{ch.first} + ch.count > stored)
                    return bad(where + ": keys " + std::to_string(ch.first) + ".." +
                               std::to_string(std::uint64_t{ch.first} + ch.count) + " beyond the " +
                               std::to_string(stored) + " stored");
                for (int i = 0; i < 3; ++i)
                    if (!std::isfinite(ch.min[i]) || !(ch.extent[i] >= 0.0f) || !std::isfinite(ch.extent[i]) ||
                        !std::isfinite(ch.min[i] + ch.extent[i]))
                        return bad(where + ": range is not finite");
                // The same division compact::decode_unit makes, once: decoding stays bit-identical.
                ch.unit = ch.extent / static_cast<float>(compact::vector_code_max);
            }
        }
        compact_animation out;
        out.parts_ = std::move(parts);
        return out;
    }

    const compact_parts& parts() const noexcept { return parts_; }
    const std::string& name() const noexcept { return parts_.name; }
    float length() const noexcept { return parts_.length; }
    float frame_rate() const noexcept { return parts_.frame_rate; }
    std::size_t track_count() const noexcept { return parts_.tracks.size(); }
    std::size_t group_count() const noexcept { return parts_.groups.size(); }
    const compact_track& track(std::size_t i) const noexcept { return parts_.tracks[i]; }
    /// Index of the first track of this name, or npos (a search: resolve at bind time).
    std::size_t find_track(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < parts_.tracks.size(); ++i)
            if (parts_.tracks[i].name == name) return i;
        return npos;
    }
    /// Keys of all channels (a key of a channel in a shared group counts once per channel).
    std::size_t key_count() const noexcept {
        return (parts_.positions.size() + parts_.rotations.size() + parts_.scales.size()) / 3;
    }
    /// Largest model-space position error against the clip it was built from: the reduction's
    /// share plus quantisation_error() (docs/compact_clips.md, "The error budget").
    float error_bound() const noexcept { return parts_.error_bound; }
    /// The part of error_bound() that the quantisation of the kept keys accounts for.
    float quantisation_error() const noexcept { return parts_.quantisation_error; }

    /// Storage in bytes, headers and names included: exactly the size of the binary form.
    std::size_t bytes() const noexcept {
        std::size_t n = header_bytes + parts_.name.size() + group_bytes * parts_.groups.size() +
                        frame_bytes * parts_.frames.size() + value_bytes * key_count();
        for (const compact_track& t : parts_.tracks) n += track_bytes + t.name.size();
        return n;
    }
    /// Fixed sizes of the binary form (docs/compact_clips.md, "Binary form").
    static constexpr std::size_t header_bytes = 56;
    static constexpr std::size_t track_bytes = 79;
    static constexpr std::size_t group_bytes = 8;
    static constexpr std::size_t frame_bytes = 2;
    static constexpr std::size_t value_bytes = 6;

    /// The state of one playing instance, for sample(): keep one per instance.
    compact_context make_context() const {
        compact_context c;
        c.cursors.resize(parts_.groups.size());
        c.keys.resize(parts_.tracks.size());
        c.clip = this;
        return c;
    }

    /// Samples every track at `time` into `out[track]` (channels without keys are left as they
    /// are). The keys around the time are found once per frame group, from the context's
    /// cursor (O(1) for forward playback); a channel whose group moved to another segment
    /// decodes its two keys into the context, then every channel interpolates its two keys.
    /// Looping and clamping follow the float tracks (docs/resource.md). No allocation unless
    /// refused; a context of the wrong size is refused before anything is written.
    status sample(float time, compact_context& context, std::span<transform> out, bool looped = false) const {
        if (context.cursors.size() != parts_.groups.size() || context.keys.size() != parts_.tracks.size() ||
            out.size() != parts_.tracks.size())
            return {errc::out_of_range,
                    "compact_animation::sample: a context of " + std::to_string(context.cursors.size()) +
                        " cursors and " + std::to_string(context.keys.size()) + " tracks and " +
                        std::to_string(out.size()) + " transforms for " + std::to_string(parts_.groups.size()) +
                        " frame groups and " + std::to_string(parts_.tracks.size()) + " tracks"};
        advance(time, context, looped);
        const compact_cursor* cursors = context.cursors.data();
        compact_track_keys* keys = context.keys.data();
        for (std::size_t t = 0; t < parts_.tracks.size(); ++t)
            sample_cached(parts_.tracks[t], cursors, keys[t], out[t]);
        return {};
    }

    /// One track, searching from scratch: for tests, tools and the controller's root motion.
    /// No allocation unless refused; an index out of range is refused.
    result<transform> sample_track(std::size_t track, float time, bool looped = false) const {
        if (track >= parts_.tracks.size())
            return status{errc::out_of_range, "compact_animation::sample_track: track " + std::to_string(track) +
                                                  " of " + std::to_string(parts_.tracks.size())};
        const compact_track& tr = parts_.tracks[track];
        const float f = frame_of(time);
        const float end = parts_.length * parts_.frame_rate;
        // Local cursors for this track's (at most three) groups, indexed through a remapped copy
        // of its channels (not its name: the controller's root motion calls this every step,
        // docs/compact_clips.md, "Playing compact clips", so it must not allocate).
        compact_track local;
        local.position = tr.position;
        local.rotation = tr.rotation;
        local.scale = tr.scale;
        compact_cursor cursors[3];
        compact_channel* channels[3] = {&local.position, &local.rotation, &local.scale};
        for (std::uint32_t c = 0; c < 3; ++c) {
            if (channels[c]->group == compact_no_group) continue;
            const compact_group& group = parts_.groups[channels[c]->group];
            find(parts_.frames.data() + group.first, group.count, f, end, looped, cursors[c]);
            channels[c]->group = c;
        }
        transform out;
        sample_one(local, cursors, out);
        return out;
    }

    /// For compact_context::block_groups: per block of `blocks` (each within the tracks), the
    /// frame group that every channel of more than one key of its lanes is in, none of them
    /// a step channel; compact_block_static when none has more than one key; compact_no_group
    /// otherwise. share_block_frames (compact_build.hpp) makes the first the usual case.
    void block_groups(const detail::soa_block* blocks, std::size_t count, std::vector<std::uint32_t>& out) const {
        out.assign(count, compact_no_group);
        for (std::size_t i = 0; i < count; ++i) {
            std::uint32_t shared = compact_block_static;
            bool one = true;
            for (std::uint32_t l = 0; l < blocks[i].lanes && one; ++l) {
                const compact_track& track = parts_.tracks[blocks[i].first_track + l];
                for (const compact_channel* c : {&track.position, &track.rotation, &track.scale}) {
                    if (c->group == compact_no_group || c->count <= 1) continue;
                    if (c->step || (shared != compact_block_static && shared != c->group)) {
                        one = false;
                        break;
                    }
                    shared = c->group;
                }
            }
            if (one) out[i] = shared;
        }
    }

    /// As sample(), into the lanes of `count` plan blocks (compact_lane_block): for each block,
    /// its tracks' keys decoded where their group moved to another segment and every lane's
    /// factors, so that interpolating a block four-wide gives each lane what sample() gives
    /// its track, to the bit. `context` serves this call only (its `keys` may be empty): its
    /// cursors say what the lanes hold. No allocation; a context of the wrong size or a block
    /// beyond the tracks is refused before anything is written.
    bool sample_lanes(float time, compact_context& context, const detail::soa_block* blocks, compact_lane_block* out,
                      std::size_t count, bool looped) const {
        if (context.cursors.size() != parts_.groups.size()) return false;
        for (std::size_t i = 0; i < count; ++i)
            if (std::size_t{blocks[i].first_track} + blocks[i].lanes > parts_.tracks.size() || blocks[i].lanes > 4)
                return false;
        advance(time, context, looped);
        const compact_cursor* cursors = context.cursors.data();
        // Blocks on one frame group (block_groups): one cursor serves all their lanes.
        const std::uint32_t* shared =
            context.blocks == blocks && context.block_groups.size() == count && !context.single_fresh
                ? context.block_groups.data()
                : nullptr;
        for (std::size_t i = 0; i < count; ++i) {
            compact_lane_block& lanes = out[i];
            if (shared && shared[i] != compact_no_group) {
                if (shared[i] == compact_block_static) continue;  // decoded by an earlier sample
                const compact_cursor& s = cursors[shared[i]];
                if (!s.fresh || s.shifted) {
                    shared_block(blocks[i], s, shared[i], lanes);
                    continue;
                }
            }
            for (std::uint32_t l = 0; l < blocks[i].lanes; ++l) {
                const compact_track& track = parts_.tracks[blocks[i].first_track + l];
                if (track.position.group != compact_no_group)
                    lane_vector(track.position, parts_.positions.data(), cursors[track.position.group], lanes, 0, l);
                if (track.rotation.group != compact_no_group) {
                    const compact_channel& c = track.rotation;
                    const compact_cursor& s = cursors[c.group];
                    lanes.factor[1].lane[l] = s.factor;
                    if (s.fresh) {
                        const std::uint16_t* base = parts_.rotations.data() + 3 * std::size_t{c.first};
                        float q[4];
                        if (s.shifted) {
                            for (int r = 0; r < 4; ++r) lanes.key[0][3 + r].lane[l] = lanes.key[1][3 + r].lane[l];
                        } else {
                            const glm::quat a = compact::decode_rotation(base + 3 * std::size_t{s.a});
                            std::memcpy(q, &a, sizeof q);  // glm::quat's memory order, as the rows
                            for (int r = 0; r < 4; ++r) lanes.key[0][3 + r].lane[l] = q[r];
                        }
                        const glm::quat b = compact::decode_rotation(base + 3 * std::size_t{s.b});
                        std::memcpy(q, &b, sizeof q);
                        for (int r = 0; r < 4; ++r) lanes.key[1][3 + r].lane[l] = q[r];
                        lanes.hold[l] = c.step || s.a == s.b ? -1 : 0;
                    }
                }
                if (track.scale.group != compact_no_group)
                    lane_vector(track.scale, parts_.scales.data(), cursors[track.scale.group], lanes, 7, l);
            }
        }
        return true;
    }

private:
    /// sample_lanes on a block whose lanes' channels of more than one key are all in group
    /// `g`, its cursor `s` not fresh or shifted: the one factor in every lane (a channel of
    /// one key, or none, holds two equal keys, which any factor gives to the bit); when
    /// shifted, key 1 becomes key 0 in every row and the new key 1 is decoded.
    ANIM_INLINE void shared_block(const detail::soa_block& block, const compact_cursor& s, std::uint32_t g,
                                  compact_lane_block& lanes) const noexcept {
        for (auto& row : lanes.factor)
            for (float& x : row.lane) x = s.factor;
        if (!s.fresh) return;
        for (int r = 0; r < 10; ++r) lanes.key[0][r] = lanes.key[1][r];
        for (std::uint32_t l = 0; l < block.lanes; ++l) {
            const compact_track& track = parts_.tracks[block.first_track + l];
            if (track.position.group == g) {
                const compact_channel& c = track.position;
                const glm::vec3 b = decode_vector(parts_.positions.data() + 3 * (std::size_t{c.first} + s.b), c);
                for (int r = 0; r < 3; ++r) lanes.key[1][r].lane[l] = b[r];
            }
            if (track.rotation.group == g) {
                const compact_channel& c = track.rotation;
                const glm::quat b =
                    compact::decode_rotation(parts_.rotations.data() + 3 * (std::size_t{c.first} + s.b));
                float q[4];
                std::memcpy(q, &b, sizeof q);
                for (int r = 0; r < 4; ++r) lanes.key[1][3 + r].lane[l] = q[r];
                lanes.hold[l] = s.a == s.b ? -1 : 0;
            }
            if (track.scale.group == g) {
                const compact_channel& c = track.scale;
                const glm::vec3 b = decode_vector(parts_.scales.data() + 3 * (std::size_t{c.first} + s.b), c);
                for (int r = 0; r < 3; ++r) lanes.key[1][7 + r].lane[l] = b[r];
            }
        }
    }

    /// Moves every group's cursor to the frame of `time` (sample's first half): a search only
    /// where the time left the cursor's segment; `fresh` and `shifted` say what changed.
    ANIM_INLINE void advance(float time, compact_context& context, bool looped) const noexcept {
        if (context.clip != this) {
            // Keys cached from another clip (or a copy of this one): start afresh.
            for (compact_cursor& c : context.cursors) c = compact_cursor{};
            context.clip = this;
        }
        if (context.looped != looped) {
            // Before the first key and after the last, a looped sample wraps where another
            // holds: no cursor may take its shortcut from the other mode.
            for (compact_cursor& c : context.cursors) c.next = -1.0f;
            context.looped = looped;
        }
        const float f = frame_of(time);
        const float end = parts_.length * parts_.frame_rate;
        const std::uint16_t* frames = parts_.frames.data();
        compact_cursor* cursors = context.cursors.data();
        bool single_fresh = false;
        for (std::size_t g = 0; g < parts_.groups.size(); ++g) {
            const compact_group& group = parts_.groups[g];
            compact_cursor& c = cursors[g];
            if (f >= c.start && f < c.next) {
                // Still in the same segment (the usual case of forward playback): no search.
                c.factor = (f - c.origin) * c.inv_span;
                c.fresh = false;
                continue;
            }
            const std::uint32_t a = c.a, b = c.b;
            find(frames + group.first, group.count, f, end, looped, c);
            c.fresh = c.a != a || c.b != b;
            c.shifted = c.a == b;
            single_fresh = single_fresh || (c.fresh && group.count <= 1);
        }
        context.single_fresh = single_fresh;
    }

    /// One vector channel of sample_lanes into rows `row` .. `row` + 2 of lane `l`. A step
    /// channel gets key 0 twice: the lerp then gives key 0 to the bit (decoded values are
    /// finite and never -0, docs/compact_clips.md).
    ANIM_INLINE static void lane_vector(const compact_channel& c, const std::uint16_t* values, const compact_cursor& s,
                                        compact_lane_block& lanes, int row, std::uint32_t l) noexcept {
        lanes.factor[row == 0 ? 0 : 2].lane[l] = s.factor;
        if (!s.fresh) return;
        const std::uint16_t* base = values + 3 * std::size_t{c.first};
        if (!s.shifted) {
            const glm::vec3 a = decode_vector(base + 3 * std::size_t{s.a}, c);
            for (int r = 0; r < 3; ++r) lanes.key[0][row + r].lane[l] = a[r];
        } else {
            for (int r = 0; r < 3; ++r) lanes.key[0][row + r].lane[l] = lanes.key[1][row + r].lane[l];
        }
        if (c.step) {
            for (int r = 0; r < 3; ++r) lanes.key[1][row + r].lane[l] = lanes.key[0][row + r].lane[l];
            return;
        }
        const glm::vec3 b = decode_vector(base + 3 * std::size_t{s.b}, c);
        for (int r = 0; r < 3; ++r) lanes.key[1][row + r].lane[l] = b[r];
    }

    float frame_of(float time) const noexcept {
        // Written so that NaN lands on 0, as the float tracks do.
        const float t = time > 0.0f ? std::min(time, parts_.length) : 0.0f;
        return t * parts_.frame_rate;
    }

    /// The keys around frame position `f` of one frame group (key_search.hpp's rules, on
    /// frame indices), into `s.a`, `s.b`, `s.factor`; `s.index` gives forward playback O(1).
    ANIM_INLINE static void find(const std::uint16_t* frames, std::uint32_t n, float f, float end, bool looped,
                                 compact_cursor& s) noexcept {
        constexpr float inf = std::numeric_limits<float>::infinity();
        s.a = s.b = 0;
        s.factor = 0.0f;
        s.inv_span = 0.0f;
        s.origin = 0.0f;
        s.start = 0.0f;
        s.next = -1.0f;  // no shortcut unless set below
        if (n <= 1) {
            s.start = -inf;  // one key holds at every time
            s.next = inf;
            return;
        }
        const std::uint32_t last = n - 1;
        std::uint32_t k = std::min(s.index, last);
        const auto later = [](float v, std::uint16_t x) { return v < static_cast<float>(x); };
        if (static_cast<float>(frames[k]) <= f) {
            // Forward playback advances by a key or two per frame; further is a jump.
            for (int step = 0; k < last && static_cast<float>(frames[k + 1]) <= f; ++step) {
                if (step == 2) {
                    k = static_cast<std::uint32_t>(std::upper_bound(frames + k, frames + n, f, later) - frames) - 1;
                    break;
                }
                ++k;
            }
        } else if (static_cast<float>(frames[0]) > f) {
            s.index = 0;
            if (looped) {
                wrap(frames, last, f + (end - static_cast<float>(frames[last])), end, s);
            } else {
                s.start = -inf;  // the first key holds until its frame
                s.next = static_cast<float>(frames[0]);
            }
            return;
        } else {
            k = static_cast<std::uint32_t>(std::upper_bound(frames, frames + k, f, later) - frames) - 1;
        }
        s.index = k;
        if (k == last) {
            if (looped && f > static_cast<float>(frames[last])) {
                wrap(frames, last, f - static_cast<float>(frames[last]), end, s);
            } else {
                s.a = s.b = last;
                if (!looped) {
                    s.start = static_cast<float>(frames[last]);  // the last key holds from its frame on
                    s.next = inf;
                }
            }
            return;
        }
        s.a = k;
        s.b = k + 1;
        s.start = static_cast<float>(frames[k]);
        s.next = static_cast<float>(frames[k + 1]);
        s.origin = s.start;
        const float span = s.next - s.start;
        s.inv_span = span > 0.0f ? 1.0f / span : 0.0f;
        s.factor = (f - s.origin) * s.inv_span;
    }
    static void wrap(const std::uint16_t* frames, std::uint32_t last, float elapsed, float end,
                     compact_cursor& s) noexcept {
        const float span = (end - static_cast<float>(frames[last])) + static_cast<float>(frames[0]);
        s.a = s.b = last;
        if (!(span > 0.0f)) return;
        s.b = 0;
        s.factor = std::clamp(elapsed / span, 0.0f, 1.0f);
    }

    ANIM_INLINE static glm::vec3 decode_vector(const std::uint16_t* w, const compact_channel& c) noexcept {
        return {c.min.x + static_cast<float>(w[0]) * c.unit.x, c.min.y + static_cast<float>(w[1]) * c.unit.y,
                c.min.z + static_cast<float>(w[2]) * c.unit.z};
    }

    ANIM_INLINE static glm::vec3 sample_vector(const compact_channel& c, const std::uint16_t* values,
                                               const compact_cursor& s) noexcept {
        const std::uint16_t* base = values + 3 * std::size_t{c.first};
        const glm::vec3 a = decode_vector(base + 3 * std::size_t{s.a}, c);
        if (s.a == s.b || c.step) return a;
        const glm::vec3 b = decode_vector(base + 3 * std::size_t{s.b}, c);
        return a + (b - a) * s.factor;
    }

    /// As sample_one, through the decoded keys of `keys`, refreshed where the group moved.
    ANIM_INLINE void sample_cached(const compact_track& track, const compact_cursor* cursors, compact_track_keys& keys,
                                   transform& out) const noexcept {
        if (track.position.group != compact_no_group) {
            const compact_channel& c = track.position;
            const compact_cursor& s = cursors[c.group];
            if (s.fresh) decode_pair(c, parts_.positions.data(), s, keys.position);
            out.position =
                c.step ? keys.position[0] : keys.position[0] + (keys.position[1] - keys.position[0]) * s.factor;
        }
        if (track.rotation.group != compact_no_group) {
            const compact_channel& c = track.rotation;
            const compact_cursor& s = cursors[c.group];
            if (s.fresh) {
                const std::uint16_t* base = parts_.rotations.data() + 3 * std::size_t{c.first};
                // The segment's first key is the one before's second when playback moved on by one.
                keys.rotation[0] = s.shifted ? keys.rotation[1] : compact::decode_rotation(base + 3 * std::size_t{s.a});
                keys.rotation[1] = compact::decode_rotation(base + 3 * std::size_t{s.b});
            }
            out.rotation =
                c.step || s.a == s.b ? keys.rotation[0] : fast_slerp(keys.rotation[0], keys.rotation[1], s.factor);
        }
        if (track.scale.group != compact_no_group) {
            const compact_channel& c = track.scale;
            const compact_cursor& s = cursors[c.group];
            if (s.fresh) decode_pair(c, parts_.scales.data(), s, keys.scale);
            out.scale = c.step ? keys.scale[0] : keys.scale[0] + (keys.scale[1] - keys.scale[0]) * s.factor;
        }
    }
    ANIM_INLINE static void decode_pair(const compact_channel& c, const std::uint16_t* values, const compact_cursor& s,
                                        glm::vec3* pair) noexcept {
        const std::uint16_t* base = values + 3 * std::size_t{c.first};
        pair[0] = s.shifted ? pair[1] : decode_vector(base + 3 * std::size_t{s.a}, c);
        pair[1] = decode_vector(base + 3 * std::size_t{s.b}, c);
    }

    ANIM_INLINE void sample_one(const compact_track& track, const compact_cursor* cursors,
                                transform& out) const noexcept {
        if (track.position.group != compact_no_group)
            out.position = sample_vector(track.position, parts_.positions.data(), cursors[track.position.group]);
        if (track.rotation.group != compact_no_group) {
            const compact_channel& c = track.rotation;
            const compact_cursor& s = cursors[c.group];
            const std::uint16_t* base = parts_.rotations.data() + 3 * std::size_t{c.first};
            const glm::quat a = compact::decode_rotation(base + 3 * std::size_t{s.a});
            out.rotation = s.a == s.b || c.step
                               ? a
                               : fast_slerp(a, compact::decode_rotation(base + 3 * std::size_t{s.b}), s.factor);
        }
        if (track.scale.group != compact_no_group)
            out.scale = sample_vector(track.scale, parts_.scales.data(), cursors[track.scale.group]);
    }

    compact_parts parts_;
};

}  // namespace anim
