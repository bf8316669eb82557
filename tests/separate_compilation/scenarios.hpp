#pragma once
// Two scenarios, each defined in its own unit (walk_unit.cpp, blend_unit.cpp), compiled in the
// build mode of the executable they are linked into, plus the same two compiled header-only
// (header_only_unit.cpp): the tests compare both against values worked out by hand and against
// each other (docs/build_modes.md).

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace scenario {

/// One looped clip on node "hips": position keys (0,0,0) at 0 and (4,0,0) at 1, rotation from
/// identity to 90 degrees about z. After update(0.25) and update(0.5) more.
struct walk_result {
    glm::vec3 position_at_quarter{0.0f};
    glm::quat rotation_at_quarter{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 position_at_three_quarters{0.0f};
    bool ok = false;
};

/// Two clips on node "hips" in one layer: "a" holds (2,0,0) at weight 1, "b" holds (0,2,0) at
/// weight 0.5, plus a float variable "speed" keyed 0 at 0 and 10 at 1, sampled at 0.5.
struct blend_result {
    glm::vec3 position{0.0f};
    float speed = 0.0f;
    bool ok = false;
};

walk_result walk();
blend_result blend();

namespace header_only {
walk_result walk();
blend_result blend();
}  // namespace header_only

/// The walk on a controller with the user's own policy bundle, declared extern with
/// ANIM_EXTERN_CONTROLLER (custom_controller.hpp) and instantiated in custom_controller.cpp.
namespace custom {
walk_result walk();
}  // namespace custom

}  // namespace scenario
