// SPDX-License-Identifier: MIT
#pragma once
// anim: header-only animation playback for game engines. Umbrella header.

#include <anim/core/config.hpp>
#include <anim/core/hash.hpp>
#include <anim/core/integer_blend.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/core/transform_math.hpp>
#include <anim/core/type_list.hpp>

#include <anim/resource/animation.hpp>
#include <anim/resource/compact/attach_compact.hpp>
#include <anim/resource/compact/compact_animation.hpp>
#include <anim/resource/compact/compact_build.hpp>
#include <anim/resource/compact/quantize.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/interpolation.hpp>
#include <anim/resource/key_reduction.hpp>
#include <anim/resource/key_search.hpp>
#include <anim/resource/transform_track.hpp>
#include <anim/resource/sync_marker.hpp>
#include <anim/resource/trigger.hpp>
#include <anim/resource/value_traits.hpp>
#include <anim/resource/variant_track.hpp>

#include <anim/parameters/animation_parameters.hpp>
#include <anim/parameters/blend_mode.hpp>
#include <anim/parameters/bone_mask.hpp>
#include <anim/parameters/identical.hpp>
#include <anim/parameters/parameters_lookup.hpp>

#include <anim/policies/blending.hpp>
#include <anim/policies/channel_tag.hpp>
#include <anim/policies/default_policies.hpp>
#include <anim/policies/fading.hpp>
#include <anim/policies/root_motion.hpp>
#include <anim/policies/scheduling.hpp>
#include <anim/policies/policy_concepts.hpp>

#include <anim/executors/serial_executor.hpp>
#include <anim/executors/evaluate_bones.hpp>
#include <anim/executors/update_report.hpp>
#include <anim/executors/update_controllers.hpp>

#include <anim/scene/attribute_path.hpp>
#include <anim/scene/scene_adapter.hpp>
#include <anim/scene/reflected_member.hpp>
#include <anim/scene/node_attribute.hpp>
#include <anim/scene/scene_fwd.hpp>
#include <anim/scene/component.hpp>
#include <anim/scene/reflected_component.hpp>
#include <anim/scene/animated_model.hpp>
#include <anim/scene/scene_node.hpp>
#include <anim/scene/scene.hpp>
#include <anim/scene/embedded_scene.hpp>
#include <anim/scene/embedded_attribute_handle.hpp>
#include <anim/scene/embedded_adapter.hpp>

#include <anim/controller/animation_ref.hpp>
#include <anim/controller/binding.hpp>
#include <anim/controller/compact_sampling.hpp>
#include <anim/controller/instance_index_pool.hpp>
#include <anim/controller/instance_step.hpp>
#include <anim/controller/replace_animations.hpp>
#include <anim/controller/root_motion_state.hpp>
#include <anim/controller/sync_groups.hpp>
#include <anim/controller/basic_animation_controller.hpp>
#include <anim/controller/animation_controller.hpp>

// Blend spaces: users of the controller's public calls (docs/blend_spaces.md).
#include <anim/blend/blend_weights.hpp>
#include <anim/blend/blend_space_1d.hpp>
#include <anim/blend/blend_space_2d.hpp>

#include <anim/io/snapshot.hpp>
// The readers that need no third-party library (docs/io.md); templates, so they cost a unit
// nothing until called (docs/benchmarks.md, "Compile time").
#include <anim/io/ani.hpp>
#include <anim/io/bvh.hpp>
#include <anim/io/compact.hpp>
