// SPDX-License-Identifier: MIT
#pragma once
// Binding resolution: which node, bone or attribute each track name means, decided when an
// instance is bound (names, paths and searches happen here only, never per frame;
// docs/controller.md, "Binding"). The per-frame side is pose_accumulator.hpp.

#include <anim/controller/detail/handle_map.hpp>
#include <anim/controller/target_handle.hpp>
#include <anim/core/config.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/bone_mask.hpp>
#include <anim/scene/attribute_path.hpp>
#include <anim/scene/scene_adapter.hpp>

#include <concepts>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace anim::detail {

template <class Adapter>
class target_resolver {
public:
    using node_handle = typename Adapter::node_handle;
    using skeleton_handle = typename Adapter::skeleton_handle;
    using attribute_handle = typename Adapter::attribute_handle;

    /// With node_id (docs/scene_adapter.md) a binding can tell that the node it holds is still
    /// the same live node, and keeps it through renames and re-resolutions.
    static constexpr bool has_node_ids = requires(const Adapter& a, node_handle n) {
        { a.node_id(n) } -> std::convertible_to<std::uint64_t>;
    };
    static constexpr bool has_name_versions = requires(const Adapter& a) {
        { a.name_version() } -> std::convertible_to<std::uint64_t>;
    };

    /// The node a binding resolved to, with its node_id (0 without node_id).
    struct held_node {
        node_handle node{};
        std::uint64_t id = 0;
    };

    /// A resolved attribute: the track name and type it was resolved for, the handle and the
    /// node the path led to.
    struct variant_binding {
        std::string key;
        std::size_t type_index;
        attribute_handle handle;
        held_node target;
    };

    /// Forgets every target (the scene's structure changed); begin() starts over.
    void reset() noexcept {
        nodes_.clear();
        node_ids_.clear();
        bones_.clear();
        bones_in_order_ = true;
        bone_nodes_.clear();
        variants_.clear();
        unresolved_ = false;
        initialised_ = false;
        end_bind();
    }
    /// Records the skeleton and the versions the targets are resolved against; the first
    /// call also records the name of the controller's node (see bind_transform).
    void begin(const Adapter& a, node_handle root) {
        if (initialised_) return;
        skeleton_ = a.skeleton(root);
        version_ = a.structure_version();
        if constexpr (has_name_versions) names_ = a.name_version();
        if (!root_name_known_) {
            root_name_ = std::string(std::string_view(a.name(root)));
            root_name_known_ = true;
        }
        initialised_ = true;
    }
    /// Whether the targets were resolved against the scene's current structure.
    bool current(const Adapter& a) const { return initialised_ && a.structure_version() == version_; }
    /// Whether names changed since the last resolution while some name had not resolved (it
    /// may now). Resolved bindings hold their nodes, so a rename alone never needs them again.
    bool retry_names(const Adapter& a) {
        if constexpr (has_name_versions) {
            if (!initialised_ || a.name_version() == names_) return false;
            names_ = a.name_version();
            return unresolved_;
        } else {
            (void)a;
            return false;
        }
    }
    /// Frees the indices built while binding; they are only valid within one refresh.
    void end_bind() noexcept {
        search_indices_.clear();
        bone_names_.clear();
        bone_of_node_.clear();
        bone_index_built_ = false;
        node_slots_.clear();
        bone_slots_.clear();
        variant_slots_.clear();
    }

    const std::vector<node_handle>& nodes() const noexcept { return nodes_; }
    const std::vector<std::size_t>& bones() const noexcept { return bones_; }
    /// Whether bones()[i] == i for every slot i (the tracks drive the skeleton's bones from the
    /// first, in order): the per-frame writes then skip the index list and its cache lines.
    bool bones_in_order() const noexcept { return bones_in_order_; }
    const std::vector<variant_binding>& variants() const noexcept { return variants_; }
    skeleton_handle skeleton() const noexcept { return skeleton_; }

    const std::vector<status>& errors() const noexcept { return errors_; }
    /// Reports a problem once per key (a track or start bone name).
    void report(std::string key, status s) {
        unresolved_ = true;
        if (!reported_.emplace(std::move(key), true).second) return;
        errors_.push_back(std::move(s));
    }
    /// Reports a problem every time (callers keep their own once-only flag).
    void add_error(status s) { errors_.push_back(std::move(s)); }

    /// The node target `t` resolved to, to carry it over a re-resolution.
    held_node held_of(target_handle t) const {
        switch (t.kind) {
        case target_kind::node: return {nodes_[t.index], has_node_ids ? node_ids_[t.index] : 0};
        case target_kind::bone: return bone_nodes_[t.index];
        case target_kind::variant: return variants_[t.index].target;
        case target_kind::none: break;
        }
        return {};
    }
    /// Whether `h` is still the live node it was when resolved (never without node_id).
    bool alive(const Adapter& a, const held_node& h) const {
        if constexpr (has_node_ids)
            return h.id != 0 && h.node != node_handle{} && static_cast<std::uint64_t>(a.node_id(h.node)) == h.id;
        else {
            (void)a;
            (void)h;
            return false;
        }
    }

    /// The start bone's node: a bone of the skeleton, else the controller's node or a node
    /// below it; a null handle if none has that name.
    node_handle find_start(const Adapter& a, node_handle root, const std::string& name) {
        if (const std::size_t bone = find_bone(a, name); bone != npos) return a.bone_node(skeleton_, bone);
        if (is_root_name(a, root, name)) return root;
        return search(a, root).first_named(name);
    }

    /// Empty name: the controller's node. A track named like the start bone: the start bone.
    /// Without a start bone, a track named like the controller's node (now, or when it was
    /// first bound): that node (imported clips name their root track after the file's root,
    /// docs/scene_adapter.md). Otherwise a skeleton bone of that name (inside the start
    /// bone's sub-tree, if any) wins; else the first descendant of that name, depth-first
    /// pre-order. Each name costs O(1) after one pass over the sub-tree per refresh.
    target_handle bind_transform(const Adapter& a, node_handle root, node_handle search_root,
                                 const std::string& start_bone, const std::string& name) {
        if (name.empty()) return node_target_for(a, root);
        if (!start_bone.empty() && name == start_bone) return node_target_for(a, search_root);
        if (start_bone.empty() && is_root_name(a, root, name)) return node_target_for(a, root);
        if (const std::size_t bone = find_bone(a, name); bone != npos) {
            if (start_bone.empty() || search(a, search_root).contains(a.bone_node(skeleton_, bone)))
                return bone_target_for(a, bone);
        }
        if (const node_handle n = search(a, search_root).first_named(name); n != node_handle{})
            return node_target_for(a, n);
        report(detail::join_text({"transform track '", name, "'"}),
               {errc::unresolved_binding,
                detail::join_text({"transform track '", name, "': no node or bone of that name under '",
                                   std::string_view(a.name(search_root)), "'"})});
        return {};
    }

    /// The node `n` as a target: its bone if it is a bone of the skeleton, else a plain node.
    target_handle node_target_for(const Adapter& a, node_handle n) {
        if (const std::size_t bone = bone_of_node(a, n); bone != npos) return bone_target_for(a, bone);
        if (node_slots_.empty())
            for (std::size_t i = 0; i < nodes_.size(); ++i)
                node_slots_.emplace(nodes_[i], static_cast<std::uint32_t>(i));
        if (const std::uint32_t* slot = node_slots_.find(n)) return {target_kind::node, *slot};
        nodes_.push_back(n);
        if constexpr (has_node_ids) node_ids_.push_back(static_cast<std::uint64_t>(a.node_id(n)));
        node_slots_.emplace(n, static_cast<std::uint32_t>(nodes_.size() - 1));
        return {target_kind::node, static_cast<std::uint32_t>(nodes_.size() - 1)};
    }

    /// Resolves a variant track; `held` (if still alive) is the node its path led to before,
    /// which the path then need not find by name again.
    target_handle bind_variant(Adapter& a, node_handle root, const std::string& name, std::size_t type_index,
                               const held_node& held = {}) {
        if (variant_slots_.empty())
            for (std::size_t i = 0; i < variants_.size(); ++i)
                variant_slots_.emplace(std::pair{variants_[i].key, variants_[i].type_index},
                                       static_cast<std::uint32_t>(i));
        if (const auto it = variant_slots_.find(std::pair{name, type_index}); it != variant_slots_.end())
            return {target_kind::variant, it->second};
        const std::string who = detail::join_text({"variant track '", name, "'"});
        auto path = parse_attribute_path(name);
        if (!path) {
            report(who, path.error());
            return {};
        }
        node_handle n = root;
        if (alive(a, held)) {
            n = held.node;
        } else {
            for (std::string_view part : path->nodes) {
                n = find_child(a, n, part);
                if (n == node_handle{}) {
                    report(who, {errc::unresolved_binding, detail::join_text({who, ": node '", part, "' not found"})});
                    return {};
                }
            }
        }
        auto handle = a.resolve_attribute(n, *path, type_index);
        if (!handle) {
            report(who, {handle.error().code(), detail::join_text({who, ": ", handle.error().message()})});
            return {};
        }
        variants_.push_back({name, type_index, *handle, hold(a, n)});
        const auto slot = static_cast<std::uint32_t>(variants_.size() - 1);
        variant_slots_.emplace(std::pair{name, type_index}, slot);
        return {target_kind::variant, slot};
    }

    /// Multiplies `weights[j]` by the weight `mask` gives the node of `targets[j]` (bind time
    /// only). Entry names are found as the start bone is; an entry whose name is not found is
    /// reported once and ignored. Entries apply in order, each overriding the earlier ones on
    /// the nodes it covers (docs/masks.md, "Rules").
    void apply_mask(const Adapter& a, node_handle root, const bone_mask& mask, std::span<const target_handle> targets,
                    std::span<float> weights, const std::string& owner) {
        std::vector<node_handle> target_nodes(targets.size());
        for (std::size_t j = 0; j < targets.size(); ++j)
            if (targets[j].kind != target_kind::none) target_nodes[j] = held_of(targets[j]).node;
        std::vector<float> masked(targets.size(), mask.default_weight());
        for (const bone_mask::entry& e : mask.entries()) {
            const node_handle n = find_start(a, root, e.bone);
            if (n == node_handle{}) {
                report(
                    detail::join_text({owner, ": mask bone '", e.bone, "'"}),
                    {errc::unresolved_binding, detail::join_text({owner, ": mask bone '", e.bone,
                                                                  "' not found; that entry of the mask is ignored"})});
                continue;
            }
            if (!e.subtree) {
                for (std::size_t j = 0; j < targets.size(); ++j)
                    if (target_nodes[j] == n) masked[j] = e.weight;
                continue;
            }
            const search_index& below = search(a, n);  // no other search() while it is used
            for (std::size_t j = 0; j < targets.size(); ++j)
                if (target_nodes[j] != node_handle{} && below.contains(target_nodes[j])) masked[j] = e.weight;
        }
        for (std::size_t j = 0; j < targets.size(); ++j) weights[j] *= masked[j];
    }

private:
    /// The first node of each name below one search root (depth-first, pre-order, children
    /// in order: the first one met wins) and the set of those nodes, built in one iterative
    /// pass, so binding n tracks costs O(sub-tree + n), whatever the depth.
    struct search_index {
        node_handle root{};
        std::unordered_map<std::string, node_handle> first;
        handle_map<node_handle, bool> members;

        node_handle first_named(const std::string& name) const {
            const auto it = first.find(name);
            return it == first.end() ? node_handle{} : it->second;
        }
        bool contains(node_handle n) const { return n == root || members.find(n) != nullptr; }
    };

    const search_index& search(const Adapter& a, node_handle root) {
        for (const search_index& s : search_indices_)
            if (s.root == root) return s;
        search_index& s = search_indices_.emplace_back();
        s.root = root;
        std::vector<node_handle> stack;
        const auto push_children = [&](node_handle n) {
            for (std::size_t i = a.child_count(n); i-- > 0;) stack.push_back(a.child(n, i));
        };
        push_children(root);
        while (!stack.empty()) {
            const node_handle n = stack.back();
            stack.pop_back();
            s.first.emplace(std::string(std::string_view(a.name(n))), n);
            s.members.emplace(n, true);
            push_children(n);
        }
        return s;
    }

    static node_handle find_child(const Adapter& a, node_handle parent, std::string_view name) {
        const std::size_t count = a.child_count(parent);
        for (std::size_t i = 0; i < count; ++i)
            if (const node_handle child = a.child(parent, i); std::string_view(a.name(child)) == name) return child;
        return {};
    }

    bool is_root_name(const Adapter& a, node_handle root, const std::string& name) const {
        return std::string_view(a.name(root)) == name || (root_name_known_ && name == root_name_);
    }

    held_node hold(const Adapter& a, node_handle n) const {
        if constexpr (has_node_ids)
            return {n, static_cast<std::uint64_t>(a.node_id(n))};
        else {
            (void)a;
            return {n, 0};
        }
    }

    void build_bone_index(const Adapter& a) {
        if (bone_index_built_) return;
        bone_index_built_ = true;
        if (skeleton_ == skeleton_handle{}) return;
        const std::size_t count = a.bone_count(skeleton_);
        for (std::size_t i = 0; i < count; ++i) {
            const node_handle n = a.bone_node(skeleton_, i);
            bone_names_.emplace(std::string(std::string_view(a.name(n))), i);  // the first bone wins
            bone_of_node_.emplace(n, i);
        }
    }

    std::size_t find_bone(const Adapter& a, const std::string& name) {
        build_bone_index(a);
        const auto it = bone_names_.find(name);
        return it == bone_names_.end() ? npos : it->second;
    }

    std::size_t bone_of_node(const Adapter& a, node_handle n) {
        build_bone_index(a);
        const std::size_t* bone = bone_of_node_.find(n);
        return bone ? *bone : npos;
    }

    target_handle bone_target_for(const Adapter& a, std::size_t bone) {
        if (bone_slots_.empty()) {
            bone_slots_.assign(a.bone_count(skeleton_), npos32);
            for (std::size_t i = 0; i < bones_.size(); ++i) bone_slots_[bones_[i]] = static_cast<std::uint32_t>(i);
        }
        if (bone_slots_[bone] != npos32) return {target_kind::bone, bone_slots_[bone]};
        bones_in_order_ = bones_in_order_ && bone == bones_.size();
        bones_.push_back(bone);
        bone_nodes_.push_back(hold(a, a.bone_node(skeleton_, bone)));
        bone_slots_[bone] = static_cast<std::uint32_t>(bones_.size() - 1);
        return {target_kind::bone, bone_slots_[bone]};
    }

    static constexpr std::uint32_t npos32 = ~std::uint32_t{0};

    std::vector<node_handle> nodes_;
    std::vector<std::uint64_t> node_ids_;  ///< parallel to nodes_ when the adapter has node_id
    std::vector<std::size_t> bones_;
    bool bones_in_order_ = true;         ///< bones_[i] == i for every i
    std::vector<held_node> bone_nodes_;  ///< parallel to bones_
    std::vector<variant_binding> variants_;
    skeleton_handle skeleton_{};
    std::uint64_t version_ = 0;
    std::uint64_t names_ = 0;
    bool initialised_ = false;
    bool unresolved_ = false;  ///< some name did not resolve since the last reset
    bool root_name_known_ = false;
    std::string root_name_;
    std::unordered_map<std::string, bool> reported_;  ///< a set (<unordered_set> is not worth its parse)
    std::vector<status> errors_;

    // Bind-time indices (end_bind frees them): built on first use within one refresh.
    std::vector<search_index> search_indices_;
    std::unordered_map<std::string, std::size_t> bone_names_;
    handle_map<node_handle, std::size_t> bone_of_node_;
    bool bone_index_built_ = false;
    handle_map<node_handle, std::uint32_t> node_slots_;
    std::vector<std::uint32_t> bone_slots_;
    std::map<std::pair<std::string, std::size_t>, std::uint32_t> variant_slots_;
};

}  // namespace anim::detail
