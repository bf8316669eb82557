// SPDX-License-Identifier: MIT
#pragma once
// The per-block decisions of a fused run of instances (pose_accumulator.hpp, blend_fused),
// taken once per layout rather than every frame (docs/controller.md, "Applying to the scene").

#include <cstddef>
#include <cstdint>

namespace anim::detail {

/// One block of a fused run: the slots of its four lanes, which lanes feed the pass's kind,
/// whether some member leaves its run of key times there (and so searches), and whether
/// every member samples position and rotation at lane weight 1 and no scale in the used
/// lanes; and whether it can be blended in one step with the blocks before it (joins:
/// plain, no search, none of its slots in the max_joined - 1 blocks before). Each instance holds room for the blocks of the runs it leads, sized when it is
/// bound, so that making them again never allocates.
struct fused_block {
    static constexpr std::uint32_t no_slot = 0xFFFFFFFFu;
    /// The most blocks blended in one step: eight with AVX (four eight-wide chains), four at a
    /// time without (docs/benchmarks.md, "Node scenario (2026-12-25, second pass)").
    static constexpr std::size_t max_joined = 8;
    std::uint32_t slot[4] = {no_slot, no_slot, no_slot, no_slot};
    unsigned active = 0;
    bool search = false;
    bool plain = false;
    bool joins = false;
};

}  // namespace anim::detail
