// SPDX-License-Identifier: MIT
#pragma once
// Blending policy: how a sampled value combines with what earlier instances wrote (docs/controller.md, "Applying to the scene").
// The default defers to value_traits<T>, the customisation point for user types.

#include <anim/core/config.hpp>
#include <anim/policies/channel_tag.hpp>
#include <anim/resource/value_traits.hpp>

#include <type_traits>

namespace anim {

/// Every function takes the channel's tag (channel_tag.hpp) last; the defaults treat all
/// channels alike.
struct default_blending {
    /// Lerp blend of a later instance. Values that cannot interpolate are replaced whenever the
    /// weight is positive, like step tracks.
    template <class T, class Channel>
    ANIM_INLINE static void lerp(T& current, const T& sample, float weight, bool step, Channel) {
        if (weight >= 1.0f || step || !value_traits<T>::interpolable)
            current = sample;
        else
            current = value_traits<T>::lerp(current, sample, weight);
    }

    /// Additive blend: current + (sample - reference) * weight. Types without a meaningful
    /// addition (bool, string) are left unchanged.
    template <class T, class Channel>
    static void add(T& current, const T& sample, const T& reference, float weight, Channel) {
        if constexpr (value_traits<T>::additive)
            current = value_traits<T>::add_difference(current, sample, reference, weight);
    }
};

/// default_blending with exact slerp for rotations (the default uses fast_slerp, see
/// docs/resource.md): `struct my_policies : anim::default_policies { using blending =
/// anim::exact_rotation_blending; };`
struct exact_rotation_blending : default_blending {
    template <class T, class Channel>
    static void lerp(T& current, const T& sample, float weight, bool step, Channel c) {
        if constexpr (std::is_same_v<T, glm::quat>) {
            if (weight >= 1.0f || step)
                current = sample;
            else
                current = value_traits<glm::quat>::exact_lerp(current, sample, weight);
        } else {
            default_blending::lerp(current, sample, weight, step, c);
        }
    }
    template <class T, class Channel>
    static void add(T& current, const T& sample, const T& reference, float weight, Channel c) {
        if constexpr (std::is_same_v<T, glm::quat>)
            current = value_traits<glm::quat>::exact_add_difference(current, sample, reference, weight);
        else
            default_blending::add(current, sample, reference, weight, c);
    }
};

}  // namespace anim
