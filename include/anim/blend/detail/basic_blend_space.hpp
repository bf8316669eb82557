// SPDX-License-Identifier: MIT
#pragma once
// What the 1D and 2D blend spaces share (docs/blend_spaces.md): samples, parameter, weights and
// the clips' instances. A Geometry says what a position is and how it turns into weights:
//   using position_type;                              float or glm::vec2
//   static status check(span<const position_type>, const std::string& who);
//   static void weights(span<const position_type>, position_type, span<float> out) noexcept;
//   static bool finite(position_type) noexcept;

#include <anim/blend/detail/blended_clips.hpp>
#include <anim/core/status.hpp>

#include <cstddef>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace anim::detail {

template <class Controller, class Geometry>
class basic_blend_space {
public:
    using controller_type = Controller;
    using animation_ptr = typename Controller::animation_ptr;
    using position_type = typename Geometry::position_type;

    /// A clip and its place.
    struct sample {
        animation_ptr clip;
        position_type position{};
    };

    /// Replaces the samples (any order): each clip non-null and used once, the positions as the
    /// geometry requires (docs/blend_spaces.md, "Rules"); otherwise an error that changes
    /// nothing. Not while started.
    status set_samples(std::span<const sample> samples) {
        std::vector<animation_ptr> clips;
        std::vector<position_type> positions;
        clips.reserve(samples.size());
        positions.reserve(samples.size());
        for (const auto& s : samples) {
            clips.push_back(s.clip);
            positions.push_back(s.position);
        }
        if (clips_.started())
            return clips_.error(errc::invalid_state, "set_samples",
                                "cannot change the samples while started (stop first)");
        if (auto s = Geometry::check(positions, clips_.who("set_samples")); !s) return s;
        if (auto s = clips_.set_clips(clips, "set_samples"); !s) return s;
        positions_ = std::move(positions);
        weights_.assign(positions_.size(), 0.0f);
        next_.assign(positions_.size(), 0.0f);  // set_parameter's scratch: no allocation per frame
        return {};
    }
    status set_samples(std::initializer_list<sample> samples) {
        return set_samples(std::span<const sample>(samples.begin(), samples.size()));
    }

    /// Plays every clip (looped, in `layer`) weighted for `parameter`, fading in over `fade`.
    status start(Controller& c, position_type parameter, unsigned layer = 0, float fade = 0.0f) {
        if (!Geometry::finite(parameter))
            return c.report(clips_.error(errc::non_finite, "start", "parameter is not finite"));
        if (clips_.started())
            return c.report(clips_.error(errc::invalid_state, "start", "already started (stop first)"));
        Geometry::weights(positions_, parameter, next_);
        if (auto s = clips_.start(c, layer, fade, next_, "start"); !s) return s;
        commit(parameter);
        return {};
    }

    /// Each frame: the weights for `parameter`, at once or over `fade` seconds. A non-finite
    /// parameter is an error and changes nothing.
    status set_parameter(Controller& c, position_type parameter, float fade = 0.0f) {
        if (!Geometry::finite(parameter))
            return c.report(clips_.error(errc::non_finite, "set_parameter", "parameter is not finite"));
        Geometry::weights(positions_, parameter, next_);
        if (auto s = clips_.set_weights(c, next_, fade, "set_parameter"); !s) return s;
        commit(parameter);
        return {};
    }

    /// A factor r on every clip's speed, applied from the next start or set_parameter: the
    /// clips' common cycle lasts D* / r (docs/blend_spaces.md, "Keeping the clips in step").
    /// Not finite: an error that changes nothing.
    status set_playback_rate(float rate) { return clips_.set_playback_rate(rate, "set_playback_rate"); }
    float playback_rate() const noexcept { return clips_.playback_rate(); }
    /// The speed last given to sample i's instance: r * L_i / D*, D* = sum of weight * length.
    float speed(std::size_t i) const noexcept { return clips_.speed(i); }

    /// Fades out and removes the clips' instances over `fade` seconds.
    status stop(Controller& c, float fade = 0.0f) { return clips_.stop(c, fade, "stop"); }

    const std::string& name() const noexcept { return clips_.name(); }
    bool started() const noexcept { return clips_.started(); }
    std::size_t size() const noexcept { return positions_.size(); }
    const animation_ptr& clip(std::size_t i) const noexcept { return clips_.clip(i); }
    position_type position(std::size_t i) const noexcept { return positions_[i]; }
    /// The parameter of the last successful start or set_parameter.
    position_type parameter() const noexcept { return parameter_; }
    /// The weights last given to the clips, in sample order; they sum to 1.
    std::span<const float> weights() const noexcept { return weights_; }

protected:
    basic_blend_space(const char* kind, std::string name) : clips_(kind, std::move(name)) {}

private:
    void commit(position_type parameter) {
        parameter_ = parameter;
        weights_.swap(next_);
    }

    blended_clips<Controller> clips_;
    std::vector<position_type> positions_;
    std::vector<float> weights_;
    std::vector<float> next_;
    position_type parameter_{};
};

}  // namespace anim::detail
