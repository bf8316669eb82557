// SPDX-License-Identifier: MIT
#pragma once
// The key search shared by all track kinds: which two keys surround a sample time, with a
// per-instance hint that makes forward playback O(1). Looping rules in docs/resource.md.

#include <anim/core/config.hpp>

#include <algorithm>
#include <cstdint>
#include <span>

namespace anim {

/// Per-instance cache of the last key found on a track: makes forward playback O(1).
struct frame_hint {
    std::uint32_t index = 0;
};

/// The two keys around a sample time and how far between them the time lies.
struct key_segment {
    std::uint32_t first = 0;
    std::uint32_t second = 0;
    float factor = 0.0f;    ///< 0 at `first`, 1 at `second`
    float duration = 0.0f;  ///< seconds between the keys (through `length` for the wrap segment)
    bool wraps = false;     ///< the looped segment from the last key to the first
};

namespace detail {

/// Index of the last key whose time is <= t, or npos when t precedes every key. Uses and
/// updates the hint: forward steps and small backward steps cost O(1), jumps O(log n).
inline std::size_t find_key(std::span<const float> times, float t, frame_hint& hint) noexcept {
    const std::size_t n = times.size();
    if (n == 0 || t < times[0]) {
        hint.index = 0;
        return npos;
    }
    std::size_t k = std::min<std::size_t>(hint.index, n - 1);
    if (times[k] <= t) {
        // Forward playback advances by at most a couple of keys per frame.
        for (int step = 0; step < 2; ++step) {
            if (k + 1 < n && times[k + 1] <= t)
                ++k;
            else {
                hint.index = static_cast<std::uint32_t>(k);
                return k;
            }
        }
        if (k + 1 < n && times[k + 1] <= t)
            k = static_cast<std::size_t>(
                    std::upper_bound(times.begin() + static_cast<std::ptrdiff_t>(k), times.end(), t) - times.begin()) -
                1;
    } else if (k > 0 && times[k - 1] <= t) {
        --k;
    } else {
        k = static_cast<std::size_t>(
                std::upper_bound(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(k), t) - times.begin()) -
            1;
    }
    hint.index = static_cast<std::uint32_t>(k);
    return k;
}

}  // namespace detail

/// Finds the segment to interpolate at time t (clamped to [0, length]). Looped tracks wrap
/// from the last key through `length` to the first key; non-looped tracks hold the end keys.
inline key_segment find_segment(std::span<const float> times, float t, float length, bool looped,
                                frame_hint& hint) noexcept {
    key_segment seg;
    const std::size_t n = times.size();
    if (n <= 1) return seg;
    // Written so that NaN lands on 0 (std::clamp would pass it through into the factor).
    t = t > 0.0f ? std::min(t, length) : 0.0f;
    const std::size_t last = n - 1;
    const std::size_t k = detail::find_key(times, t, hint);

    auto wrap_segment = [&](float elapsed) {
        const float duration = (length - times[last]) + times[0];
        seg.first = static_cast<std::uint32_t>(last);
        if (!(duration > 0.0f)) {
            seg.second = seg.first;
            return;
        }
        seg.second = 0;
        seg.duration = duration;
        seg.wraps = true;
        seg.factor = std::clamp(elapsed / duration, 0.0f, 1.0f);
    };

    if (k == npos) {  // before the first key
        if (looped) wrap_segment(t + (length - times[last]));
        return seg;  // otherwise hold the first key: first = second = 0
    }
    if (k == last) {  // at or after the last key
        if (looped && t > times[last])
            wrap_segment(t - times[last]);
        else
            seg.first = seg.second = static_cast<std::uint32_t>(last);
        return seg;
    }
    seg.first = static_cast<std::uint32_t>(k);
    seg.second = static_cast<std::uint32_t>(k + 1);
    seg.duration = times[k + 1] - times[k];
    seg.factor = seg.duration > 0.0f ? (t - times[k]) / seg.duration : 0.0f;
    return seg;
}

/// The last segment found during one sampling pass (one instance, one time), offered to the
/// next channel: channels and tracks of a clip usually share their key times, and then one
/// search serves them all (docs/benchmarks.md, "Sharing the key search"). Reuse is checked,
/// not assumed: the times must agree at every key the segment depends on.
struct segment_memo {
    const float* times = nullptr;  ///< the array the segment was found on; nullptr: none yet
    std::size_t size = 0;
    float t = 0.0f, length = 0.0f;
    bool looped = false;
    std::uint32_t hint_index = 0;
    key_segment seg;
};

/// find_segment, reusing `memo` when it was found at the same time on an array whose times
/// equal these at the first and last keys and at the segment's keys. Since the times are
/// sorted, those keys alone decide the search (the last key <= t), so the result and the
/// hint are exactly what find_segment would give.
ANIM_INLINE key_segment find_segment(std::span<const float> times, float t, float length, bool looped, frame_hint& hint,
                                     segment_memo& memo) noexcept {
    const std::size_t n = times.size();
    if (memo.times && memo.size == n && memo.t == t && memo.length == length && memo.looped == looped) {
        const float* other = memo.times;
        const float* own = times.data();
        if (own == other ||
            (own[0] == other[0] && own[n - 1] == other[n - 1] && own[memo.seg.first] == other[memo.seg.first] &&
             own[memo.seg.second] == other[memo.seg.second])) {
            hint.index = memo.hint_index;
            return memo.seg;
        }
    }
    const key_segment seg = find_segment(times, t, length, looped, hint);
    if (n > 1) memo = {times.data(), n, t, length, looped, hint.index, seg};
    return seg;
}

}  // namespace anim
