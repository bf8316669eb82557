// SPDX-License-Identifier: MIT
#pragma once
// Trigger points: payloads attached to times that fire when playback crosses them.

#include <algorithm>
#include <span>
#include <vector>

namespace anim {

template <class Payload>
struct trigger {
    float time = 0.0f;
    Payload payload{};
};

namespace detail {

/// Calls f(trigger) for every trigger whose time lies in the interval travelled from `from`
/// to `to` (from excluded, to included). `wrapped` means the step crossed the loop seam
/// (moving forward past `max` back to `min`, or backward past `min` to `max`); a step of a
/// whole cycle or more (`full_cycle`) crosses every trigger, each reported once.
template <class Payload, class F>
void for_each_crossed(std::span<const trigger<Payload>> triggers, float from, float to, bool forward, bool wrapped,
                      bool full_cycle, float min, float max, F&& f) {
    auto in_open_closed = [](float t, float lo, float hi) { return t > lo && t <= hi; };
    auto in_closed_open = [](float t, float lo, float hi) { return t >= lo && t < hi; };
    for (const auto& tr : triggers) {
        const float t = tr.time;
        bool hit;
        if (full_cycle) {
            hit = t >= min && t <= max;
        } else if (forward) {
            hit = wrapped ? (in_open_closed(t, from, max) || (t >= min && t <= to)) : in_open_closed(t, from, to);
        } else {
            hit = wrapped ? (in_closed_open(t, min, from) || (t >= to && t <= max)) : in_closed_open(t, to, from);
        }
        if (hit) f(tr);
    }
}

/// A ping-pong step that bounced once (docs/sync.md, "Ping-pong"): from -> `end` in the
/// direction `forward`, then back from `end` to `to`. A trigger passed on both legs is
/// reported once, on the first, so a step still reports each trigger at most once.
template <class Payload, class F>
void for_each_crossed_bounce(std::span<const trigger<Payload>> triggers, float from, float end, float to, bool forward,
                             F&& f) {
    for (const auto& tr : triggers) {
        const float t = tr.time;
        const bool first = forward ? (t > from && t <= end) : (t >= end && t < from);
        const bool second = forward ? (t >= to && t < end) : (t > end && t <= to);
        if (first || second) f(tr);
    }
}

}  // namespace detail

}  // namespace anim
