#pragma once
// Transform track: keyed position / rotation / scale of one node or bone. Keys are stored as
// structure-of-arrays so sampling touches only the channels it needs.

#include <anim/core/hash.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/resource/sampling.hpp>

#include <algorithm>
#include <string>
#include <string_view>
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

class transform_track {
public:
    explicit transform_track(std::string name, channel_mask channels = channel::all)
        : name_(std::move(name)), hash_(hash_name(name_)), channels_(channels) {}

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }

    channel_mask channels() const noexcept { return channels_; }
    void set_channels(channel_mask mask) noexcept { channels_ = mask; }

    interpolation mode() const noexcept { return mode_; }
    void set_interpolation(interpolation mode) noexcept { mode_ = mode; }
    float tension() const noexcept { return tension_; }
    status set_tension(float tension) {
        if (!is_finite(tension)) return error("tension", "is not finite", errc::non_finite);
        tension_ = tension;
        return {};
    }

    /// Blend weight of one channel (default 1); scales the instance weight when applied.
    float weight(channel c) const noexcept { return weights_[slot(c)]; }
    status set_weight(channel c, float w) {
        if (!is_finite(w) || w < 0.0f) return error("weight", "must be finite and >= 0");
        if (c == channel::all) weights_[0] = weights_[1] = weights_[2] = w;
        else weights_[slot(c)] = w;
        return {};
    }

    std::size_t size() const noexcept { return times_.size(); }
    bool empty() const noexcept { return times_.empty(); }
    bool has_tangents() const noexcept { return !position_tangents_.in.empty(); }

    std::span<const float> times() const noexcept { return times_; }
    std::span<const glm::vec3> positions() const noexcept { return positions_; }
    std::span<const glm::quat> rotations() const noexcept { return rotations_; }
    std::span<const glm::vec3> scales() const noexcept { return scales_; }

    transform_key key(std::size_t i) const {
        return {times_[i], positions_[i], rotations_[i], scales_[i]};
    }
    transform_tangents tangents(std::size_t i) const {
        if (!has_tangents()) return {};
        return {position_tangents_.in[i], position_tangents_.out[i], rotation_tangents_.in[i],
                rotation_tangents_.out[i],  scale_tangents_.in[i],    scale_tangents_.out[i]};
    }

    /// Inserts a key keeping keys sorted by time (a key at an existing time goes after it).
    /// Rejects non-finite components and zero rotations; the track is unchanged on error.
    status add_key(const transform_key& k) { return insert(k, nullptr); }
    status add_key(const transform_key& k, const transform_tangents& t) { return insert(k, &t); }

    void clear() {
        times_.clear();
        positions_.clear();
        rotations_.clear();
        scales_.clear();
        position_tangents_ = {};
        rotation_tangents_ = {};
        scale_tangents_ = {};
    }

    /// Samples the channels in `mask` into `out`; others are left untouched.
    void sample(float t, float length, bool looped, frame_hint& hint, transform& out,
                channel_mask mask = channel::all) const {
        if (times_.empty()) return;
        const key_segment seg = find_segment(times_, t, length, looped, hint);
        mask = mask & channels_;
        if (mode_ == interpolation::linear || mode_ == interpolation::step || seg.first == seg.second) {
            sample_linear(seg, mask, out);  // the common case, kept free of the generic dispatch
            return;
        }
        if (has_channel(mask, channel::position))
            out.position = sample_channel<glm::vec3>(positions_, position_tangents_.in, position_tangents_.out,
                                                     effective_interpolation<glm::vec3>(mode_), tension_, looped, seg);
        if (has_channel(mask, channel::rotation))
            out.rotation = sample_channel<glm::quat>(rotations_, rotation_tangents_.in, rotation_tangents_.out,
                                                     effective_interpolation<glm::quat>(mode_), tension_, looped, seg);
        if (has_channel(mask, channel::scale))
            out.scale = sample_channel<glm::vec3>(scales_, scale_tangents_.in, scale_tangents_.out,
                                                  effective_interpolation<glm::vec3>(mode_), tension_, looped, seg);
    }

    transform sample(float t, float length, bool looped, frame_hint& hint) const {
        transform out;
        sample(t, length, looped, hint, out);
        return out;
    }

    /// The first key: the reference pose that additive blending subtracts.
    transform reference() const {
        transform r;
        if (!times_.empty()) r = {positions_[0], rotations_[0], scales_[0]};
        return r;
    }

private:
    void sample_linear(const key_segment& seg, channel_mask mask, transform& out) const {
        const std::size_t i = seg.first, j = seg.second;
        if (i == j || mode_ == interpolation::step) {
            if (has_channel(mask, channel::position)) out.position = positions_[i];
            if (has_channel(mask, channel::rotation)) out.rotation = rotations_[i];
            if (has_channel(mask, channel::scale)) out.scale = scales_[i];
            return;
        }
        const float f = seg.factor;
        if (has_channel(mask, channel::position)) out.position = positions_[i] + (positions_[j] - positions_[i]) * f;
        if (has_channel(mask, channel::rotation)) out.rotation = slerp_shortest(rotations_[i], rotations_[j], f);
        if (has_channel(mask, channel::scale)) out.scale = scales_[i] + (scales_[j] - scales_[i]) * f;
    }

    static constexpr std::size_t slot(channel c) noexcept {
        return c == channel::rotation ? 1 : c == channel::scale ? 2 : 0;
    }

    // Non-finite input reports errc::non_finite, as everywhere else in the library.
    status error(std::string_view what, std::string_view why, errc code = errc::invalid_argument) const {
        return {code, "transform track '" + name_ + "': " + std::string(what) + " " + std::string(why)};
    }

    status key_error(errc code, std::string_view why, float time) const {
        return {code, "transform track '" + name_ + "': key #" + std::to_string(times_.size()) + " (time " +
                          std::to_string(time) + ") " + std::string(why)};
    }

    template <class T>
    struct channel_tangents {
        std::vector<T> in, out;
    };

    status insert(const transform_key& k, const transform_tangents* t) {
        if (!is_finite(k.time)) return key_error(errc::non_finite, "has a non-finite time", k.time);
        if (!is_finite(k.position)) return key_error(errc::non_finite, "has a non-finite position", k.time);
        if (!is_finite(k.rotation)) return key_error(errc::non_finite, "has a non-finite rotation", k.time);
        if (!is_finite(k.scale)) return key_error(errc::non_finite, "has a non-finite scale", k.time);
        const float len = glm::length(k.rotation);
        if (!(len > 1e-6f)) return key_error(errc::invalid_argument, "has a zero rotation quaternion", k.time);
        if (t && !(is_finite(t->in_position) && is_finite(t->out_position) && is_finite(t->in_rotation) &&
                   is_finite(t->out_rotation) && is_finite(t->in_scale) && is_finite(t->out_scale)))
            return key_error(errc::non_finite, "has a non-finite tangent", k.time);

        const auto at = static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), k.time) - times_.begin());
        const auto pos = [at](auto& v) { return v.begin() + static_cast<std::ptrdiff_t>(at); };
        if (t && !has_tangents()) {
            // Keys added before the first tangent get zero tangents.
            for (auto* c : {&position_tangents_, &scale_tangents_}) c->in.resize(times_.size()), c->out.resize(times_.size());
            rotation_tangents_.in.resize(times_.size(), glm::quat(0, 0, 0, 0));
            rotation_tangents_.out.resize(times_.size(), glm::quat(0, 0, 0, 0));
        }
        times_.insert(pos(times_), k.time);
        positions_.insert(pos(positions_), k.position);
        rotations_.insert(pos(rotations_), k.rotation / len);
        scales_.insert(pos(scales_), k.scale);
        // `t` too: on an empty track the resize above leaves the arrays empty, so
        // has_tangents() alone would drop the first key's tangents.
        if (t || has_tangents()) {
            const transform_tangents tk = t ? *t : transform_tangents{};
            position_tangents_.in.insert(pos(position_tangents_.in), tk.in_position);
            position_tangents_.out.insert(pos(position_tangents_.out), tk.out_position);
            rotation_tangents_.in.insert(pos(rotation_tangents_.in), tk.in_rotation);
            rotation_tangents_.out.insert(pos(rotation_tangents_.out), tk.out_rotation);
            scale_tangents_.in.insert(pos(scale_tangents_.in), tk.in_scale);
            scale_tangents_.out.insert(pos(scale_tangents_.out), tk.out_scale);
        }
        return {};
    }

    std::string name_;
    name_hash hash_;
    channel_mask channels_;
    interpolation mode_ = interpolation::linear;
    float tension_ = 0.5f;
    float weights_[3] = {1.0f, 1.0f, 1.0f};
    std::vector<float> times_;
    std::vector<glm::vec3> positions_;
    std::vector<glm::quat> rotations_;
    std::vector<glm::vec3> scales_;
    channel_tangents<glm::vec3> position_tangents_;
    channel_tangents<glm::quat> rotation_tangents_;
    channel_tangents<glm::vec3> scale_tangents_;
};

}  // namespace anim
