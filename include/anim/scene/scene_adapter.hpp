// SPDX-License-Identifier: MIT
#pragma once
// The scene-adapter concept: everything the controller needs from a scene graph. Write an
// adapter for your engine's scene graph and the controller drives it; the library's own
// embedded scene graph (embedded_scene.hpp) is just one such adapter.
//
// Requirements on an adapter type A (see docs/scene_adapter.md):
//   A::node_handle        cheap to copy; value-initialised = "no node"; == comparable
//   A::skeleton_handle    same, for the skeleton of an animated model
//   A::attribute_handle   a resolved variant target (copyable)
//   A::value_types        anim::type_list of attribute value types (usually the animation's)
//
//   a.name(n)                 -> string_view    node name
//   a.parent(n)               -> node_handle    null for a root
//   a.child_count(n)          -> size_t
//   a.child(n, i)             -> node_handle    children in order
//   a.local_transform(n)      -> anim::transform
//   a.set_local_transform(n, t)
//   a.skeleton(n)             -> skeleton_handle  animated model on node n (null if none)
//   a.bone_count(s)           -> size_t
//   a.bone_node(s, i)         -> node_handle    the node that represents bone i
//   a.bone_pose(s, i)         -> anim::transform
//   a.set_bone_pose(s, i, t)  must be safe to call concurrently for different skeletons
//   a.resolve_attribute(n, path, type_index) -> anim::result<attribute_handle>
//        path: anim::attribute_path with `nodes` already walked (n is the target node);
//        type_index: index of the track's type in value_types. Errors carry the reason.
//   a.write_attribute(h, const value_type&)
//   a.structure_version()     -> uint64_t, changes whenever nodes, names, components or
//                                skeletons change, so cached bindings can be re-resolved

#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/core/type_list.hpp>
#include <anim/scene/attribute_path.hpp>

#include <concepts>
#include <cstdint>
#include <string_view>

namespace anim {

template <class A>
concept scene_adapter = requires {
    typename A::node_handle;
    typename A::skeleton_handle;
    typename A::attribute_handle;
    typename A::value_types;
}
&&is_type_list<typename A::value_types>::value&& std::regular<typename A::node_handle>&&
    std::equality_comparable<typename A::skeleton_handle>&& std::copyable<typename A::attribute_handle>&& requires(
        A& a, const A& ca, typename A::node_handle n, typename A::skeleton_handle s, typename A::attribute_handle h,
        std::size_t i, const transform& t, const attribute_path& path, const typename A::value_types::variant& value) {
    { ca.name(n) } -> std::convertible_to<std::string_view>;
    { ca.parent(n) } -> std::same_as<typename A::node_handle>;
    { ca.child_count(n) } -> std::convertible_to<std::size_t>;
    { ca.child(n, i) } -> std::same_as<typename A::node_handle>;
    { ca.local_transform(n) } -> std::convertible_to<transform>;
    a.set_local_transform(n, t);
    { ca.skeleton(n) } -> std::same_as<typename A::skeleton_handle>;
    { ca.bone_count(s) } -> std::convertible_to<std::size_t>;
    { ca.bone_node(s, i) } -> std::same_as<typename A::node_handle>;
    { ca.bone_pose(s, i) } -> std::convertible_to<transform>;
    a.set_bone_pose(s, i, t);
    { a.resolve_attribute(n, path, i) } -> std::same_as<result<typename A::attribute_handle>>;
    a.write_attribute(h, value);
    { ca.structure_version() } -> std::convertible_to<std::uint64_t>;
};

}  // namespace anim
