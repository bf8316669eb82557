// SPDX-License-Identifier: MIT
#pragma once
// A node's generic component of the embedded scene: a type name plus named attributes.

#include <anim/core/status.hpp>
#include <anim/scene/detail/named_values.hpp>
#include <anim/scene/reflected_member.hpp>
#include <anim/scene/scene_fwd.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

namespace anim {

/// A generic component: a type name ("CollisionShape", "Light", ...) plus named attributes of
/// the scene's value types. Attribute names may contain spaces.
template <class ValueTypes>
class basic_component {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using node_type = basic_scene_node<ValueTypes>;
    using attribute_map = typename detail::named_values<value_type>::map;

    basic_component(const basic_component&) = delete;
    basic_component& operator=(const basic_component&) = delete;
    virtual ~basic_component() = default;

    const std::string& type_name() const noexcept { return type_name_; }
    /// The node that owns this component.
    node_type& node() noexcept { return *node_; }
    const node_type& node() const noexcept { return *node_; }

    /// Creates or overwrites. Changing an existing attribute's type bumps the structure version.
    void set_attribute(std::string name, value_type value) {
        if (attributes_.set(std::move(name), std::move(value))) node_->bump_structure();
    }
    const value_type* attribute(std::string_view name) const { return attributes_.find(name); }
    /// The attribute if it holds a T, else null.
    template <class T>
    const T* attribute_as(std::string_view name) const {
        return attributes_.template find_as<T>(name);
    }
    /// Bumps the structure version: bindings may point at the removed value.
    bool remove_attribute(std::string_view name) {
        if (!attributes_.erase(name)) return false;
        node_->bump_structure();
        return true;
    }
    const attribute_map& attributes() const noexcept { return attributes_.entries(); }

    /// True for components that hold a reflected struct (basic_reflected_component).
    virtual bool reflected() const noexcept { return false; }
    /// The struct member `name` for a track of type `type_index`; only reflected components
    /// have members.
    virtual result<reflected_member<ValueTypes>> reflect(std::string_view name, std::size_t /*type_index*/,
                                                         std::string_view what) {
        return status{errc::unresolved_binding, std::string(what) + " has no member '" + std::string(name) + "'"};
    }

protected:
    basic_component(node_type& node, std::string type_name) : node_(&node), type_name_(std::move(type_name)) {}

private:
    friend class basic_scene_node<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    value_type* find_attribute_mutable(std::string_view name) { return attributes_.find(name); }

    node_type* node_;
    std::string type_name_;
    detail::named_values<value_type> attributes_;
};

using component = basic_component<>;

}  // namespace anim
