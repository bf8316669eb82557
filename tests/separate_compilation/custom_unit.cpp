// A user unit playing the walk on game::controller, which it only sees declared extern.

#include "custom_controller.hpp"
#include "scenarios.hpp"

#include <memory>

namespace scenario::custom {
using controller_type = game::controller;
#include "walk_scenario.inl"
}  // namespace scenario::custom
