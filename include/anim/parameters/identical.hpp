// SPDX-License-Identifier: MIT
#pragma once
// Bit-for-bit equality of two parameter sets: what "restores bit-identically" means for
// snapshots and replication. Unlike operator== it tells -0 from +0 and compares time at
// double precision.

#include <bit>
#include <cstdint>

namespace anim {

template <class Parameters>
bool identical(const Parameters& a, const Parameters& b) noexcept {
    const auto same = [](float x, float y) {
        return std::bit_cast<std::uint32_t>(x) == std::bit_cast<std::uint32_t>(y);
    };
    return a.animation() == b.animation() && a.animation_name_hash() == b.animation_name_hash() &&
           a.instance_index == b.instance_index && a.looped == b.looped &&
           a.remove_on_completion == b.remove_on_completion && a.layer == b.layer && a.blend_mode == b.blend_mode &&
           a.start_bone == b.start_bone && same(a.auto_fade_out_time, b.auto_fade_out_time) &&
           std::bit_cast<std::uint64_t>(a.get_time_precise()) == std::bit_cast<std::uint64_t>(b.get_time_precise()) &&
           same(a.time_min(), b.time_min()) && same(a.time_max(), b.time_max()) && same(a.speed, b.speed) &&
           a.remove_on_zero_weight == b.remove_on_zero_weight && same(a.weight, b.weight) &&
           same(a.target_weight, b.target_weight) && same(a.target_weight_delay, b.target_weight_delay) &&
           a.mask == b.mask &&  // by content (docs/masks.md)
           a.ping_pong == b.ping_pong && a.ping_pong_reversed == b.ping_pong_reversed && a.sync_group == b.sync_group;
}

}  // namespace anim
