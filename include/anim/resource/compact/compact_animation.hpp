// SPDX-License-Identifier: MIT
#pragma once
// A clip in quantised storage, sampled straight from its 16-bit codes: per-channel arrays
// of frame indices and packed values, keys in forward order (docs/compact_clips.md,
// "Quantised storage" and "Sampling").

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/resource/compact/quantize.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/key_search.hpp>
#include <anim/resource/transform_track.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

/// One channel of one compact track: `count` keys from index `first` of the clip's arrays
/// for that channel kind. Positions and scales decode against `min` and `extent`.
struct compact_channel {
    std::uint32_t first = 0;
    std::uint32_t count = 0;  ///< 0: the channel is not keyed (sampling leaves it untouched)
    bool step = false;        ///< hold each key (interpolation::step) instead of interpolating
    glm::vec3 min{0.0f};
    glm::vec3 extent{0.0f};
};

struct compact_track {
    std::string name;
    compact_channel position, rotation, scale;
};

/// Everything a compact clip stores, as the binary form lays it out (docs/compact_clips.md,
/// "Binary form"). Frames are key times in frames of `frame_rate`; values are three 16-bit
/// words per key (compact::encode_rotation, compact::encode_unit).
struct compact_parts {
    std::string name;
    float length = 0.0f;
    float frame_rate = 30.0f;
    float error_bound = 0.0f;
    float quantisation_error = 0.0f;
    std::vector<compact_track> tracks;
    std::vector<std::uint16_t> position_frames, rotation_frames, scale_frames;
    std::vector<std::uint16_t> positions, rotations, scales;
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
        const std::vector<std::uint16_t>* frames[3] = {&parts.position_frames, &parts.rotation_frames,
                                                       &parts.scale_frames};
        const std::vector<std::uint16_t>* values[3] = {&parts.positions, &parts.rotations, &parts.scales};
        static constexpr const char* kinds[3] = {"position", "rotation", "scale"};
        for (std::size_t c = 0; c < 3; ++c)
            if (values[c]->size() != 3 * frames[c]->size())
                return bad(std::string(kinds[c]) + " values are not three words per key");
        for (std::size_t k = 0; k < parts.rotation_frames.size(); ++k)
            if (parts.rotations[3 * k + 2] & 0x8000u)
                return bad(std::string("rotation key ").append(std::to_string(k)).append(" has its spare bit set"));
        for (std::size_t t = 0; t < parts.tracks.size(); ++t) {
            const compact_track& track = parts.tracks[t];
            const compact_channel* channels[3] = {&track.position, &track.rotation, &track.scale};
            for (std::size_t c = 0; c < 3; ++c) {
                const compact_channel& ch = *channels[c];
                const std::string where = std::string("track ")
                                              .append(std::to_string(t))
                                              .append(" ('")
                                              .append(track.name)
                                              .append("') ")
                                              .append(kinds[c]);
                if (std::uint64_t{ch.first} + ch.count > frames[c]->size())
                    return bad(where + ": keys " + std::to_string(ch.first) + ".." +
                               std::to_string(std::uint64_t{ch.first} + ch.count) + " beyond the " +
                               std::to_string(frames[c]->size()) + " stored");
                for (std::size_t k = 1; k < ch.count; ++k)
                    if ((*frames[c])[ch.first + k] < (*frames[c])[ch.first + k - 1])
                        return bad(where + ": key " + std::to_string(k) + " precedes the key before it");
                for (int i = 0; i < 3; ++i)
                    if (!std::isfinite(ch.min[i]) || !(ch.extent[i] >= 0.0f) || !std::isfinite(ch.extent[i]) ||
                        !std::isfinite(ch.min[i] + ch.extent[i]))
                        return bad(where + ": range is not finite");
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
    const compact_track& track(std::size_t i) const noexcept { return parts_.tracks[i]; }
    /// Index of the first track of this name, or npos (a search: resolve at bind time).
    std::size_t find_track(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < parts_.tracks.size(); ++i)
            if (parts_.tracks[i].name == name) return i;
        return npos;
    }
    std::size_t key_count() const noexcept {
        return parts_.position_frames.size() + parts_.rotation_frames.size() + parts_.scale_frames.size();
    }
    /// Largest model-space position error against the clip it was built from: the reduction's
    /// share plus quantisation_error() (docs/compact_clips.md, "The error budget").
    float error_bound() const noexcept { return parts_.error_bound; }
    /// The part of error_bound() that the quantisation of the kept keys accounts for.
    float quantisation_error() const noexcept { return parts_.quantisation_error; }

    /// Storage in bytes, headers and names included: exactly the size of the binary form.
    std::size_t bytes() const noexcept {
        std::size_t n = header_bytes + parts_.name.size() + key_bytes * key_count();
        for (const compact_track& t : parts_.tracks) n += track_bytes + t.name.size();
        return n;
    }
    /// Fixed sizes of the binary form (docs/compact_clips.md, "Binary form").
    static constexpr std::size_t header_bytes = 48;
    static constexpr std::size_t track_bytes = 79;
    static constexpr std::size_t key_bytes = 8;

    /// One hint per track, for sample(): keep one per playing instance.
    std::vector<transform_hint> make_hints() const { return std::vector<transform_hint>(parts_.tracks.size()); }

    /// Samples every track at `time` into `out[track]` (channels without keys are left as they
    /// are), with `hints[track]` caching each channel's key for O(1) forward playback. Looping
    /// and clamping follow the float tracks (docs/resource.md). No allocation unless refused.
    status sample(float time, std::span<transform_hint> hints, std::span<transform> out, bool looped = false) const {
        if (hints.size() != parts_.tracks.size() || out.size() != parts_.tracks.size())
            return {errc::out_of_range, "compact_animation::sample: " + std::to_string(hints.size()) + " hints and " +
                                            std::to_string(out.size()) + " transforms for " +
                                            std::to_string(parts_.tracks.size()) + " tracks"};
        const float f = frame_of(time);
        const float end = parts_.length * parts_.frame_rate;
        for (std::size_t t = 0; t < parts_.tracks.size(); ++t) sample_one(t, f, end, looped, hints[t], out[t]);
        return {};
    }

    /// One track, for tests and tools; an index out of range is refused.
    result<transform> sample_track(std::size_t track, float time, transform_hint& hint, bool looped = false) const {
        if (track >= parts_.tracks.size())
            return status{errc::out_of_range, "compact_animation::sample_track: track " + std::to_string(track) +
                                                  " of " + std::to_string(parts_.tracks.size())};
        transform out;
        sample_one(track, frame_of(time), parts_.length * parts_.frame_rate, looped, hint, out);
        return out;
    }

private:
    struct segment {
        std::uint32_t a = 0, b = 0;
        float factor = 0.0f;
    };

    float frame_of(float time) const noexcept {
        // Written so that NaN lands on 0, as the float tracks do.
        const float t = time > 0.0f ? std::min(time, parts_.length) : 0.0f;
        return t * parts_.frame_rate;
    }

    /// The keys around frame position `f` of one channel (key_search.hpp's rules, on frame
    /// indices): the hint gives forward playback O(1).
    ANIM_INLINE static segment find(const std::uint16_t* frames, std::uint32_t n, float f, float end, bool looped,
                                    frame_hint& hint) noexcept {
        segment s;
        if (n <= 1) return s;
        const std::uint32_t last = n - 1;
        std::uint32_t k = std::min(hint.index, last);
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
            hint.index = 0;
            if (looped) wrap(frames, last, f + (end - static_cast<float>(frames[last])), end, s);
            return s;
        } else {
            k = static_cast<std::uint32_t>(std::upper_bound(frames, frames + k, f, later) - frames) - 1;
        }
        hint.index = k;
        if (k == last) {
            if (looped && f > static_cast<float>(frames[last]))
                wrap(frames, last, f - static_cast<float>(frames[last]), end, s);
            else
                s.a = s.b = last;
            return s;
        }
        s.a = k;
        s.b = k + 1;
        const float span = static_cast<float>(frames[k + 1]) - static_cast<float>(frames[k]);
        s.factor = span > 0.0f ? (f - static_cast<float>(frames[k])) / span : 0.0f;
        return s;
    }
    static void wrap(const std::uint16_t* frames, std::uint32_t last, float elapsed, float end, segment& s) noexcept {
        const float span = (end - static_cast<float>(frames[last])) + static_cast<float>(frames[0]);
        s.a = s.b = last;
        if (!(span > 0.0f)) return;
        s.b = 0;
        s.factor = std::clamp(elapsed / span, 0.0f, 1.0f);
    }

    ANIM_INLINE static glm::vec3 decode_vector(const std::uint16_t* w, const compact_channel& c) noexcept {
        return {compact::decode_unit(w[0], c.min.x, c.extent.x, compact::vector_code_max),
                compact::decode_unit(w[1], c.min.y, c.extent.y, compact::vector_code_max),
                compact::decode_unit(w[2], c.min.z, c.extent.z, compact::vector_code_max)};
    }

    ANIM_INLINE glm::vec3 sample_vector(const compact_channel& c, const std::vector<std::uint16_t>& frames,
                                        const std::vector<std::uint16_t>& values, float f, float end, bool looped,
                                        frame_hint& hint) const noexcept {
        const segment s = find(frames.data() + c.first, c.count, f, end, looped, hint);
        const std::uint16_t* base = values.data() + 3 * std::size_t{c.first};
        const glm::vec3 a = decode_vector(base + 3 * std::size_t{s.a}, c);
        if (s.a == s.b || c.step) return a;
        const glm::vec3 b = decode_vector(base + 3 * std::size_t{s.b}, c);
        return a + (b - a) * s.factor;
    }

    ANIM_INLINE void sample_one(std::size_t t, float f, float end, bool looped, transform_hint& hint,
                                transform& out) const noexcept {
        const compact_track& track = parts_.tracks[t];
        if (track.position.count > 0)
            out.position =
                sample_vector(track.position, parts_.position_frames, parts_.positions, f, end, looped, hint.position);
        if (track.rotation.count > 0) {
            const compact_channel& c = track.rotation;
            const segment s = find(parts_.rotation_frames.data() + c.first, c.count, f, end, looped, hint.rotation);
            const std::uint16_t* base = parts_.rotations.data() + 3 * std::size_t{c.first};
            const glm::quat a = compact::decode_rotation(base + 3 * std::size_t{s.a});
            out.rotation = s.a == s.b || c.step
                               ? a
                               : fast_slerp(a, compact::decode_rotation(base + 3 * std::size_t{s.b}), s.factor);
        }
        if (track.scale.count > 0)
            out.scale = sample_vector(track.scale, parts_.scale_frames, parts_.scales, f, end, looped, hint.scale);
    }

    compact_parts parts_;
};

}  // namespace anim
