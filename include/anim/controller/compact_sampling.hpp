// SPDX-License-Identifier: MIT
#pragma once
// What a controller instance keeps to play a clip's compact form (resource/compact/
// attach_compact.hpp): the sampling context and a transform per track, both sized when the
// instance is bound, so that sampling allocates nothing per frame (docs/compact_clips.md,
// "Playing compact clips").

#include <anim/core/math.hpp>
#include <anim/resource/compact/compact_animation.hpp>

#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <vector>

namespace anim::detail {

/// Per instance: the compact form it was bound for (null: it plays the float tracks), its
/// context, and the latest sample of every track with the time and mode it was taken at.
struct compact_playback {
    std::shared_ptr<const compact_animation> form;
    compact_context context;
    std::vector<transform> pose;
    float sampled_time = std::numeric_limits<float>::quiet_NaN();  ///< NaN: no sample yet
    bool sampled_looped = false;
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
    if (!form || form->track_count() != clip.transform_tracks().size() || form->length() != clip.length()) {
        c = compact_playback{};
        return;
    }
    if (c.form != form || c.context.clip != form.get()) c.context = form->make_context();
    c.pose.assign(form->track_count(), transform{});
    c.form = form;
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
    if (!form.sample(time, c.context, std::span<transform>(c.pose), looped)) return false;
    c.sampled_time = time;
    c.sampled_looped = looped;
    return true;
}

/// One track of the compact form (root motion's samples at a step's ends); false if none.
inline bool sample_compact_track(const compact_animation& form, std::size_t track, float time, bool looped,
                                 transform& out) {
    auto sampled = form.sample_track(track, time, looped);
    if (!sampled) return false;
    out = *sampled;
    return true;
}

}  // namespace anim::detail
