// SPDX-License-Identifier: MIT
#pragma once
// The controller on the library's embedded scene graph: what most users start with.
//   anim::scene scene; auto& actor = scene.root().create_child("Actor");
//   anim::animation_controller controller(scene, actor);

#include <anim/controller/basic_animation_controller.hpp>
#include <anim/core/config.hpp>
#include <anim/scene/embedded_adapter.hpp>

namespace anim {

template <class ValueTypes = default_value_types, class Policies = default_policies>
using basic_embedded_controller = basic_animation_controller<basic_embedded_adapter<ValueTypes>, Policies>;

using animation_controller = basic_embedded_controller<>;

#ifdef ANIM_DEFAULT_INSTANTIATION
ANIM_DEFAULT_INSTANTIATION class basic_animation_controller<basic_embedded_adapter<default_value_types>,
                                                            default_policies>;
#endif

}  // namespace anim
