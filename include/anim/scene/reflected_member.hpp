// SPDX-License-Identifier: MIT
#pragma once
// Animating the members of a user's own struct by name, through Boost.Hana reflection: a
// struct declared with BOOST_HANA_DEFINE_STRUCT (or adapted with BOOST_HANA_ADAPT_STRUCT)
// needs no hand-written attribute resolver. The embedded scene uses it for reflected
// components; foreign adapters call anim::reflect_member in their resolve_attribute
// (docs/scene_adapter.md, "Reflected structs").

#include <anim/core/status.hpp>
#include <anim/resource/value_traits.hpp>

#include <boost/hana/accessors.hpp>
#include <boost/hana/concept/struct.hpp>
#include <boost/hana/first.hpp>
#include <boost/hana/for_each.hpp>
#include <boost/hana/second.hpp>
#include <boost/hana/string.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

namespace anim {

/// A struct whose members Boost.Hana can enumerate by name.
template <class S>
concept reflected_struct = boost::hana::Struct<S>::value;

/// One member of a reflected struct, resolved once at bind time: its address and a writer for
/// its type, so a frame's write is an indirect call with no name lookup.
template <class ValueTypes>
struct reflected_member {
    using value_type = typename ValueTypes::variant;

    void* address = nullptr;
    std::size_t type_index = 0;  ///< position of the member's type in ValueTypes
    void (*write)(void* address, const value_type& value) noexcept = nullptr;

    /// Writes `value` if it holds the member's type; other values are dropped.
    void assign(const value_type& value) const noexcept {
        if (address && write) write(address, value);
    }
    friend bool operator==(const reflected_member&, const reflected_member&) = default;
};

namespace detail {
template <class ValueTypes, class Member>
void write_member(void* address, const typename ValueTypes::variant& value) noexcept {
    if (const auto* v = std::get_if<Member>(&value)) *static_cast<Member*>(address) = *v;
}
}  // namespace detail

/// The names of the members of S, comma-separated (for error messages).
template <reflected_struct S>
std::string reflected_member_names() {
    std::string names;
    boost::hana::for_each(boost::hana::accessors<S>(), [&](auto pair) {
        if (!names.empty()) names += ", ";
        names += boost::hana::to<const char*>(boost::hana::first(pair));
    });
    return names;
}

/// Resolves member `name` of `object` for a track whose value type is at `type_index` in
/// ValueTypes. Errors: no member of that name (the message lists the members), a member type
/// that is not in ValueTypes, or a type other than the track's. `what` names the object in
/// messages (e.g. "component 'Light' #0 of node 'Lamp'").
template <class ValueTypes, reflected_struct S>
result<reflected_member<ValueTypes>> reflect_member(S& object, std::string_view name, std::size_t type_index,
                                                    std::string_view what = "struct") {
    result<reflected_member<ValueTypes>> found =
        status{errc::unresolved_binding, std::string(what) + " has no member '" + std::string(name) +
                                             "' (members: " + reflected_member_names<S>() + ")"};
    boost::hana::for_each(boost::hana::accessors<S>(), [&](auto pair) {
        if (std::string_view(boost::hana::to<const char*>(boost::hana::first(pair))) != name) return;
        auto& member = boost::hana::second(pair)(object);
        using member_type = std::remove_cvref_t<decltype(member)>;
        const std::string where = "member '" + std::string(name) + "' of " + std::string(what);
        if constexpr (!ValueTypes::template contains<member_type>) {
            found = status{errc::type_mismatch, where + " has type " + std::string(value_type_name<member_type>()) +
                                                    ", which is not in the value type list"};
        } else if (ValueTypes::template index_of<member_type> != type_index) {
            found =
                status{errc::type_mismatch,
                       where + " has type " + std::string(value_type_name<member_type>()) + " but the track has type " +
                           value_type_name_at(static_cast<const ValueTypes*>(nullptr), type_index)};
        } else {
            found = reflected_member<ValueTypes>{static_cast<void*>(&member), type_index,
                                                 &detail::write_member<ValueTypes, member_type>};
        }
    });
    return found;
}

}  // namespace anim
