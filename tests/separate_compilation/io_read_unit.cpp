// The other unit of the file scenario: reads back what io_write_unit.cpp wrote, through the
// readers' declarations in separate mode.

#include "scenarios.hpp"

#include <anim/anim.hpp>

#include <span>

namespace scenario::io {

read_back read_line(const written& w) {
    read_back out;
    auto clip = anim::io::read_ani(std::span<const std::byte>(w.ani), "line.ani");
    if (!clip || (*clip)->transform_tracks().size() != 1) return out;
    const anim::transform_track& track = (*clip)->transform_tracks()[0];
    out.ani_track = track.name();
    out.ani_length = (*clip)->length();
    out.ani_positions = track.positions().size();
    if (out.ani_positions == 3) out.ani_middle = track.positions()[1];
    auto compact = anim::io::read_compact_binary(w.compact);
    if (!compact) return out;
    out.compact_tracks = compact->track_count();
    out.compact_keys = compact->key_count();
    out.compact_frame_rate = compact->frame_rate();
    out.ok = true;
    return out;
}

}  // namespace scenario::io
