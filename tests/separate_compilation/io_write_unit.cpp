// A user unit reading and writing files in the executable's build mode: in separate mode it
// calls the file formats, the key reduction and the compact build through their
// declarations, their definitions being in the implementation unit (docs/build_modes.md,
// "What is compiled where"). io_read_unit.cpp reads back what this unit writes.

#include "scenarios.hpp"

#include <anim/anim.hpp>

namespace scenario::io {

// One joint moving along x: (0,0,0), (1,0,0), (2,0,0) at 0, 0.5 and 1 s.
const char* const line_bvh =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 3 Xposition Yposition Zposition\n"
    "}\n"
    "MOTION\n"
    "Frames: 3\n"
    "Frame Time: 0.5\n"
    "0 0 0\n"
    "1 0 0\n"
    "2 0 0\n";

written write_line() {
    written out;
    auto read = anim::io::read_bvh_text(line_bvh, "line.bvh");
    if (!read || read->animations.size() != 1) return out;
    out.bvh_nodes = read->skeleton.nodes.size();
    const anim::animation& clip = *read->animations[0];
    auto ani = anim::io::write_ani(clip);
    if (!ani) return out;
    out.ani = std::move(*ani);
    anim::compact_settings settings;
    settings.frame_rate = 2.0f;  // the keys are frames 0, 1 and 2
    anim::key_reduction_report report;
    auto compact = anim::make_compact_animation(clip, read->skeleton.nodes, settings, &report);
    if (!compact) return out;
    out.keys_before = report.keys_before;
    out.keys_after = report.keys_after;
    auto binary = anim::io::write_compact_binary(*compact);
    if (!binary) return out;
    out.compact = std::move(*binary);
    out.ok = true;
    return out;
}

}  // namespace scenario::io
