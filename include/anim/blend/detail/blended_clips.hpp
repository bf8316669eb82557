// SPDX-License-Identifier: MIT
#pragma once
// The clips of a blend space as instances of one controller, driven by weights through the
// controller's public calls only: play_new to start, update_animation_weight each frame,
// stop to end (docs/blend_spaces.md, "Rules"). The 1D and 2D blend spaces share it; they
// differ only in how the weights are computed (detail/basic_blend_space.hpp).

#include <anim/blend/blend_weights.hpp>
#include <anim/core/status.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace anim::detail {

template <class Controller>
class blended_clips {
public:
    using animation_ptr = typename Controller::animation_ptr;
    using parameters = typename Controller::parameters;

    /// `kind` and `name` start every message: "blend_space_1d 'locomotion': start: ...".
    blended_clips(const char* kind, std::string name) : kind_(kind), name_(std::move(name)) {}

    const std::string& name() const noexcept { return name_; }
    bool started() const noexcept { return started_; }
    std::size_t size() const noexcept { return clips_.size(); }
    const animation_ptr& clip(std::size_t i) const noexcept { return clips_[i]; }

    /// "<kind> '<name>': <call>", the start of every message.
    std::string who(const char* call) const {
        return std::string(kind_).append(" '").append(name_).append("': ").append(call);
    }
    /// "<kind> '<name>': <call>: <text>", built only when there is an error to report.
    status error(errc code, const char* call, const std::string& text) const {
        return {code, who(call).append(": ").append(text)};
    }

    /// Takes the clips; every later per-frame buffer is reserved here (docs/blend_spaces.md,
    /// "Cost"). A null clip, or a clip given twice, is an error and changes nothing: the
    /// blend space addresses its instances by clip (update_animation_weight), so one clip
    /// can hold only one place.
    status set_clips(std::span<const animation_ptr> clips, const char* call) {
        if (started_) return error(errc::invalid_state, call, "cannot change the samples while started (stop first)");
        for (std::size_t i = 0; i < clips.size(); ++i) {
            if (!clips[i])
                return error(errc::invalid_argument, call, "the clip of sample " + std::to_string(i) + " is null");
            for (std::size_t j = 0; j < i; ++j)
                if (clips[j] == clips[i])
                    return error(errc::invalid_argument, call,
                                 "samples " + std::to_string(j) + " and " + std::to_string(i) +
                                     " play the same clip '" + clips[i]->name() +
                                     "' (each clip can hold one place only)");
        }
        clips_.assign(clips.begin(), clips.end());
        lengths_.resize(clips_.size());
        for (std::size_t i = 0; i < clips_.size(); ++i) lengths_[i] = clips_[i]->length();
        speeds_.assign(clips_.size(), 1.0f);
        instance_indices_.assign(clips_.size(), 0);
        delays_.assign(clips_.size(), 0.0f);
        instance_weights_.assign(clips_.size(), 0.0f);
        return {};
    }

    /// Adds one looped instance per clip in `layer` with play_new, fading in to `weights` (the
    /// blend weights, summing to 1) over `fade` seconds. On failure the instances already
    /// added are removed again.
    status start(Controller& c, unsigned layer, float fade, std::span<const float> weights, const char* call) {
        if (started_) return c.report(error(errc::invalid_state, call, "already started (stop first)"));
        if (clips_.empty()) return c.report(error(errc::invalid_state, call, "has no samples (set_samples first)"));
        if (auto s = check_fade(fade, call); !s) return c.report(std::move(s));
        sequential_lerp_weights(weights, instance_weights_);
        compute_speeds(weights);
        std::size_t added = 0;
        for (; added < clips_.size(); ++added) {
            auto p = parameters(clips_[added])
                         .set_looped()
                         .set_layer(layer)
                         .set_keep_on_zero_weight()
                         .set_weight(instance_weights_[added])
                         .set_speed(speeds_[added])
                         .set_sync_group(name_);
            const std::size_t index = c.play_new(std::move(p), fade);
            if (index == Controller::npos) break;  // the controller reported why
            instance_indices_[added] = c.get_animation_parameters(index).instance_index;
        }
        if (added < clips_.size()) {
            const status why = c.last_error();
            // play_new appends, so ours are the last `added` instances.
            for (std::size_t k = 0; k < added; ++k) c.remove_animation(c.get_num_animations() - 1).ignore();
            return c.report(error(why.code(), call, "clip '" + clips_[added]->name() + "': " + why.message()));
        }
        started_ = true;
        leader_set_ = false;
        return lead_sync_group(c, weights, call);
    }

    /// Sets every instance's weight for the blend weights `weights`: at once with `fade == 0`, else over `fade` seconds; a fade
    /// still running (the fade-in of start) keeps its end and moves to the new weight. Checks
    /// all instances first, so an error changes nothing. Allocation-free.
    status set_weights(Controller& c, std::span<const float> weights, float fade, const char* call) {
        if (!started_) return c.report(error(errc::invalid_state, call, "not started (start first)"));
        if (auto s = check_fade(fade, call); !s) return c.report(std::move(s));
        sequential_lerp_weights(weights, instance_weights_);
        compute_speeds(weights);
        for (float w : instance_weights_)  // the maths keeps them finite; checked so a slip cannot half-apply
            if (!std::isfinite(w)) return c.report(error(errc::non_finite, call, "a computed weight is not finite"));
        for (std::size_t k = 0; k < clips_.size(); ++k) {
            const std::size_t index = c.find_last_animation(clips_[k]);
            if (index == Controller::npos)
                return c.report(error(errc::invalid_state, call,
                                      "clip '" + clips_[k]->name() + "' no longer plays (stopped or removed)"));
            const auto& p = read_parameters(c, index);
            if (p.instance_index != instance_indices_[k])
                return c.report(error(errc::invalid_state, call,
                                      "another instance of clip '" + clips_[k]->name() +
                                          "' was added after the blend space started; the blend space drives "
                                          "the last instance of each of its clips"));
            delays_[k] = std::max(fade, p.target_weight_delay);
        }
        for (std::size_t k = 0; k < clips_.size(); ++k)
            if (!c.update_animation_weight(clips_[k], instance_weights_[k], delays_[k]) ||
                !c.update_animation_speed(clips_[k], speeds_[k]))
                return c.last_error();  // not reached: checked above
        return lead_sync_group(c, weights, call);
    }

    /// The user's playback rate r, a factor on every clip's speed from the next start or
    /// set_weights (docs/blend_spaces.md, "Keeping the clips in step"). Finite, else an error
    /// that changes nothing; 0 holds the clips, a negative rate plays them backwards.
    status set_playback_rate(float rate, const char* call) {
        if (!std::isfinite(rate)) return error(errc::non_finite, call, "playback rate is not finite");
        rate_ = rate;
        return {};
    }
    float playback_rate() const noexcept { return rate_; }
    /// The speed last given to clip k's instance.
    float speed(std::size_t k) const noexcept { return speeds_[k]; }

    /// Stops (fades out and removes) the instances that are still the blend space's own.
    status stop(Controller& c, float fade, const char* call) {
        if (!started_) return c.report(error(errc::invalid_state, call, "not started"));
        if (auto s = check_fade(fade, call); !s) return c.report(std::move(s));
        for (std::size_t k = 0; k < clips_.size(); ++k) {
            const std::size_t index = c.find_last_animation(clips_[k]);
            if (index != Controller::npos && read_parameters(c, index).instance_index == instance_indices_[k])
                c.stop(clips_[k], fade);
        }
        started_ = false;
        return {};
    }

private:
    /// Reads without a copy where the controller offers it (a copy costs a reference-count
    /// round trip on the clip and a string copy per clip per frame; docs/benchmarks.md,
    /// "Blend spaces").
    static decltype(auto) read_parameters(const Controller& c, std::size_t index) {
        if constexpr (requires { c.peek_animation_parameters(index); })
            return *c.peek_animation_parameters(index);
        else
            return c.get_animation_parameters(index);
    }

    status check_fade(float fade, const char* call) const {
        if (!std::isfinite(fade)) return error(errc::non_finite, call, "fade time is not finite");
        if (fade < 0.0f)
            return error(errc::invalid_argument, call, "fade time " + std::to_string(fade) + " is negative");
        return {};
    }

    // --- keeping the clips in step (docs/blend_spaces.md, "Keeping the clips in step") -----------
    // s_k = r * L_k / D* with D* = sum(b_k L_k): every clip's cycle then lasts D* / r, so the sync
    // group's weight-blended duration is D* / r whatever the instance weights (which are
    // sequential-lerp weights, not the blend weights b_k).
    void compute_speeds(std::span<const float> weights) noexcept {
        double blended = 0.0;
        for (std::size_t k = 0; k < clips_.size(); ++k)
            blended += static_cast<double>(weights[k]) * static_cast<double>(lengths_[k]);
        for (std::size_t k = 0; k < clips_.size(); ++k)
            speeds_[k] =
                blended > 0.0 && lengths_[k] > 0.0f
                    ? static_cast<float>(static_cast<double>(rate_) * static_cast<double>(lengths_[k]) / blended)
                    : rate_;
    }
    // The clips share one sync group named after the blend space, led by the heaviest clip
    // (pinned with set_sync_leader, by list position); the pin moves only when the heaviest
    // clip changes, so the steady state does not touch the pin list.
    status lead_sync_group(Controller& c, std::span<const float> weights, const char* call) {
        const auto heaviest =
            static_cast<std::size_t>(std::max_element(weights.begin(), weights.end()) - weights.begin());
        if (heaviest == leader_ && leader_set_) return {};
        const std::size_t index = c.find_last_animation(clips_[heaviest]);
        if (index == Controller::npos)
            return c.report(error(errc::invalid_state, call,
                                  "clip '" + clips_[heaviest]->name() + "' no longer plays (stopped or removed)"));
        if (auto s = c.set_sync_leader(name_, index); !s) return c.report(error(s.code(), call, s.message()));
        leader_ = heaviest;
        leader_set_ = true;
        return {};
    }
    std::size_t leader_ = 0;
    bool leader_set_ = false;
    float rate_ = 1.0f;
    std::vector<float> lengths_;  ///< L_k, each clip's length, from set_clips
    std::vector<float> speeds_;   ///< s_k, scratch of start and set_weights, reserved by set_clips
    // --- end of keeping the clips in step -------------------------------------------------------

    const char* kind_;
    std::string name_;
    std::vector<animation_ptr> clips_;
    std::vector<std::size_t> instance_indices_;  ///< of each clip's instance, from start
    std::vector<float> delays_;                  ///< scratch of set_weights, reserved by set_clips
    std::vector<float> instance_weights_;        ///< scratch of start and set_weights, likewise
    bool started_ = false;
};

}  // namespace anim::detail
