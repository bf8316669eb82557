// SPDX-License-Identifier: MIT
#pragma once
// Declarations of the embedded scene's classes (their default value types are declared once,
// here): scene.hpp, scene_node.hpp, component.hpp, animated_model.hpp, embedded_adapter.hpp.

#include <anim/resource/animation.hpp>  // default_value_types

namespace anim {

template <class ValueTypes = default_value_types>
class basic_scene;
template <class ValueTypes = default_value_types>
class basic_scene_node;
template <class ValueTypes = default_value_types>
class basic_component;
template <class ValueTypes = default_value_types>
class basic_animated_model;
template <class ValueTypes = default_value_types>
class basic_embedded_adapter;

}  // namespace anim
