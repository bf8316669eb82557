// SPDX-License-Identifier: MIT
#pragma once
// Importer-side form of an animation: per-channel key arrays as the file stores them, built
// into an anim::animation in one step once the whole file has been read (so a failure never
// leaves a half-built animation). Shared by the assimp and glTF importers.

#include <anim/resource/animation.hpp>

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

inline status fill_transform_track(transform_track& track, const imported_transform_track& in) {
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

/// Builds the finished animation; `source` (the file) prefixes any error.
inline result<std::shared_ptr<animation>> build_animation(const imported_animation& in, std::string_view source) {
    auto out = std::make_shared<animation>(in.name);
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
    for (const auto& t : in.floats) {
        auto track = out->add_variant_track<float>(t.name, t.keys.mode);
        if (!track) return status{track.error().code(), where + ": " + track.error().message()};
        const bool tangents = !t.keys.in_tangents.empty();
        for (std::size_t k = 0; k < t.keys.times.size(); ++k) {
            status s = tangents ? track->add_key(t.keys.times[k], t.keys.values[k], t.keys.in_tangents[k],
                                                 t.keys.out_tangents[k])
                                : track->add_key(t.keys.times[k], t.keys.values[k]);
            if (!s) return status{s.code(), where + ": " + s.message()};
        }
    }
    return out;
}

}  // namespace anim::io::detail
