#pragma once
// Two scenarios, each defined in its own unit (walk_unit.cpp, blend_unit.cpp), compiled in the
// build mode of the executable they are linked into, plus the same two compiled header-only
// (header_only_unit.cpp): the tests compare both against values worked out by hand and against
// each other (docs/build_modes.md).

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <string>
#include <vector>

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

/// The files (io_write_unit.cpp, io_read_unit.cpp): a BVH text of one joint moving from
/// (0,0,0) to (2,0,0) in three frames 0.5 s apart is read; its clip written as .ani and, built
/// compact at 2 Hz, as a compact binary; the other unit reads both back.
namespace io {
struct written {
    std::size_t bvh_nodes = 0;
    std::vector<std::byte> ani;
    std::size_t keys_before = 0, keys_after = 0;  // the compact build's key reduction
    std::string compact;
    bool ok = false;
};
struct read_back {
    std::string ani_track;
    float ani_length = 0.0f;
    std::size_t ani_positions = 0;
    glm::vec3 ani_middle{0.0f};
    std::size_t compact_tracks = 0, compact_keys = 0;
    float compact_frame_rate = 0.0f;
    bool ok = false;
};
written write_line();
read_back read_line(const written& w);
}  // namespace io

}  // namespace scenario
