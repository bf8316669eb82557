// SPDX-License-Identifier: MIT
#pragma once
// The bone pose kept four-wide while a controller's instances are blended: bone 4q + l is
// lane l of quad q, and a plan block (resource/transform_plan.hpp) whose lanes feed the
// bones 4q .. 4q + 3 in lane order is sampled and blended into quad q without a transpose;
// the quads are written out once per frame, four bones per transpose. Used only when every
// instance that drives bones qualifies, with the default blend policy on SSE2; the
// arithmetic is the per-lane arithmetic of the block path, so the pose is the same to the
// bit (docs/benchmarks.md, "Against ozz-animation 0.16 (2026-12-20)").

#include <anim/controller/target_handle.hpp>
#include <anim/core/config.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/key_search.hpp>
#include <anim/resource/transform_plan.hpp>
#include <anim/resource/transform_track.hpp>

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace anim::detail {

/// Where plan block i of an instance lands in the four-wide pose: lane l feeds lane l of
/// quad `quad` when bit l of `lanes` is set (0: the block drives no bone).
struct block_lanes {
    std::uint32_t quad = 0;
    std::uint32_t lanes = 0;
};

/// The identity map (block k feeds quad k, every lane) for up to 64 blocks, shared by every
/// instance whose map is the identity, so that their own maps' lines are never read. A block
/// of fewer than four lanes may take all four: its lanes past `lanes` have weight 0 in every
/// channel (transform_plan.hpp), so the blend leaves them alone as when they are not in use.
inline constexpr std::size_t identity_lane_blocks = 64;
struct identity_lane_table {
    block_lanes blocks[identity_lane_blocks];
    constexpr identity_lane_table() noexcept : blocks{} {
        for (std::size_t k = 0; k < identity_lane_blocks; ++k) blocks[k] = {static_cast<std::uint32_t>(k), 0xFu};
    }
};
inline constexpr identity_lane_table identity_lanes{};

/// An instance's blocks mapped onto the quads, made once per binding or plan (bind time):
/// `made` is cleared wherever the instance's targets or plan are replaced (binding.hpp).
struct bone_lane_map {
    std::vector<block_lanes> blocks;
    bool made = false;
    /// True when every track that drives a bone is in a plan block and the block's bone lanes
    /// feed one quad in lane order.
    bool usable = false;
    /// True when usable and block i feeds quad i with all its lanes (a clip whose tracks are
    /// the skeleton's bones in order), for at most identity_lane_blocks blocks: the pass then
    /// reads identity_lanes instead of `blocks`, whose lines stay out of the cache
    /// (docs/benchmarks.md, "Crowd (2026-12-25, second pass)").
    bool identity = false;
    /// How many key hints from the first the four-wide pass may read (one past the last
    /// track that starts a run of shared key times): the hints worth prefetching.
    std::uint32_t hints_read = 0;

    void make(const transform_plan& plan, const target_handle* targets) {
        made = true;
        usable = false;
        identity = false;
        hints_read = 0;
        blocks.assign(plan.blocks.size(), block_lanes{});
        for (std::size_t i = 0; i < plan.tracks.size(); ++i)
            if (targets[i].kind == target_kind::bone && !plan.tracks[i].direct) return;
        for (std::size_t i = 0; i < plan.blocks.size(); ++i) {
            const soa_block& b = plan.blocks[i];
            block_lanes m;
            for (std::uint32_t l = 0; l < b.lanes; ++l) {
                const target_handle t = targets[b.first_track + l];
                if (t.kind != target_kind::bone) continue;
                if (t.index % 4 != l || (m.lanes != 0 && t.index / 4 != m.quad)) return;
                m.quad = t.index / 4;
                m.lanes |= 1u << l;
            }
            blocks[i] = m;
        }
        usable = true;
        identity = plan.blocks.size() <= identity_lane_blocks;
        std::uint32_t group = 0xFFFFFFFFu;
        for (std::size_t i = 0; i < plan.blocks.size(); ++i) {
            const soa_block& b = plan.blocks[i];
            if (blocks[i].quad != i || blocks[i].lanes != (1u << b.lanes) - 1) identity = false;
            // As the pass: a block that drives no bone searches nothing.
            if (blocks[i].lanes != 0 && b.times_group != group) {
                group = b.times_group;
                hints_read = b.first_track + 1;
            }
        }
    }
};

#if ANIM_FAST_SLERP_SSE
/// Four bones' accumulated transforms: row r holds float r of each lane's anim::transform
/// (as in a plan block's keys), `written` each lane's channel bits.
struct alignas(16) bone_quad {
    soa_row rows[10];
    alignas(16) std::int32_t written[4];  // no initialiser: a pass clears it (stack scratch)
};

/// The quads of a bone pass are scratch, not state: each pass clears their written bits
/// first and writes the bones from them before it returns, so they live on the stack for
/// skeletons of up to 4 * stack_bone_quads bones (the same addresses for every controller a
/// thread evaluates, warm in the cache) and a character keeps no four-wide pose of its own
/// between frames (docs/benchmarks.md, "Crowd (2026-12-20, second pass)").
inline constexpr std::size_t stack_bone_quads = 64;

/// Larger skeletons use one buffer per thread instead, which grows only when a larger
/// skeleton comes by.
inline std::vector<bone_quad>& bone_quad_scratch() {
    static thread_local std::vector<bone_quad> quads;
    return quads;
}

/// Samples block `b` at `seg` into ten rows: the block path's load, 4-wide lerp and
/// fast_slerp4, operation for operation.
ANIM_INLINE void sample_block_rows(const transform_plan& plan, const soa_block& b, const key_segment& seg,
                                   __m128 (&out)[10]) noexcept {
    const soa_row* k0 = plan.block_keys.data() + b.keys + std::size_t{10} * seg.first;
    for (int r = 0; r < 10; ++r) out[r] = _mm_load_ps(k0[r].lane);
    if (seg.first == seg.second) return;
    const soa_row* k1 = plan.block_keys.data() + b.keys + std::size_t{10} * seg.second;
    const __m128 f = _mm_set1_ps(seg.factor);
    for (int r : {0, 1, 2, 7, 8, 9})
        out[r] = _mm_add_ps(out[r], _mm_mul_ps(_mm_sub_ps(_mm_load_ps(k1[r].lane), out[r]), f));
    const quat4 a{{out[3], out[4], out[5], out[6]}};
    const quat4 n{{_mm_load_ps(k1[3].lane), _mm_load_ps(k1[4].lane), _mm_load_ps(k1[5].lane), _mm_load_ps(k1[6].lane)}};
    const quat4 q = fast_slerp4(a, n, f);
    for (int c = 0; c < 4; ++c) out[3 + c] = q.c[c];
}

/// One channel of blend_into_quad: rows First .. First + Rows - 1 (Rows 4: the rotation).
template <int Bit, int First, int Rows>
ANIM_INLINE void blend_quad_channel(bone_quad& q, const soa_row& weights, const __m128 (&sample)[10], __m128 w,
                                    __m128 in_use, __m128i was, __m128i& now) noexcept {
    const __m128i bit = _mm_set1_epi32(Bit);
    const __m128 written = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(was, bit), bit));
    const __m128 cw = _mm_mul_ps(w, _mm_load_ps(weights.lane));
    const __m128 on = _mm_and_ps(in_use, _mm_cmpgt_ps(cw, _mm_setzero_ps()));
    const int on_bits = _mm_movemask_ps(on);
    if (on_bits == 0) return;
    const __m128 take =
        _mm_or_ps(_mm_andnot_ps(written, _mm_castsi128_ps(_mm_set1_epi32(-1))), _mm_cmpge_ps(cw, _mm_set1_ps(1.0f)));
    const int take_bits = _mm_movemask_ps(_mm_and_ps(on, take));
    now = _mm_or_si128(now, _mm_and_si128(_mm_castps_si128(on), bit));
    soa_row* row = q.rows + First;
    if (take_bits == 0xF) {  // the first instance: every lane takes its sample
        for (int r = 0; r < Rows; ++r) _mm_store_ps(row[r].lane, sample[First + r]);
        return;
    }
    __m128 current[Rows], blended[Rows];
    for (int r = 0; r < Rows; ++r) current[r] = _mm_load_ps(row[r].lane);
    if (take_bits != on_bits) {  // some lane blends toward its sample
        if constexpr (Rows == 4) {
            const quat4 r = fast_slerp4(quat4{{current[0], current[1], current[2], current[3]}},
                                        quat4{{sample[3], sample[4], sample[5], sample[6]}}, cw);
            for (int c = 0; c < 4; ++c) blended[c] = r.c[c];
        } else {
            for (int r = 0; r < Rows; ++r)
                blended[r] = _mm_add_ps(current[r], _mm_mul_ps(_mm_sub_ps(sample[First + r], current[r]), cw));
        }
    } else {
        for (int r = 0; r < Rows; ++r) blended[r] = sample[First + r];
    }
    if (take_bits == 0 && on_bits == 0xF) {  // every lane blends (a later instance): no selects
        for (int r = 0; r < Rows; ++r) _mm_store_ps(row[r].lane, blended[r]);
        return;
    }
    for (int r = 0; r < Rows; ++r) {
        const __m128 chosen = _mm_or_ps(_mm_and_ps(take, sample[First + r]), _mm_andnot_ps(take, blended[r]));
        _mm_store_ps(row[r].lane, _mm_or_ps(_mm_and_ps(on, chosen), _mm_andnot_ps(on, current[r])));
    }
}

/// Blends a block's sample into its quad by default_blending's rule, per lane and channel:
/// nothing where the lane is not in `lanes` or its weight (`w` times the block's channel
/// weight) is not positive; the sample where the channel was not written yet or the weight
/// is 1 or more; otherwise the lerp (fast_slerp4 for rotations) toward the sample.
ANIM_INLINE void blend_into_quad(bone_quad& q, const soa_block& b, const __m128 (&sample)[10], __m128 w,
                                 unsigned lanes) noexcept {
    const __m128i lane_bits = _mm_setr_epi32(1, 2, 4, 8);
    const __m128 in_use =
        _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(static_cast<int>(lanes)), lane_bits), lane_bits));
    const __m128i was = _mm_load_si128(reinterpret_cast<const __m128i*>(q.written));
    __m128i now = was;
    blend_quad_channel<1, 0, 3>(q, b.weights[0], sample, w, in_use, was, now);  // position
    blend_quad_channel<2, 3, 4>(q, b.weights[1], sample, w, in_use, was, now);  // rotation
    blend_quad_channel<4, 7, 3>(q, b.weights[2], sample, w, in_use, was, now);  // scale
    _mm_store_si128(reinterpret_cast<__m128i*>(q.written), now);
}
#endif

}  // namespace anim::detail
