// SPDX-License-Identifier: MIT
#pragma once
// Pose accumulation, the per-frame side of bindings: every bound instance's samples blended
// into contiguous per-node, per-bone and per-attribute slots in application order, then one
// write per target through the adapter (docs/controller.md, "Applying to the scene"). Which
// slot a track feeds was decided by target_resolver.hpp at bind time.

#include <anim/controller/bone_lanes.hpp>
#include <anim/controller/compact_sampling.hpp>
#include <anim/controller/fused_block.hpp>
#include <anim/controller/target_handle.hpp>
#include <anim/controller/target_resolver.hpp>
#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/blend_mode.hpp>
#include <anim/policies/blending.hpp>
#include <anim/policies/channel_tag.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/key_search.hpp>
#include <anim/resource/transform_plan.hpp>
#include <anim/resource/transform_track.hpp>
#include <anim/resource/value_traits.hpp>
#include <anim/resource/variant_blend.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace anim::detail {

template <class Adapter>
class pose_accumulator {
public:
    using resolver_type = target_resolver<Adapter>;
    using value_type = typename Adapter::value_types::variant;

    /// Gives every resolved target a slot (bind time only; existing slots keep their state).
    void match(const resolver_type& r) {
        node_pose_.resize(r.nodes().size());
        bone_pose_.resize(r.bones().size());
        variant_values_.resize(r.variants().size());
#if ANIM_FAST_SLERP_SSE
        fused_pairs_[0].clear();  // targets may have changed
        fused_pairs_[1].clear();
        forget_fused_layouts();
#endif
    }
    void clear() noexcept {
        node_pose_.clear();
        bone_pose_.clear();
        variant_values_.clear();
#if ANIM_FAST_SLERP_SSE
        fused_pairs_[0].clear();
        fused_pairs_[1].clear();
        forget_fused_layouts();
#endif
    }

    /// The one blending loop of nodes and bones: every bound instance's transform tracks
    /// whose target is of `kind`, in application order (`order`: positions in `instances`).
    template <class Blending, class Instances, class Order>
    void blend_transforms(target_kind kind, Instances& instances, const Order& order) {
        auto& slots = kind == target_kind::bone ? bone_pose_ : node_pose_;
        for (auto& t : slots) {
            t.written = channel::none;
            t.checked = false;
        }
        for (std::size_t at = 0; at < order.size(); ++at) {
            auto& inst = instances[order[at]];
#if ANIM_FAST_SLERP_SSE
            if constexpr (std::is_same_v<Blending, default_blending>) {
                // Consecutive instances whose blocks feed the same slots: one pass over the
                // blocks for all of them (docs/controller.md, "Applying to the scene").
                const std::size_t run = fused_run(kind, instances, order, at);
                if (run > 1) {
                    // A run that ends the order is the last writer of its slots this pass.
                    blend_fused(slots, kind, instances, order, at, run,
                                fused_layout_of(kind, instances, order, at, run), at + run == order.size());
                    at += run - 1;
                    continue;
                }
            }
#endif
            if ((kind == target_kind::bone ? inst.bone_tracks : inst.node_tracks) == 0) continue;  // cheapest first
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !inst.is_bound()) continue;
            const auto& clip = *inst.params.animation();
            const sample_pass pass{inst.params.get_time(), clip.length(), inst.params.looped,
                                   inst.params.blend_mode == blend_mode::additive, w};
            const target_handle* target = inst.transform_targets.data();
            if (const compact_animation* form = compact_of(inst)) {
                // The compact form's samples, blended as the float ones (docs/compact_clips.md,
                // "Playing compact clips"); a mask weight of 0 leaves the target as it was.
                if (!sample_compact(inst, *form, pass.time, pass.looped)) continue;
                const transform* sample = inst.compact.pose.data();
                const float* mask = inst.mask_weights.empty() ? nullptr : inst.mask_weights.data();
                for (const auto& track : clip.transform_tracks()) {
                    const float m = mask ? *mask++ : 1.0f;
                    if (target->kind == kind && m > 0.0f)
                        blend_sample<Blending>(slots[target->index], track, track.keyed_channels(), *sample,
                                               mask ? masked(pass, m) : pass);
                    ++target;
                    ++sample;
                }
                continue;
            }
            transform_hint* hint = inst.transform_hints.data();
            // The plan's blocks step over several tracks at once: it must match the tracks
            // as well as the targets in number.
            if (!pass.additive && inst.plan && inst.plan->tracks.size() == inst.transform_targets.size() &&
                inst.plan->tracks.size() == clip.transform_tracks().size()) {
                const auto& tracks = clip.transform_tracks();
                const transform_plan& plan = *inst.plan;
                // One load instead of a revision check per track: while no track in the
                // program changed since every track was found current, none of these did.
                const std::uint64_t latest = track_revision::latest();
                if (inst.plan_checked != latest && plan.current(tracks)) inst.plan_checked = latest;
                if (inst.plan_checked == latest) {
                    // Masked or not, one loop: the mask is a run-time test per block and per
                    // track, not a second instantiation (docs/masks.md, "Cost").
                    const float* mask = inst.mask_weights.empty() ? nullptr : inst.mask_weights.data();
                    blend_planned<Blending>(slots, kind, plan, target, hint, pass, mask);
                    continue;
                }
                // A track of this animation changed since the plan was made: only this frame,
                // every track samples itself below (the same bits as through the plan) and
                // the next refresh fetches a new plan. No plan-checking copy of the loops is
                // compiled (docs/resource.md, "Revisions and the sampling plan").
                inst.plan_stale = true;
            }
            segment_memo memo;
            if (!inst.mask_weights.empty()) {
                // Weight 0 skips the track, so its targets keep their value to the bit.
                const float* mask = inst.mask_weights.data();
                for (const auto& track : clip.transform_tracks()) {
                    if (target->kind == kind && *mask > 0.0f)
                        blend_transform<Blending>(slots[target->index], track, *hint, masked(pass, *mask), memo);
                    ++target;
                    ++hint;
                    ++mask;
                }
                continue;
            }
            for (const auto& track : clip.transform_tracks()) {
                if (target->kind == kind) blend_transform<Blending>(slots[target->index], track, *hint, pass, memo);
                ++target;
                ++hint;
            }
        }
    }

#if ANIM_FAST_SLERP_SSE
    /// The bone pass of blend_transforms with the pose kept four-wide (bone_lanes.hpp): taken
    /// when every instance that drives bones is unmasked, not additive, on a plan found
    /// current, and its blocks feed the bones in lane order; otherwise false, nothing done.
    template <class Instances, class Order>
    bool blend_bone_quads(bone_quad* quad, std::size_t quad_count, Instances& instances, const Order& order) {
        const std::uint64_t latest = track_revision::latest();
        bool any = false;
        // Which instances blend is decided here, once per instance and frame; the blending
        // loop below reads only the flag (docs/benchmarks.md, "Crowd (2026-12-20, second pass)").
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            inst.quad_pass = false;
            if (inst.bone_tracks == 0) continue;  // before is_bound, the costlier test
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !inst.is_bound()) continue;
            const compact_animation* form = compact_of(inst);
            const auto& tracks = inst.params.animation()->transform_tracks();
            if (inst.params.blend_mode == blend_mode::additive || !inst.mask_weights.empty() || !inst.plan ||
                inst.plan->tracks.size() != inst.transform_targets.size() || inst.plan->tracks.size() != tracks.size())
                return false;
            if (inst.plan_checked != latest && inst.plan->current(tracks)) inst.plan_checked = latest;
            if (inst.plan_checked != latest) return false;
            if (!inst.bone_lanes.made) inst.bone_lanes.make(*inst.plan, inst.transform_targets.data());
            if (!inst.bone_lanes.usable) return false;
            // A compact form is decoded into lanes of the same blocks (compact_sampling.hpp).
            if (form && !prepare_compact_lanes(inst.compact, *form, inst.plan)) return false;
            inst.quad_pass = true;
            any = true;
        }
        if (!any) return false;
        for (std::size_t q = 0; q < quad_count; ++q)
            _mm_store_si128(reinterpret_cast<__m128i*>(quad[q].written), _mm_setzero_si128());
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            if (!inst.quad_pass) continue;
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            const auto& clip = *inst.params.animation();
            const transform_plan& plan = *inst.plan;
            const float time = inst.params.get_time(), length = clip.length();
            const bool looped = inst.params.looped;
            const __m128 weight = _mm_set1_ps(w);
            transform_hint* hint = inst.transform_hints.data();
            const block_lanes* map = inst.bone_lanes.blocks.data();
            if (const compact_animation* form = compact_of(inst)) {
                compact_playback& c = inst.compact;
                if (!c.sampler->sample_lanes(*form, c.lanes_context, plan.blocks.data(), c.lanes.data(), c.lanes.size(),
                                             time, looped))
                    continue;  // as the track-by-track pass skips a refused sample
                for (std::size_t k = 0; k < plan.blocks.size(); ++k) {
                    if (map[k].lanes == 0) continue;
                    __m128 sample[10];
                    sample_compact_rows(c.lanes[k], sample);
                    blend_into_quad(quad[map[k].quad], plan.blocks[k], sample, weight, map[k].lanes);
                }
                continue;
            }
            std::uint32_t group = 0xFFFFFFFFu;
            key_segment seg;
            // An identity map is read from the shared table: the instance's stays out of the
            // cache (bone_lanes.hpp).
            if (inst.bone_lanes.identity) map = identity_lanes.blocks;
            for (std::size_t k = 0; k < plan.blocks.size(); ++k) {
                if (map[k].lanes == 0) continue;
                const soa_block& b = plan.blocks[k];
                if (b.times_group != group) {
                    // As in blend_block: the block's first track searches and keeps its hint.
                    seg = find_segment(std::span<const float>(plan.block_times.data() + b.times, b.key_count), time,
                                       length, looped, hint[b.first_track].position);
                    group = b.times_group;
                }
                __m128 sample[10];
                sample_block_rows(plan, b, seg, sample);
                blend_into_quad(quad[map[k].quad], b, sample, weight, map[k].lanes);
            }
        }
        return true;
    }

    /// write_bones after a four-wide bone pass: one transpose per quad, with write_poses'
    /// usual case (all channels written and finite, the rotation's squared length in the safe
    /// range) checked and renormalised for four bones at once; such a bone goes straight to
    /// the adapter, without a copy in its slot. The other written bones take their slot and
    /// write_slot's checks, as in write_poses; bones are written in index order either way.
    void write_bone_quads(Adapter& a, resolver_type& r, const bone_quad* quads) {
        const auto skeleton = r.skeleton();
        // Read once: the pose writes cannot change them, but the compiler cannot tell.
        const auto* const index = r.bones().data();
        // Slots in bone order (a clip of the whole skeleton): the list is not read, so its
        // lines stay out of the cache.
        const bool in_order = r.bones_in_order();
        const auto bone_of = [index, in_order](std::size_t i) { return in_order ? i : index[i]; };
        const auto name = [&](std::size_t i) { return "bone " + std::to_string(bone_of(i)); };
        const auto read = [&](std::size_t i) { return transform(a.bone_pose(skeleton, bone_of(i))); };
        const auto write = [&a, skeleton, bone_of](std::size_t i, const transform& v) {
            a.set_bone_pose(skeleton, bone_of(i), v);
        };
        const std::size_t bones = bone_pose_.size();
        for (std::size_t q = 0; 4 * q < bones; ++q) {
            const bone_quad& quad = quads[q];
            transform4 v = {{row_of(quad, 0), row_of(quad, 1), row_of(quad, 2)},
                            {{row_of(quad, 3), row_of(quad, 4), row_of(quad, 5), row_of(quad, 6)}},
                            {row_of(quad, 7), row_of(quad, 8), row_of(quad, 9)}};
            const int ok = normalise_checked(v, quad);
            transform out[4];
            float* const f[4] = {reinterpret_cast<float*>(&out[0]), reinterpret_cast<float*>(&out[1]),
                                 reinterpret_cast<float*>(&out[2]), reinterpret_cast<float*>(&out[3])};
            scatter(v, f);
            const std::size_t lanes = std::min<std::size_t>(4, bones - 4 * q);
            for (std::size_t l = 0; l < lanes; ++l) {
                const std::size_t bone = 4 * q + l;
                if ((ok >> l) & 1) {
                    write(bone, out[l]);
                } else if (quad.written[l] != 0) {
                    pose_slot& t = bone_pose_[bone];
                    t.value = out[l];
                    t.written = static_cast<channel>(quad.written[l]);
                    t.checked = false;
                    write_slot(t, bone, r, name, read, write);
                }
            }
        }
    }

    ANIM_INLINE static __m128 row_of(const bone_quad& q, int r) noexcept { return _mm_load_ps(q.rows[r].lane); }

    /// sanitise's usual case on four lanes: the lanes with every channel written, all ten
    /// floats finite (x - x == 0) and the rotation's squared length in (1e-6, 1e6) get their
    /// rotation scaled by 1 / sqrt of it, computed in normalise's order (x x + w w) + (z z +
    /// y y), so each lane is what normalise gives to the bit. Returns those lanes' bits; the
    /// others are left as they are for write_poses to check one by one.
    /// (`Lanes` is transform4, declared further down.)
    template <class Lanes>
    ANIM_INLINE static int normalise_checked(Lanes& v, const bone_quad& q) noexcept {
        const __m128i all = _mm_set1_epi32(static_cast<int>(channel::all));
        __m128 ok = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(q.written)), all));
        const __m128 zero = _mm_setzero_ps();
        const auto finite = [zero](__m128 x) { return _mm_cmpeq_ps(_mm_sub_ps(x, x), zero); };
        ok = _mm_and_ps(ok, _mm_and_ps(_mm_and_ps(finite(v.position.x), finite(v.position.y)), finite(v.position.z)));
        ok = _mm_and_ps(ok, _mm_and_ps(_mm_and_ps(finite(v.scale.x), finite(v.scale.y)), finite(v.scale.z)));
        const quat4& r = v.rotation;
        ok = _mm_and_ps(
            ok, _mm_and_ps(_mm_and_ps(finite(r.c[0]), finite(r.c[1])), _mm_and_ps(finite(r.c[2]), finite(r.c[3]))));
        return renormalise_lanes(v.rotation, ok);
    }

    /// The rotations of the lanes in `ok` whose squared length, summed in sanitise's order
    /// (c0 c0 + c3 c3) + (c2 c2 + c1 c1), lies in (1e-6, 1e6), scaled by 1 / sqrt of it;
    /// returns those lanes' bits (the others are left as they are).
    ANIM_INLINE static int renormalise_lanes(quat4& r, __m128 ok) noexcept {
        const __m128 length2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(r.c[0], r.c[0]), _mm_mul_ps(r.c[3], r.c[3])),
                                          _mm_add_ps(_mm_mul_ps(r.c[2], r.c[2]), _mm_mul_ps(r.c[1], r.c[1])));
        ok = _mm_and_ps(
            ok, _mm_and_ps(_mm_cmpgt_ps(length2, _mm_set1_ps(1e-6f)), _mm_cmplt_ps(length2, _mm_set1_ps(1e6f))));
        const int bits = _mm_movemask_ps(ok);
        if (bits == 0) return 0;
        const __m128 scale = _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(length2));
        for (int c = 0; c < 4; ++c) r.c[c] = select(ok, _mm_mul_ps(r.c[c], scale), r.c[c]);
        return bits;
    }
#endif

    /// Every bound instance's variant tracks, in application order.
    template <class Blending, class Instances, class Order>
    void blend_variants(Instances& instances, const Order& order) {
        for (auto& t : variant_values_) t.written = false;
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            if (inst.params.animation()->variant_tracks().empty()) continue;  // before the costlier tests
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !inst.is_bound()) continue;
            std::size_t j = 0;
            for (const auto& track : inst.params.animation()->variant_tracks()) {
                const target_handle target = inst.variant_targets[j];
                if (target.kind == target_kind::variant)
                    blend_variant<Blending>(variant_values_[target.index], track, inst.variant_hints[j], inst.params,
                                            w);
                ++j;
            }
        }
    }

    void write_nodes(Adapter& a, resolver_type& r) {
        write_poses(
            node_pose_, r, [&](std::size_t i) { return "node '" + std::string(a.name(r.nodes()[i])) + "'"; },
            [&](std::size_t i) { return transform(a.local_transform(r.nodes()[i])); },
            [&](std::size_t i, const transform& v) { a.set_local_transform(r.nodes()[i], v); });
    }
    void write_bones(Adapter& a, resolver_type& r) {
        const auto skeleton = r.skeleton();
        write_poses(
            bone_pose_, r, [&](std::size_t i) { return "bone " + std::to_string(r.bones()[i]); },
            [&](std::size_t i) { return transform(a.bone_pose(skeleton, r.bones()[i])); },
            [&](std::size_t i, const transform& v) { a.set_bone_pose(skeleton, r.bones()[i], v); });
    }

    /// The bone step: blend_transforms for bones, then write_bones; with the default blend
    /// policy on SSE2, the four-wide pass when every instance qualifies (blend_bone_quads).
    template <class Blending, class Instances, class Order>
    void apply_bones(Adapter& a, resolver_type& r, Instances& instances, const Order& order) {
#if ANIM_FAST_SLERP_SSE
        if constexpr (std::is_same_v<Blending, default_blending>) {
            const std::size_t quad_count = (bone_pose_.size() + 3) / 4;
            if (quad_count <= stack_bone_quads) {
                bone_quad quads[stack_bone_quads];  // not initialised: blend_bone_quads clears what it uses
                if (blend_bone_quads(quads, quad_count, instances, order)) return write_bone_quads(a, r, quads);
            } else {
                std::vector<bone_quad>& quads = bone_quad_scratch();
                if (quads.size() < quad_count) quads.resize(quad_count);
                if (blend_bone_quads(quads.data(), quad_count, instances, order))
                    return write_bone_quads(a, r, quads.data());
            }
        }
#endif
        blend_transforms<Blending>(target_kind::bone, instances, order);
        write_bones(a, r);
    }
    void write_variants(Adapter& a, resolver_type& r) {
        for (std::size_t i = 0; i < variant_values_.size(); ++i) {
            auto& t = variant_values_[i];
            if (!t.written) continue;
            if (sanitise(t))
                a.write_attribute(r.variants()[i].handle, t.value);
            else if (!t.reported)
                report_non_finite(r, t.reported, "variant track '" + r.variants()[i].key + "'");
        }
    }

private:
    /// One target's pose being accumulated this pass: the blended value and which channels
    /// some track wrote (only those reach the scene).
    struct pose_slot {
        transform value;
        channel written = channel::none;
        bool reported = false;  ///< a non-finite result was reported already
        /// Every channel written, finite and the rotation renormalised already (the four-wide
        /// bone pass checks four at once): write_poses need not check again.
        bool checked = false;
    };
    using variant_slot = detail::variant_slot<value_type>;

    /// Writes every slot some track wrote, once. The current transform is read back only
    /// when a channel is missing (an adapter may pay a matrix decomposition for it).
    template <class Name, class Read, class Write>
    ANIM_INLINE static void write_poses(std::vector<pose_slot>& slots, resolver_type& r, const Name& name,
                                        const Read& read, const Write& write) {
        for (std::size_t i = 0; i < slots.size(); ++i) {
            auto& t = slots[i];
            if (t.written == channel::none) continue;
            write_slot(t, i, r, name, read, write);
        }
    }
    /// One written slot of write_poses: the final guard, then the write.
    template <class Name, class Read, class Write>
    ANIM_INLINE static void write_slot(pose_slot& t, std::size_t i, resolver_type& r, const Name& name,
                                       const Read& read, const Write& write) {
        if (!t.checked && !sanitise(t.value, t.written) && !t.reported) report_non_finite(r, t.reported, name(i));
        if (t.written == channel::all) {
            write(i, t.value);
        } else if (t.written == (channel::position | channel::rotation)) {
            // Tracks without scale keys, the usual partial case: only the scale is read back.
            t.value.scale = read(i).scale;
            write(i, t.value);
        } else if (t.written != channel::none) {
            // The slot's unwritten channels are never read: they take the current ones.
            keep_unwritten(t.value, read(i), t.written);
            write(i, t.value);
        }
    }

    // --- the final guard: only finite values and unit quaternions reach the scene ------------
    // Huge but finite keys and weights can still overflow while blending (lerp of 3e38 toward
    // -3e38); such a result is not written, and reported once per target
    // (docs/controller.md, "Applying to the scene").

    /// Scales q to unit length; false if it has none (zero or not finite).
    static bool normalise(glm::quat& q) noexcept {
#if ANIM_FAST_SLERP_SSE
        // glm::dot's sum, (w w + x x) + (y y + z z), on SSE2 (float addition commutes, so the
        // result is the same to the bit), then the same scaling.
        const __m128 v = _mm_loadu_ps(reinterpret_cast<const float*>(&q));
        const __m128 squares = _mm_mul_ps(v, v);
        const __m128 pairs = _mm_add_ps(squares, _mm_shuffle_ps(squares, squares, _MM_SHUFFLE(2, 1, 0, 3)));
        const float length2 = _mm_cvtss_f32(_mm_add_ss(pairs, _mm_movehl_ps(pairs, pairs)));
        if (length2 > 1e-6f && length2 < 1e6f) {  // the usual case: no overflow or underflow possible
            _mm_storeu_ps(reinterpret_cast<float*>(&q), _mm_mul_ps(v, _mm_set1_ps(1.0f / std::sqrt(length2))));
            return true;
        }
#else
        const float length2 = glm::dot(q, q);
        if (length2 > 1e-6f && length2 < 1e6f) {  // the usual case: no overflow or underflow possible
            q = q * (1.0f / std::sqrt(length2));
            return true;
        }
#endif
        if (!is_finite(q)) return false;
        const float big = std::max(std::max(std::abs(q.w), std::abs(q.x)), std::max(std::abs(q.y), std::abs(q.z)));
        if (!(big > 0.0f)) return false;
        q = q / big;  // so that the squared length cannot overflow or underflow
        q = q / std::sqrt(glm::dot(q, q));
        return is_finite(q);
    }

    /// is_finite without a branch per component: x - x is 0 for every finite x and NaN for
    /// infinities and NaN, and NaN spreads through the sum.
    static bool finite(const glm::vec3& v) noexcept { return (v.x - v.x) + (v.y - v.y) + (v.z - v.z) == 0.0f; }

    /// Drops the written channels whose value is not finite; false if any was dropped.
    /// Forced inline, as write_poses: it runs once per written target and frame, and g++
    /// stopped inlining both into apply() when blend_transforms shrank (node scenario +5.9 %
    /// instructions).
    ANIM_INLINE static bool sanitise(transform& value, channel& written) noexcept {
#if ANIM_FAST_SLERP_SSE
        // The usual cases, all three channels or position and rotation written and finite, in
        // one test of the floats (x - x is 0 only for finite x); then only the rotation may fail.
        static_assert(sizeof(transform) == 10 * sizeof(float));
        float* f = reinterpret_cast<float*>(&value);
        if (written == (channel::position | channel::rotation)) {  // tracks without scale keys
            const __m128 a = _mm_loadu_ps(f), b = _mm_loadu_ps(f + 3), zero = _mm_setzero_ps();
            if (_mm_movemask_ps(
                    _mm_and_ps(_mm_cmpeq_ps(_mm_sub_ps(a, a), zero), _mm_cmpeq_ps(_mm_sub_ps(b, b), zero))) == 0xF) {
                // normalise's usual case, here so that it needs no call (b holds the rotation).
                const __m128 squares = _mm_mul_ps(b, b);
                const __m128 pairs = _mm_add_ps(squares, _mm_shuffle_ps(squares, squares, _MM_SHUFFLE(2, 1, 0, 3)));
                const float length2 = _mm_cvtss_f32(_mm_add_ss(pairs, _mm_movehl_ps(pairs, pairs)));
                if (length2 > 1e-6f && length2 < 1e6f) {
                    _mm_storeu_ps(f + 3, _mm_mul_ps(b, _mm_set1_ps(1.0f / std::sqrt(length2))));
                    return true;
                }
                if (normalise(value.rotation)) return true;
                written = channel::position;
                return false;
            }
        }
        if (written == channel::all) {
            const __m128 a = _mm_loadu_ps(f), b = _mm_loadu_ps(f + 4), c = _mm_loadu_ps(f + 6);
            const __m128 zero = _mm_setzero_ps();
            const __m128 finite_lanes =
                _mm_and_ps(_mm_and_ps(_mm_cmpeq_ps(_mm_sub_ps(a, a), zero), _mm_cmpeq_ps(_mm_sub_ps(b, b), zero)),
                           _mm_cmpeq_ps(_mm_sub_ps(c, c), zero));
            if (_mm_movemask_ps(finite_lanes) == 0xF) {
                if (normalise(value.rotation)) return true;
                written = channel::position | channel::scale;
                return false;
            }
        }
#endif
        bool ok = true;
        const auto drop = [&](channel c) {
            written = static_cast<channel>(static_cast<std::uint8_t>(written) & ~static_cast<std::uint8_t>(c));
            ok = false;
        };
        if (has_channel(written, channel::position) && !finite(value.position)) drop(channel::position);
        if (has_channel(written, channel::rotation) && !normalise(value.rotation)) drop(channel::rotation);
        if (has_channel(written, channel::scale) && !finite(value.scale)) drop(channel::scale);
        return ok;
    }

    /// Whether a blended variant value may be written; quaternions are renormalised. The
    /// finite check is the one of the slot's type, set by the track that wrote it.
    static bool sanitise(variant_slot& t) noexcept {
        if constexpr (Adapter::value_types::template contains<glm::quat>)
            if (auto* q = std::get_if<glm::quat>(&t.value)) return normalise(*q);
        return t.finite(t.value);
    }

    static void report_non_finite(resolver_type& r, bool& reported, std::string what) {
        reported = true;
        r.add_error({errc::non_finite, what + ": the blended value is not finite; it is not written "
                                              "(reported once)"});
    }

    static void keep_unwritten(transform& value, const transform& current, channel written) noexcept {
        if (!has_channel(written, channel::position)) value.position = current.position;
        if (!has_channel(written, channel::rotation)) value.rotation = current.rotation;
        if (!has_channel(written, channel::scale)) value.scale = current.scale;
    }

    /// What every track of one instance is sampled with in one pass.
    struct sample_pass {
        float time, length;
        bool looped, additive;
        float weight;  ///< the instance weight, in (0, 1]
    };
    /// `pass` for one track whose mask weight is `m` (in (0, 1]; 1 leaves the weight exact).
    ANIM_INLINE static sample_pass masked(const sample_pass& pass, float m) noexcept {
        sample_pass out = pass;
        out.weight = pass.weight * m;
        return out;
    }

    template <class Blending>
    ANIM_INLINE static void blend_transform(pose_slot& acc, const transform_track& track, transform_hint& hint,
                                            const sample_pass& pass, segment_memo& memo) {
        const channel mask = track.keyed_channels();  // an unkeyed channel must not blend
        if (mask == channel::none) return;            // contributes nothing, not even as a first writer
        transform sample;
        track.sample(pass.time, pass.length, pass.looped, hint, sample, mask, memo);
        blend_sample<Blending>(acc, track, mask, sample, pass);
    }

    /// The blending half of blend_transform, shared with the samples of a compact form:
    /// `sample` holds the track's channels `mask` at the pass's time.
    template <class Blending>
    ANIM_INLINE static void blend_sample(pose_slot& acc, const transform_track& track, channel mask,
                                         const transform& sample, const sample_pass& pass) {
        if (mask == channel::none) return;
        const float w = pass.weight;
        // Only channels this track has and whose weight is positive take part.
        const float wp = has_channel(mask, channel::position) ? w * track.weight(channel::position) : 0.0f;
        const float wr = has_channel(mask, channel::rotation) ? w * track.weight(channel::rotation) : 0.0f;
        const float ws = has_channel(mask, channel::scale) ? w * track.weight(channel::scale) : 0.0f;
        channel& written = acc.written;
        if (pass.additive) {
            // Additive needs something written before; the reference is the first key, read
            // now (keys added later count).
            if (wp > 0.0f && has_channel(written, channel::position))
                Blending::add(acc.value.position, sample.position, track.positions().front(), wp, position_tag{});
            if (wr > 0.0f && has_channel(written, channel::rotation))
                Blending::add(acc.value.rotation, sample.rotation, track.rotations().front(), wr, rotation_tag{});
            if (ws > 0.0f && has_channel(written, channel::scale))
                Blending::add(acc.value.scale, sample.scale, track.scales().front(), ws, scale_tag{});
            return;
        }
        const auto lerp = [&written](channel c, auto& value, const auto& sampled, float cw, auto tag) {
            accumulate<Blending>(written, c, value, sampled, cw, tag);
        };
        if (wp > 0.0f) lerp(channel::position, acc.value.position, sample.position, wp, position_tag{});
        if (wr > 0.0f) lerp(channel::rotation, acc.value.rotation, sample.rotation, wr, rotation_tag{});
        if (ws > 0.0f) lerp(channel::scale, acc.value.scale, sample.scale, ws, scale_tag{});
    }

    /// blend_transforms for one non-additive instance through its animation's sampling plan:
    /// direct tracks are sampled here, one key search per run of tracks with equal times, four
    /// tracks at once where the plan has blocks (blend_block); other tracks sample themselves
    /// as in blend_transform. The plan must have been found current (blend_transforms checks
    /// it once per instance), so the tracks are reached through the plan's own pointers
    /// rather than the deque.
    /// `mask` holds one weight per track (docs/masks.md), or is null for an unmasked instance.
    template <class Blending>
    static void blend_planned(std::vector<pose_slot>& slots, target_kind kind, const transform_plan& plan,
                              const target_handle* target, transform_hint* hint, const sample_pass& pass,
                              const float* mask) {
        // Unmasked: weight 1 for every track, read from four ones that do not advance. The
        // weight times 1 is the weight to the bit, so one loop serves both and no second copy
        // is compiled (docs/masks.md, "Cost").
        static constexpr float unmasked[4] = {1.0f, 1.0f, 1.0f, 1.0f};
        const std::size_t mask_step = mask ? 1 : 0;
        if (!mask) mask = unmasked;
        const planned_track* p = plan.tracks.data();
        const planned_track* const end = p + plan.tracks.size();
        planned_cursor cursor;
        while (p != end) {
#if ANIM_FAST_SLERP_SSE
            if (p->block != planned_track::no_block) {
                const soa_block& b = plan.blocks[p->block];
                blend_block<Blending>(slots, kind, plan, b, p, target, hint, pass, cursor, mask);
                p += b.lanes;
                target += b.lanes;
                hint += b.lanes;
                mask += mask_step * b.lanes;
                continue;
            }
#endif
            if (*mask > 0.0f)  // weight 0: the target keeps its value to the bit
                blend_planned_one<Blending>(slots, kind, *p, *target, *hint, masked(pass, *mask), cursor);
            mask += mask_step;
            ++target;
            ++hint;
            ++p;
        }
    }

    /// What blend_planned carries from track to track: the run whose segment `seg` holds
    /// (none yet), the memo of tracks that sample themselves, and a slot that takes the lanes
    /// of a block whose target is of the other kind.
    struct planned_cursor {
        std::uint32_t group = 0xFFFFFFFFu;
        key_segment seg;
        segment_memo memo;
        pose_slot unused;
    };

    /// One track of blend_planned, on its own.
    template <class Blending>
    ANIM_INLINE static void blend_planned_one(std::vector<pose_slot>& slots, target_kind kind, const planned_track& p,
                                              const target_handle& target, transform_hint& hint,
                                              const sample_pass& pass, planned_cursor& cursor) {
        if (target.kind != kind) return;
        pose_slot& acc = slots[target.index];
        if (!p.direct) {
            blend_transform<Blending>(acc, *p.track, hint, pass, cursor.memo);
            return;
        }
        if (p.times_group != cursor.group) {
            // Only the track that searches keeps its hint current: the others are only
            // searched with theirs once they leave the run, and a stale hint costs one
            // search, never a wrong key.
            cursor.seg = find_segment(std::span<const float>(p.times, p.key_count), pass.time, pass.length, pass.looped,
                                      hint.position);
            cursor.group = p.times_group;
        }
        blend_direct<Blending>(acc, p, cursor.seg, pass.weight);
    }

#if ANIM_FAST_SLERP_SSE
    /// Three coordinates of four vectors, one vector per lane.
    struct vec3x4 {
        __m128 x, y, z;
    };
    /// Four transforms, one per lane (a block's samples, or four slots' values).
    struct transform4 {
        vec3x4 position;
        quat4 rotation;
        vec3x4 scale;
    };

    ANIM_INLINE static transform4 load_key(const soa_row* k) noexcept {
        const auto row = [k](int r) { return _mm_load_ps(k[r].lane); };
        return {{row(0), row(1), row(2)}, {{row(3), row(4), row(5), row(6)}}, {row(7), row(8), row(9)}};
    }
    /// a + (b - a) f per coordinate, as glm's vec3 arithmetic computes it.
    ANIM_INLINE static vec3x4 lerp4(const vec3x4& a, const vec3x4& b, __m128 f) noexcept {
        const auto one = [f](__m128 u, __m128 v) { return _mm_add_ps(u, _mm_mul_ps(_mm_sub_ps(v, u), f)); };
        return {one(a.x, b.x), one(a.y, b.y), one(a.z, b.z)};
    }
    /// Per lane: `yes` where `mask` is set, otherwise `no`.
    ANIM_INLINE static __m128 select(__m128 mask, __m128 yes, __m128 no) noexcept {
        return _mm_or_ps(_mm_and_ps(mask, yes), _mm_andnot_ps(mask, no));
    }
    ANIM_INLINE static vec3x4 select(__m128 mask, const vec3x4& yes, const vec3x4& no) noexcept {
        return {select(mask, yes.x, no.x), select(mask, yes.y, no.y), select(mask, yes.z, no.z)};
    }
    ANIM_INLINE static quat4 select(__m128 mask, const quat4& yes, const quat4& no) noexcept {
        return {{select(mask, yes.c[0], no.c[0]), select(mask, yes.c[1], no.c[1]), select(mask, yes.c[2], no.c[2]),
                 select(mask, yes.c[3], no.c[3])}};
    }

    /// The four slots' transforms as lanes: floats 0-3, 4-7 and 6-9 of each, transposed.
    ANIM_INLINE static transform4 gather(float* const (&f)[4]) noexcept {
        __m128 a0 = _mm_loadu_ps(f[0]), a1 = _mm_loadu_ps(f[1]), a2 = _mm_loadu_ps(f[2]), a3 = _mm_loadu_ps(f[3]);
        _MM_TRANSPOSE4_PS(a0, a1, a2, a3);
        __m128 b0 = _mm_loadu_ps(f[0] + 4), b1 = _mm_loadu_ps(f[1] + 4), b2 = _mm_loadu_ps(f[2] + 4),
               b3 = _mm_loadu_ps(f[3] + 4);
        _MM_TRANSPOSE4_PS(b0, b1, b2, b3);
        __m128 c0 = _mm_loadu_ps(f[0] + 6), c1 = _mm_loadu_ps(f[1] + 6), c2 = _mm_loadu_ps(f[2] + 6),
               c3 = _mm_loadu_ps(f[3] + 6);
        _MM_TRANSPOSE4_PS(c0, c1, c2, c3);
        return {{a0, a1, a2}, {{a3, b0, b1, b2}}, {b3, c2, c3}};
    }
    /// gather's inverse, in the same three overlapping pieces (floats 6 and 7 are written
    /// twice, with the same values).
    ANIM_INLINE static void scatter(const transform4& v, float* const (&f)[4]) noexcept {
        __m128 a0 = v.position.x, a1 = v.position.y, a2 = v.position.z, a3 = v.rotation.c[0];
        _MM_TRANSPOSE4_PS(a0, a1, a2, a3);
        __m128 b0 = v.rotation.c[1], b1 = v.rotation.c[2], b2 = v.rotation.c[3], b3 = v.scale.x;
        _MM_TRANSPOSE4_PS(b0, b1, b2, b3);
        __m128 c0 = v.rotation.c[3], c1 = v.scale.x, c2 = v.scale.y, c3 = v.scale.z;
        _MM_TRANSPOSE4_PS(c0, c1, c2, c3);
        _mm_storeu_ps(f[0], a0);
        _mm_storeu_ps(f[1], a1);
        _mm_storeu_ps(f[2], a2);
        _mm_storeu_ps(f[3], a3);
        _mm_storeu_ps(f[0] + 4, b0);
        _mm_storeu_ps(f[1] + 4, b1);
        _mm_storeu_ps(f[2] + 4, b2);
        _mm_storeu_ps(f[3] + 4, b3);
        _mm_storeu_ps(f[0] + 6, c0);
        _mm_storeu_ps(f[1] + 6, c1);
        _mm_storeu_ps(f[2] + 6, c2);
        _mm_storeu_ps(f[3] + 6, c3);
    }

    /// Lane l of a block: its slot when its target is of `kind`.
    /// A lane whose mask weight (`m`) is 0 is left out like one of the other kind.
    ANIM_INLINE static void block_lane(std::uint32_t l, target_kind kind, const target_handle& target,
                                       std::vector<pose_slot>& slots, pose_slot* (&lane_slot)[4], unsigned& active,
                                       float m = 1.0f) noexcept {
        if (target.kind != kind || !(m > 0.0f)) return;
        lane_slot[l] = &slots[target.index];
        active |= 1u << l;
    }

    /// The four tracks of a plan block (soa_block) sampled and blended at once, lane by lane
    /// the same arithmetic as blend_direct and default_blending, so the results are the same
    /// to the bit. Only the default policy blends in lanes: any other gets its own lerp
    /// calls, track by track, with the samples of the lanes. A block with (default policy)
    /// two lanes feeding one slot takes the per-track path instead.
    /// Lane l's weight is the instance weight times `mask[l]` (1 unmasked; docs/masks.md).
    template <class Blending>
    ANIM_INLINE static void blend_block(std::vector<pose_slot>& slots, target_kind kind, const transform_plan& plan,
                                        const soa_block& b, const planned_track* p, const target_handle* target,
                                        transform_hint* hint, const sample_pass& pass, planned_cursor& cursor,
                                        const float* mask) {
        constexpr bool lanes_blend = std::is_same_v<Blending, default_blending>;
        pose_slot* lane_slot[4] = {&cursor.unused, &cursor.unused, &cursor.unused, &cursor.unused};
        unsigned active = 0;
        // Written out, so that the four lanes compile to straight code.
        block_lane(0, kind, target[0], slots, lane_slot, active, mask[0]);
        for (std::uint32_t l = 1; l < 4; ++l)
            if (l < b.lanes) block_lane(l, kind, target[l], slots, lane_slot, active, mask[l]);
        if (active == 0) return;
        bool distinct = true;
        if constexpr (lanes_blend) {
            // Tracks usually come in the order of their targets: then three comparisons do.
            if (active != 0xFu ||
                !(lane_slot[0] < lane_slot[1] && lane_slot[1] < lane_slot[2] && lane_slot[2] < lane_slot[3]))
                for (int l = 0; l < 3; ++l)
                    for (int m = l + 1; m < 4; ++m)
                        distinct = distinct && (lane_slot[l] != lane_slot[m] || lane_slot[l] == &cursor.unused);
        }
        if (!distinct) {
            for (std::uint32_t l = 0; l < b.lanes; ++l) {
                if (mask[l] > 0.0f)
                    blend_planned_one<Blending>(slots, kind, p[l], target[l], hint[l], masked(pass, mask[l]), cursor);
            }
            return;
        }
        if (b.times_group != cursor.group) {
            cursor.seg = find_segment(std::span<const float>(plan.block_times.data() + b.times, b.key_count), pass.time,
                                      pass.length, pass.looped, hint->position);
            cursor.group = b.times_group;
        }
        const key_segment& seg = cursor.seg;

        const soa_row* keys = plan.block_keys.data() + b.keys;
        transform4 sample = load_key(keys + std::size_t{10} * seg.first);
        if (seg.first != seg.second) {
            const transform4 next = load_key(keys + std::size_t{10} * seg.second);
            const __m128 f = _mm_set1_ps(seg.factor);
            sample.position = lerp4(sample.position, next.position, f);
            sample.rotation = fast_slerp4(sample.rotation, next.rotation, f);
            sample.scale = lerp4(sample.scale, next.scale, f);
        }

        if constexpr (lanes_blend) {
            // The 4 padding zeros after a mask's last track keep this load in bounds.
            blend_lanes(lane_slot, active, b, sample, _mm_mul_ps(_mm_set1_ps(pass.weight), _mm_loadu_ps(mask)));
        } else {
            alignas(16) float rows[10][4];
            _mm_store_ps(rows[0], sample.position.x);
            _mm_store_ps(rows[1], sample.position.y);
            _mm_store_ps(rows[2], sample.position.z);
            for (int r = 0; r < 4; ++r) _mm_store_ps(rows[3 + r], sample.rotation.c[r]);
            _mm_store_ps(rows[7], sample.scale.x);
            _mm_store_ps(rows[8], sample.scale.y);
            _mm_store_ps(rows[9], sample.scale.z);
            for (std::uint32_t l = 0; l < b.lanes; ++l) {
                if (!(active & (1u << l))) continue;
                pose_slot& acc = *lane_slot[l];
                const float lw = pass.weight * mask[l];
                const float wp = lw * b.weights[0].lane[l];
                const float wr = lw * b.weights[1].lane[l];
                const float ws = lw * b.weights[2].lane[l];
                if (wp > 0.0f)
                    accumulate<Blending>(acc.written, channel::position, acc.value.position,
                                         glm::vec3(rows[0][l], rows[1][l], rows[2][l]), wp, position_tag{});
                if (wr > 0.0f) {
                    const float c[4] = {rows[3][l], rows[4][l], rows[5][l], rows[6][l]};
                    glm::quat q;
                    std::memcpy(&q, c, sizeof q);
                    accumulate<Blending>(acc.written, channel::rotation, acc.value.rotation, q, wr, rotation_tag{});
                }
                if (ws > 0.0f)
                    accumulate<Blending>(acc.written, channel::scale, acc.value.scale,
                                         glm::vec3(rows[7][l], rows[8][l], rows[9][l]), ws, scale_tag{});
            }
        }
    }

    // --- several instances over one layout of blocks -----------------------------------------
    // Instances that follow each other in the application order, whose plans cut the tracks
    // into the same blocks and whose tracks feed the same slots (the clips of one character),
    // are blended block by block: the four slots of a block are read once, every instance's
    // sample is blended into them in registers in application order, and they are written
    // once. Each slot sees the same operations in the same order as instance by instance, so
    // the results are the same to the bit (docs/controller.md, "Applying to the scene").

    /// At most this many instances are blended together (their state lives on the stack).
    static constexpr std::size_t max_fused = 8;

    /// Whether `inst` may join a fused run: bound, weighted, unmasked, not additive, with a
    /// plan found current (the check the plan path makes, with the same effect).
    template <class Instance>
    static bool fusable(target_kind kind, Instance& inst) noexcept {
        const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
        if (!(w > 0.0f) || !inst.plan || !inst.mask_weights.empty() || inst.params.blend_mode == blend_mode::additive ||
            compact_of(inst))
            return false;
        if ((kind == target_kind::bone ? inst.bone_tracks : inst.node_tracks) == 0 || !inst.is_bound()) return false;
        const auto& tracks = inst.params.animation()->transform_tracks();
        const transform_plan& plan = *inst.plan;
        if (plan.tracks.size() != inst.transform_targets.size() || plan.tracks.size() != tracks.size()) return false;
        const std::uint64_t latest = track_revision::latest();
        if (inst.plan_checked != latest && plan.current(tracks)) inst.plan_checked = latest;
        return inst.plan_checked == latest;
    }

    /// Whether two consecutive instances of the order share one layout: every track of the
    /// first in a block, the same lanes per block and the same targets, and the first's
    /// targets of `kind` rising strictly, so that no two of its tracks feed one slot
    /// (blending block by block would change their order). Cached per position with the
    /// plans it was found for; the plans are held, so their addresses cannot be reused.
    struct fused_pair {
        const target_handle* lead_targets = nullptr;
        const target_handle* next_targets = nullptr;
        std::shared_ptr<const transform_plan> lead_plan, next_plan;
        bool same = false;
    };

    template <class Instance>
    static bool same_layout(target_kind kind, const Instance& lead, const Instance& next) noexcept {
        const transform_plan& lp = *lead.plan;
        const transform_plan& np = *next.plan;
        if (np.blocks.size() != lp.blocks.size() || np.tracks.size() != lp.tracks.size()) return false;
        std::size_t covered = 0;
        for (std::size_t j = 0; j < lp.blocks.size(); ++j) {
            if (np.blocks[j].lanes != lp.blocks[j].lanes) return false;
            covered += lp.blocks[j].lanes;
        }
        if (covered != lp.tracks.size()) return false;
        const target_handle* a = lead.transform_targets.data();
        const target_handle* b = next.transform_targets.data();
        bool any = false;
        std::uint32_t last = 0;
        for (std::size_t t = 0; t < lp.tracks.size(); ++t) {
            if (a[t].kind != b[t].kind || a[t].index != b[t].index) return false;
            if (a[t].kind != kind) continue;
            if (any && a[t].index <= last) return false;
            last = a[t].index;
            any = true;
        }
        return true;
    }

    /// How many instances from order[at] on can be blended together (0 or 1: none).
    template <class Instances, class Order>
    std::size_t fused_run(target_kind kind, Instances& instances, const Order& order, std::size_t at) {
        if (at + 1 >= order.size()) return 0;
        auto& lead = instances[order[at]];
        if (!fusable(kind, lead)) return 0;
        auto& pairs = fused_pairs_[kind == target_kind::bone ? 1 : 0];
        if (pairs.size() < order.size()) pairs.resize(order.size());  // after a bind only
        std::size_t n = 1;
        while (n < max_fused && at + n < order.size()) {
            const auto& before = instances[order[at + n - 1]];
            auto& next = instances[order[at + n]];
            if (!fusable(kind, next)) break;
            fused_pair& pair = pairs[at + n];
            if (pair.lead_targets != before.transform_targets.data() ||
                pair.next_targets != next.transform_targets.data() || pair.lead_plan != before.plan ||
                pair.next_plan != next.plan) {
                pair.lead_targets = before.transform_targets.data();
                pair.next_targets = next.transform_targets.data();
                pair.lead_plan = before.plan;
                pair.next_plan = next.plan;
                pair.same = same_layout(kind, before, next);
                ++fused_generation_[kind == target_kind::bone ? 1 : 0];  // the runs' layouts are made again
            }
            if (!pair.same) break;
            ++n;
        }
        return n < 2 ? 0 : n;
    }

    /// One instance of a fused run: what blend_block reads from its plan and its pass, and
    /// its own key search (the cursor of blend_planned).
    struct fused_member {
        const soa_block* blocks;
        const soa_row* keys;
        const float* times;
        transform_hint* hint;
        float time, length;
        bool looped;
        __m128 weight;
        std::uint32_t group;
        key_segment seg;
        /// The rows of seg's two keys in a block at offset 0 and the factor between them,
        /// set with seg: a block's rows are these plus its `keys` (blend_fused's usual case).
        const soa_row* first_rows;
        const soa_row* second_rows;
        __m128 factor;
        bool hold;  ///< seg.first == seg.second: the first key's rows as they are
        void found(const key_segment& s) noexcept {
            seg = s;
            first_rows = keys + std::size_t{10} * s.first;
            second_rows = keys + std::size_t{10} * s.second;
            factor = _mm_set1_ps(s.factor);
            hold = s.first == s.second;
        }
    };

    /// What blend_fused decides per block of a run from the members' plans and the lead's
    /// targets alone, so once per layout rather than every frame (docs/controller.md,
    /// "Applying to the scene"): the lanes' slots, which lanes feed this pass's kind, whether
    /// some member leaves its run of key times there (and so searches), and whether every
    /// member samples position and rotation at lane weight 1 and no scale in the used lanes.
    /// Which run a position's lead holds the blocks of (fused_block.hpp).
    struct fused_layout {
        std::uint64_t generation = 0;  ///< fused_generation_ when made; 0: never
        std::size_t n = 0;
    };

    void forget_fused_layouts() noexcept {
        ++fused_generation_[0];  // the layouts keep their storage for the next binding
        ++fused_generation_[1];
    }

    /// The layout of the run of `n` instances from order[at], made again when some pair of
    /// the run was found again since (a binding, a new plan) or the run's length changed.
    template <class Instances, class Order>
    std::span<const fused_block> fused_layout_of(target_kind kind, Instances& instances, const Order& order,
                                                 std::size_t at, std::size_t n) {
        const std::size_t which = kind == target_kind::bone ? 1 : 0;
        auto& layouts = fused_layouts_[which];
        if (layouts.size() < order.size()) layouts.resize(order.size());  // after a bind only
        fused_layout& layout = layouts[at];
        auto& lead = instances[order[at]];
        std::vector<fused_block>& blocks = lead.fused_blocks[which];  // reserved when bound
        if (layout.generation == fused_generation_[which] && layout.n == n) return blocks;
        const target_handle* target = lead.transform_targets.data();
        const std::size_t block_count = lead.plan->blocks.size();
        blocks.assign(block_count, fused_block{});
        std::uint32_t group[max_fused];
        for (std::size_t k = 0; k < n; ++k) group[k] = 0xFFFFFFFFu;
        const __m128 one = _mm_set1_ps(1.0f);
        for (std::size_t j = 0; j < block_count; ++j) {
            fused_block& fb = blocks[j];
            const soa_block& b0 = lead.plan->blocks[j];
            for (std::uint32_t l = 0; l < b0.lanes; ++l) {
                const target_handle& t = target[b0.first_track + l];
                if (t.kind != kind) continue;
                fb.slot[l] = t.index;
                fb.active |= 1u << l;
            }
            if (fb.active == 0) continue;  // blend_fused skips the block, searching nothing
            const int used = static_cast<int>(fb.active);
            fb.plain = true;
            for (std::size_t k = 0; k < n; ++k) {
                const soa_block& b = instances[order[at + k]].plan->blocks[j];
                if (b.times_group != group[k]) {
                    fb.search = true;
                    group[k] = b.times_group;
                }
                const int plain = _mm_movemask_ps(_mm_and_ps(_mm_cmpeq_ps(_mm_load_ps(b.weights[0].lane), one),
                                                             _mm_cmpeq_ps(_mm_load_ps(b.weights[1].lane), one)));
                const int unscaled = _mm_movemask_ps(_mm_cmpeq_ps(_mm_load_ps(b.weights[2].lane), _mm_setzero_ps()));
                if ((plain & used) != used || unscaled != 0xF) fb.plain = false;
            }
            if (j > 0 && fb.plain && !fb.search) {
                // A step's blocks read their slots' written channels before any of them writes.
                fb.joins = true;
                for (std::size_t i = j - std::min(j, fused_block::max_joined - 1); i < j; ++i)
                    for (int l = 0; l < 4; ++l)
                        for (int e = 0; e < 4; ++e)
                            if (fb.slot[l] != fused_block::no_slot && fb.slot[l] == blocks[i].slot[e]) fb.joins = false;
            }
        }
        layout.generation = fused_generation_[which];
        layout.n = n;
        return blocks;
    }

    /// blend_planned for the `n` instances order[at] .. order[at + n - 1] of a fused run, whose
    /// per-block decisions are `layout`'s. `last`: no instance after the run writes its slots
    /// in this pass, so the usual blocks are checked and renormalised here, four at once
    /// (write_poses then skips them).
    template <class Instances, class Order>
    static void blend_fused(std::vector<pose_slot>& slots, target_kind kind, Instances& instances, const Order& order,
                            std::size_t at, std::size_t n, std::span<const fused_block> layout, bool last) {
        fused_member m[max_fused];
        for (std::size_t k = 0; k < n; ++k) {
            auto& inst = instances[order[at + k]];
            const transform_plan& plan = *inst.plan;
            m[k] = {plan.blocks.data(),
                    plan.block_keys.data(),
                    plan.block_times.data(),
                    inst.transform_hints.data(),
                    inst.params.get_time(),
                    inst.params.animation()->length(),
                    inst.params.looped,
                    _mm_set1_ps(std::clamp(inst.params.weight, 0.0f, 1.0f)),
                    0xFFFFFFFFu,
                    {},
                    nullptr,
                    nullptr,
                    _mm_setzero_ps(),
                    true};
        }
        (void)kind;  // the layout holds which lanes feed this pass's kind
        // blend_held's lerp case needs every instance after the first below weight 1.
        bool later_below_one = true;
        for (std::size_t k = 1; k < n; ++k) later_below_one = later_below_one && _mm_cvtss_f32(m[k].weight) < 1.0f;
        const std::size_t block_count = layout.size();
        pose_slot unused;
        for (std::size_t j = 0; j < block_count; ++j) {
            const fused_block& fb = layout[j];
            const unsigned active = fb.active;
            if (active == 0) continue;
            if (fb.search) {
                for (std::size_t k = 0; k < n; ++k) {
                    fused_member& mk = m[k];
                    const soa_block& b = mk.blocks[j];
                    if (b.times_group != mk.group) {
                        mk.found(find_segment(std::span<const float>(mk.times + b.times, b.key_count), mk.time,
                                              mk.length, mk.looped, mk.hint[b.first_track].position));
                        mk.group = b.times_group;
                    }
                }
            }
            fused_lanes lanes[max_plain];
            lanes[0] = lanes_of(slots, fb, unused);
            if (fb.plain && later_below_one && lanes[0].blank) {
                // The next blocks too while they are as usual and need no search: the blocks'
                // rotation chains, independent of each other, are interleaved so that one's
                // steps fill the others' waits (docs/benchmarks.md, "Node scenario
                // (2026-12-25, second pass)").
                std::size_t p = 1;
                while (p < max_plain && j + p < block_count && layout[j + p].joins) {
                    lanes[p] = lanes_of(slots, layout[j + p], unused);
                    if (!lanes[p].blank) break;
                    ++p;
                }
#if ANIM_FAST_SLERP_AVX
                if (p > 1 && use_avx) {
                    blend_plain_avx(m, n, j, lanes, p, last);
                    j += p - 1;
                    continue;
                }
#endif
                // Four at a time on SSE2's sixteen registers (measured best).
                for (std::size_t q = 0; q < p; q += 4) {
                    switch (std::min<std::size_t>(p - q, 4)) {
                    case 1: blend_plain<1>(m, n, j + q, lanes + q, last); break;
                    case 2: blend_plain<2>(m, n, j + q, lanes + q, last); break;
                    case 3: blend_plain<3>(m, n, j + q, lanes + q, last); break;
                    default: blend_plain<4>(m, n, j + q, lanes + q, last); break;
                    }
                }
                j += p - 1;
                continue;
            }
            pose_slot* const(&lane_slot)[4] = lanes[0].slot;
            float* f[4];
            for (int l = 0; l < 4; ++l) f[l] = reinterpret_cast<float*>(&lane_slot[l]->value);
            const __m128 in_use = lanes[0].in_use;
            const __m128i was = lanes[0].was;
            __m128i now = was;
            transform4 value;  // set by the first blend_held
            bool loaded = false;
            for (std::size_t k = 0; k < n; ++k) {
                fused_member& mk = m[k];
                const soa_block& b = mk.blocks[j];
                const soa_row* keys = mk.keys + b.keys;
                transform4 sample = load_key(keys + std::size_t{10} * mk.seg.first);
                if (mk.seg.first != mk.seg.second) {
                    const transform4 next = load_key(keys + std::size_t{10} * mk.seg.second);
                    const __m128 factor = _mm_set1_ps(mk.seg.factor);
                    sample.position = lerp4(sample.position, next.position, factor);
                    sample.rotation = fast_slerp4(sample.rotation, next.rotation, factor);
                    // A block that samples no scale holds the identity in both keys' scale rows,
                    // which the lerp would give back unchanged.
                    if (_mm_movemask_ps(_mm_cmpgt_ps(_mm_load_ps(b.weights[2].lane), _mm_setzero_ps())) != 0)
                        sample.scale = lerp4(sample.scale, next.scale, factor);
                }
                blend_held(value, loaded, now, f, in_use, static_cast<int>(active), b, sample, mk.weight);
            }
            scatter(value, f);
            if (_mm_movemask_epi8(_mm_cmpeq_epi32(now, was)) != 0xFFFF) {
                alignas(16) std::int32_t written[4];
                _mm_store_si128(reinterpret_cast<__m128i*>(written), now);
                for (int l = 0; l < 4; ++l) lane_slot[l]->written = static_cast<channel>(written[l]);
            }
        }
    }

    /// The most usual blocks blended in one step.
    static constexpr std::size_t max_plain = fused_block::max_joined;
    /// A block's four slots in a pass (`unused` for the lanes not in use), those lanes as a
    /// mask, the slots' written channels, and whether none is written yet in the used lanes.
    struct fused_lanes {
        pose_slot* slot[4];
        __m128 in_use;
        __m128i was;
        bool blank;
    };
    ANIM_INLINE static fused_lanes lanes_of(std::vector<pose_slot>& slots, const fused_block& fb,
                                            pose_slot& unused) noexcept {
        fused_lanes r;
        for (int l = 0; l < 4; ++l) r.slot[l] = fb.slot[l] == fused_block::no_slot ? &unused : &slots[fb.slot[l]];
        const __m128i lane_bits = _mm_setr_epi32(1, 2, 4, 8);
        const int used = static_cast<int>(fb.active);
        r.in_use = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(used), lane_bits), lane_bits));
        r.was = _mm_setr_epi32(static_cast<int>(r.slot[0]->written), static_cast<int>(r.slot[1]->written),
                               static_cast<int>(r.slot[2]->written), static_cast<int>(r.slot[3]->written));
        r.blank = (_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(r.was, _mm_setzero_si128()))) & used) == used;
        return r;
    }

    /// blend_held's two usual cases for every member on P consecutive blocks from j whose
    /// layouts are plain and whose used slots are blank (lanes[p] those of block j + p): the
    /// first member takes its sample, the others lerp toward theirs. One channel at a time,
    /// so that fewer values are live at once; the blocks step by step, so that their chains
    /// overlap.
    template <std::size_t P>
    ANIM_INLINE static void blend_plain(const fused_member* m, std::size_t n, std::size_t j, const fused_lanes* lanes,
                                        bool last) noexcept {
        vec3x4 position[P];
        for (std::size_t p = 0; p < P; ++p) position[p] = sample_position(m[0], m[0].blocks[j + p]);
        for (std::size_t k = 1; k < n; ++k)
            for (std::size_t p = 0; p < P; ++p)
                position[p] = lerp4(position[p], sample_position(m[k], m[k].blocks[j + p]), m[k].weight);
        quat4 rotation[P];
        for (std::size_t p = 0; p < P; ++p) rotation[p] = sample_rotation(m[0], m[0].blocks[j + p]);
        for (std::size_t k = 1; k < n; ++k)
            for (std::size_t p = 0; p < P; ++p)
                rotation[p] = fast_slerp4(rotation[p], sample_rotation(m[k], m[k].blocks[j + p]), m[k].weight);
        for (std::size_t p = 0; p < P; ++p)
            write_plain(m[0], m[0].blocks[j + p], lanes[p], position[p], rotation[p], last);
    }

    /// blend_plain's result for one block into its slots.
    ANIM_INLINE static void write_plain(const fused_member& m0, const soa_block& b, const fused_lanes& lanes,
                                        vec3x4 position, quat4 rotation, bool last) noexcept {
        pose_slot* const(&lane_slot)[4] = lanes.slot;
        // The first sample's scale rows: the identity, as the lerp of two of them gives.
        const soa_row* first = m0.first_rows + b.keys;
        // Nothing was written in the used lanes: now position and rotation are (the other
        // lanes write to `unused`).
        for (int l = 0; l < 4; ++l) lane_slot[l]->written = channel::position | channel::rotation;
        // The last writer: write_poses' finite check and renormalisation, four at once.
        if (last) {
            const int ok = normalise_written(position, rotation, lanes.in_use);
            for (int l = 0; l < 4; ++l) lane_slot[l]->checked = (ok >> l) & 1;
        }
        const transform4 value{
            position, rotation, {_mm_load_ps(first[7].lane), _mm_load_ps(first[8].lane), _mm_load_ps(first[9].lane)}};
        float* f[4];
        for (int l = 0; l < 4; ++l) f[l] = reinterpret_cast<float*>(&lane_slot[l]->value);
        scatter(value, f);
    }

#if ANIM_FAST_SLERP_AVX
    /// Three coordinates of eight vectors, one per lane: two blocks' vec3x4 side by side.
    struct vec3x8 {
        avx::f8 x, y, z;
    };
    ANIM_AVX static avx::f8 rows8(const soa_row* a, const soa_row* b, int r) noexcept {
        return avx::join(_mm_load_ps(a[r].lane), _mm_load_ps(b[r].lane));
    }
    /// lerp4 on eight lanes.
    ANIM_AVX static vec3x8 lerp8(const vec3x8& a, const vec3x8& b, avx::f8 f) noexcept {
        return {avx::add(a.x, avx::mul(avx::sub(b.x, a.x), f)), avx::add(a.y, avx::mul(avx::sub(b.y, a.y), f)),
                avx::add(a.z, avx::mul(avx::sub(b.z, a.z), f))};
    }
    /// sample_position of blocks b0 and b1, side by side.
    ANIM_AVX static vec3x8 sample_position8(const fused_member& mk, const soa_block& b0, const soa_block& b1) noexcept {
        const soa_row* a0 = mk.first_rows + b0.keys;
        const soa_row* a1 = mk.first_rows + b1.keys;
        const vec3x8 at{rows8(a0, a1, 0), rows8(a0, a1, 1), rows8(a0, a1, 2)};
        if (mk.hold) return at;
        const soa_row* c0 = mk.second_rows + b0.keys;
        const soa_row* c1 = mk.second_rows + b1.keys;
        return lerp8(at, {rows8(c0, c1, 0), rows8(c0, c1, 1), rows8(c0, c1, 2)}, avx::join(mk.factor, mk.factor));
    }
    /// sample_rotation of blocks b0 and b1, side by side.
    ANIM_AVX static quat8 sample_rotation8(const fused_member& mk, const soa_block& b0, const soa_block& b1) noexcept {
        const soa_row* a0 = mk.first_rows + b0.keys;
        const soa_row* a1 = mk.first_rows + b1.keys;
        const quat8 at{{rows8(a0, a1, 3), rows8(a0, a1, 4), rows8(a0, a1, 5), rows8(a0, a1, 6)}};
        if (mk.hold) return at;
        const soa_row* c0 = mk.second_rows + b0.keys;
        const soa_row* c1 = mk.second_rows + b1.keys;
        return fast_slerp8(at, {{rows8(c0, c1, 3), rows8(c0, c1, 4), rows8(c0, c1, 5), rows8(c0, c1, 6)}},
                           avx::join(mk.factor, mk.factor));
    }
    /// blend_plain on 2 G blocks from j, two per eight-wide step: the same operations on each
    /// lane, so the same results.
    template <std::size_t G>
    ANIM_AVX static void blend_plain8(const fused_member* m, std::size_t n, std::size_t j, const fused_lanes* lanes,
                                      bool last) noexcept {
        vec3x8 position[G];
        for (std::size_t g = 0; g < G; ++g)
            position[g] = sample_position8(m[0], m[0].blocks[j + 2 * g], m[0].blocks[j + 2 * g + 1]);
        for (std::size_t k = 1; k < n; ++k)
            for (std::size_t g = 0; g < G; ++g)
                position[g] =
                    lerp8(position[g], sample_position8(m[k], m[k].blocks[j + 2 * g], m[k].blocks[j + 2 * g + 1]),
                          avx::join(m[k].weight, m[k].weight));
        quat8 rotation[G];
        for (std::size_t g = 0; g < G; ++g)
            rotation[g] = sample_rotation8(m[0], m[0].blocks[j + 2 * g], m[0].blocks[j + 2 * g + 1]);
        for (std::size_t k = 1; k < n; ++k)
            for (std::size_t g = 0; g < G; ++g)
                rotation[g] =
                    fast_slerp8(rotation[g], sample_rotation8(m[k], m[k].blocks[j + 2 * g], m[k].blocks[j + 2 * g + 1]),
                                avx::join(m[k].weight, m[k].weight));
        for (std::size_t g = 0; g < G; ++g)
            for (std::size_t h = 0; h < 2; ++h) {
                const vec3x8& p = position[g];
                const quat8& r = rotation[g];
                write_plain(m[0], m[0].blocks[j + 2 * g + h], lanes[2 * g + h],
                            {avx::half(p.x, h), avx::half(p.y, h), avx::half(p.z, h)},
                            {{avx::half(r.c[0], h), avx::half(r.c[1], h), avx::half(r.c[2], h), avx::half(r.c[3], h)}},
                            last);
            }
    }
    /// blend_plain of `count` (2 to max_plain) blocks, compiled for AVX.
    ANIM_AVX_ENTRY static void blend_plain_avx(const fused_member* m, std::size_t n, std::size_t j,
                                               const fused_lanes* lanes, std::size_t count, bool last) noexcept {
        switch (count / 2) {
        case 1: blend_plain8<1>(m, n, j, lanes, last); break;
        case 2: blend_plain8<2>(m, n, j, lanes, last); break;
        case 3: blend_plain8<3>(m, n, j, lanes, last); break;
        default: blend_plain8<4>(m, n, j, lanes, last); break;
        }
        if (count % 2 != 0) blend_plain<1>(m, n, j + count - 1, lanes + count - 1, last);
    }
#endif

    /// sanitise's usual case for slots whose written channels are position and rotation, on
    /// the lanes of `in_use`: where the seven floats are finite and the rotation's squared
    /// length lies in (1e-6, 1e6), the rotation is scaled by 1 / sqrt of it, the length
    /// summed in sanitise's order (c0 c0 + c3 c3) + (c2 c2 + c1 c1), so each lane is what
    /// sanitise gives to the bit. Returns those lanes' bits; write_poses checks the others
    /// one by one, reporting what fails. The length's range already holds only for a finite
    /// rotation (an infinite or NaN component makes it infinite or NaN), and the position is
    /// finite where x + y + z is (s - s == 0); a sum that overflows only sends its lane to the
    /// check one by one.
    ANIM_INLINE static int normalise_written(const vec3x4& p, quat4& r, __m128 in_use) noexcept {
        const __m128 sum = _mm_add_ps(_mm_add_ps(p.x, p.y), p.z);
        return renormalise_lanes(r, _mm_and_ps(in_use, _mm_cmpeq_ps(_mm_sub_ps(sum, sum), _mm_setzero_ps())));
    }
    /// The position rows of a member's sample of block b at its segment, as blend_fused
    /// computes them with the other rows.
    ANIM_INLINE static vec3x4 sample_position(const fused_member& mk, const soa_block& b) noexcept {
        const soa_row* a = mk.first_rows + b.keys;
        const vec3x4 at{_mm_load_ps(a[0].lane), _mm_load_ps(a[1].lane), _mm_load_ps(a[2].lane)};
        if (mk.hold) return at;
        const soa_row* c = mk.second_rows + b.keys;
        return lerp4(at, {_mm_load_ps(c[0].lane), _mm_load_ps(c[1].lane), _mm_load_ps(c[2].lane)}, mk.factor);
    }
    ANIM_INLINE static quat4 sample_rotation(const fused_member& mk, const soa_block& b) noexcept {
        const soa_row* a = mk.first_rows + b.keys;
        const quat4 at{
            {_mm_load_ps(a[3].lane), _mm_load_ps(a[4].lane), _mm_load_ps(a[5].lane), _mm_load_ps(a[6].lane)}};
        if (mk.hold) return at;
        const soa_row* c = mk.second_rows + b.keys;
        return fast_slerp4(
            at, {{_mm_load_ps(c[3].lane), _mm_load_ps(c[4].lane), _mm_load_ps(c[5].lane), _mm_load_ps(c[6].lane)}},
            mk.factor);
    }

    /// The lane decisions of one channel (see blend_lanes).
    struct lane_choice {
        __m128 cw, on, take;
        int sample_only, lerp_only, unread;
    };
    ANIM_INLINE static lane_choice choose(channel c, const soa_row& weights, __m128 w, __m128 in_use, __m128i was,
                                          __m128i& now) noexcept {
        const __m128i bit = _mm_set1_epi32(static_cast<int>(c));
        const __m128 written = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(was, bit), bit));
        lane_choice d;
        d.cw = _mm_mul_ps(w, _mm_load_ps(weights.lane));
        d.on = _mm_and_ps(in_use, _mm_cmpgt_ps(d.cw, _mm_setzero_ps()));
        d.take = _mm_or_ps(_mm_andnot_ps(written, _mm_castsi128_ps(_mm_set1_epi32(-1))),
                           _mm_cmpge_ps(d.cw, _mm_set1_ps(1.0f)));
        d.sample_only = _mm_movemask_ps(_mm_and_ps(d.on, d.take));
        d.lerp_only = _mm_movemask_ps(_mm_andnot_ps(d.take, d.on));
        // A channel no track wrote is never read (write_poses merges only written ones).
        d.unread = d.sample_only | _mm_movemask_ps(_mm_andnot_ps(_mm_or_ps(d.on, written), in_use));
        now = _mm_or_si128(now, _mm_and_si128(_mm_castps_si128(d.on), bit));
        return d;
    }

    /// One channel of four lanes by its lane_choice: the sample where every used lane takes
    /// it, the lerp where every used lane lerps (a later instance, the usual case),
    /// otherwise a choice per lane.
    template <class T, class Lerp>
    ANIM_INLINE static void blend_channel(const lane_choice& d, int used, T& current, const T& sampled,
                                          const Lerp& lerp) noexcept {
        if (d.sample_only == used) {
            current = sampled;
        } else if (d.lerp_only == used) {
            current = lerp();
        } else if ((d.sample_only | d.lerp_only) != 0) {
            const T blended = d.lerp_only != 0 ? lerp() : sampled;
            current = select(d.on, select(d.take, sampled, blended), current);
        }
    }

    /// blend_lanes on four slots held in registers: `value` stands for the slots' values
    /// once `loaded` (read from `f` when first needed), `now` for their written channels.
    /// The same decisions and arithmetic as blend_lanes, so the same results.
    ANIM_INLINE static void blend_held(transform4& value, bool& loaded, __m128i& now, float* const (&f)[4],
                                       __m128 in_use, int used, const soa_block& b, const transform4& sample,
                                       __m128 w) noexcept {
        // The usual cases, for blocks of tracks that sample position and rotation at lane
        // weight 1 and no scale: what the choices below come to, found in fewer steps.
        const __m128 one = _mm_set1_ps(1.0f);
        const int plain = _mm_movemask_ps(_mm_and_ps(_mm_cmpeq_ps(_mm_load_ps(b.weights[0].lane), one),
                                                     _mm_cmpeq_ps(_mm_load_ps(b.weights[1].lane), one)));
        const int unscaled = _mm_movemask_ps(_mm_cmpeq_ps(_mm_load_ps(b.weights[2].lane), _mm_setzero_ps()));
        if ((plain & used) == used && unscaled == 0xF) {
            const __m128i pr = _mm_set1_epi32(static_cast<int>(channel::position | channel::rotation));
            if (!loaded) {
                // Nothing written yet in the used lanes: the sample is taken as it is, and
                // position and rotation become written there.
                const int blank = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(now, _mm_setzero_si128())));
                if ((blank & used) == used) {
                    value = sample;
                    loaded = true;
                    now = _mm_or_si128(now, _mm_and_si128(_mm_castps_si128(in_use), pr));
                    return;
                }
            } else if (_mm_cvtss_f32(w) < 1.0f) {
                // Position and rotation written in every used lane and an instance weight
                // below 1: both lerp by the instance weight; the written channels stay.
                const int written = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(now, pr), pr)));
                if ((written & used) == used) {
                    value.position = lerp4(value.position, sample.position, w);
                    value.rotation = fast_slerp4(value.rotation, sample.rotation, w);
                    return;
                }
            }
        }
        const __m128i was = now;
        const lane_choice dp = choose(channel::position, b.weights[0], w, in_use, was, now);
        const lane_choice dr = choose(channel::rotation, b.weights[1], w, in_use, was, now);
        const lane_choice ds = choose(channel::scale, b.weights[2], w, in_use, was, now);
        if ((dp.unread & dr.unread & ds.unread) == used) {  // blend_lanes writes the sample as it is
            value = sample;
            loaded = true;
            return;
        }
        if (!loaded) {
            value = gather(f);
            loaded = true;
        }
        blend_channel(dp, used, value.position, sample.position,
                      [&] { return lerp4(value.position, sample.position, dp.cw); });
        blend_channel(dr, used, value.rotation, sample.rotation,
                      [&] { return fast_slerp4(value.rotation, sample.rotation, dr.cw); });
        blend_channel(ds, used, value.scale, sample.scale, [&] { return lerp4(value.scale, sample.scale, ds.cw); });
    }

    /// accumulate with default_blending for the four lanes of a block: per lane and channel,
    /// nothing when its weight is not positive, the sample when the slot's channel was not
    /// written yet or the weight is 1 or more, otherwise the lerp (fast_slerp for rotations)
    /// from the slot's value toward the sample by the lane's weight `w` (the instance weight,
    /// times the lane's mask weight when masked). Lanes not in `active` write
    /// only to the unused slot.
    ANIM_INLINE static void blend_lanes(pose_slot* const (&lane_slot)[4], unsigned active, const soa_block& b,
                                        const transform4& sample, __m128 w) {
        const __m128i lane_bits = _mm_setr_epi32(1, 2, 4, 8);
        const __m128 in_use = _mm_castsi128_ps(
            _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(static_cast<int>(active)), lane_bits), lane_bits));
        const __m128i was =
            _mm_setr_epi32(static_cast<int>(lane_slot[0]->written), static_cast<int>(lane_slot[1]->written),
                           static_cast<int>(lane_slot[2]->written), static_cast<int>(lane_slot[3]->written));
        __m128i now = was;
        const lane_choice dp = choose(channel::position, b.weights[0], w, in_use, was, now);
        const lane_choice dr = choose(channel::rotation, b.weights[1], w, in_use, was, now);
        const lane_choice ds = choose(channel::scale, b.weights[2], w, in_use, was, now);
        float* f[4];
        for (int l = 0; l < 4; ++l) f[l] = reinterpret_cast<float*>(&lane_slot[l]->value);
        const int used = static_cast<int>(active);
        if ((dp.unread & dr.unread & ds.unread) == used) {
            scatter(sample, f);  // first writers only: the slots need not be read
        } else {
            transform4 value = gather(f);
            blend_channel(dp, used, value.position, sample.position,
                          [&] { return lerp4(value.position, sample.position, dp.cw); });
            blend_channel(dr, used, value.rotation, sample.rotation,
                          [&] { return fast_slerp4(value.rotation, sample.rotation, dr.cw); });
            blend_channel(ds, used, value.scale, sample.scale, [&] { return lerp4(value.scale, sample.scale, ds.cw); });
            scatter(value, f);
        }
        if (_mm_movemask_epi8(_mm_cmpeq_epi32(now, was)) != 0xFFFF) {  // some lane wrote a channel first
            alignas(16) std::int32_t written[4];
            _mm_store_si128(reinterpret_cast<__m128i*>(written), now);
            for (int l = 0; l < 4; ++l) lane_slot[l]->written = static_cast<channel>(written[l]);
        }
    }
#endif

    /// One channel of one track into its slot: the first writer sets the value at full
    /// weight, later ones blend toward their sample by their weight.
    template <class Blending, class T, class Tag>
    ANIM_INLINE static void accumulate(channel& written, channel c, T& value, const T& sampled, float w, Tag tag) {
        if (!has_channel(written, c)) {
            value = sampled;
            written = written | c;
        } else {
            Blending::lerp(value, sampled, w, false, tag);
        }
    }

    /// One direct track of the plan at `seg`, blended as blend_transform does.
    template <class Blending>
    ANIM_INLINE static void blend_direct(pose_slot& acc, const planned_track& p, const key_segment& seg, float w) {
        const bool hold = seg.first == seg.second;
        const float f = seg.factor;
        channel& written = acc.written;
        const auto lerp = [&written](channel c, auto& value, const auto& sampled, float cw, auto tag) {
            accumulate<Blending>(written, c, value, sampled, cw, tag);
        };
        if (p.positions) {
            const float cw = w * p.position_weight;
            if (cw > 0.0f) {
                const glm::vec3& a = p.positions[seg.first];
                lerp(channel::position, acc.value.position, hold ? a : a + (p.positions[seg.second] - a) * f, cw,
                     position_tag{});
            }
        }
        if (p.rotations) {
            const float cw = w * p.rotation_weight;
            if (cw > 0.0f) {
                const glm::quat& a = p.rotations[seg.first];
                lerp(channel::rotation, acc.value.rotation, hold ? a : fast_slerp(a, p.rotations[seg.second], f), cw,
                     rotation_tag{});
            }
        }
        if (p.scales) {
            const float cw = w * p.scale_weight;
            if (cw > 0.0f) {
                const glm::vec3& a = p.scales[seg.first];
                lerp(channel::scale, acc.value.scale, hold ? a : a + (p.scales[seg.second] - a) * f, cw, scale_tag{});
            }
        }
    }

    /// One variant track into its slot. The additive reference is the track's first key,
    /// read now rather than cached at bind time: keys added later (even to a track that was
    /// empty) count. The built-in blending policies go through the track's per-type
    /// operations (one indirect call, compiled only for the types of the tracks a program
    /// creates); another policy is dispatched here over every value type.
    template <class Blending, class Track, class Params>
    static void blend_variant(variant_slot& t, const Track& track, frame_hint& hint, const Params& p, float w) {
        const float cw = w * track.weight();
        if (!(cw > 0.0f) || track.empty()) return;
        const bool additive = p.blend_mode == blend_mode::additive;
        if constexpr (builtin_blending_index<Blending> >= 0) {
            track.blend_into(builtin_blending_index<Blending>, p.get_time(), p.animation()->length(), p.looped, hint, t,
                             cw, additive);
        } else {
            track.sample(p.get_time(), p.animation()->length(), p.looped, hint, t.scratch);
            const bool step = track.effective_mode() == interpolation::step;
            std::visit(
                [&]<class T>(const T& sampled) {
                    const T* reference = nullptr;
                    if constexpr (!std::is_same_v<T, bool>) reference = track.template values<T>().data();
                    blend_variant_value<Blending>(t, sampled, reference, cw, additive, step);
                },
                t.scratch);
        }
    }

    std::vector<pose_slot> node_pose_;
    std::vector<pose_slot> bone_pose_;
    std::vector<variant_slot> variant_values_;
#if ANIM_FAST_SLERP_SSE
    /// What fused_run found for order[p - 1] and order[p] at position p, nodes [0] and bones
    /// [1]; emptied whenever an instance is bound, since that is when targets change.
    std::vector<fused_pair> fused_pairs_[2];
    /// What blend_fused found for the run that starts at position p, nodes [0] and bones [1];
    /// valid while no pair of fused_pairs_ was found again since (the generation) and the run
    /// has as many instances.
    std::vector<fused_layout> fused_layouts_[2];
    std::uint64_t fused_generation_[2] = {1, 1};
#endif
};

}  // namespace anim::detail
