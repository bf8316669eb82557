// SPDX-License-Identifier: MIT
#pragma once
// The scene adapter for the embedded scene graph (embedded_scene.hpp). It is also the
// reference for writing adapters of foreign scene graphs: see docs/scene_adapter.md.
//
// Variant targets are resolved once into an attribute_handle that points straight at the
// stored value (node, variable, component attribute or animated model + morph index), so
// writing a frame's value never looks up a string.

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/scene/attribute_path.hpp>
#include <anim/scene/embedded_attribute_handle.hpp>
#include <anim/scene/embedded_scene.hpp>
#include <anim/scene/node_attribute.hpp>
#include <anim/scene/scene_adapter.hpp>

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <string_view>
#include <variant>

namespace anim {

template <class ValueTypes>
class basic_embedded_adapter {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using scene_type = basic_scene<ValueTypes>;
    using node_type = basic_scene_node<ValueTypes>;
    using component_type = basic_component<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;

    using node_handle = node_type*;
    using skeleton_handle = animated_model_type*;
    using attribute_handle = embedded_attribute_handle<ValueTypes>;

    /// The adapter refers to `scene`, which must outlive it. Cheap to copy.
    explicit basic_embedded_adapter(scene_type& scene) noexcept : scene_(&scene) {}

    scene_type& scene() const noexcept { return *scene_; }
    node_handle root() const noexcept { return &scene_->root(); }

    // --- hierarchy (all node handles must be non-null) -----------------------------------

    std::string_view name(node_handle n) const noexcept { return n->name(); }
    node_handle parent(node_handle n) const noexcept { return n->parent(); }
    std::size_t child_count(node_handle n) const noexcept { return n->child_count(); }
    node_handle child(node_handle n, std::size_t i) const noexcept { return &n->child(i); }

    transform local_transform(node_handle n) const noexcept { return n->local_transform(); }
    void set_local_transform(node_handle n, const transform& t) const noexcept { n->set_local_transform(t); }

    // --- skeletons -------------------------------------------------------------------------

    /// The animated model component of node n, or null.
    skeleton_handle skeleton(node_handle n) const noexcept { return n->animated_model_component(); }
    std::size_t bone_count(skeleton_handle s) const noexcept { return s->bone_count(); }
    node_handle bone_node(skeleton_handle s, std::size_t i) const noexcept { return &s->bone_node(i); }
    /// A bone's pose is its node's local transform.
    transform bone_pose(skeleton_handle s, std::size_t i) const noexcept { return s->bone_transform(i); }
    /// Touches only bone i's transform, so different skeletons can be posed concurrently.
    /// Goes straight to the transform slot, not through the node (docs/scene_adapter.md,
    /// "Memory layout").
    void set_bone_pose(skeleton_handle s, std::size_t i, const transform& t) const noexcept {
        s->bone_transform(i) = t;
    }
    /// Optional adapter member (docs/scene_adapter.md, "Skinning"): called by the controller
    /// after it evaluated the bones; touches only this skeleton's matrices.
    void update_skinning(skeleton_handle s) const { s->update_skinning_matrices(); }

    // --- variant attributes ----------------------------------------------------------------

    /// Resolves `path` on node n (path.nodes is ignored: the caller has walked it). Node
    /// attributes: Position (vec3), Rotation (quat), Scale (vec3), Name (string) and
    /// Variables/NAME (created with the default of the track's type if missing). Component
    /// "AnimatedModel": Morphs/N (float). Any component: its attribute of that name.
    result<attribute_handle> resolve_attribute(node_handle n, const attribute_path& path, std::size_t type_index) {
        if (!n) return status{errc::unresolved_binding, "no target node"};
        if (type_index >= ValueTypes::size)
            return status{errc::type_mismatch,
                          "type index " + std::to_string(type_index) + " is not in the value type list"};
        if (path.component.empty()) return resolve_node_attribute(*n, path, type_index);

        component_type* c = n->find_component(path.component, path.component_index);
        if (!c) {
            const std::size_t have = n->component_count(path.component);
            return status{errc::unresolved_binding,
                          detail::join_text({"node '", n->name(), "' has no component ",
                                             describe(path.component, path.component_index), " (it has ",
                                             std::to_string(have), " of that type)"})};
        }
        const std::string where = detail::join_text(
            {"component ", describe(path.component, path.component_index), " of node '", n->name(), "'"});
        if (c == n->animated_model_component() && path.attribute == "Morphs")
            return resolve_morph(*n->animated_model_component(), path, type_index, where);

        if (!path.sub.empty()) return no_sub_attribute(path, where);
        if (c->reflected()) {
            auto member = c->reflect(path.attribute, type_index, where);
            if (!member) return member.error();
            return attribute_handle{embedded_target::struct_member<ValueTypes>{*member}};
        }
        value_type* v = c->find_attribute_mutable(path.attribute);
        if (!v)
            return status{errc::unresolved_binding,
                          detail::join_text({where, " has no attribute '", path.attribute, "'"})};
        if (v->index() != type_index)
            return mismatch(detail::join_text({"attribute '", path.attribute, "' of ", where}), v->index(), type_index);
        return attribute_handle{embedded_target::stored_value<ValueTypes>{v}};
    }

    /// Writes `value` (of the resolved type) through h. A value whose type no longer matches
    /// the target (the user changed an attribute's type since resolution) is dropped.
    void write_attribute(const attribute_handle& h, const value_type& value) const {
        if (const auto* n = std::get_if<embedded_target::node_attribute_target<ValueTypes>>(&h)) {
            write_node_attribute(*n, value);
        } else if (const auto* v = std::get_if<embedded_target::stored_value<ValueTypes>>(&h)) {
            if (v->value->index() == value.index()) *v->value = value;
        } else if (const auto* m = std::get_if<embedded_target::morph_weight<ValueTypes>>(&h)) {
            if constexpr (ValueTypes::template contains<float>) {
                // Bounds-checked because morph_weights() can be resized without a version bump.
                auto& weights = m->model->morph_weights();
                if (const auto* w = std::get_if<float>(&value); w && m->index < weights.size()) weights[m->index] = *w;
            }
        } else if (const auto* r = std::get_if<embedded_target::struct_member<ValueTypes>>(&h)) {
            r->member.assign(value);
        }
    }

    std::uint64_t structure_version() const noexcept { return scene_->structure_version(); }
    /// Optional adapter member (docs/scene_adapter.md): changes on renames, which
    /// structure_version() leaves out; the controller then retries only names that had not
    /// resolved.
    std::uint64_t name_version() const noexcept { return scene_->name_version(); }

    /// Optional adapter member (docs/scene_adapter.md): non-zero while n is a live node of
    /// this adapter's scene, never reused; the controller uses it to refuse a node of another
    /// scene and to notice that its own node was removed.
    std::uint64_t node_id(node_handle n) const { return scene_->node_id(n); }

private:
    result<attribute_handle> resolve_node_attribute(node_type& n, const attribute_path& path, std::size_t type_index) {
        const std::string where = detail::join_text({"node '", n.name(), "'"});
        if (path.attribute == "Variables") return resolve_variable(n, path, type_index, where);
        const auto attribute = anim::resolve_node_attribute(
            path, where, all_node_attributes, "node attributes: Position, Rotation, Scale, Name, Variables");
        if (!attribute) return attribute.error();
        if (auto s = check_node_attribute_type<ValueTypes>(*attribute, where, type_index); !s) return s;
        return attribute_handle{embedded_target::node_attribute_target<ValueTypes>{&n, *attribute}};
    }

    static void write_node_attribute(const embedded_target::node_attribute_target<ValueTypes>& target,
                                     const value_type& value) {
        switch (target.attribute) {
        case node_attribute::position:
            if constexpr (ValueTypes::template contains<glm::vec3>)
                if (const auto* p = std::get_if<glm::vec3>(&value)) target.node->set_position(*p);
            return;
        case node_attribute::rotation:
            if constexpr (ValueTypes::template contains<glm::quat>)
                if (const auto* q = std::get_if<glm::quat>(&value)) target.node->set_rotation(*q);
            return;
        case node_attribute::scale:
            if constexpr (ValueTypes::template contains<glm::vec3>)
                if (const auto* sc = std::get_if<glm::vec3>(&value)) target.node->set_scale(*sc);
            return;
        case node_attribute::name:
            if constexpr (ValueTypes::template contains<std::string>)
                if (const auto* text = std::get_if<std::string>(&value)) target.node->set_name(*text);
            return;
        }
    }

    result<attribute_handle> resolve_variable(node_type& n, const attribute_path& path, std::size_t type_index,
                                              const std::string& where) {
        if (path.sub.empty())
            return status{errc::unresolved_binding,
                          detail::join_text({"attribute 'Variables' of ", where, " needs a variable name"})};
        value_type& v = n.ensure_variable(path.sub, type_index);
        if (v.index() != type_index)
            return mismatch(detail::join_text({"variable '", path.sub, "' of ", where}), v.index(), type_index);
        return attribute_handle{embedded_target::stored_value<ValueTypes>{&v}};
    }

    result<attribute_handle> resolve_morph(animated_model_type& model, const attribute_path& path,
                                           std::size_t type_index, const std::string& where) {
        if (path.sub.empty())
            return status{errc::unresolved_binding,
                          detail::join_text({"attribute 'Morphs' of ", where, " needs a morph index"})};
        std::size_t index = 0;
        const char* first = path.sub.data();
        const char* last = first + path.sub.size();
        const auto [end, ec] = std::from_chars(first, last, index);
        if (ec != std::errc{} || end != last)
            return status{errc::unresolved_binding,
                          detail::join_text({"morph index '", path.sub, "' of ", where, " is not a decimal number"})};
        if (index >= model.morph_count())
            return status{errc::unresolved_binding,
                          detail::join_text({where, " has no morph ", std::to_string(index), " (it has ",
                                             std::to_string(model.morph_count()), ")"})};
        if (auto s = expect<float>(detail::join_text({"morph ", std::to_string(index), " of ", where}), type_index); !s)
            return s;
        return attribute_handle{embedded_target::morph_weight<ValueTypes>{&model, index}};
    }

    /// The target holds a T; the track must too.
    template <class T>
    static status expect(std::string_view what, std::size_t type_index) {
        if constexpr (!ValueTypes::template contains<T>) {
            return {errc::type_mismatch, detail::join_text({what, " has type ", value_type_name<T>(),
                                                            ", which is not in the value type list"})};
        } else {
            if (type_index == ValueTypes::template index_of<T>) return {};
            return mismatch(what, ValueTypes::template index_of<T>, type_index);
        }
    }

    static status mismatch(std::string_view what, std::size_t have, std::size_t want) {
        return {errc::type_mismatch,
                detail::join_text({what, " has type ", type_name(have), " but the track has type ", type_name(want)})};
    }

    static status no_sub_attribute(const attribute_path& path, const std::string& where) {
        return {errc::unresolved_binding, detail::join_text({"attribute '", path.attribute, "' of ", where,
                                                             " has no sub-attribute '", path.sub, "'"})};
    }

    static const char* type_name(std::size_t index) {
        return value_type_name_at(static_cast<const ValueTypes*>(nullptr), index);
    }

    static std::string describe(std::string_view component_name, std::size_t index) {
        // Built by appending: g++ 12 reports a false -Wrestrict on "'" + std::string(...) at -O2+.
        std::string text;
        text.append("'").append(component_name).append("' #").append(std::to_string(index));
        return text;
    }

    scene_type* scene_;
};

using embedded_adapter = basic_embedded_adapter<>;

static_assert(scene_adapter<embedded_adapter>, "the embedded adapter must satisfy anim::scene_adapter");

}  // namespace anim
