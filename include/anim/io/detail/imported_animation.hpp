// SPDX-License-Identifier: MIT
#pragma once
// Importer-side form of an animation: per-channel key arrays as the file stores them, built
// into an anim::animation in one step once the whole file has been read (so a failure never
// leaves a half-built animation). Shared by the assimp and glTF importers.

#include <anim/core/config.hpp>
#include <anim/resource/animation.hpp>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace anim::io::detail {

template <class T>
struct imported_channel {
    std::vector<float> times;
    std::vector<T> values;
    std::vector<T> in_tangents, out_tangents;  // empty unless mode == cubic
    interpolation mode = interpolation::linear;
    bool present() const noexcept { return !times.empty(); }
};

struct imported_transform_track {
    std::string name;
    imported_channel<glm::vec3> position;
    imported_channel<glm::quat> rotation;
    imported_channel<glm::vec3> scale;

    channel_mask mask() const noexcept {
        channel m = channel::none;
        if (position.present()) m = m | channel::position;
        if (rotation.present()) m = m | channel::rotation;
        if (scale.present()) m = m | channel::scale;
        return m;
    }
};

struct imported_float_track {
    std::string name;
    imported_channel<float> keys;
};

struct imported_animation {
    std::string name;
    float length = 0.0f;
    std::vector<imported_transform_track> transforms;
    std::vector<imported_float_track> floats;
};

ANIM_COMPILED_INLINE status fill_transform_track(transform_track& track, const imported_transform_track& in);

/// The key-time rule of every reader (docs/io.md, "Key times"): when the earliest key of
/// the animation lies before 0, every key time is shifted by the same amount so that the
/// clip starts at 0, and a warning says so. (Key order does not matter: the tracks'
/// bulk paths sort.) The length is at least the last key.
ANIM_COMPILED_INLINE void normalise_key_times(imported_animation& a, std::string_view source,
                                              std::vector<std::string>& warnings);

/// Builds the finished animation; `source` (the file) prefixes any error. Applies the
/// key-time rule first (normalise_key_times).
template <class ValueTypes>
result<std::shared_ptr<basic_animation<ValueTypes>>> build_animation(imported_animation& in, std::string_view source,
                                                                     std::vector<std::string>& warnings) {
    normalise_key_times(in, source, warnings);
    auto out = std::make_shared<basic_animation<ValueTypes>>(in.name);
    const std::string where = std::string(source) + ": animation '" + in.name + "'";
    if (auto s = out->set_length(in.length); !s) return status{s.code(), where + ": " + s.message()};
    for (const auto& t : in.transforms) {
        const channel_mask mask = t.mask();
        if (mask == channel::none) continue;
        if (out->find_transform_track(t.name))
            return status{errc::duplicate_name, where + ": two transform tracks for node '" + t.name + "'"};
        auto& track = out->add_transform_track(t.name, mask);
        if (auto s = fill_transform_track(track, t); !s) return status{s.code(), where + ": " + s.message()};
    }
    if constexpr (ValueTypes::template contains<float>) {
        for (const auto& t : in.floats) {
            auto track = out->template add_variant_track<float>(t.name, t.keys.mode);
            if (!track) return status{track.error().code(), where + ": " + track.error().message()};
            // The bulk path: sorted once, O(n log n) in any key order.
            if (auto s = track->set_keys(t.keys.times, t.keys.values, t.keys.in_tangents, t.keys.out_tangents); !s)
                return status{s.code(), where + ": " + s.message()};
        }
    } else if (!in.floats.empty()) {
        warnings.push_back(where + ": " + std::to_string(in.floats.size()) +
                           " morph weight tracks left out: the value-type list has no float");
    }
    return out;
}

}  // namespace anim::io::detail

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

ANIM_COMPILED_INLINE status fill_transform_track(transform_track& track, const imported_transform_track& in) {
    if (in.position.present()) {
        track.set_interpolation(channel::position, in.position.mode);
        if (auto s = track.set_position_keys(in.position.times, in.position.values, in.position.in_tangents,
                                             in.position.out_tangents);
            !s)
            return s;
    }
    if (in.rotation.present()) {
        track.set_interpolation(channel::rotation, in.rotation.mode);
        if (auto s = track.set_rotation_keys(in.rotation.times, in.rotation.values, in.rotation.in_tangents,
                                             in.rotation.out_tangents);
            !s)
            return s;
    }
    if (in.scale.present()) {
        track.set_interpolation(channel::scale, in.scale.mode);
        if (auto s = track.set_scale_keys(in.scale.times, in.scale.values, in.scale.in_tangents, in.scale.out_tangents);
            !s)
            return s;
    }
    return {};
}

ANIM_COMPILED_INLINE void normalise_key_times(imported_animation& a, std::string_view source,
                                              std::vector<std::string>& warnings) {
    float earliest = 0.0f;
    float latest = 0.0f;
    const auto scan = [&](const std::vector<float>& times) {
        for (const float t : times) earliest = std::min(earliest, t), latest = std::max(latest, t);
    };
    for (const auto& t : a.transforms) scan(t.position.times), scan(t.rotation.times), scan(t.scale.times);
    for (const auto& t : a.floats) scan(t.keys.times);
    if (earliest < 0.0f) {
        const auto shift = [&](std::vector<float>& times) {
            for (float& t : times) t -= earliest;
        };
        for (auto& t : a.transforms) shift(t.position.times), shift(t.rotation.times), shift(t.scale.times);
        for (auto& t : a.floats) shift(t.keys.times);
        latest -= earliest;
        a.length -= earliest;
        warnings.push_back(std::string(source) + ": animation '" + a.name + "': the earliest key lies at " +
                           std::to_string(earliest) + " s; every key is shifted by " + std::to_string(-earliest) +
                           " s so that the clip starts at 0");
    }
    a.length = std::max(a.length, latest);
}

}  // namespace anim::io::detail
#endif
