// SPDX-License-Identifier: MIT
#pragma once
// What a controller instance keeps to play a clip's compact form (resource/compact/
// attach_compact.hpp): the sampling context and a transform per track, both sized when the
// instance is bound, so that sampling allocates nothing per frame (docs/compact_clips.md,
// "Playing compact clips").

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/resource/animation.hpp>
#include <anim/resource/compact/compact_animation.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/transform_plan.hpp>

#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <vector>

namespace anim::detail {

/// Per instance: the compact form it was bound for (null: it plays the float tracks), its
/// context, and the latest sample of every track with the time and mode it was taken at.
/// The decoding is called through `sampler` (the animation's compact_sampler), so a unit that
/// never attaches a form does not compile it (docs/compact_clips.md, "Cost"). The four-wide
/// bone pass samples into `lanes` instead, one per block of `lanes_plan`, with a context of
/// its own (docs/compact_clips.md, "Playing compact clips").
struct compact_playback {
    std::shared_ptr<const compact_animation> form;
    const compact_sampler* sampler = nullptr;
    compact_context context;
    std::vector<transform> pose;
    float sampled_time = std::numeric_limits<float>::quiet_NaN();  ///< NaN: no sample yet
    bool sampled_looped = false;
    std::shared_ptr<const transform_plan> lanes_plan;  ///< the plan `lanes` is sized for; null: none yet
    compact_context lanes_context;
    std::vector<compact_lane_block> lanes;
};

/// The compact form `inst` samples this frame, or null. Only the form it was bound for
/// counts: one attached or detached since is taken up by the next refresh (bind_compact),
/// so that this per-frame test is one pointer comparison.
template <class Instance>
const compact_animation* compact_of(const Instance& inst) noexcept {
    const compact_animation* form = inst.compact.form.get();
    return form != nullptr && form == inst.params.animation()->compact_form().get() ? form : nullptr;
}

/// Whether the instance's compact state no longer matches its animation's compact form.
template <class Instance>
bool compact_changed(const Instance& inst) noexcept {
    return inst.compact.form != inst.params.animation()->compact_form();
}

/// Bind time: sizes the context and the samples for the animation's compact form, or drops
/// them when it has none or no longer fits its tracks (changed after attach_compact: the
/// float tracks play).
template <class Instance>
void bind_compact(Instance& inst) {
    const auto& clip = *inst.params.animation();
    compact_playback& c = inst.compact;
    const auto& form = clip.compact_form();
    c.sampled_time = std::numeric_limits<float>::quiet_NaN();
    c.lanes_plan.reset();  // the four-wide pass sizes its lanes again
    if (!form || !clip.compact_sampler() || form->track_count() != clip.transform_tracks().size() ||
        form->length() != clip.length()) {
        c = compact_playback{};
        return;
    }
    if (c.form != form || c.context.clip != form.get()) c.context = form->make_context();
    c.pose.assign(form->track_count(), transform{});
    c.form = form;
    c.sampler = clip.compact_sampler();
}

/// The samples of every track of `form` at the instance's time into inst.compact.pose, once
/// per time and mode (the node and bone passes of one frame share them; a context gives the
/// same values whatever it sampled before, docs/compact_clips.md, "Sampling"). False if the
/// form refused (it cannot, once bound: the sizes were set for it).
template <class Instance>
bool sample_compact(Instance& inst, const compact_animation& form, float time, bool looped) {
    compact_playback& c = inst.compact;
    if (c.sampled_time == time && c.sampled_looped == looped) return true;
    c.sampled_time = std::numeric_limits<float>::quiet_NaN();
    if (!c.sampler->sample(form, c.context, std::span<transform>(c.pose), time, looped)) return false;
    c.sampled_time = time;
    c.sampled_looped = looped;
    return true;
}

/// One track of the compact form (root motion's samples at a step's ends); false if none.
inline bool sample_compact_track(const compact_playback& c, const compact_animation& form, std::size_t track,
                                 float time, bool looped, transform& out) {
    return c.sampler->sample_track(form, track, time, looped, out);
}

/// Bind time of the four-wide bone pass (or after its plan changed): one lane block per
/// block of `plan`, all lanes decoded afresh by the first sample (through the sampler, as
/// the decoding). False (nothing changed) if a block lies beyond the form's tracks.
inline bool prepare_compact_lanes(compact_playback& c, const compact_animation& form,
                                  const std::shared_ptr<const transform_plan>& plan) {
    if (c.lanes_plan == plan) return true;
    if (!c.sampler->make_lanes(form, *plan, c.lanes_context, c.lanes)) return false;
    c.lanes_plan = plan;
    return true;
}

#if ANIM_FAST_SLERP_SSE
/// Block `lanes` interpolated into ten rows, as sample_block_rows does a plan block: each lane
/// is what compact_animation::sample gives its track, to the bit (the same lerp, fast_slerp4
/// is fast_slerp per lane, a held rotation keeps key 0).
ANIM_INLINE void sample_compact_rows(const compact_lane_block& lanes, __m128 (&out)[10]) noexcept {
    const __m128 fp = _mm_load_ps(lanes.factor[0].lane), fs = _mm_load_ps(lanes.factor[2].lane);
    for (int r = 0; r < 3; ++r) {
        const __m128 a = _mm_load_ps(lanes.key[0][r].lane);
        out[r] = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(_mm_load_ps(lanes.key[1][r].lane), a), fp));
    }
    for (int r = 7; r < 10; ++r) {
        const __m128 a = _mm_load_ps(lanes.key[0][r].lane);
        out[r] = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(_mm_load_ps(lanes.key[1][r].lane), a), fs));
    }
    const quat4 a{{_mm_load_ps(lanes.key[0][3].lane), _mm_load_ps(lanes.key[0][4].lane),
                   _mm_load_ps(lanes.key[0][5].lane), _mm_load_ps(lanes.key[0][6].lane)}};
    const quat4 b{{_mm_load_ps(lanes.key[1][3].lane), _mm_load_ps(lanes.key[1][4].lane),
                   _mm_load_ps(lanes.key[1][5].lane), _mm_load_ps(lanes.key[1][6].lane)}};
    const quat4 q = fast_slerp4(a, b, _mm_load_ps(lanes.factor[1].lane));
    const __m128 hold = _mm_load_ps(reinterpret_cast<const float*>(lanes.hold));
    for (int c = 0; c < 4; ++c) out[3 + c] = _mm_or_ps(_mm_and_ps(hold, a.c[c]), _mm_andnot_ps(hold, q.c[c]));
}
#endif

}  // namespace anim::detail
