// SPDX-License-Identifier: MIT
#pragma once
// Binding resolution: which node, bone or attribute each track name means, decided when an
// instance is bound (names, paths and searches happen here only, never per frame;
// docs/controller.md, "Binding"). The per-frame side is pose_accumulator.hpp.

#include <anim/controller/target_handle.hpp>
#include <anim/core/config.hpp>
#include <anim/core/status.hpp>
#include <anim/scene/attribute_path.hpp>
#include <anim/scene/scene_adapter.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace anim::detail {

template <class Adapter>
class target_resolver {
public:
    using node_handle = typename Adapter::node_handle;
    using skeleton_handle = typename Adapter::skeleton_handle;
    using attribute_handle = typename Adapter::attribute_handle;

    /// A resolved attribute: the track name and type it was resolved for, and the handle.
    struct variant_binding {
        std::string key;
        std::size_t type_index;
        attribute_handle handle;
    };

    /// Forgets every target (the scene's structure changed); begin() starts over.
    void reset() noexcept {
        nodes_.clear();
        bones_.clear();
        variants_.clear();
        initialised_ = false;
    }
    /// Records the skeleton and structure version the targets are resolved against.
    void begin(const Adapter& a, node_handle root) {
        if (initialised_) return;
        skeleton_ = a.skeleton(root);
        version_ = a.structure_version();
        initialised_ = true;
    }
    /// Whether the targets were resolved against the scene's current structure.
    bool current(const Adapter& a) const { return initialised_ && a.structure_version() == version_; }

    const std::vector<node_handle>& nodes() const noexcept { return nodes_; }
    const std::vector<std::size_t>& bones() const noexcept { return bones_; }
    const std::vector<variant_binding>& variants() const noexcept { return variants_; }
    skeleton_handle skeleton() const noexcept { return skeleton_; }

    const std::vector<status>& errors() const noexcept { return errors_; }
    /// Reports a problem once per key (a track or start bone name).
    void report(std::string key, status s) {
        if (std::find(reported_.begin(), reported_.end(), key) != reported_.end()) return;
        reported_.push_back(std::move(key));
        errors_.push_back(std::move(s));
    }
    /// Reports a problem every time (callers keep their own once-only flag).
    void add_error(status s) { errors_.push_back(std::move(s)); }

    /// The start bone's node: a bone of the skeleton, else the controller's node or a node
    /// below it; a null handle if none has that name.
    node_handle find_start(const Adapter& a, node_handle root, std::string_view name) const {
        if (const std::size_t bone = find_bone(a, name); bone != npos) return a.bone_node(skeleton_, bone);
        if (std::string_view(a.name(root)) == name) return root;
        return find_descendant(a, root, name);
    }

    /// Empty name: the controller's node. A track named like the start bone: the start bone.
    /// Without a start bone, a track named like the controller's node: that node (imported
    /// clips name their root track after the file's root, docs/scene_adapter.md).
    /// Otherwise a skeleton bone of that name (inside the start bone's sub-tree, if any) wins;
    /// else the first descendant of that name, depth-first pre-order.
    target_handle bind_transform(const Adapter& a, node_handle root, node_handle search_root,
                                 const std::string& start_bone, const std::string& name) {
        if (name.empty()) return node_target_for(a, root);
        if (!start_bone.empty() && name == start_bone) return node_target_for(a, search_root);
        if (start_bone.empty() && std::string_view(a.name(root)) == name) return node_target_for(a, root);
        if (const std::size_t bone = find_bone(a, name); bone != npos) {
            if (start_bone.empty() || is_within(a, a.bone_node(skeleton_, bone), search_root))
                return bone_target_for(bone);
        }
        if (const node_handle n = find_descendant(a, search_root, name); n != node_handle{})
            return node_target_for(a, n);
        report("transform track '" + name + "'",
               {errc::unresolved_binding, "transform track '" + name + "': no node or bone of that name under '" +
                                              std::string(a.name(search_root)) + "'"});
        return {};
    }

    target_handle bind_variant(Adapter& a, node_handle root, const std::string& name, std::size_t type_index) {
        for (std::size_t i = 0; i < variants_.size(); ++i)
            if (variants_[i].key == name && variants_[i].type_index == type_index)
                return {target_kind::variant, static_cast<std::uint32_t>(i)};
        const std::string who = "variant track '" + name + "'";
        auto path = parse_attribute_path(name);
        if (!path) {
            report(who, path.error());
            return {};
        }
        node_handle n = root;
        for (std::string_view part : path->nodes) {
            n = find_child(a, n, part);
            if (n == node_handle{}) {
                report(who, {errc::unresolved_binding, who + ": node '" + std::string(part) + "' not found"});
                return {};
            }
        }
        auto handle = a.resolve_attribute(n, *path, type_index);
        if (!handle) {
            report(who, {handle.error().code(), who + ": " + handle.error().message()});
            return {};
        }
        variants_.push_back({name, type_index, *handle});
        return {target_kind::variant, static_cast<std::uint32_t>(variants_.size() - 1)};
    }

private:
    static node_handle find_descendant(const Adapter& a, node_handle parent, std::string_view name) {
        const std::size_t count = a.child_count(parent);
        for (std::size_t i = 0; i < count; ++i) {
            const node_handle child = a.child(parent, i);
            if (std::string_view(a.name(child)) == name) return child;
            if (const node_handle found = find_descendant(a, child, name); found != node_handle{}) return found;
        }
        return {};
    }

    static node_handle find_child(const Adapter& a, node_handle parent, std::string_view name) {
        const std::size_t count = a.child_count(parent);
        for (std::size_t i = 0; i < count; ++i)
            if (const node_handle child = a.child(parent, i); std::string_view(a.name(child)) == name) return child;
        return {};
    }

    static bool is_within(const Adapter& a, node_handle n, node_handle ancestor) {
        for (; n != node_handle{}; n = a.parent(n))
            if (n == ancestor) return true;
        return false;
    }

    std::size_t find_bone(const Adapter& a, std::string_view name) const {
        if (skeleton_ == skeleton_handle{}) return npos;
        const std::size_t count = a.bone_count(skeleton_);
        for (std::size_t i = 0; i < count; ++i)
            if (std::string_view(a.name(a.bone_node(skeleton_, i))) == name) return i;
        return npos;
    }

    std::size_t bone_of_node(const Adapter& a, node_handle n) const {
        if (skeleton_ == skeleton_handle{}) return npos;
        const std::size_t count = a.bone_count(skeleton_);
        for (std::size_t i = 0; i < count; ++i)
            if (a.bone_node(skeleton_, i) == n) return i;
        return npos;
    }

    target_handle node_target_for(const Adapter& a, node_handle n) {
        if (const std::size_t bone = bone_of_node(a, n); bone != npos) return bone_target_for(bone);
        for (std::size_t i = 0; i < nodes_.size(); ++i)
            if (nodes_[i] == n) return {target_kind::node, static_cast<std::uint32_t>(i)};
        nodes_.push_back(n);
        return {target_kind::node, static_cast<std::uint32_t>(nodes_.size() - 1)};
    }

    target_handle bone_target_for(std::size_t bone) {
        for (std::size_t i = 0; i < bones_.size(); ++i)
            if (bones_[i] == bone) return {target_kind::bone, static_cast<std::uint32_t>(i)};
        bones_.push_back(bone);
        return {target_kind::bone, static_cast<std::uint32_t>(bones_.size() - 1)};
    }

    std::vector<node_handle> nodes_;
    std::vector<std::size_t> bones_;
    std::vector<variant_binding> variants_;
    skeleton_handle skeleton_{};
    std::uint64_t version_ = 0;
    bool initialised_ = false;
    std::vector<std::string> reported_;
    std::vector<status> errors_;
};

}  // namespace anim::detail
