// SPDX-License-Identifier: MIT
#pragma once
// What one bound track writes: a plain node, a skeleton bone or an attribute, as an index into
// the controller's list of targets of that kind (docs/controller.md, "Binding").

#include <cstdint>

namespace anim::detail {

enum class target_kind : std::uint8_t { none, node, bone, variant };

/// `none` when the track did not resolve.
struct target_handle {
    target_kind kind = target_kind::none;
    std::uint32_t index = 0;
};

}  // namespace anim::detail
