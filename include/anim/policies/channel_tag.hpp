// SPDX-License-Identifier: MIT
#pragma once
// Which channel a blending policy is combining: position and scale are both glm::vec3, so the
// policy receives one of these tags as its last argument and may treat them differently
// (docs/controller.md, "Policies").

namespace anim {

struct position_tag {};  ///< a transform track's position
struct rotation_tag {};  ///< a transform track's rotation
struct scale_tag {};     ///< a transform track's scale
struct variant_tag {};   ///< a variant track's value (any type of the value type list)

}  // namespace anim
