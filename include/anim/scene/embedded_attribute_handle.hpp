// SPDX-License-Identifier: MIT
#pragma once
// What a variant track of the embedded scene writes to, resolved once from its attribute path
// by basic_embedded_adapter::resolve_attribute: one alternative per kind of target, each
// holding exactly what a write needs (docs/scene_adapter.md, "The embedded adapter").

#include <anim/scene/node_attribute.hpp>
#include <anim/scene/reflected_member.hpp>
#include <anim/scene/scene_fwd.hpp>

#include <cstddef>
#include <variant>

namespace anim {

namespace embedded_target {

/// A node's own attribute: Position, Rotation, Scale or Name. A write of another name bumps
/// the structure version (bindings are by name).
template <class ValueTypes>
struct node_attribute_target {
    basic_scene_node<ValueTypes>* node = nullptr;
    node_attribute attribute = node_attribute::position;
    friend bool operator==(const node_attribute_target&, const node_attribute_target&) = default;
};

/// A node variable or a component attribute, written in place.
template <class ValueTypes>
struct stored_value {
    typename ValueTypes::variant* value = nullptr;
    friend bool operator==(const stored_value&, const stored_value&) = default;
};

/// Morph weight `index` of an animated model (float).
template <class ValueTypes>
struct morph_weight {
    basic_animated_model<ValueTypes>* model = nullptr;
    std::size_t index = 0;
    friend bool operator==(const morph_weight&, const morph_weight&) = default;
};

/// A member of a reflected component's struct.
template <class ValueTypes>
struct struct_member {
    reflected_member<ValueTypes> member{};
    friend bool operator==(const struct_member&, const struct_member&) = default;
};

}  // namespace embedded_target

/// Empty (std::monostate, the default) means unresolved: writes do nothing.
template <class ValueTypes>
using embedded_attribute_handle =
    std::variant<std::monostate, embedded_target::node_attribute_target<ValueTypes>,
                 embedded_target::stored_value<ValueTypes>, embedded_target::morph_weight<ValueTypes>,
                 embedded_target::struct_member<ValueTypes>>;

}  // namespace anim
