// SPDX-License-Identifier: MIT
#pragma once
// The demo's root-motion picture (docs/root_motion.md): the clip's looped part played with
// root motion, the character moved by the deltas, drawn from above.

#include <string>

namespace demo {

/// Imports `clip`, plays seconds [from, to] looped for `seconds` with ground-plane + yaw
/// root motion on "Hips", and writes a top view (x-z) of the character's path to `png`,
/// next to the path the hips take in the pose without root motion (snapping back at every
/// loop). Prints what it did; false (with a message) on failure.
bool write_root_motion_path(const std::string& clip, const std::string& png, float from, float to, float seconds);

}  // namespace demo
