// A second user unit in the executable's build mode, using the same controller type as
// walk_unit.cpp: both must link against the one implementation unit.

#include "scenarios.hpp"

#include <anim/anim.hpp>

#include <memory>

namespace scenario {
using controller_type = anim::animation_controller;
#include "blend_scenario.inl"
}  // namespace scenario
