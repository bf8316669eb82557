// SPDX-License-Identifier: MIT
#pragma once
// The embedded scene: owns the node tree and counts structure changes.

#include <anim/core/config.hpp>
#include <anim/core/type_list.hpp>
#include <anim/scene/detail/transform_storage.hpp>
#include <anim/scene/scene_fwd.hpp>
#include <anim/scene/scene_node.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>

namespace anim {

/// Owns the node tree. Neither copyable nor movable: nodes point back to their scene.
template <class ValueTypes>
class basic_scene {
    static_assert(value_type_list<ValueTypes>, "ValueTypes must be an anim::type_list<...> without duplicates");

public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using node_type = basic_scene_node<ValueTypes>;
    using component_type = basic_component<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;

    explicit basic_scene(std::string root_name = {});
    ~basic_scene();
    basic_scene(const basic_scene&) = delete;
    basic_scene& operator=(const basic_scene&) = delete;

    node_type& root() noexcept { return *root_; }
    const node_type& root() const noexcept { return *root_; }

    /// Incremented on every add/remove/rename of a node, add/remove of a component, change
    /// of a skeleton's bone list or morph count, removal of a variable or attribute and type
    /// change of one. Never by transform, variable or attribute value writes.
    std::uint64_t structure_version() const noexcept { return structure_version_; }

    /// A non-zero identifier of node `n` while it is a live node of this scene, never reused
    /// within the scene; 0 for a removed node, a node of another scene or null. `n` is only
    /// compared, never dereferenced, so a dangling pointer is fine to ask about.
    std::uint64_t node_id(const node_type* n) const {
        const auto it = live_nodes_.find(n);
        return it == live_nodes_.end() ? 0 : it->second;
    }

private:
    friend class basic_scene_node<ValueTypes>;

    void register_node(const node_type& n) { live_nodes_.emplace(&n, ++last_node_id_); }

    std::uint64_t structure_version_ = 0;
    std::uint64_t last_node_id_ = 0;
    std::unordered_map<const node_type*, std::uint64_t> live_nodes_;
    // Every node's local transform, in creation order (docs/scene_adapter.md, "Memory layout").
    detail::transform_storage transforms_;
    // Declared last so that the tree dies while the scene's members still exist.
    std::unique_ptr<node_type> root_;
};

// Defined out of the class body, so that separate compilation leaves them to the
// implementation unit (docs/build_modes.md).
template <class ValueTypes>
basic_scene<ValueTypes>::basic_scene(std::string root_name)
    : root_(new node_type(*this, nullptr, std::move(root_name))) {
    register_node(*root_);
}

template <class ValueTypes>
basic_scene<ValueTypes>::~basic_scene() = default;

using scene = basic_scene<>;

// Here rather than in scene_node.hpp: instantiating a node needs the complete scene.
#ifdef ANIM_DEFAULT_INSTANTIATION
ANIM_DEFAULT_INSTANTIATION class basic_scene<default_value_types>;
ANIM_DEFAULT_INSTANTIATION class basic_scene_node<default_value_types>;
#endif

}  // namespace anim
