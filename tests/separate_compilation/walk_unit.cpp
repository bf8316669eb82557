// A user unit in the executable's build mode (separate compilation for these tests).

#include "scenarios.hpp"

#include <anim/anim.hpp>

#include <memory>

namespace scenario {
using controller_type = anim::animation_controller;
#include "walk_scenario.inl"
}  // namespace scenario
