// SPDX-License-Identifier: MIT
#pragma once
// A named node of the embedded scene: hierarchy, local transform, variables, components.

#include <anim/core/math.hpp>
#include <anim/core/transform_math.hpp>
#include <anim/scene/animated_model.hpp>
#include <anim/scene/component.hpp>
#include <anim/scene/detail/default_value.hpp>
#include <anim/scene/detail/named_values.hpp>
#include <anim/scene/detail/pointee_range.hpp>
#include <anim/scene/reflected_component.hpp>
#include <anim/scene/reflected_member.hpp>
#include <anim/scene/scene_fwd.hpp>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

/// A named node. Created only through basic_scene::root() and create_child(); its address
/// stays valid until it (or an ancestor) is removed.
template <class ValueTypes>
class basic_scene_node {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using scene_type = basic_scene<ValueTypes>;
    using component_type = basic_component<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;
    using variable_map = typename detail::named_values<value_type>::map;

    basic_scene_node(const basic_scene_node&) = delete;
    basic_scene_node& operator=(const basic_scene_node&) = delete;
    ~basic_scene_node();

    scene_type& scene() const noexcept { return *scene_; }

    // --- name and hierarchy --------------------------------------------------------------

    const std::string& name() const noexcept { return name_; }
    /// A real rename bumps the structure version (bindings are by name); the same name does not.
    void set_name(std::string name);

    basic_scene_node* parent() noexcept { return parent_; }
    const basic_scene_node* parent() const noexcept { return parent_; }

    using child_range = detail::pointee_range<basic_scene_node, std::unique_ptr<basic_scene_node>>;
    using const_child_range = detail::pointee_range<const basic_scene_node, std::unique_ptr<basic_scene_node>>;

    /// Children in creation order, as a random-access range of node references.
    child_range children() noexcept { return {children_.data(), children_.size()}; }
    const_child_range children() const noexcept { return {children_.data(), children_.size()}; }
    std::size_t child_count() const noexcept { return children_.size(); }
    /// Precondition: i < child_count().
    basic_scene_node& child(std::size_t i) noexcept { return *children_[i]; }
    const basic_scene_node& child(std::size_t i) const noexcept { return *children_[i]; }

    /// Appends a child. Names need not be unique (find_child returns the first).
    basic_scene_node& create_child(std::string name);

    /// Destroys a direct child and its subtree; bones of animated models elsewhere in the
    /// scene that lived in that subtree are dropped from their bone lists. Returns false
    /// (and does nothing) if `child` is not a direct child.
    bool remove_child(basic_scene_node& child);

    /// First direct child with this name, or null.
    const basic_scene_node* find_child(std::string_view name) const noexcept {
        for (const auto& c : children_)
            if (c->name_ == name) return c.get();
        return nullptr;
    }
    basic_scene_node* find_child(std::string_view name) noexcept {
        return const_cast<basic_scene_node*>(std::as_const(*this).find_child(name));
    }
    /// First descendant with this name, depth-first, pre-order, children in order (the
    /// search order the controller uses for transform tracks). Excludes this node.
    const basic_scene_node* find_descendant(std::string_view name) const noexcept {
        for (const auto& c : children_) {
            if (c->name_ == name) return c.get();
            if (const auto* found = std::as_const(*c).find_descendant(name)) return found;
        }
        return nullptr;
    }
    basic_scene_node* find_descendant(std::string_view name) noexcept {
        return const_cast<basic_scene_node*>(std::as_const(*this).find_descendant(name));
    }
    /// Whether this node is `other` or lies below it.
    bool is_in_subtree_of(const basic_scene_node& other) const noexcept {
        for (const basic_scene_node* n = this; n; n = n->parent_)
            if (n == &other) return true;
        return false;
    }

    // --- transform -----------------------------------------------------------------------

    // The transform lives in the scene's contiguous storage, not in the node
    // (docs/scene_adapter.md, "Memory layout"); references stay valid until the node dies.
    const glm::vec3& position() const noexcept { return local_->position; }
    void set_position(const glm::vec3& p) noexcept { local_->position = p; }
    const glm::quat& rotation() const noexcept { return local_->rotation; }
    void set_rotation(const glm::quat& q) noexcept { local_->rotation = q; }
    const glm::vec3& scale() const noexcept { return local_->scale; }
    void set_scale(const glm::vec3& s) noexcept { local_->scale = s; }
    const transform& local_transform() const noexcept { return *local_; }
    void set_local_transform(const transform& t) noexcept { *local_ = t; }

    /// T * R * S of this node.
    glm::mat4 local_matrix() const noexcept { return detail::to_matrix(*local_); }
    /// Product of the local matrices from the root down to this node.
    glm::mat4 world_matrix() const noexcept {
        glm::mat4 m = local_matrix();
        for (const basic_scene_node* p = parent_; p; p = p->parent_) m = p->local_matrix() * m;
        return m;
    }
    /// World position, rotation and scale composed component-wise; equals world_matrix()
    /// whenever no ancestor combines a non-uniform scale with a rotated child (shear).
    transform world_transform() const noexcept {
        transform t = *local_;
        for (const basic_scene_node* p = parent_; p; p = p->parent_) t = detail::compose(*p->local_, t);
        return t;
    }

    // --- variables -------------------------------------------------------------------------

    /// Creates or overwrites. Changing an existing variable's type bumps the structure version.
    void set_variable(std::string name, value_type value);
    const value_type* variable(std::string_view name) const { return variables_.find(name); }
    template <class T>
    const T* variable_as(std::string_view name) const {
        return variables_.template find_as<T>(name);
    }
    bool remove_variable(std::string_view name) {
        if (!variables_.erase(name)) return false;
        bump_structure();
        return true;
    }
    const variable_map& variables() const noexcept { return variables_.entries(); }

    // --- components ------------------------------------------------------------------------

    component_type& add_component(std::string type_name);
    /// A component holding `data`, a struct reflected with Boost.Hana; its members are
    /// animatable by name (`@TypeName/Member`).
    template <reflected_struct S>
    basic_reflected_component<ValueTypes, S>& add_reflected_component(std::string type_name, S data = {}) {
        auto c = std::unique_ptr<basic_reflected_component<ValueTypes, S>>(
            new basic_reflected_component<ValueTypes, S>(*this, std::move(type_name), std::move(data)));
        auto& ref = *c;
        components_.push_back(std::move(c));
        bump_structure();
        return ref;
    }
    /// A node has at most one animated model; a second call returns the existing one.
    animated_model_type& add_animated_model();
    /// Destroys a component of this node. Returns false if it is not one.
    bool remove_component(component_type& c) {
        const auto it = std::find_if(components_.begin(), components_.end(),
                                     [&](const std::unique_ptr<component_type>& p) { return p.get() == &c; });
        if (it == components_.end()) return false;
        if (it->get() == animated_model_) animated_model_ = nullptr;
        components_.erase(it);
        bump_structure();
        return true;
    }
    /// The index-th (0-based) component of that type name, in creation order, or null.
    const component_type* find_component(std::string_view type_name, std::size_t index = 0) const noexcept {
        for (const auto& c : components_)
            if (c->type_name() == type_name && index-- == 0) return c.get();
        return nullptr;
    }
    component_type* find_component(std::string_view type_name, std::size_t index = 0) noexcept {
        return const_cast<component_type*>(std::as_const(*this).find_component(type_name, index));
    }
    /// How many components of that type name the node has.
    std::size_t component_count(std::string_view type_name) const noexcept {
        return static_cast<std::size_t>(std::count_if(components_.begin(), components_.end(),
                                                      [&](const auto& c) { return c->type_name() == type_name; }));
    }
    std::size_t component_count() const noexcept { return components_.size(); }
    using component_range = detail::pointee_range<component_type, std::unique_ptr<component_type>>;
    using const_component_range = detail::pointee_range<const component_type, std::unique_ptr<component_type>>;

    /// Components in creation order, as a random-access range of component references.
    component_range components() noexcept { return {components_.data(), components_.size()}; }
    const_component_range components() const noexcept { return {components_.data(), components_.size()}; }
    animated_model_type* animated_model_component() noexcept { return animated_model_; }
    const animated_model_type* animated_model_component() const noexcept { return animated_model_; }

private:
    friend class basic_scene<ValueTypes>;
    friend class basic_component<ValueTypes>;
    friend class basic_animated_model<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    basic_scene_node(scene_type& scene, basic_scene_node* parent, std::string name);

    void bump_structure() noexcept { ++scene_->structure_version_; }

    void collect_subtree(std::vector<const basic_scene_node*>& out) const {
        out.push_back(this);
        for (const auto& c : children_) c->collect_subtree(out);
    }
    void forget_bones(const std::vector<const basic_scene_node*>& dying) {
        if (animated_model_) animated_model_->forget_bones(dying);
        for (const auto& c : children_) c->forget_bones(dying);
    }

    value_type* find_variable_mutable(std::string_view name) { return variables_.find(name); }
    /// The variable, created with the default of type `type_index` if missing.
    value_type& ensure_variable(std::string_view name, std::size_t type_index) {
        return variables_.ensure(
            name, [&] { return detail::default_value_at(static_cast<const ValueTypes*>(nullptr), type_index); });
    }

    scene_type* scene_;
    basic_scene_node* parent_;
    std::string name_;
    transform* local_;  // a slot of scene_->transforms_, released by the destructor
    std::vector<std::unique_ptr<basic_scene_node>> children_;
    detail::named_values<value_type> variables_;
    std::vector<std::unique_ptr<component_type>> components_;
    animated_model_type* animated_model_ = nullptr;  // also owned by components_
};

// The calls that do work are defined out of the class body, so that separate compilation
// leaves them to the implementation unit (docs/build_modes.md).
template <class ValueTypes>
basic_scene_node<ValueTypes>::basic_scene_node(scene_type& scene, basic_scene_node* parent, std::string name)
    : scene_(&scene), parent_(parent), name_(std::move(name)), local_(scene.transforms_.acquire()) {}

template <class ValueTypes>
basic_scene_node<ValueTypes>::~basic_scene_node() {
    // The scene's storage outlives the tree (scene.hpp declares it before the root). Nothing
    // the members' destructors run reads this node's transform.
    scene_->transforms_.release(local_);
}

template <class ValueTypes>
void basic_scene_node<ValueTypes>::set_name(std::string name) {
    if (name == name_) return;
    name_ = std::move(name);
    bump_structure();
}

template <class ValueTypes>
auto basic_scene_node<ValueTypes>::create_child(std::string name) -> basic_scene_node& {
    children_.push_back(std::unique_ptr<basic_scene_node>(new basic_scene_node(*scene_, this, std::move(name))));
    scene_->register_node(*children_.back());
    bump_structure();
    return *children_.back();
}

template <class ValueTypes>
bool basic_scene_node<ValueTypes>::remove_child(basic_scene_node& child) {
    const auto it = std::find_if(children_.begin(), children_.end(),
                                 [&](const std::unique_ptr<basic_scene_node>& c) { return c.get() == &child; });
    if (it == children_.end()) return false;
    std::vector<const basic_scene_node*> dying;
    child.collect_subtree(dying);
    std::sort(dying.begin(), dying.end());
    std::unique_ptr<basic_scene_node> doomed = std::move(*it);
    children_.erase(it);
    for (const basic_scene_node* n : dying) scene_->live_nodes_.erase(n);
    scene_->root().forget_bones(dying);
    bump_structure();
    return true;
}

template <class ValueTypes>
void basic_scene_node<ValueTypes>::set_variable(std::string name, value_type value) {
    if (variables_.set(std::move(name), std::move(value))) bump_structure();
}

template <class ValueTypes>
auto basic_scene_node<ValueTypes>::add_component(std::string type_name) -> component_type& {
    components_.push_back(std::unique_ptr<component_type>(new component_type(*this, std::move(type_name))));
    bump_structure();
    return *components_.back();
}

template <class ValueTypes>
auto basic_scene_node<ValueTypes>::add_animated_model() -> animated_model_type& {
    if (animated_model_) return *animated_model_;
    auto model = std::unique_ptr<animated_model_type>(new animated_model_type(*this));
    animated_model_ = model.get();
    components_.push_back(std::move(model));
    bump_structure();
    return *animated_model_;
}

using scene_node = basic_scene_node<>;

}  // namespace anim
