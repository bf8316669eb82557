#pragma once
// A controller over the user's own policy bundle, compiled once (custom_controller.cpp) and
// declared extern for every other unit: what docs/build_modes.md shows for user types.

#include <anim/anim.hpp>

namespace game {

/// The default policies under another name: a controller type the library does not instantiate.
struct policies : anim::default_policies {};

using controller = anim::basic_embedded_controller<anim::default_value_types, policies>;

}  // namespace game

ANIM_EXTERN_CONTROLLER(anim::basic_embedded_adapter<anim::default_value_types>, game::policies);
