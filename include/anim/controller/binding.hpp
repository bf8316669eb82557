// SPDX-License-Identifier: MIT
#pragma once
// Track bindings of one controller: resolution (target_resolver.hpp, bind time only) and the
// per-frame pose accumulation (pose_accumulator.hpp), kept in step: re-resolved when the
// scene's structure or an instance's binding inputs change (docs/controller.md, "Binding"
// and "Applying to the scene").

#include <anim/controller/controller_instance.hpp>
#include <anim/controller/pose_accumulator.hpp>
#include <anim/controller/target_handle.hpp>
#include <anim/controller/target_resolver.hpp>
#include <anim/core/status.hpp>
#include <anim/resource/key_search.hpp>
#include <anim/resource/transform_track.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace anim::detail {

template <class Adapter>
class binding_table {
public:
    using node_handle = typename Adapter::node_handle;

    const std::vector<status>& errors() const noexcept { return resolver_.errors(); }

    /// Brings the bindings up to date: everything is re-resolved when the scene's structure
    /// changed; otherwise only instances that are new, changed their start bone or blend
    /// mode, or whose animation's track lists no longer match the cached ones.
    template <class Instances>
    void refresh(Adapter& a, node_handle root, Instances& instances) {
        if (!resolver_.current(a)) {
            resolver_.reset();
            pose_.clear();
            // Also with no instance: the skeleton is then known for skinning updates.
            resolver_.begin(a, root);
            for (auto& inst : instances) bind(a, root, inst);
            return;
        }
        for (auto& inst : instances) {
            if (!inst.is_bound()) {
                bind(a, root, inst);
            } else if (inst.plan_stale) {
                inst.plan = inst.params.animation()->sampling_plan();
                inst.plan_stale = false;
                inst.plan_checked = 0;
            }
        }
    }

    /// Resolves every track of one instance. Unresolvable tracks are reported once.
    template <class Instance>
    void bind(Adapter& a, node_handle root, Instance& inst) {
        resolver_.begin(a, root);
        const auto& params = inst.params;
        const auto& clip = *params.animation();
        const std::size_t transform_count = clip.transform_tracks().size();
        const std::size_t variant_count = clip.variant_tracks().size();
        inst.transform_hints.assign(transform_count, transform_hint{});
        inst.variant_hints.assign(variant_count, frame_hint{});
        inst.transform_targets.assign(transform_count, target_handle{});
        inst.variant_targets.assign(variant_count, target_handle{});
        inst.bound = true;
        inst.plan = clip.sampling_plan();
        inst.plan_stale = false;
        inst.plan_checked = 0;

        // Start bone: a bone of the skeleton, else a node below the controller's node.
        node_handle search_root = root;
        bool start_ok = true;
        if (!params.start_bone.empty()) {
            search_root = resolver_.find_start(a, root, params.start_bone);
            if (search_root == node_handle{}) {
                start_ok = false;
                resolver_.report(
                    "start bone '" + params.start_bone + "'",
                    {errc::unresolved_binding, "animation '" + clip.name() + "': start bone '" + params.start_bone +
                                                   "' not found; its transform tracks are skipped"});
            }
        }

        std::size_t j = 0;
        for (const auto& track : clip.transform_tracks()) {
            if (start_ok)
                inst.transform_targets[j] =
                    resolver_.bind_transform(a, root, search_root, params.start_bone, track.name());
            ++j;
        }
        inst.node_tracks = inst.bone_tracks = 0;
        for (const target_handle& t : inst.transform_targets) {
            if (t.kind == target_kind::node) ++inst.node_tracks;
            if (t.kind == target_kind::bone) ++inst.bone_tracks;
        }
        j = 0;
        for (const auto& track : clip.variant_tracks()) {
            inst.variant_targets[j] = resolver_.bind_variant(a, root, track.name(), track.type_index());
            ++j;
        }
        pose_.match(resolver_);
    }

    /// Blends every instance's plain-node and variant tracks, in the application order
    /// `order` (positions in `instances`), and writes the results.
    template <class Policies, class Instances, class Order>
    void apply_nodes(Adapter& a, Instances& instances, const Order& order) {
        using blending = typename Policies::blending;
        pose_.template blend_transforms<blending>(target_kind::node, instances, order);
        pose_.template blend_variants<blending>(instances, order);
        pose_.write_nodes(a, resolver_);
        pose_.write_variants(a, resolver_);
    }

    /// The skeleton on the controller's node if the bindings were resolved against the
    /// scene's current structure (so the handle is live), else a null handle.
    typename Adapter::skeleton_handle current_skeleton(const Adapter& a) const {
        return resolver_.current(a) ? resolver_.skeleton() : typename Adapter::skeleton_handle{};
    }

    /// Blends every instance's bone tracks into the skeleton pose.
    template <class Policies, class Instances, class Order>
    void apply_bones(Adapter& a, Instances& instances, const Order& order) {
        // Deferred evaluation may run after the scene changed or before new instances were
        // bound; stale bone indices must not reach the adapter, so wait for the next refresh.
        if (resolver_.bones().empty() || !resolver_.current(a)) return;
        pose_.template blend_transforms<typename Policies::blending>(target_kind::bone, instances, order);
        pose_.write_bones(a, resolver_);
    }

private:
    target_resolver<Adapter> resolver_;
    pose_accumulator<Adapter> pose_;
};

}  // namespace anim::detail
