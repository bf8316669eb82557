#pragma once
// Pose accumulation, the per-frame side of bindings: every bound instance's samples blended
// into contiguous per-node, per-bone and per-attribute slots in application order, then one
// write per target through the adapter (docs/controller.md, "Applying to the scene"). Which
// slot a track feeds was decided by target_resolver.hpp at bind time.

#include <anim/controller/target_handle.hpp>
#include <anim/controller/target_resolver.hpp>
#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/blend_mode.hpp>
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
    }
    void clear() noexcept {
        node_pose_.clear();
        bone_pose_.clear();
        variant_values_.clear();
    }

    /// The one blending loop of nodes and bones: every bound instance's transform tracks
    /// whose target is of `kind`, in application order (`order`: positions in `instances`).
    template <class Blending, class Instances, class Order>
    void blend_transforms(target_kind kind, Instances& instances, const Order& order) {
        auto& slots = kind == target_kind::bone ? bone_pose_ : node_pose_;
        for (auto& t : slots) t.written = channel::none;
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !inst.is_bound()) continue;
            if ((kind == target_kind::bone ? inst.bone_tracks : inst.node_tracks) == 0) continue;
            const auto& clip = *inst.params.animation();
            const sample_pass pass{inst.params.get_time(), clip.length(), inst.params.looped,
                                   inst.params.blend_mode == blend_mode::additive, w};
            const target_handle* target = inst.transform_targets.data();
            transform_hint* hint = inst.transform_hints.data();
            if (!pass.additive && inst.plan && inst.plan->tracks.size() == inst.transform_targets.size()) {
                blend_planned<Blending>(slots, kind, clip.transform_tracks(), *inst.plan, target, hint, pass,
                                        inst.plan_stale);
                continue;
            }
            segment_memo memo;
            for (const auto& track : clip.transform_tracks()) {
                if (target->kind == kind) blend_transform<Blending>(slots[target->index], track, *hint, pass, memo);
                ++target;
                ++hint;
            }
        }
    }

    /// Every bound instance's variant tracks, in application order.
    template <class Blending, class Instances, class Order>
    void blend_variants(Instances& instances, const Order& order) {
        for (auto& t : variant_values_) t.written = false;
        for (const std::size_t i : order) {
            auto& inst = instances[i];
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
    };
    using variant_slot = detail::variant_slot<value_type>;

    /// Writes every slot some track wrote, once. The current transform is read back only
    /// when a channel is missing (an adapter may pay a matrix decomposition for it).
    template <class Name, class Read, class Write>
    static void write_poses(std::vector<pose_slot>& slots, resolver_type& r, const Name& name, const Read& read,
                            const Write& write) {
        for (std::size_t i = 0; i < slots.size(); ++i) {
            auto& t = slots[i];
            if (t.written == channel::none) continue;
            if (!sanitise(t.value, t.written) && !t.reported) report_non_finite(r, t.reported, name(i));
            if (t.written == channel::all)
                write(i, t.value);
            else if (t.written != channel::none)
                write(i, merge(read(i), t.value, t.written));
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
    static bool sanitise(transform& value, channel& written) noexcept {
#if ANIM_FAST_SLERP_SSE
        // The usual case, all three channels written and finite, in one test of the ten floats
        // (x - x is 0 only for finite x); then only the rotation may still fail.
        static_assert(sizeof(transform) == 10 * sizeof(float));
        if (written == channel::all) {
            const float* f = reinterpret_cast<const float*>(&value);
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

    static transform merge(transform current, const transform& value, channel written) {
        if (has_channel(written, channel::position)) current.position = value.position;
        if (has_channel(written, channel::rotation)) current.rotation = value.rotation;
        if (has_channel(written, channel::scale)) current.scale = value.scale;
        return current;
    }

    /// What every track of one instance is sampled with in one pass.
    struct sample_pass {
        float time, length;
        bool looped, additive;
        float weight;  ///< the instance weight, in (0, 1]
    };

    template <class Blending>
    ANIM_INLINE static void blend_transform(pose_slot& acc, const transform_track& track, transform_hint& hint,
                                            const sample_pass& pass, segment_memo& memo) {
        const channel mask = track.keyed_channels();  // an unkeyed channel must not blend
        if (mask == channel::none) return;            // contributes nothing, not even as a first writer
        transform sample;
        track.sample(pass.time, pass.length, pass.looped, hint, sample, mask, memo);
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
    /// direct tracks are sampled here, one key search per run of tracks with equal times;
    /// other tracks, and tracks changed since the plan was made (`stale` is then set so that
    /// the next refresh fetches a new plan), sample themselves as in blend_transform.
    template <class Blending, class Tracks>
    static void blend_planned(std::vector<pose_slot>& slots, target_kind kind, const Tracks& tracks,
                              const transform_plan& plan, const target_handle* target, transform_hint* hint,
                              const sample_pass& pass, bool& stale) {
        const planned_track* p = plan.tracks.data();
        std::uint32_t group = 0xFFFFFFFFu;  // the run whose segment `seg` holds; none yet
        key_segment seg;
        segment_memo memo;
        for (const auto& track : tracks) {
            if (target->kind == kind) {
                pose_slot& acc = slots[target->index];
                const bool current = p->current(track);
                if (!current) stale = true;
                if (!current || !p->direct) {
                    blend_transform<Blending>(acc, track, *hint, pass, memo);
                } else {
                    if (p->times_group != group) {
                        // Only the track that searches keeps its hint current: the others
                        // are only searched with theirs once they leave the run, and a
                        // stale hint costs one search, never a wrong key.
                        seg = find_segment(std::span<const float>(p->times, p->key_count), pass.time, pass.length,
                                           pass.looped, hint->position);
                        group = p->times_group;
                    }
                    blend_direct<Blending>(acc, *p, seg, pass.weight);
                }
            }
            ++target;
            ++hint;
            ++p;
        }
    }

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
};

}  // namespace anim::detail
