// SPDX-License-Identifier: MIT
#pragma once
// A 2D blend space: clips placed on a plane (sideways and forward speed, say), blended by a
// 2D parameter with gradient band interpolation (docs/blend_spaces.md). An ordinary user of the controller's public calls: it plays one
// instance per clip and sets their weights.

#include <anim/blend/blend_weights.hpp>
#include <anim/blend/detail/blended_clips.hpp>
#include <anim/core/status.hpp>

#include <glm/vec2.hpp>

#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace anim {

template <class Controller>
class blend_space_2d {
public:
    using controller_type = Controller;
    using animation_ptr = typename Controller::animation_ptr;

    /// A clip and its place on the plane.
    struct sample {
        animation_ptr clip;
        glm::vec2 position{0.0f, 0.0f};
    };

    /// `name` appears in error messages and names the sync group of the clips.
    explicit blend_space_2d(std::string name = "blend_space_2d") : clips_("blend_space_2d", std::move(name)) {}

    /// Replaces the samples (any order). At least 3, each clip non-null and used once, each
    /// position finite and different from the others; otherwise an error that changes
    /// nothing. Not while started.
    status set_samples(std::span<const sample> samples) {
        std::vector<animation_ptr> clips;
        std::vector<glm::vec2> positions;
        clips.reserve(samples.size());
        positions.reserve(samples.size());
        for (const auto& s : samples) {
            clips.push_back(s.clip);
            positions.push_back(s.position);
        }
        if (clips_.started())
            return clips_.error(errc::invalid_state, "set_samples",
                                "cannot change the samples while started (stop first)");
        if (auto s = check_blend_positions_2d(positions, clips_.who("set_samples")); !s) return s;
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
    status start(Controller& c, glm::vec2 parameter, unsigned layer = 0, float fade = 0.0f) {
        if (!finite(parameter)) return c.report(clips_.error(errc::non_finite, "start", "parameter is not finite"));
        if (clips_.started())
            return c.report(clips_.error(errc::invalid_state, "start", "already started (stop first)"));
        gradient_band_weights(positions_, parameter, scratch());
        if (auto s = clips_.start(c, layer, fade, next_, "start"); !s) return s;
        commit(parameter);
        return {};
    }

    /// Each frame: the weights for `parameter` (anywhere on the plane; docs/blend_spaces.md,
    /// "Outside the samples"), at once or over `fade` seconds. A non-finite parameter is an
    /// error and changes nothing.
    status set_parameter(Controller& c, glm::vec2 parameter, float fade = 0.0f) {
        if (!finite(parameter))
            return c.report(clips_.error(errc::non_finite, "set_parameter", "parameter is not finite"));
        gradient_band_weights(positions_, parameter, scratch());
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
    glm::vec2 position(std::size_t i) const noexcept { return positions_[i]; }
    /// The parameter of the last successful start or set_parameter.
    glm::vec2 parameter() const noexcept { return parameter_; }
    /// The weights last given to the clips, in sample order; they sum to 1.
    std::span<const float> weights() const noexcept { return weights_; }

private:
    static bool finite(glm::vec2 v) noexcept { return std::isfinite(v.x) && std::isfinite(v.y); }
    std::span<float> scratch() noexcept { return next_; }
    void commit(glm::vec2 parameter) {
        parameter_ = parameter;
        weights_.swap(next_);
    }

    detail::blended_clips<Controller> clips_;
    std::vector<glm::vec2> positions_;
    std::vector<float> weights_;
    std::vector<float> next_;
    glm::vec2 parameter_{0.0f, 0.0f};
};

}  // namespace anim
