// SPDX-License-Identifier: MIT
#pragma once
// One playing instance inside a controller: its parameters plus the cached targets and key
// hints of its tracks, parallel to its animation's track lists (docs/controller.md, "Binding").

#include <anim/controller/bone_lanes.hpp>
#include <anim/controller/compact_sampling.hpp>
#include <anim/controller/fused_block.hpp>
#include <anim/controller/root_motion_state.hpp>
#include <anim/controller/target_handle.hpp>
#include <anim/core/hash.hpp>
#include <anim/core/prefetch.hpp>
#include <anim/resource/key_search.hpp>
#include <anim/resource/transform_plan.hpp>
#include <anim/resource/transform_track.hpp>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace anim::detail {

template <class Parameters>
struct controller_instance {
    using value_type = typename Parameters::animation_type::value_type;

    explicit controller_instance(Parameters p) : params(std::move(p)) { refresh_sync_key(); }

    /// Hashes the sync group name; called wherever params are replaced, so that update()
    /// never hashes it (docs/sync.md).
    void refresh_sync_key() noexcept {
        sync_member = !params.sync_group.empty();
        sync_key = sync_member ? hash_name(params.sync_group) : 0;
    }

    Parameters params;
    bool remove = false;
    bool bound = false;  ///< false until resolved, and again after a start bone, blend mode or mask change
    std::vector<transform_hint> transform_hints;
    std::vector<frame_hint> variant_hints;
    std::vector<target_handle> transform_targets;  ///< a node or bone target, or none
    std::vector<target_handle> variant_targets;
    /// The animation's sampling plan as of binding; when a track changed since, the tracks
    /// that changed are sampled by themselves and `plan_stale` asks the next refresh for a
    /// new plan (docs/controller.md, "Binding").
    std::shared_ptr<const transform_plan> plan;
    bool plan_stale = false;
    /// The program's latest track revision when every track was last found current against
    /// `plan`; while it is still the latest, no track anywhere changed and the per-frame loop
    /// skips the checks (0: not checked since the plan was fetched).
    std::uint64_t plan_checked = 0;
    /// The plan's blocks mapped onto the four-wide bone pose (bone_lanes.hpp); remade after
    /// every new binding or plan.
    bone_lane_map bone_lanes;
    /// Room for the blocks of a fused run this instance leads, nodes [0] and bones [1]
    /// (fused_block.hpp): reserved for the plan's blocks at bind time.
    std::vector<fused_block> fused_blocks[2];
    /// Set by the four-wide bone pass for the instances it blends this frame (decided once per
    /// frame, so its blending loop repeats none of the tests; pose_accumulator.hpp).
    bool quad_pass = false;
    /// How many transform tracks target nodes and bones: a pass over one kind skips the
    /// instances with none (set with the targets at bind time).
    std::uint32_t node_tracks = 0, bone_tracks = 0;
    /// Per transform track, the product of the instance's and its layer's mask weights,
    /// followed by 4 zeros (a 4-wide block may load past the last track); empty when no mask
    /// applies or every weight is 1, so an unmasked instance pays nothing (docs/masks.md).
    std::vector<float> mask_weights;
    /// The root track and this step's motion, used only with root motion on (docs/root_motion.md).
    root_motion_cache root_motion;
    /// The clip's compact form, when it has one, with its context and samples (sized at
    /// bind time; docs/compact_clips.md, "Playing compact clips").
    compact_playback compact;
    /// Sync group membership (controller/sync_groups.hpp): the hash of params.sync_group and
    /// the group's slot in the current update.
    bool sync_member = false;
    name_hash sync_key = 0;
    std::uint32_t sync_slot = 0;

    /// Asks for the lines of this instance's own heap blocks that a frame reads: the block map
    /// of the four-wide bone pass and the key hints its blocks search from (core/prefetch.hpp);
    /// once that pass's map is made, only what it reads: no identity map (bone_lanes.hpp), the
    /// hints up to the last one searched from. A hint only: nothing is read or changed.
    void prefetch_frame_state() const noexcept {
        if (bone_lanes.usable && compact.form == nullptr) {
            if (!bone_lanes.identity) prefetch_elements(bone_lanes.blocks);
            if (bone_lanes.hints_read != 0 && bone_lanes.hints_read <= transform_hints.size())
                prefetch_lines(transform_hints.data(), bone_lanes.hints_read * sizeof(transform_hint));
            return;
        }
        prefetch_elements(bone_lanes.blocks);
        prefetch_elements(transform_hints);
    }

    /// Whether the cached targets match the animation's track lists. An instance added by a
    /// callback during apply, or whose animation gained tracks, is not yet bound: it is
    /// skipped until the next refresh binds it.
    bool is_bound() const noexcept {
        const auto& clip = *params.animation();
        return bound && transform_targets.size() == clip.transform_tracks().size() &&
               variant_targets.size() == clip.variant_tracks().size() &&
               transform_hints.size() == transform_targets.size() && variant_hints.size() == variant_targets.size();
    }
};

}  // namespace anim::detail
