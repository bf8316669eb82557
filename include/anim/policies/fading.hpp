// SPDX-License-Identifier: MIT
#pragma once
// Fading policy: the weight ramp (docs/controller_api.md, "One update", steps 2 and 3).

#include <algorithm>

namespace anim {

struct linear_fading {
    /// Moves weight toward target so that it arrives exactly when the delay runs out:
    /// lerp by dt / delay each step gives a linear ramp.
    template <class Params>
    static void update_weight(Params& p, float dt) {
        if (p.target_weight_delay <= 0.0f) {
            p.weight = p.target_weight;
            return;
        }
        const double f = std::min(1.0, static_cast<double>(dt) / static_cast<double>(p.target_weight_delay));
        // In double: target - weight overflows float for weights near +-3e38; the result lies
        // between weight and target, so it is a finite float again.
        const double w = static_cast<double>(p.weight);
        p.weight = static_cast<float>(std::clamp(w + (static_cast<double>(p.target_weight) - w) * f,
                                                 std::min(w, static_cast<double>(p.target_weight)),
                                                 std::max(w, static_cast<double>(p.target_weight))));
        p.target_weight_delay = std::max(0.0f, p.target_weight_delay - dt);
    }

    /// Called when a non-looped instance completes with auto fade-out set: the fade starts at
    /// the moment of completion, so the overtime is already part of it.
    template <class Params>
    static void begin_auto_fade_out(Params& p, float overtime) {
        if (!(p.auto_fade_out_time > 0.0f) || p.target_weight == 0.0f) return;
        p.target_weight = 0.0f;
        p.target_weight_delay = std::max(0.0f, p.auto_fade_out_time - overtime);
        p.remove_on_zero_weight = true;
        p.weight = p.weight * (1.0f - std::min(1.0f, overtime / p.auto_fade_out_time));
    }
};

}  // namespace anim
