// SPDX-License-Identifier: MIT
#pragma once
// A component of the embedded scene that holds a user struct reflected with Boost.Hana.

#include <anim/core/status.hpp>
#include <anim/scene/component.hpp>
#include <anim/scene/reflected_member.hpp>
#include <anim/scene/scene_fwd.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

namespace anim {

/// A component that holds a user struct reflected with Boost.Hana (BOOST_HANA_DEFINE_STRUCT or
/// BOOST_HANA_ADAPT_STRUCT): tracks animate its members by name, `Node/@Light/Color`, with the
/// member's type checked against the track's at bind time (docs/scene_adapter.md).
template <class ValueTypes, reflected_struct S>
class basic_reflected_component : public basic_component<ValueTypes> {
    using base = basic_component<ValueTypes>;

public:
    using struct_type = S;

    S& data() noexcept { return data_; }
    const S& data() const noexcept { return data_; }

    bool reflected() const noexcept override { return true; }
    result<reflected_member<ValueTypes>> reflect(std::string_view name, std::size_t type_index,
                                                 std::string_view what) override {
        return reflect_member<ValueTypes>(data_, name, type_index, what);
    }

private:
    friend class basic_scene_node<ValueTypes>;
    basic_reflected_component(basic_scene_node<ValueTypes>& node, std::string type_name, S data)
        : base(node, std::move(type_name)), data_(std::move(data)) {}

    S data_;
};

template <reflected_struct S>
using reflected_component = basic_reflected_component<default_value_types, S>;

}  // namespace anim
