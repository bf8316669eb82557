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
#include <anim/core/prefetch.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/bone_mask.hpp>
#include <anim/resource/key_search.hpp>
#include <anim/resource/transform_track.hpp>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace anim::detail {

template <class Adapter>
class binding_table {
public:
    using node_handle = typename Adapter::node_handle;
    using held_node = typename target_resolver<Adapter>::held_node;

    const std::vector<status>& errors() const noexcept { return resolver_.errors(); }

    /// Brings the bindings up to date: everything is re-resolved when the scene's structure
    /// changed (or names changed while some name had not resolved); otherwise only instances
    /// that are new, changed their start bone or blend mode, or whose animation's track lists
    /// no longer match the cached ones. A re-resolved track keeps the node it held while that
    /// node lives (docs/controller.md, "Binding").
    template <class Instances>
    void refresh(Adapter& a, node_handle root, Instances& instances) {
        if (!resolver_.current(a) || resolver_.retry_names(a)) {
            // What each track held, in instance order (transform tracks, then variant tracks).
            std::vector<held_node> held;
            for (auto& inst : instances) {
                if (!inst.bound) continue;
                for (const target_handle& t : inst.transform_targets) held.push_back(resolver_.held_of(t));
                for (const target_handle& t : inst.variant_targets) held.push_back(resolver_.held_of(t));
            }
            resolver_.reset();
            pose_.clear();
            // Also with no instance: the skeleton is then known for skinning updates.
            resolver_.begin(a, root);
            std::size_t at = 0;
            for (auto& inst : instances) {
                if (!inst.bound) {
                    bind(a, root, inst);
                    continue;
                }
                const std::size_t transforms = inst.transform_targets.size(), variants = inst.variant_targets.size();
                bind(a, root, inst, std::span<const held_node>(held.data() + at, transforms),
                     std::span<const held_node>(held.data() + at + transforms, variants));
                at += transforms + variants;
            }
            resolver_.end_bind();
            return;
        }
        bool bound_any = false;
        for (auto& inst : instances) {
            if (!inst.is_bound()) {
                bind(a, root, inst);
                bound_any = true;
                continue;
            }
            if (inst.plan_stale) {
                take_plan(inst);
                reserve_fused_blocks(inst);
            }
            if (compact_changed(inst)) bind_compact(inst);  // attached or detached since the bind
        }
        // Every refresh ends with the bind-time indices freed: with nothing bound they are still.
        if (bound_any) resolver_.end_bind();
    }

    /// Resolves every track of one instance. Unresolvable tracks are reported once. Track j
    /// whose held node (`held_transforms[j]`, `held_variants[j]`) is still alive keeps it.
    template <class Instance>
    void bind(Adapter& a, node_handle root, Instance& inst, std::span<const held_node> held_transforms = {},
              std::span<const held_node> held_variants = {}) {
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
        take_plan(inst);
        bind_compact(inst);

        // Start bone: a bone of the skeleton, else a node below the controller's node; looked
        // up only when some track has no live held node.
        node_handle search_root = root;
        enum class start {
            unknown,
            found,
            missing
        } start_state = params.start_bone.empty() ? start::found : start::unknown;

        std::size_t j = 0;
        for (const auto& track : clip.transform_tracks()) {
            if (j < held_transforms.size() && resolver_.alive(a, held_transforms[j])) {
                inst.transform_targets[j] = resolver_.node_target_for(a, held_transforms[j].node);
            } else {
                if (start_state == start::unknown) {
                    search_root = resolver_.find_start(a, root, params.start_bone);
                    start_state = search_root == node_handle{} ? start::missing : start::found;
                    if (start_state == start::missing)
                        resolver_.report("start bone '" + params.start_bone + "'",
                                         {errc::unresolved_binding,
                                          "animation '" + clip.name() + "': start bone '" + params.start_bone +
                                              "' not found; its transform tracks are skipped"});
                }
                if (start_state == start::found)
                    inst.transform_targets[j] =
                        resolver_.bind_transform(a, root, search_root, params.start_bone, track.name());
            }
            ++j;
        }
        inst.node_tracks = inst.bone_tracks = 0;
        for (const target_handle& t : inst.transform_targets) {
            if (t.kind == target_kind::node) ++inst.node_tracks;
            if (t.kind == target_kind::bone) ++inst.bone_tracks;
        }
        j = 0;
        for (const auto& track : clip.variant_tracks()) {
            const held_node held = j < held_variants.size() ? held_variants[j] : held_node{};
            inst.variant_targets[j] = resolver_.bind_variant(a, root, track.name(), track.type_index(), held);
            ++j;
        }
        resolve_masks(a, root, inst);
        reserve_fused_blocks(inst);
        pose_.match(resolver_);
    }

    /// The animation's current sampling plan, not yet found current and without its bone
    /// lanes (made at the next bone pass): what bind() and a refresh after a track changed
    /// both start from.
    template <class Instance>
    static void take_plan(Instance& inst) {
        inst.plan = inst.params.animation()->sampling_plan();
        inst.plan_stale = false;
        inst.plan_checked = 0;
        inst.bone_lanes.made = false;
    }

    /// Room for the blocks of the fused runs `inst` may lead (controller_instance.hpp), so
    /// that no frame allocates for them.
    template <class Instance>
    static void reserve_fused_blocks(Instance& inst) {
        const std::size_t blocks = inst.plan ? inst.plan->blocks.size() : 0;
        if (inst.node_tracks > 0) inst.fused_blocks[0].reserve(blocks);
        if (inst.bone_tracks > 0) inst.fused_blocks[1].reserve(blocks);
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

    /// Whether the bindings were resolved against the scene's current structure.
    bool current(const Adapter& a) const { return resolver_.current(a); }

    /// Prefetches the lines a frame reads from the instances' and the resolver's heap blocks
    /// (core/prefetch.hpp), so that their misses overlap.
    template <class Instances>
    void prefetch(const Instances& instances) const noexcept {
        prefetch_own();
        for (const auto& inst : instances) inst.prefetch_frame_state();
    }
    /// The part of prefetch() that reads only this table, not the instances.
    void prefetch_own() const noexcept {
        if (!resolver_.bones_in_order()) prefetch_elements(resolver_.bones());  // else not read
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
        pose_.template apply_bones<typename Policies::blending>(a, resolver_, instances, order);
    }

    // --- layer masks (docs/masks.md, "Layer masks") -------------------------------------------
    /// The mask of `layer`, or null.
    const bone_mask* layer_mask(unsigned layer) const noexcept {
        for (const auto& [l, m] : layer_masks_)
            if (l == layer) return m.get();
        return nullptr;
    }
    bool has_layer_masks() const noexcept { return !layer_masks_.empty(); }
    /// Every layer with a mask, with its mask, in the order they were set.
    const std::vector<std::pair<unsigned, std::shared_ptr<const bone_mask>>>& layer_masks() const noexcept {
        return layer_masks_;
    }
    /// Sets (or, with null, removes) the mask of `layer`; the caller rebinds that layer.
    void set_layer_mask(unsigned layer, std::shared_ptr<const bone_mask> mask) {
        const auto it =
            std::find_if(layer_masks_.begin(), layer_masks_.end(), [layer](const auto& e) { return e.first == layer; });
        if (!mask) {
            if (it != layer_masks_.end()) layer_masks_.erase(it);
        } else if (it != layer_masks_.end()) {
            it->second = std::move(mask);
        } else {
            layer_masks_.emplace_back(layer, std::move(mask));
        }
    }

    /// Passes the local transform of one resolved node or bone target through `f` and writes
    /// it back: root motion's keep-in-place after the pose was written (docs/root_motion.md).
    /// Nothing for other targets, or while the bindings are stale.
    template <class F>
    void modify_transform(Adapter& a, target_handle t, F&& f) {
        if (!resolver_.current(a)) return;
        if (t.kind == target_kind::node && t.index < resolver_.nodes().size()) {
            const auto n = resolver_.nodes()[t.index];
            transform v = a.local_transform(n);
            f(v);
            a.set_local_transform(n, v);
        } else if (t.kind == target_kind::bone && t.index < resolver_.bones().size()) {
            const auto s = resolver_.skeleton();
            const auto bone = resolver_.bones()[t.index];
            transform v = a.bone_pose(s, bone);
            f(v);
            a.set_bone_pose(s, bone, v);
        }
    }

private:
    /// The per-track weights of the instance's and its layer's masks, resolved once here;
    /// left empty when no mask applies or all weights are 1, so that the blend loops take
    /// their unmasked path (docs/masks.md, "Cost").
    template <class Instance>
    void resolve_masks(Adapter& a, node_handle root, Instance& inst) {
        inst.mask_weights.clear();
        const bone_mask* own = inst.params.mask.get();
        const bone_mask* layer = layer_mask(inst.params.layer);
        if (!own && !layer) return;
        const std::size_t count = inst.transform_targets.size();
        std::vector<float> weights(count + 4, 1.0f);
        const std::string owner = "animation '" + inst.params.animation()->name() + "'";
        if (own)
            resolver_.apply_mask(a, root, *own, inst.transform_targets, std::span<float>(weights.data(), count), owner);
        if (layer)
            resolver_.apply_mask(a, root, *layer, inst.transform_targets, std::span<float>(weights.data(), count),
                                 std::string("layer ").append(std::to_string(inst.params.layer)).append(" mask"));
        if (std::all_of(weights.begin(), weights.begin() + static_cast<std::ptrdiff_t>(count),
                        [](float w) { return w == 1.0f; }))
            return;
        std::fill(weights.begin() + static_cast<std::ptrdiff_t>(count), weights.end(), 0.0f);
        inst.mask_weights = std::move(weights);
    }

    target_resolver<Adapter> resolver_;
    std::vector<std::pair<unsigned, std::shared_ptr<const bone_mask>>> layer_masks_;
    pose_accumulator<Adapter> pose_;
};

}  // namespace anim::detail
