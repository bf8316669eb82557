#pragma once
// The per-frame digest of an animation's transform tracks, shared by every instance that
// plays it: which tracks the controller may sample directly (every sampled channel linear,
// one set of key times), the arrays and weights they are sampled from, and which tracks have
// the same key times as the one before, so that one key search serves a run of them. Made
// lazily from the tracks and checked against their revisions before use, so a track changed
// while it plays is never read through a stale digest (docs/benchmarks.md, "What changed,
// and why this way"; docs/resource.md, "Revisions").

#include <anim/core/math.hpp>
#include <anim/resource/transform_track.hpp>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

namespace anim::detail {

/// One track as the plan sees it, valid while the track's revision equals `revision`.
struct planned_track {
    const transform_track* track = nullptr;
    std::uint64_t revision = 0;
    /// True when the plan's loop may sample the track: all sampled channels linear (fast_slerp
    /// for rotations) on one set of key times. Otherwise the track samples itself.
    bool direct = false;
    /// Index of the first track of the run of consecutive direct tracks with the same key
    /// times as this one (its own index when it starts the run): one search per run.
    std::uint32_t times_group = 0;
    const float* times = nullptr;
    std::uint32_t key_count = 0;
    /// Values of the sampled channels; nullptr for a channel that is not sampled (unkeyed,
    /// not applied or of weight 0).
    const glm::vec3* positions = nullptr;
    const glm::quat* rotations = nullptr;
    const glm::vec3* scales = nullptr;
    float position_weight = 0.0f, rotation_weight = 0.0f, scale_weight = 0.0f;

    bool current(const transform_track& t) const noexcept { return track == &t && revision == t.revision(); }
};

struct transform_plan {
    std::vector<planned_track> tracks;

    static planned_track plan_one(const transform_track& t) {
        planned_track p;
        p.track = &t;
        p.revision = t.revision();
        const channel keyed = t.keyed_channels();
        if (keyed == channel::none || !t.keyed_channels_share_times()) return p;
        for (const channel c : {channel::position, channel::rotation, channel::scale})
            if (has_channel(keyed, c) && t.mode(c) != interpolation::linear) return p;
        p.direct = true;
        // Every keyed channel has the same times; the first one's serve all.
        const channel first = has_channel(keyed, channel::position)   ? channel::position
                              : has_channel(keyed, channel::rotation) ? channel::rotation
                                                                      : channel::scale;
        const auto times = t.times(first);
        p.times = times.data();
        p.key_count = static_cast<std::uint32_t>(times.size());
        if (has_channel(keyed, channel::position) && t.weight(channel::position) > 0.0f) {
            p.positions = t.positions().data();
            p.position_weight = t.weight(channel::position);
        }
        if (has_channel(keyed, channel::rotation) && t.weight(channel::rotation) > 0.0f) {
            p.rotations = t.rotations().data();
            p.rotation_weight = t.weight(channel::rotation);
        }
        if (has_channel(keyed, channel::scale) && t.weight(channel::scale) > 0.0f) {
            p.scales = t.scales().data();
            p.scale_weight = t.weight(channel::scale);
        }
        return p;
    }

    explicit transform_plan(const std::deque<transform_track>& all) {
        tracks.reserve(all.size());
        for (const auto& t : all) {
            planned_track p = plan_one(t);
            p.times_group = static_cast<std::uint32_t>(tracks.size());
            if (p.direct && !tracks.empty()) {
                const planned_track& before = tracks.back();
                if (before.direct && before.key_count == p.key_count &&
                    (before.times == p.times || std::equal(p.times, p.times + p.key_count, before.times)))
                    p.times_group = before.times_group;
            }
            tracks.push_back(p);
        }
    }

    /// Whether the plan still describes `all` exactly.
    bool current(const std::deque<transform_track>& all) const noexcept {
        if (all.size() != tracks.size()) return false;
        const planned_track* p = tracks.data();
        for (const auto& t : all)
            if (!(p++)->current(t)) return false;
        return true;
    }
};

/// An animation's plan, made on first request and again after a track changed. Requests from
/// several threads (controllers updating in parallel) are serialised; a plan handed out stays
/// alive while an instance holds it. Copies of the cache start empty.
class transform_plan_cache {
public:
    transform_plan_cache() = default;
    transform_plan_cache(const transform_plan_cache&) noexcept {}
    transform_plan_cache& operator=(const transform_plan_cache&) noexcept {
        const std::lock_guard<std::mutex> lock(mutex_);
        plan_.reset();
        return *this;
    }

    std::shared_ptr<const transform_plan> get(const std::deque<transform_track>& tracks) const {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (!plan_ || !plan_->current(tracks)) plan_ = std::make_shared<const transform_plan>(tracks);
        return plan_;
    }

private:
    mutable std::mutex mutex_;
    mutable std::shared_ptr<const transform_plan> plan_;
};

}  // namespace anim::detail
