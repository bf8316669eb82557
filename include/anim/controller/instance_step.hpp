// SPDX-License-Identifier: MIT
#pragma once
// One instance's step of update(dt): time, weight ramp, auto fade-out and the removal
// decision (docs/controller_api.md, "One update"). Shared by update() and by
// replace_animations, which advances incoming entries exactly as update() would.

#include <anim/policies/scheduling.hpp>

namespace anim::detail {

struct instance_step_result {
    time_step step;
    bool remove = false;  ///< completed with remove-on-completion, or reached zero weight
};

template <class Policies, class Parameters>
instance_step_result step_instance(Parameters& p, float dt, float zero_weight) {
    using scheduling = typename Policies::scheduling;
    using fading = typename Policies::fading;
    instance_step_result r;
    r.step = scheduling::advance(p, dt);
    fading::update_weight(p, dt);
    if (r.step.completed) fading::begin_auto_fade_out(p, r.step.overtime);
    const bool completed_removal = r.step.completed && p.remove_on_completion && p.auto_fade_out_time == 0.0f;
    const bool zero_weight_removal = p.remove_on_zero_weight && p.weight < zero_weight && p.target_weight < zero_weight;
    r.remove = completed_removal || zero_weight_removal;
    return r;
}

}  // namespace anim::detail
