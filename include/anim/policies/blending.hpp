#pragma once
// Blending policy: how a sampled value combines with what earlier instances wrote (SPEC §5).
// The default defers to value_traits<T>, the customisation point for user types.

#include <anim/resource/value_traits.hpp>

namespace anim {

struct default_blending {
    /// Lerp blend of a later instance. Values that cannot interpolate are replaced whenever the
    /// weight is positive, like step tracks.
    template <class T>
    static void lerp(T& current, const T& sample, float weight, bool step) {
        if (weight >= 1.0f || step || !value_traits<T>::interpolable) current = sample;
        else current = value_traits<T>::lerp(current, sample, weight);
    }

    /// Additive blend: current + (sample - reference) * weight. Types without a meaningful
    /// addition (bool, string) are left unchanged.
    template <class T>
    static void add(T& current, const T& sample, const T& reference, float weight) {
        if constexpr (value_traits<T>::additive) current = value_traits<T>::add_difference(current, sample, reference, weight);
    }
};

}  // namespace anim
