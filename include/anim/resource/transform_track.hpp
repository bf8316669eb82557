// SPDX-License-Identifier: MIT
#pragma once
// Transform track: keyed position / rotation / scale of one node or bone. Each channel has its
// own key times, values, optional tangents and interpolation mode, as glTF, FBX and assimp key
// them; sampling searches each channel with its own cached hint. See docs/resource.md.

#include <anim/core/config.hpp>
#include <anim/core/hash.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/resource/interpolation.hpp>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace anim {

enum class channel : std::uint8_t { none = 0, position = 1, rotation = 2, scale = 4, all = 7 };
using channel_mask = channel;
constexpr channel operator|(channel a, channel b) noexcept {
    return static_cast<channel>(static_cast<std::uint8_t>(a) | static_cast<std::uint8_t>(b));
}
constexpr channel operator&(channel a, channel b) noexcept {
    return static_cast<channel>(static_cast<std::uint8_t>(a) & static_cast<std::uint8_t>(b));
}
constexpr bool has_channel(channel mask, channel c) noexcept { return (mask & c) != channel::none; }

/// One key on all three channels at once (see transform_track::add_key).
struct transform_key {
    float time = 0.0f;
    glm::vec3 position{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 scale{1.0f};
};

/// In/out tangents of one key for interpolation::cubic, in value units per second (glTF).
struct transform_tangents {
    glm::vec3 in_position{0.0f}, out_position{0.0f};
    glm::quat in_rotation{0.0f, 0.0f, 0.0f, 0.0f}, out_rotation{0.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 in_scale{0.0f}, out_scale{0.0f};
};

/// Per-instance cache of the last key found on each channel of a transform track: forward
/// playback costs O(1) per channel.
struct transform_hint {
    frame_hint position, rotation, scale;
};

/// Read-only view of one channel's keys. Tangent spans are empty when the channel has none.
template <class T>
struct channel_keys {
    std::span<const float> times;
    std::span<const T> values;
    std::span<const T> in_tangents, out_tangents;
    interpolation mode = interpolation::linear;

    std::size_t size() const noexcept { return times.size(); }
    bool empty() const noexcept { return times.empty(); }
    bool has_tangents() const noexcept { return !in_tangents.empty(); }
};

namespace detail {

/// Identifies one state of a track: a new number, unique in the program, after every change
/// and for every copy, so that a cache made from a track (transform_plan.hpp) can tell cheaply
/// whether it still describes it (docs/resource.md, "Revisions").
class track_revision {
public:
    track_revision() noexcept : value_(next()) {}
    track_revision(const track_revision&) noexcept : value_(next()) {}
    track_revision& operator=(const track_revision&) noexcept {
        value_ = next();
        return *this;
    }
    /// A track's end counts as a change too, so that while latest() stays the same no track
    /// anywhere was made, changed or destroyed.
    ~track_revision() { (void)next(); }
    void bump() noexcept { value_ = next(); }
    std::uint64_t value() const noexcept { return value_; }

    /// The newest revision handed out in the program: a controller that found its plan
    /// current at this value need not check the tracks again until it moves.
    static std::uint64_t latest() noexcept { return counter().load(std::memory_order_relaxed); }

private:
    static std::atomic<std::uint64_t>& counter() noexcept {
        static std::atomic<std::uint64_t> value{0};
        return value;
    }
    static std::uint64_t next() noexcept { return counter().fetch_add(1, std::memory_order_relaxed) + 1; }
    std::uint64_t value_;
};

template <class T>
T zero_tangent() {
    if constexpr (std::is_same_v<T, glm::quat>)
        return glm::quat(0.0f, 0.0f, 0.0f, 0.0f);
    else
        return T(0.0f);
}

/// Storage of one channel: times sorted ascending, values (and tangents, if any) parallel.
template <class T>
struct key_channel {
    std::vector<float> times;
    std::vector<T> values;
    std::vector<T> in, out;  // empty, or one per key
    interpolation mode = interpolation::linear;

    bool has_tangents() const noexcept { return !in.empty(); }

    /// Inserts after the keys at the same time. Pass both tangents or neither.
    void insert(float time, const T& value, const T* in_tangent, const T* out_tangent) {
        // Appending in time order is the common case; test the end first to keep it O(1).
        const std::size_t at =
            times.empty() || times.back() <= time
                ? times.size()
                : static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), time) - times.begin());
        const auto pos = [at](auto& v) { return v.begin() + static_cast<std::ptrdiff_t>(at); };
        if (in_tangent && !has_tangents()) {
            // Keys added before the first tangent get zero tangents.
            in.assign(times.size(), zero_tangent<T>());
            out.assign(times.size(), zero_tangent<T>());
        }
        if (in_tangent || has_tangents()) {
            in.insert(pos(in), in_tangent ? *in_tangent : zero_tangent<T>());
            out.insert(pos(out), out_tangent ? *out_tangent : zero_tangent<T>());
        }
        times.insert(pos(times), time);
        values.insert(pos(values), value);
    }

    void clear() noexcept {
        times.clear();
        values.clear();
        in.clear();
        out.clear();
    }

    channel_keys<T> view() const noexcept { return {times, values, in, out, mode}; }
};

}  // namespace detail

class transform_track {
public:
    explicit transform_track(std::string name, channel_mask channels = channel::all)
        : name_(std::move(name)), hash_(hash_name(name_)), channels_(channels) {}

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }

    /// The channels this track applies. Per-channel adders do not change it.
    channel_mask channels() const noexcept { return channels_; }
    void set_channels(channel_mask mask) noexcept {
        channels_ = mask;
        revision_.bump();
    }
    /// Changes with every modification of the track (keys, modes, weights, channels) and for
    /// every copy; equal values mean an unchanged track (docs/resource.md, "Revisions").
    std::uint64_t revision() const noexcept { return revision_.value(); }
    /// Whether every channel with keys has the same key times (false may also mean "not
    /// known"): then one key search serves all channels.
    bool keyed_channels_share_times() const noexcept { return shared_times_; }
    /// The channels that are applied and have at least one key: what sampling writes.
    channel_mask keyed_channels() const noexcept { return keyed_ & channels_; }

    /// Sets the interpolation of every channel.
    void set_interpolation(interpolation mode) noexcept {
        position_.mode = rotation_.mode = scale_.mode = mode;
        revision_.bump();
    }
    /// Sets the interpolation of the channels in `c` (glTF samplers differ per channel).
    void set_interpolation(channel c, interpolation mode) noexcept {
        if (has_channel(c, channel::position)) position_.mode = mode;
        if (has_channel(c, channel::rotation)) rotation_.mode = mode;
        if (has_channel(c, channel::scale)) scale_.mode = mode;
        revision_.bump();
    }
    /// The interpolation of channel `c` (of the first channel in `c` for a combined mask).
    interpolation mode(channel c) const noexcept {
        if (has_channel(c, channel::position)) return position_.mode;
        if (has_channel(c, channel::rotation)) return rotation_.mode;
        return scale_.mode;
    }

    float tension() const noexcept { return tension_; }
    status set_tension(float tension) {
        if (!is_finite(tension)) return error("tension", "is not finite", errc::non_finite);
        tension_ = tension;
        revision_.bump();
        return {};
    }

    /// Blend weight of one channel in [0, 1] (default 1); scales the instance weight.
    float weight(channel c) const noexcept { return weights_[slot(c)]; }
    status set_weight(channel c, float w) {
        if (!(w >= 0.0f && w <= 1.0f)) return error("weight", "must lie in [0, 1]");  // also rejects NaN
        if (c == channel::all)
            weights_[0] = weights_[1] = weights_[2] = w;
        else
            weights_[slot(c)] = w;
        revision_.bump();
        return {};
    }

    /// True when no channel has a key.
    bool empty() const noexcept { return position_.times.empty() && rotation_.times.empty() && scale_.times.empty(); }
    /// Number of keys of channel `c` (the largest among the channels of a combined mask).
    std::size_t size(channel c) const noexcept {
        std::size_t n = 0;
        if (has_channel(c, channel::position)) n = std::max(n, position_.times.size());
        if (has_channel(c, channel::rotation)) n = std::max(n, rotation_.times.size());
        if (has_channel(c, channel::scale)) n = std::max(n, scale_.times.size());
        return n;
    }
    /// Whether any channel in `c` has tangents.
    bool has_tangents(channel c = channel::all) const noexcept {
        return (has_channel(c, channel::position) && position_.has_tangents()) ||
               (has_channel(c, channel::rotation) && rotation_.has_tangents()) ||
               (has_channel(c, channel::scale) && scale_.has_tangents());
    }

    std::span<const float> position_times() const noexcept { return position_.times; }
    std::span<const glm::vec3> positions() const noexcept { return position_.values; }
    std::span<const float> rotation_times() const noexcept { return rotation_.times; }
    std::span<const glm::quat> rotations() const noexcept { return rotation_.values; }
    std::span<const float> scale_times() const noexcept { return scale_.times; }
    std::span<const glm::vec3> scales() const noexcept { return scale_.values; }
    /// The times of one channel (`c` must be a single channel).
    std::span<const float> times(channel c) const noexcept {
        return c == channel::rotation ? rotation_times() : c == channel::scale ? scale_times() : position_times();
    }

    channel_keys<glm::vec3> position_keys() const noexcept { return position_.view(); }
    channel_keys<glm::quat> rotation_keys() const noexcept { return rotation_.view(); }
    channel_keys<glm::vec3> scale_keys() const noexcept { return scale_.view(); }

    /// Adds one key at k.time to every channel in channels(), keeping each sorted (a key at
    /// an existing time goes after it). Rejects non-finite components and zero rotations;
    /// the track is unchanged on error.
    status add_key(const transform_key& k) { return insert_all(k, nullptr); }
    status add_key(const transform_key& k, const transform_tangents& t) { return insert_all(k, &t); }

    /// One key on one channel. Rotations are normalised on entry.
    status add_position_key(float time, const glm::vec3& value) {
        return insert_one(position_, "position", time, value, nullptr, nullptr);
    }
    status add_position_key(float time, const glm::vec3& value, const glm::vec3& in_tangent,
                            const glm::vec3& out_tangent) {
        return insert_one(position_, "position", time, value, &in_tangent, &out_tangent);
    }
    status add_rotation_key(float time, const glm::quat& value) {
        return insert_one(rotation_, "rotation", time, value, nullptr, nullptr);
    }
    status add_rotation_key(float time, const glm::quat& value, const glm::quat& in_tangent,
                            const glm::quat& out_tangent) {
        return insert_one(rotation_, "rotation", time, value, &in_tangent, &out_tangent);
    }
    status add_scale_key(float time, const glm::vec3& value) {
        return insert_one(scale_, "scale", time, value, nullptr, nullptr);
    }
    status add_scale_key(float time, const glm::vec3& value, const glm::vec3& in_tangent,
                         const glm::vec3& out_tangent) {
        return insert_one(scale_, "scale", time, value, &in_tangent, &out_tangent);
    }

    /// Replaces one channel's keys. Input in any order: stable-sorted by time and validated
    /// once (O(n log n)); on any error nothing changes. Tangent spans are empty (no tangents;
    /// if only one is empty it means zeros) or as long as `times`.
    status set_position_keys(std::span<const float> times, std::span<const glm::vec3> values,
                             std::span<const glm::vec3> in_tangents = {},
                             std::span<const glm::vec3> out_tangents = {}) {
        return assign(position_, "position", times, values, in_tangents, out_tangents);
    }
    status set_rotation_keys(std::span<const float> times, std::span<const glm::quat> values,
                             std::span<const glm::quat> in_tangents = {},
                             std::span<const glm::quat> out_tangents = {}) {
        return assign(rotation_, "rotation", times, values, in_tangents, out_tangents);
    }
    status set_scale_keys(std::span<const float> times, std::span<const glm::vec3> values,
                          std::span<const glm::vec3> in_tangents = {}, std::span<const glm::vec3> out_tangents = {}) {
        return assign(scale_, "scale", times, values, in_tangents, out_tangents);
    }

    /// Removes every key of every channel (modes, weights and the mask stay).
    void clear() noexcept {
        position_.clear();
        rotation_.clear();
        scale_.clear();
        shared_times_ = true;
        keyed_ = channel::none;
        revision_.bump();
    }

    /// Samples the channels in `mask` that this track applies and that have keys into `out`;
    /// others are left untouched. Each channel finds its own segment (docs/resource.md).
    void sample(float t, float length, bool looped, transform_hint& hint, transform& out,
                channel_mask mask = channel::all) const {
        segment_memo memo;
        sample(t, length, looped, hint, out, mask, memo);
    }

    /// Same, offering each channel the segment found last (on this track or, within one
    /// sampling pass at one time, on an earlier one): channels keyed at the same times share
    /// one key search.
    ANIM_INLINE void sample(float t, float length, bool looped, transform_hint& hint, transform& out, channel_mask mask,
                            segment_memo& memo) const {
        mask = mask & channels_;
        if (shared_times_) {
            // Every keyed channel has the same times: one search serves all three.
            const channel keyed = mask & keyed_;
            if (keyed == channel::none) return;
            const channel first = first_channel(keyed);
            frame_hint& first_hint = hint_of(hint, first);
            const key_segment seg = find_segment(times(first), t, length, looped, first_hint, memo);
            const std::uint32_t index = first_hint.index;
            if (has_channel(keyed, channel::position)) {
                hint.position.index = index;
                out.position = interpolate(position_, seg, looped);
            }
            if (has_channel(keyed, channel::rotation)) {
                hint.rotation.index = index;
                out.rotation = interpolate(rotation_, seg, looped);
            }
            if (has_channel(keyed, channel::scale)) {
                hint.scale.index = index;
                out.scale = interpolate(scale_, seg, looped);
            }
            return;
        }
        if (has_channel(mask, channel::position) && !position_.times.empty())
            out.position = sample_keys(position_, t, length, looped, hint.position, memo);
        if (has_channel(mask, channel::rotation) && !rotation_.times.empty())
            out.rotation = sample_keys(rotation_, t, length, looped, hint.rotation, memo);
        if (has_channel(mask, channel::scale) && !scale_.times.empty())
            out.scale = sample_keys(scale_, t, length, looped, hint.scale, memo);
    }

    transform sample(float t, float length, bool looped, transform_hint& hint) const {
        transform out;
        sample(t, length, looped, hint, out);
        return out;
    }

    /// The first key of each channel: the reference pose that additive blending subtracts.
    /// A channel without keys contributes the identity value.
    transform reference() const {
        transform r;
        if (!position_.values.empty()) r.position = position_.values.front();
        if (!rotation_.values.empty()) r.rotation = rotation_.values.front();
        if (!scale_.values.empty()) r.scale = scale_.values.front();
        return r;
    }

private:
    template <class T>
    T sample_keys(const detail::key_channel<T>& c, float t, float length, bool looped, frame_hint& hint,
                  segment_memo& memo) const {
        return interpolate(c, find_segment(c.times, t, length, looped, hint, memo), looped);
    }

    template <class T>
    ANIM_INLINE T interpolate(const detail::key_channel<T>& c, const key_segment& seg, bool looped) const {
        const T& a = c.values[seg.first];
        if (seg.first == seg.second || c.mode == interpolation::step) return a;
        if (c.mode == interpolation::linear) {
            // The common case, kept free of the generic dispatch.
            if constexpr (std::is_same_v<T, glm::quat>)
                return fast_slerp(a, c.values[seg.second], seg.factor);
            else
                return a + (c.values[seg.second] - a) * seg.factor;
        }
        return interpolate_generic(c, seg, looped);
    }
    template <class T>
    ANIM_NOINLINE T interpolate_generic(const detail::key_channel<T>& c, const key_segment& seg, bool looped) const {
        return sample_channel<T>(c.values, c.in, c.out, c.mode, tension_, looped, seg);
    }

    void update_keyed() noexcept {
        revision_.bump();  // every change of keys comes through here
        keyed_ = channel::none;
        if (!position_.times.empty()) keyed_ = keyed_ | channel::position;
        if (!rotation_.times.empty()) keyed_ = keyed_ | channel::rotation;
        if (!scale_.times.empty()) keyed_ = keyed_ | channel::scale;
    }
    static frame_hint& hint_of(transform_hint& hint, channel c) noexcept {
        return c == channel::rotation ? hint.rotation : c == channel::scale ? hint.scale : hint.position;
    }

    /// Whether every channel with keys has the same key times (kept up to date by every
    /// change of keys; false may also mean "not known", which only costs separate searches).
    bool keyed_times_equal() const noexcept {
        const std::vector<float>* first = nullptr;
        for (const std::vector<float>* t : {&position_.times, &rotation_.times, &scale_.times}) {
            if (t->empty()) continue;
            if (!first)
                first = t;
            else if (*t != *first)
                return false;
        }
        return true;
    }
    std::size_t keyed_count() const noexcept {
        return std::size_t{!position_.times.empty()} + std::size_t{!rotation_.times.empty()} +
               std::size_t{!scale_.times.empty()};
    }

    static constexpr std::size_t slot(channel c) noexcept {
        return c == channel::rotation ? 1 : c == channel::scale ? 2 : 0;
    }

    status error(std::string_view what, std::string_view why, errc code = errc::invalid_argument) const {
        return {code, "transform track '" + name_ + "': " + std::string(what) + " " + std::string(why)};
    }

    /// "transform track 'hips': rotation key #3 (time 0.5) has a zero rotation quaternion"
    status key_error(errc code, std::string_view which, std::size_t index, float time, std::string_view why) const {
        const bool timed = is_finite(time);
        return {code, detail::join_text({"transform track '", name_, "': ", which, which.empty() ? "" : " ", "key #",
                                         std::to_string(index), timed ? " (time " : "",
                                         timed ? std::to_string(time) : std::string(), timed ? ")" : "", " ", why})};
    }

    // Why a key is unacceptable, or nullptr. `kind` names the channel. The bounds keep every
    // product sampling and blending form finite (docs/resource.md, "Limits").
    static const char* check_time(float time) noexcept {
        if (!is_finite(time)) return "has a non-finite time";
        return detail::within_time_bound(time) ? nullptr : "has a time beyond +-1e9 s";
    }
    static const char* check_value(const glm::vec3& v, const char* kind) noexcept {
        const bool scale = kind[0] == 's';
        if (!is_finite(v)) return scale ? "has a non-finite scale" : "has a non-finite position";
        if (!detail::within_key_bound(v))
            return scale ? "has a scale component beyond +-1e18" : "has a position component beyond +-1e18";
        return nullptr;
    }
    static const char* check_value(const glm::quat& q, const char*) noexcept {
        if (!is_finite(q)) return "has a non-finite rotation";
        if (q.w == 0.0f && q.x == 0.0f && q.y == 0.0f && q.z == 0.0f) return "has a zero rotation quaternion";
        return nullptr;  // any other finite quaternion normalises safely
    }
    template <class T>
    static const char* check_tangents(const T* in, const T* out) noexcept {
        if ((in && !is_finite(*in)) || (out && !is_finite(*out))) return "has a non-finite tangent";
        if ((in && !detail::within_key_bound(*in)) || (out && !detail::within_key_bound(*out)))
            return "has a tangent component beyond +-1e18";
        return nullptr;
    }

    static glm::vec3 stored(const glm::vec3& v) noexcept { return v; }
    static glm::quat stored(const glm::quat& q) noexcept { return detail::normalize_rotation(q); }

    template <class T>
    status insert_one(detail::key_channel<T>& c, const char* kind, float time, const T& value,
                      const std::type_identity_t<T>* in, const std::type_identity_t<T>* out);

    // A template only so that separate compilation can declare its instantiation extern
    // (docs/build_modes.md); Key is always transform_key.
    template <class Key>
    status insert_all(const Key& k, const transform_tangents* t);

    template <class T>
    status assign(detail::key_channel<T>& c, const char* kind, std::span<const float> times, std::span<const T> values,
                  std::span<const T> in, std::span<const T> out);

    static errc errc_of(const char* why) noexcept {
        const std::string_view w(why);
        if (w.find("non-finite") != std::string_view::npos) return errc::non_finite;
        if (w.find("beyond") != std::string_view::npos) return errc::out_of_range;
        return errc::invalid_argument;
    }
    static channel first_channel(channel mask) noexcept {
        return has_channel(mask, channel::position)   ? channel::position
               : has_channel(mask, channel::rotation) ? channel::rotation
                                                      : channel::scale;
    }

    std::string name_;
    name_hash hash_;
    channel_mask channels_;
    float tension_ = 0.5f;
    float weights_[3] = {1.0f, 1.0f, 1.0f};
    detail::key_channel<glm::vec3> position_;
    detail::key_channel<glm::quat> rotation_;
    detail::key_channel<glm::vec3> scale_;
    bool shared_times_ = true;       ///< see keyed_times_equal()
    channel keyed_ = channel::none;  ///< the channels with at least one key
    detail::track_revision revision_;
};

// Adding keys is defined out of the class body, so that separate compilation can leave it to
// the implementation unit (docs/build_modes.md).
template <class T>
status transform_track::insert_one(detail::key_channel<T>& c, const char* kind, float time, const T& value,
                                   const std::type_identity_t<T>* in, const std::type_identity_t<T>* out) {
    const char* why = check_time(time);
    if (!why) why = check_value(value, kind);
    if (!why) why = check_tangents(in, out);
    if (why) return key_error(errc_of(why), kind, c.times.size(), time, why);
    c.insert(time, stored(value), in, out);
    update_keyed();
    shared_times_ = keyed_count() <= 1;  // conservative: an exact check would cost O(n) per key
    return {};
}

template <class Key>
status transform_track::insert_all(const Key& k, const transform_tangents* t) {
    // The index reported is the key's number on the first channel it goes to.
    const std::size_t index = size(first_channel(channels_));
    const char* why = check_time(k.time);
    if (!why) why = check_value(k.position, "position");
    if (!why) why = check_value(k.rotation, "rotation");
    if (!why) why = check_value(k.scale, "scale");
    if (!why && t) why = check_tangents(&t->in_position, &t->out_position);
    if (!why && t) why = check_tangents(&t->in_rotation, &t->out_rotation);
    if (!why && t) why = check_tangents(&t->in_scale, &t->out_scale);
    if (why) return key_error(errc_of(why), "", index, k.time, why);
    // Equal time arrays stay equal when the same time goes into each of them.
    const channel keyed_before = keyed_;
    const bool stays_shared =
        shared_times_ && (keyed_before == channel::none || keyed_before == (channels_ & channel::all));
    if (has_channel(channels_, channel::position))
        position_.insert(k.time, k.position, t ? &t->in_position : nullptr, t ? &t->out_position : nullptr);
    if (has_channel(channels_, channel::rotation))
        rotation_.insert(k.time, stored(k.rotation), t ? &t->in_rotation : nullptr, t ? &t->out_rotation : nullptr);
    if (has_channel(channels_, channel::scale))
        scale_.insert(k.time, k.scale, t ? &t->in_scale : nullptr, t ? &t->out_scale : nullptr);
    update_keyed();
    shared_times_ = stays_shared || keyed_count() <= 1;
    return {};
}

template <class T>
status transform_track::assign(detail::key_channel<T>& c, const char* kind, std::span<const float> times,
                               std::span<const T> values, std::span<const T> in, std::span<const T> out) {
    const std::size_t n = times.size();
    if (values.size() != n || (!in.empty() && in.size() != n) || (!out.empty() && out.size() != n))
        return error(std::string(kind) + " keys:", std::to_string(n) + " times, " + std::to_string(values.size()) +
                                                       " values, " + std::to_string(in.size()) + " in and " +
                                                       std::to_string(out.size()) +
                                                       " out tangents (tangents must be absent or one per key)");
    if (n > 0xFFFFFFFEu) return error(std::string(kind) + " keys:", "too many keys for 32-bit key indices");
    // Validate in input order, so the error names the key as the caller numbered it.
    for (std::size_t i = 0; i < n; ++i) {
        const char* why = check_time(times[i]);
        if (!why) why = check_value(values[i], kind);
        if (!why) why = check_tangents(in.empty() ? nullptr : &in[i], out.empty() ? nullptr : &out[i]);
        if (why) return key_error(errc_of(why), kind, i, times[i], why);
    }
    // Sort a permutation once (stable: keys at equal times keep their input order).
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    if (!std::is_sorted(times.begin(), times.end()))
        std::stable_sort(order.begin(), order.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return times[a] < times[b]; });
    detail::key_channel<T> next;
    next.mode = c.mode;
    next.times.reserve(n);
    next.values.reserve(n);
    const bool tangents = !in.empty() || !out.empty();
    if (tangents) {
        next.in.reserve(n);
        next.out.reserve(n);
    }
    for (const std::uint32_t i : order) {
        next.times.push_back(times[i]);
        next.values.push_back(stored(values[i]));
        if (tangents) {
            next.in.push_back(in.empty() ? detail::zero_tangent<T>() : in[i]);
            next.out.push_back(out.empty() ? detail::zero_tangent<T>() : out[i]);
        }
    }
    c = std::move(next);
    update_keyed();
    shared_times_ = keyed_times_equal();  // O(n), within the O(n log n) of the bulk path
    return {};
}

#ifdef ANIM_DEFAULT_INSTANTIATION
ANIM_DEFAULT_INSTANTIATION status transform_track::insert_all<transform_key>(const transform_key&,
                                                                             const transform_tangents*);
ANIM_DEFAULT_INSTANTIATION status transform_track::insert_one<glm::vec3>(detail::key_channel<glm::vec3>&, const char*,
                                                                         float, const glm::vec3&, const glm::vec3*,
                                                                         const glm::vec3*);
ANIM_DEFAULT_INSTANTIATION status transform_track::insert_one<glm::quat>(detail::key_channel<glm::quat>&, const char*,
                                                                         float, const glm::quat&, const glm::quat*,
                                                                         const glm::quat*);
ANIM_DEFAULT_INSTANTIATION status transform_track::assign<glm::vec3>(detail::key_channel<glm::vec3>&, const char*,
                                                                     std::span<const float>, std::span<const glm::vec3>,
                                                                     std::span<const glm::vec3>,
                                                                     std::span<const glm::vec3>);
ANIM_DEFAULT_INSTANTIATION status transform_track::assign<glm::quat>(detail::key_channel<glm::quat>&, const char*,
                                                                     std::span<const float>, std::span<const glm::quat>,
                                                                     std::span<const glm::quat>,
                                                                     std::span<const glm::quat>);
#endif

}  // namespace anim
