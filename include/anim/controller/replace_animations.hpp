// SPDX-License-Identifier: MIT
#pragma once
// The merge behind basic_animation_controller::replace_animations: an external list of
// parameters (a server's state, a recorded frame, a snapshot) becomes the controller's
// instance list, smoothly when a fade time is given. The rules are in docs/controller.md,
// "Replication: replace_animations". These functions work on the instance list only; the
// controller validates first, so a rejected call changes nothing.

#include <anim/controller/instance_step.hpp>
#include <anim/core/status.hpp>
#include <anim/policies/scheduling.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace anim::detail {

/// Which layers a replacement affects: all of them, or the ones listed.
class affected_layers {
public:
    affected_layers() = default;  // all layers
    explicit affected_layers(std::span<const unsigned> layers) : layers_(layers), all_(false) {}

    bool contains(unsigned layer) const noexcept {
        return all_ || std::find(layers_.begin(), layers_.end(), layer) != layers_.end();
    }

private:
    std::span<const unsigned> layers_;
    bool all_ = true;
};

/// Identity of an instance across controllers: the animation played and its instance index.
template <class Animation>
struct instance_key {
    const Animation* animation = nullptr;
    std::size_t instance_index = 0;
    std::size_t position = 0;  ///< where it came from (list entry or instance list position)

    friend bool operator<(const instance_key& a, const instance_key& b) noexcept {
        if (a.animation != b.animation) return std::less<const Animation*>{}(a.animation, b.animation);
        if (a.instance_index != b.instance_index) return a.instance_index < b.instance_index;
        return a.position < b.position;
    }
    bool same_instance(const instance_key& other) const noexcept {
        return animation == other.animation && instance_index == other.instance_index;
    }
};

/// Largest instance index an external list (replace_animations, snapshots) may carry. Indices
/// the controller assigns itself never exceed the number of simultaneous instances.
inline constexpr std::size_t max_replicated_instance_index = (std::size_t{1} << 20) - 1;

/// Checks the arguments of replace_animations; the message names the call and the entry.
template <class Parameters>
status validate_replacement(std::span<const Parameters> list, float elapsed, float fade,
                            const affected_layers& layers) {
    using key = instance_key<typename Parameters::animation_type>;
    const std::string who = "replace_animations: ";
    if (!std::isfinite(elapsed)) return {errc::non_finite, who + "elapsed time is not finite"};
    if (elapsed < 0.0f)
        return {errc::invalid_argument, who + "elapsed time " + std::to_string(elapsed) + " is negative"};
    if (!std::isfinite(fade)) return {errc::non_finite, who + "fade time is not finite"};
    if (fade < 0.0f) return {errc::invalid_argument, who + "fade time " + std::to_string(fade) + " is negative"};
    std::vector<key> keys;
    keys.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
        const Parameters& p = list[i];
        if (auto s = p.validate(); !s) return {s.code(), who + "entry " + std::to_string(i) + ": " + s.message()};
        if (!layers.contains(p.layer))
            return {errc::invalid_argument, who + "entry " + std::to_string(i) + ": layer " + std::to_string(p.layer) +
                                                " is not among the layers the replacement affects"};
        // The controller keeps the free indices below the largest one in use, so an external
        // index must stay bounded (docs/controller.md, "Replication").
        if (p.instance_index > max_replicated_instance_index)
            return {errc::out_of_range, who + "entry " + std::to_string(i) + ": instance index " +
                                            std::to_string(p.instance_index) + " exceeds the limit " +
                                            std::to_string(max_replicated_instance_index)};
        keys.push_back({p.animation().get(), p.instance_index, i});
    }
    // Sorted by (animation, instance index, entry): duplicates are neighbours. The reported
    // entry is the earliest one that repeats an earlier entry.
    std::sort(keys.begin(), keys.end());
    std::size_t repeat = list.size();
    for (std::size_t k = 1; k < keys.size(); ++k)
        if (keys[k].same_instance(keys[k - 1])) repeat = std::min(repeat, keys[k].position);
    if (repeat != list.size()) {
        // The run's first key holds the earliest entry with this identity.
        const auto it = std::lower_bound(keys.begin(), keys.end(),
                                         key{list[repeat].animation().get(), list[repeat].instance_index, 0});
        const std::size_t first = it->position;
        return {errc::invalid_argument, who + "entry " + std::to_string(repeat) + " repeats animation '" +
                                            list[repeat].animation()->name() + "' instance index " +
                                            std::to_string(list[repeat].instance_index) + " of entry " +
                                            std::to_string(first)};
    }
    return {};
}

/// Advances one entry by `elapsed` as update(elapsed) advances an instance: time, weight ramp
/// and auto fade-out. Returns false when that step would remove it. Fires no triggers: the
/// sender reported its own. elapsed == 0 leaves the entry exactly as it is.
template <class Policies, class Parameters>
bool advance_entry(Parameters& p, float elapsed, float zero_weight) {
    if (elapsed == 0.0f) return true;
    return !step_instance<Policies>(p, elapsed, zero_weight).remove;
}

/// Builds the merged instance list in `out` from the validated `list` and the running
/// `instances` (whose matched and kept elements are moved from). `remove_delayed` is the
/// controller's fade-out rule. Returns the positions in `out` of new entries whose identity an
/// untouched instance (outside the affected layers) already uses: they need a free index.
template <class Policies, class Instance, class Parameters, class RemoveDelayed>
std::vector<std::size_t> merge_replacement(std::vector<Instance>& instances, std::vector<Instance>& out,
                                           std::span<const Parameters> list, float elapsed, float fade,
                                           const affected_layers& layers, float zero_weight,
                                           RemoveDelayed remove_delayed) {
    using key = instance_key<typename Parameters::animation_type>;
    constexpr std::size_t none = static_cast<std::size_t>(-1);

    std::vector<Parameters> entries(list.begin(), list.end());
    std::vector<bool> survives(entries.size());
    for (std::size_t i = 0; i < entries.size(); ++i)
        survives[i] = advance_entry<Policies>(entries[i], elapsed, zero_weight);

    std::vector<key> running;
    running.reserve(instances.size());
    for (std::size_t i = 0; i < instances.size(); ++i)
        running.push_back({instances[i].params.animation().get(), instances[i].params.instance_index, i});
    std::sort(running.begin(), running.end());

    // For each entry: the running instance it continues, or none.
    std::vector<std::size_t> match(entries.size(), none);
    std::vector<bool> matched(instances.size(), false);
    std::vector<bool> collides(entries.size(), false);
    for (std::size_t i = 0; i < entries.size(); ++i) {
        if (!survives[i]) continue;
        const key wanted{entries[i].animation().get(), entries[i].instance_index, 0};
        const auto it = std::lower_bound(running.begin(), running.end(), wanted);
        if (it == running.end() || !it->same_instance(wanted)) continue;
        if (layers.contains(instances[it->position].params.layer)) {
            match[i] = it->position;
            matched[it->position] = true;
        } else {
            collides[i] = true;
        }
    }

    out.clear();
    out.reserve(instances.size() + entries.size());
    // Unmatched running instances first, in their order: untouched outside the affected
    // layers, faded out inside them (removed at once without a fade).
    for (std::size_t i = 0; i < instances.size(); ++i) {
        if (matched[i]) continue;
        if (layers.contains(instances[i].params.layer)) {
            if (fade == 0.0f) continue;
            remove_delayed(instances[i].params, fade);
        }
        out.push_back(std::move(instances[i]));
    }
    std::vector<std::size_t> needs_index;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        if (!survives[i]) continue;
        Parameters& p = entries[i];
        if (match[i] != none) {
            Instance& old = instances[match[i]];
            if (fade > 0.0f) {
                // Continue from the weight on screen; a new target is reached no sooner than
                // `fade`. An unchanged target keeps the running ramp: the caught-up entry's
                // delay has already run down by `elapsed`, so taking it would make the weight
                // jump (docs/controller.md, "Replication", step 3).
                p.weight = old.params.weight;
                p.target_weight_delay = p.target_weight != old.params.target_weight
                                            ? std::max(p.target_weight_delay, fade)
                                            : old.params.target_weight_delay;
            }
            // A mask, or a layer (its layer mask) changes what the tracks weigh (docs/masks.md).
            const bool rebind = p.start_bone != old.params.start_bone || p.blend_mode != old.params.blend_mode ||
                                p.mask != old.params.mask || p.layer != old.params.layer;
            old.params = std::move(p);
            old.refresh_sync_key();
            if (rebind) old.bound = false;
            out.push_back(std::move(old));
        } else {
            if (fade > 0.0f) {
                p.weight = 0.0f;
                p.target_weight_delay = fade;
            }
            if (collides[i]) needs_index.push_back(out.size());
            out.emplace_back(std::move(p));
        }
    }
    return needs_index;
}

}  // namespace anim::detail
