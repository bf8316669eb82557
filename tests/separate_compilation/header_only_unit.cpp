// The same scenarios compiled header-only (the build undefines ANIM_SEPARATE_COMPILATION for
// this file), so the tests can compare both modes in one program.

#ifdef ANIM_SEPARATE_COMPILATION
#error "header_only_unit.cpp must be compiled without ANIM_SEPARATE_COMPILATION"
#endif

#include "scenarios.hpp"

#include <anim/anim.hpp>

#include <memory>

namespace scenario::header_only {
using controller_type = anim::animation_controller;
#include "blend_scenario.inl"
#include "walk_scenario.inl"
}  // namespace scenario::header_only
