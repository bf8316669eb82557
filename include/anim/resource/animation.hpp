// SPDX-License-Identifier: MIT
#pragma once
// The Animation resource: a name, a length and two families of named tracks. It has no
// playback logic; it only samples. Share it as std::shared_ptr<const basic_animation> and do
// not modify it while it plays. Tracks are read through const views; the only way to change
// one is the reference add_*_track returns (docs/resource.md).

#include <anim/core/config.hpp>
#include <anim/core/hash.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/core/type_list.hpp>
#include <anim/resource/transform_plan.hpp>
#include <anim/resource/track_name_index.hpp>
#include <anim/resource/transform_track.hpp>
#include <anim/resource/sync_marker.hpp>
#include <anim/resource/trigger.hpp>
#include <anim/resource/variant_track.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <iterator>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

class compact_animation;    // resource/compact/compact_animation.hpp
struct compact_context;     // resource/compact/compact_animation.hpp
struct compact_lane_block;  // resource/compact/compact_animation.hpp
namespace detail {
struct compact_form_access;  // resource/compact/attach_compact.hpp

/// How a controller samples a compact form: through pointers, set by attach_compact, so that
/// only a unit that attaches a compact form compiles its decoding (docs/compact_clips.md,
/// "Cost"). The one instance is detail::compact_decoding (resource/compact/attach_compact.hpp);
/// each call is the compact_animation member of the same name and returns whether it sampled.
struct compact_sampler {
    bool (*sample)(const compact_animation& form, compact_context& context, std::span<transform> out, float time,
                   bool looped);
    bool (*sample_track)(const compact_animation& form, std::size_t track, float time, bool looped, transform& out);
    bool (*sample_lanes)(const compact_animation& form, compact_context& context, const soa_block* blocks,
                         compact_lane_block* out, std::size_t count, float time, bool looped);
    /// Sizes `context` and `lanes` for the blocks of `plan` (bind time); false if a block lies
    /// beyond the form's tracks (nothing changed).
    bool (*make_lanes)(const compact_animation& form, const transform_plan& plan, compact_context& context,
                       std::vector<compact_lane_block>& lanes);
};
}  // namespace detail

/// The value types variant tracks, node variables and attributes support by default. Extend
/// it with `default_value_types::append<my_type>`.
using default_value_types = type_list<float, double, int, std::int64_t, bool, glm::vec2, glm::vec3, glm::vec4,
                                      glm::ivec2, glm::ivec3, glm::quat, colour, std::string>;

template <class ValueTypes = default_value_types>
class basic_animation {
    static_assert(value_type_list<ValueTypes>, "ValueTypes must be an anim::type_list<...> without duplicates");

public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using variant_track = basic_variant_track<ValueTypes>;
    using trigger_type = trigger<value_type>;

    basic_animation() = default;
    explicit basic_animation(std::string name);
    basic_animation(const basic_animation&) = default;
    basic_animation(basic_animation&&) = default;
    basic_animation& operator=(const basic_animation&) = default;
    basic_animation& operator=(basic_animation&&) = default;
    ~basic_animation();

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }
    void set_name(std::string name) {
        name_ = std::move(name);
        hash_ = hash_name(name_);
    }

    float length() const noexcept { return length_; }
    status set_length(float length);

    // --- transform tracks --------------------------------------------------------------

    /// Creates the track, or returns the existing one of that name. References stay valid
    /// while tracks are added.
    transform_track& add_transform_track(std::string_view name, channel_mask channels = channel::all);
    const transform_track* find_transform_track(std::string_view name) const {
        return find_in(transform_tracks_, transform_index_, hash_name(name), name);
    }
    const transform_track* find_transform_track(name_hash hash) const {
        return find_in(transform_tracks_, transform_index_, hash);
    }
    const std::deque<transform_track>& transform_tracks() const noexcept { return transform_tracks_; }
    /// What controllers sample the transform tracks through (resource/transform_plan.hpp):
    /// made on first use and again after a track changed; safe to call from several threads.
    std::shared_ptr<const detail::transform_plan> sampling_plan() const { return plan_cache_.get(transform_tracks_); }

    // --- variant tracks ----------------------------------------------------------------

    /// Creates a track of type T (or returns the existing one of that name and type). A
    /// track of another type with that name is an error.
    template <class T>
    result<typed_variant_track<T, variant_track>> add_variant_track(std::string_view name,
                                                                    interpolation mode = interpolation::linear) {
        static_assert(ValueTypes::template contains<T>, "T is not in the animation's value type list");
        // Only T's sampling and blending are compiled here (resource/variant_track.hpp).
        auto track = add_variant_track_of_kind(name, variant_track::value_kind::template of<T>(), mode);
        if (!track) return track.error();
        return typed_variant_track<T, variant_track>(*track);
    }

    /// Run-time typed variant: `type_index` is the position in the value type list.
    result<variant_track*> add_variant_track(std::string_view name, std::size_t type_index,
                                             interpolation mode = interpolation::linear);
    const variant_track* find_variant_track(std::string_view name) const {
        return find_in(variant_tracks_, variant_index_, hash_name(name), name);
    }
    const variant_track* find_variant_track(name_hash hash) const {
        return find_in(variant_tracks_, variant_index_, hash);
    }
    const std::deque<variant_track>& variant_tracks() const noexcept { return variant_tracks_; }

    // --- triggers ------------------------------------------------------------------------

    status add_trigger(float time, value_type payload);
    /// Bulk path: adds all of `triggers` in one step, sorted once (O(n log n) for any input
    /// order). The result equals adding them one by one in input order: at equal times the
    /// existing triggers come first, then the new ones in input order. Atomic: on an error
    /// (naming the trigger by its index in `triggers`) nothing changes.
    status add_triggers(std::vector<trigger_type> triggers);
    std::span<const trigger_type> triggers() const noexcept { return triggers_; }

    // --- sync markers (docs/sync.md, "Sync markers") ----------------------------------------

    /// Adds a named marker at `time`, which must be finite and within [0, length]; the list
    /// stays sorted by time (equal times keep the order added). Nothing changes on error.
    status add_sync_marker(std::string_view name, float time) { return markers_.add(name_, name, time, length_); }
    std::span<const sync_marker> sync_markers() const noexcept { return markers_.view(); }

    /// Checks the whole resource: every track has keys (a transform track on at least one
    /// channel) and every key time and trigger lies in [0, length]. Returns the first problem found, naming the track and key.
    status validate() const;

    /// The quantised form of the transform tracks that controllers sample instead of them,
    /// or null; set only through anim::attach_compact, which checks it against the tracks
    /// (docs/compact_clips.md, "Playing compact clips").
    const std::shared_ptr<const compact_animation>& compact_form() const noexcept { return compact_; }
    /// How controllers sample compact_form(): null exactly when it is null.
    const detail::compact_sampler* compact_sampler() const noexcept { return compact_ ? compact_sampler_ : nullptr; }

private:
    friend struct detail::compact_form_access;
    transform_track* find_transform_track_mutable(name_hash hash, std::string_view name) {
        return const_cast<transform_track*>(find_in(transform_tracks_, transform_index_, hash, name));
    }

    static const char* channel_label(channel c) noexcept {
        return c == channel::rotation ? "rotation " : c == channel::scale ? "scale " : "position ";
    }

    /// `keys` prefixes the key number ("rotation " for a transform channel, "" otherwise);
    /// an empty list is an error only when `keys` is empty (a transform channel may be unkeyed).
    status check_times(const char* family, const std::string& track, std::span<const float> times,
                       const char* keys = "") const {
        const std::string where = std::string(family) + " '" + track + "' of animation '" + name_ + "'";
        if (times.empty() && keys[0] == '\0') return {errc::empty_track, where + " has no keys"};
        for (std::size_t i = 0; i < times.size(); ++i)
            if (times[i] < 0.0f || times[i] > length_)
                return {errc::out_of_range, where + ": " + keys + "key #" + std::to_string(i) + " at time " +
                                                std::to_string(times[i]) + " lies outside [0, " +
                                                std::to_string(length_) + "]"};
        return {};
    }

    // O(1) through the index, whatever the number of tracks (docs/resource.md).
    template <class Track>
    static const Track* find_in(const std::deque<Track>& tracks, const detail::track_name_index& index, name_hash hash,
                                std::string_view name) {
        for (auto i = index.first(hash); i != detail::track_name_index::none; i = index.next(i))
            if (tracks[i].name() == name) return &tracks[i];
        return nullptr;
    }
    template <class Track>
    static const Track* find_in(const std::deque<Track>& tracks, const detail::track_name_index& index,
                                name_hash hash) {
        const auto i = index.first(hash);
        return i == detail::track_name_index::none ? nullptr : &tracks[i];
    }
    /// Appends a track and indexes it; on failure neither changes.
    template <class Track, class... Args>
    static Track& append(std::deque<Track>& tracks, detail::track_name_index& index, name_hash hash, Args&&... args) {
        index.add(hash);
#if ANIM_HAS_EXCEPTIONS
        try {
            return tracks.emplace_back(std::forward<Args>(args)...);
        } catch (...) {
            index.remove_last(hash);
            throw;
        }
#else
        return tracks.emplace_back(std::forward<Args>(args)...);
#endif
    }

    std::string name_;
    name_hash hash_ = hash_name("");
    float length_ = 0.0f;
    std::deque<transform_track> transform_tracks_;
    std::deque<variant_track> variant_tracks_;
    detail::track_name_index transform_index_, variant_index_;  ///< positions in the deques by name hash

    result<variant_track*> add_variant_track_of_kind(std::string_view name, typename variant_track::value_kind kind,
                                                     interpolation mode);
    std::vector<trigger_type> triggers_;
    detail::sync_marker_list markers_;
    detail::transform_plan_cache plan_cache_;  ///< copies start empty
    /// The compact form (attach_compact.hpp); copies share it, it is immutable.
    std::shared_ptr<const compact_animation> compact_;
    const detail::compact_sampler* compact_sampler_ = nullptr;  ///< set with compact_
};

// Defined out of the class body, like the other calls that do work below, so that separate
// compilation leaves them to the implementation unit (docs/build_modes.md).
template <class ValueTypes>
basic_animation<ValueTypes>::basic_animation(std::string name) : name_(std::move(name)), hash_(hash_name(name_)) {}

template <class ValueTypes>
basic_animation<ValueTypes>::~basic_animation() = default;

template <class ValueTypes>
status basic_animation<ValueTypes>::set_length(float length) {
    if (!is_finite(length)) return {errc::non_finite, "animation '" + name_ + "': length is not finite"};
    if (length < 0.0f)
        return {errc::invalid_argument, "animation '" + name_ + "': length " + std::to_string(length) + " is negative"};
    if (length > max_key_time)  // the bound of key times (docs/resource.md, "Limits")
        return {errc::out_of_range, "animation '" + name_ + "': length " + std::to_string(length) + " is beyond 1e9 s"};
    length_ = length;
    return {};
}

template <class ValueTypes>
auto basic_animation<ValueTypes>::add_transform_track(std::string_view name, channel_mask channels)
    -> transform_track& {
    const name_hash hash = hash_name(name);
    if (auto* existing = find_transform_track_mutable(hash, name)) return *existing;
    return append(transform_tracks_, transform_index_, hash, std::string(name), channels);
}

template <class ValueTypes>
status basic_animation<ValueTypes>::add_trigger(float time, value_type payload) {
    if (!is_finite(time))
        return {errc::non_finite,
                "animation '" + name_ + "': trigger #" + std::to_string(triggers_.size()) + " has a non-finite time"};
    auto at = std::upper_bound(triggers_.begin(), triggers_.end(), time,
                               [](float t, const trigger_type& tr) { return t < tr.time; });
    triggers_.insert(at, trigger_type{time, std::move(payload)});
    return {};
}

template <class ValueTypes>
status basic_animation<ValueTypes>::add_triggers(std::vector<trigger_type> triggers) {
    for (std::size_t i = 0; i < triggers.size(); ++i)
        if (!is_finite(triggers[i].time))
            return {errc::non_finite, "animation '" + name_ + "': add_triggers: trigger #" + std::to_string(i) +
                                          " has a non-finite time"};
    const auto by_time = [](const trigger_type& a, const trigger_type& b) { return a.time < b.time; };
    std::stable_sort(triggers.begin(), triggers.end(), by_time);
    triggers_.reserve(triggers_.size() + triggers.size());  // the only step that may fail
    const auto old_end = static_cast<std::ptrdiff_t>(triggers_.size());
    std::move(triggers.begin(), triggers.end(), std::back_inserter(triggers_));
    // Stable: at equal times the existing triggers stay before the new ones.
    std::inplace_merge(triggers_.begin(), triggers_.begin() + old_end, triggers_.end(), by_time);
    return {};
}

template <class ValueTypes>
status basic_animation<ValueTypes>::validate() const {
    for (const auto& t : transform_tracks_) {
        if (t.empty())
            return {errc::empty_track, "transform track '" + t.name() + "' of animation '" + name_ + "' has no keys"};
        for (const channel c : {channel::position, channel::rotation, channel::scale})
            if (auto s = check_times("transform track", t.name(), t.times(c), channel_label(c)); !s) return s;
    }
    for (const auto& t : variant_tracks_)
        if (auto s = check_times("variant track", t.name(), t.times()); !s) return s;
    for (std::size_t i = 0; i < triggers_.size(); ++i)
        if (triggers_[i].time < 0.0f || triggers_[i].time > length_)
            return {errc::out_of_range, "animation '" + name_ + "': trigger #" + std::to_string(i) + " at time " +
                                            std::to_string(triggers_[i].time) + " lies outside [0, " +
                                            std::to_string(length_) + "]"};
    return markers_.check(name_, length_);
}

template <class ValueTypes>
auto basic_animation<ValueTypes>::add_variant_track(std::string_view name, std::size_t type_index, interpolation mode)
    -> result<variant_track*> {
    if (type_index >= ValueTypes::size)
        return status{errc::out_of_range, "variant track '" + std::string(name) + "': type index " +
                                              std::to_string(type_index) + " is not in the value type list"};
    return add_variant_track_of_kind(name, variant_track::value_kind::at(type_index), mode);
}

template <class ValueTypes>
auto basic_animation<ValueTypes>::add_variant_track_of_kind(std::string_view name,
                                                            typename variant_track::value_kind kind, interpolation mode)
    -> result<variant_track*> {
    const std::size_t type_index = kind.index();
    const name_hash hash = hash_name(name);
    if (auto* existing = const_cast<variant_track*>(find_in(variant_tracks_, variant_index_, hash, name))) {
        if (existing->type_index() != type_index)
            return status{errc::duplicate_name, "variant track '" + std::string(name) + "' already exists with type " +
                                                    existing->type_name() + ", requested " +
                                                    variant_track::type_name_of(type_index)};
        return existing;
    }
    return &append(variant_tracks_, variant_index_, hash, std::string(name), kind, mode);
}

using animation = basic_animation<>;

#ifdef ANIM_DEFAULT_INSTANTIATION
ANIM_DEFAULT_INSTANTIATION class basic_animation<default_value_types>;
ANIM_DEFAULT_INSTANTIATION class basic_variant_track<default_value_types>;
// Adding keys of each default value type to a variant track (add_key<T>, set_keys<T>), and the
// table of each type's sampling and blending; the list repeats default_value_types above.
static_assert(default_value_types::size == 13, "list every default value type below");
#define ANIM_VARIANT_TRACK_KEYS(T)                                                                                   \
    ANIM_DEFAULT_INSTANTIATION status basic_variant_track<default_value_types>::insert<T>(float, const T&, const T*, \
                                                                                          const T*);                 \
    ANIM_DEFAULT_INSTANTIATION status basic_variant_track<default_value_types>::assign<T>(                           \
        std::span<const float>, std::span<const T>, std::span<const T>, std::span<const T>);                         \
    ANIM_DEFAULT_INSTANTIATION const basic_variant_track<default_value_types>::ops_type*                             \
    basic_variant_track<default_value_types>::ops_for<T>() noexcept
ANIM_VARIANT_TRACK_KEYS(float);
ANIM_VARIANT_TRACK_KEYS(double);
ANIM_VARIANT_TRACK_KEYS(int);
ANIM_VARIANT_TRACK_KEYS(std::int64_t);
ANIM_VARIANT_TRACK_KEYS(bool);
ANIM_VARIANT_TRACK_KEYS(glm::vec2);
ANIM_VARIANT_TRACK_KEYS(glm::vec3);
ANIM_VARIANT_TRACK_KEYS(glm::vec4);
ANIM_VARIANT_TRACK_KEYS(glm::ivec2);
ANIM_VARIANT_TRACK_KEYS(glm::ivec3);
ANIM_VARIANT_TRACK_KEYS(glm::quat);
ANIM_VARIANT_TRACK_KEYS(colour);
ANIM_VARIANT_TRACK_KEYS(std::string);
#undef ANIM_VARIANT_TRACK_KEYS
#endif

}  // namespace anim
