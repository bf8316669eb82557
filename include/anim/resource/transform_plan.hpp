// SPDX-License-Identifier: MIT
#pragma once
// The per-frame digest of an animation's transform tracks, shared by every instance that
// plays it: which tracks the controller may sample directly (every sampled channel linear,
// one set of key times), the arrays and weights they are sampled from, and which tracks have
// the same key times as the one before, so that one key search serves a run of them. Made
// lazily from the tracks and checked against their revisions before use, so a track changed
// while it plays is never read through a stale digest (docs/benchmarks.md, "What changed,
// and why this way"; docs/resource.md, "Revisions").

#include <anim/core/math.hpp>
#include <anim/resource/fast_slerp.hpp>
#include <anim/resource/transform_track.hpp>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <deque>
#include <memory>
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
    /// On the first track of a block (soa_block), the block's index in transform_plan::blocks;
    /// no_block on every other track.
    std::uint32_t block = no_block;
    static constexpr std::uint32_t no_block = 0xFFFFFFFFu;

    bool current(const transform_track& t) const noexcept { return track == &t && revision == t.revision(); }
};

/// One row of a block's keys: one float of each of four tracks (a lane per track).
struct alignas(16) soa_row {
    float lane[4];
};

/// Up to four consecutive direct tracks of one run (equal key times), sampled and blended
/// four at once (docs/benchmarks.md, "What changed, and why this way"). Their keys are the
/// plan's own copy, transposed: key k is the ten rows keys + 10 k .. keys + 10 k + 9, row r
/// holding float r of anim::transform (position, rotation in glm::quat's memory order,
/// scale) of each lane. Lanes past `lanes`, and channels a lane does not sample, hold the
/// identity and weight 0.
struct soa_block {
    std::uint32_t first_track = 0;  ///< index in transform_plan::tracks of lane 0
    std::uint32_t lanes = 0;        ///< 1 to 4
    std::uint32_t times_group = 0;  ///< the run's times_group
    std::uint32_t key_count = 0;
    std::size_t times = 0;  ///< offset of the run's key times in transform_plan::block_times
    std::size_t keys = 0;   ///< offset of key 0's first row in transform_plan::block_keys
    /// Channel weights per lane (position, rotation, scale); 0 where the channel is not sampled.
    soa_row weights[3] = {};
};

struct transform_plan {
    std::vector<planned_track> tracks;
    std::vector<soa_block> blocks;
    std::vector<float> block_times;   ///< a copy of each run's key times
    std::vector<soa_row> block_keys;  ///< the blocks' transposed keys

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
#if ANIM_FAST_SLERP_SSE
        make_blocks();  // only the SSE2 path samples blocks
#endif
    }

    /// Cuts every run of direct tracks into blocks of four and copies their keys. The copy
    /// doubles the key memory of direct tracks; it is what lets one plan serve any number of
    /// instances from contiguous rows (docs/resource.md, "Revisions and the sampling plan").
    void make_blocks() {
        std::size_t rows = 0, times_total = 0;
        for (std::size_t i = 0; i < tracks.size(); ++i)
            if (tracks[i].direct) {
                if (tracks[i].times_group == i) times_total += tracks[i].key_count;
                const std::size_t in_run = i - tracks[i].times_group;
                if (in_run % 4 == 0) rows += std::size_t{10} * tracks[i].key_count;
            }
        block_keys.reserve(rows);
        block_times.reserve(times_total);
        for (std::size_t i = 0; i < tracks.size();) {
            if (!tracks[i].direct) {
                ++i;
                continue;
            }
            const std::uint32_t group = tracks[i].times_group;
            const std::size_t times_at = block_times.size();
            block_times.insert(block_times.end(), tracks[i].times, tracks[i].times + tracks[i].key_count);
            for (; i < tracks.size() && tracks[i].direct && tracks[i].times_group == group;) {
                soa_block b;
                b.first_track = static_cast<std::uint32_t>(i);
                b.times_group = group;
                b.key_count = tracks[i].key_count;
                b.times = times_at;
                b.keys = block_keys.size();
                while (b.lanes < 4 && i + b.lanes < tracks.size() && tracks[i + b.lanes].direct &&
                       tracks[i + b.lanes].times_group == group)
                    ++b.lanes;
                const transform identity;
                block_keys.resize(block_keys.size() + std::size_t{10} * b.key_count);
                for (std::uint32_t lane = 0; lane < b.lanes; ++lane) {
                    const planned_track& p = tracks[i + lane];
                    b.weights[0].lane[lane] = p.positions ? p.position_weight : 0.0f;
                    b.weights[1].lane[lane] = p.rotations ? p.rotation_weight : 0.0f;
                    b.weights[2].lane[lane] = p.scales ? p.scale_weight : 0.0f;
                }
                for (std::uint32_t k = 0; k < b.key_count; ++k) {
                    soa_row* key = block_keys.data() + b.keys + std::size_t{10} * k;
                    for (std::uint32_t lane = 0; lane < 4; ++lane) {
                        transform value = identity;
                        if (lane < b.lanes) {
                            const planned_track& p = tracks[i + lane];
                            if (p.positions) value.position = p.positions[k];
                            if (p.rotations) value.rotation = p.rotations[k];
                            if (p.scales) value.scale = p.scales[k];
                        }
                        float f[10];
                        static_assert(sizeof(transform) == sizeof f);
                        std::memcpy(f, &value, sizeof f);
                        for (int r = 0; r < 10; ++r) key[r].lane[lane] = f[r];
                    }
                }
                tracks[i].block = static_cast<std::uint32_t>(blocks.size());
                blocks.push_back(b);
                i += b.lanes;
            }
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
/// The lock is an atomic flag that waits (C++20 atomic wait) rather than a std::mutex: it is
/// taken at bind time only, and <mutex> would add about 1,800 lines to every unit that
/// includes the library (docs/benchmarks.md, "Compile time (2026-12-25)").
class transform_plan_cache {
public:
    transform_plan_cache() = default;
    transform_plan_cache(const transform_plan_cache&) noexcept {}
    transform_plan_cache& operator=(const transform_plan_cache&) noexcept {
        const lock_guard lock(busy_);
        plan_.reset();
        return *this;
    }

    std::shared_ptr<const transform_plan> get(const std::deque<transform_track>& tracks) const {
        const lock_guard lock(busy_);
        if (!plan_ || !plan_->current(tracks)) plan_ = std::make_shared<const transform_plan>(tracks);
        return plan_;
    }

private:
    /// Holds `flag` while alive; a thread that finds it held sleeps until it is released.
    /// Unlocked also when the plan's construction throws.
    class lock_guard {
    public:
        explicit lock_guard(std::atomic_flag& flag) noexcept : flag_(flag) {
            while (flag_.test_and_set(std::memory_order_acquire)) flag_.wait(true, std::memory_order_relaxed);
        }
        lock_guard(const lock_guard&) = delete;
        lock_guard& operator=(const lock_guard&) = delete;
        ~lock_guard() {
            flag_.clear(std::memory_order_release);
            flag_.notify_one();
        }

    private:
        std::atomic_flag& flag_;
    };

    mutable std::atomic_flag busy_;  // clear: C++20 value-initialises it
    mutable std::shared_ptr<const transform_plan> plan_;
};

}  // namespace anim::detail
