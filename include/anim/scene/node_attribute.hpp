// SPDX-License-Identifier: MIT
#pragma once
// The attributes a node has by itself, without a component (`@/Position`, `@/Rotation`,
// `@/Scale`, `@/Name`): their path names, in one table, and their value types. Adapters
// resolve the node part of an attribute path with resolve_node_attribute and check the
// track's type with check_node_attribute_type, so every adapter spells and reports them
// alike (docs/scene_adapter.md, "Node attributes").

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/core/type_list.hpp>
#include <anim/resource/value_traits.hpp>
#include <anim/scene/attribute_path.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace anim {

enum class node_attribute : std::uint8_t {
    position,  ///< local position, glm::vec3
    rotation,  ///< local rotation, glm::quat
    scale,     ///< local scale, glm::vec3
    name,      ///< the node's name, std::string
};

/// A set of node attributes, for adapters that support only some (bit i = enumerator i).
using node_attribute_set = std::uint8_t;

constexpr node_attribute_set node_attribute_bit(node_attribute a) noexcept {
    return static_cast<node_attribute_set>(1u << static_cast<unsigned>(a));
}
/// Position, rotation and scale: what every scene graph with local transforms has.
inline constexpr node_attribute_set transform_attributes = node_attribute_bit(node_attribute::position) |
                                                           node_attribute_bit(node_attribute::rotation) |
                                                           node_attribute_bit(node_attribute::scale);
inline constexpr node_attribute_set all_node_attributes =
    transform_attributes | node_attribute_bit(node_attribute::name);

struct node_attribute_entry {
    std::string_view name;  ///< as written in attribute paths
    node_attribute attribute;
};

/// The one place where node attribute names are spelt.
inline constexpr node_attribute_entry node_attribute_table[] = {
    {"Position", node_attribute::position},
    {"Rotation", node_attribute::rotation},
    {"Scale", node_attribute::scale},
    {"Name", node_attribute::name},
};

/// The entry called `name`, or null.
constexpr const node_attribute_entry* find_node_attribute(std::string_view name) noexcept {
    for (const node_attribute_entry& e : node_attribute_table)
        if (e.name == name) return &e;
    return nullptr;
}

constexpr std::string_view node_attribute_name(node_attribute a) noexcept {
    for (const node_attribute_entry& e : node_attribute_table)
        if (e.attribute == a) return e.name;
    return "none";
}

/// The value type of each node attribute.
template <node_attribute A>
struct node_attribute_value {
    using type = glm::vec3;
};
template <>
struct node_attribute_value<node_attribute::rotation> {
    using type = glm::quat;
};
template <>
struct node_attribute_value<node_attribute::name> {
    using type = std::string;
};

namespace detail {

/// "attribute 'Position' of node 'x'": how errors name a node attribute.
inline std::string describe_node_attribute(std::string_view attribute, std::string_view where) {
    std::string text = "attribute '";
    text.append(attribute).append("' of ").append(where);
    return text;
}

/// The error of check_value_type: attribute type `type` against the track's `track_type`
/// (null: `type` is not in the value type list). One body for every type, kept out of line:
/// it is bind-time error reporting (docs/benchmarks.md, "Compile time (2026-12-25, second pass)").
ANIM_NOINLINE inline status node_attribute_type_error(std::string_view attribute, std::string_view where,
                                                      const char* type, const char* track_type) {
    std::string text = describe_node_attribute(attribute, where);
    text.append(" has type ").append(type);
    if (track_type)
        text.append(" but the track has type ").append(track_type);
    else
        text.append(", which is not in the value type list");
    return {errc::type_mismatch, std::move(text)};
}

template <class T, class ValueTypes>
status check_value_type(std::string_view attribute, std::string_view where, std::size_t type_index) {
    if constexpr (ValueTypes::template contains<T>) {
        if (type_index == ValueTypes::template index_of<T>) return {};
        return node_attribute_type_error(attribute, where, value_type_name<T>(),
                                         value_type_name_at(static_cast<const ValueTypes*>(nullptr), type_index));
    } else {
        return node_attribute_type_error(attribute, where, value_type_name<T>(), nullptr);
    }
}

}  // namespace detail

/// The node attribute that `path` names (its component must be empty), if it is one of
/// `supported`. `where` names the node in messages ("node 'Hips'"); `listing` says what the
/// node has instead, e.g. "node attributes: Position, Rotation, Scale".
inline result<node_attribute> resolve_node_attribute(const attribute_path& path, std::string_view where,
                                                     node_attribute_set supported, std::string_view listing) {
    const node_attribute_entry* e = find_node_attribute(path.attribute);
    if (!e || !(supported & node_attribute_bit(e->attribute))) {
        std::string text(where);
        text.append(" has no attribute '").append(path.attribute).append("' (").append(listing).append(")");
        return status{errc::unresolved_binding, std::move(text)};
    }
    if (!path.sub.empty())
        return status{errc::unresolved_binding, detail::describe_node_attribute(path.attribute, where) +
                                                    " has no sub-attribute '" + std::string(path.sub) + "'"};
    return e->attribute;
}

/// Whether a track whose type is at `type_index` in ValueTypes may animate attribute `a`.
template <class ValueTypes>
status check_node_attribute_type(node_attribute a, std::string_view where, std::size_t type_index) {
    const std::string_view name = node_attribute_name(a);
    switch (a) {
    case node_attribute::position:
        return detail::check_value_type<node_attribute_value<node_attribute::position>::type, ValueTypes>(name, where,
                                                                                                          type_index);
    case node_attribute::rotation:
        return detail::check_value_type<node_attribute_value<node_attribute::rotation>::type, ValueTypes>(name, where,
                                                                                                          type_index);
    case node_attribute::scale:
        return detail::check_value_type<node_attribute_value<node_attribute::scale>::type, ValueTypes>(name, where,
                                                                                                       type_index);
    case node_attribute::name:
        return detail::check_value_type<node_attribute_value<node_attribute::name>::type, ValueTypes>(name, where,
                                                                                                      type_index);
    }
    return {errc::invalid_argument, "unknown node attribute"};
}

}  // namespace anim
