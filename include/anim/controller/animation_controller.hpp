#pragma once
// The controller on the library's embedded scene graph: what most users start with.

#include <anim/controller/basic_animation_controller.hpp>
#include <anim/scene/embedded_adapter.hpp>

namespace anim {

template <class ValueTypes = default_value_types, class Policies = default_policies>
class basic_embedded_controller : public basic_animation_controller<basic_embedded_adapter<ValueTypes>, Policies> {
    using base = basic_animation_controller<basic_embedded_adapter<ValueTypes>, Policies>;

public:
    /// Animates `node` (and its sub-tree) of `scene`.
    basic_embedded_controller(basic_scene<ValueTypes>& scene, basic_scene_node<ValueTypes>& node)
        : base(basic_embedded_adapter<ValueTypes>(scene), &node) {}
};

using animation_controller = basic_embedded_controller<>;

}  // namespace anim
