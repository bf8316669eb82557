// SPDX-License-Identifier: MIT
#pragma once
// The policy bundle a controller is templated on. Replace one policy by deriving:
//   struct my_policies : anim::default_policies { using fading = my_fading; };

#include <anim/executors/serial_executor.hpp>
#include <anim/policies/blending.hpp>
#include <anim/policies/fading.hpp>
#include <anim/policies/root_motion.hpp>
#include <anim/policies/scheduling.hpp>

namespace anim {

struct default_policies {
    using scheduling = default_scheduling;
    using fading = linear_fading;
    using blending = default_blending;
    /// Optional in a bundle: one without it gets default_root_motion (docs/root_motion.md).
    using root_motion = default_root_motion;
    /// When true, update() leaves bone tracks for evaluate_bones(), which may run many
    /// controllers' skeletons on a thread pool; when false, update() evaluates them serially.
    static constexpr bool defer_bone_evaluation = false;
};

}  // namespace anim
