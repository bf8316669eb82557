// A user unit in the executable's build mode (separate compilation for these tests).

#include "scenarios.hpp"

#include <anim/anim.hpp>

#include <memory>

namespace scenario {
#include "walk_scenario.inl"
}  // namespace scenario
