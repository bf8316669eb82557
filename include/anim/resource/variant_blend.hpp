// SPDX-License-Identifier: MIT
#pragma once
// Blending one sampled variant-track value into the slot of its target: the step every
// variant track takes per frame, written once for one value type. Variant tracks call it
// through their per-type operations (resource/variant_track.hpp), so a unit compiles it only
// for the value types whose tracks it creates (docs/benchmarks.md, "Compile time").

#include <anim/policies/blending.hpp>
#include <anim/policies/channel_tag.hpp>
#include <anim/resource/value_traits.hpp>

#include <type_traits>
#include <variant>

namespace anim::detail {

/// One variant target's value being accumulated this pass.
template <class Value>
struct variant_slot {
    Value value;
    Value scratch;  ///< the sampled value; kept across frames so strings keep their storage
    /// value_traits<T>::finite for the type `value` holds, set by the track that wrote it.
    bool (*finite)(const Value&) = nullptr;
    bool written = false;
    bool reported = false;  ///< a non-finite result was reported already
};

/// value_traits<T>::finite of a variant that holds a T.
template <class T, class Value>
bool variant_value_finite(const Value& v) {
    return value_traits<T>::finite(*std::get_if<T>(&v));
}

/// The blending policies whose variant blending the tracks' per-type operations carry
/// (index into them); -1 for any other policy, which the controller dispatches itself.
template <class Blending>
inline constexpr int builtin_blending_index = -1;
template <>
inline constexpr int builtin_blending_index<default_blending> = 0;
template <>
inline constexpr int builtin_blending_index<exact_rotation_blending> = 1;
inline constexpr int builtin_blending_count = 2;

/// Blends `sampled` into the slot: the pass's first writer (or a writer of another type)
/// copies, later ones blend with the policy's lerp; additive tracks add sample - reference
/// to what an earlier track wrote. `reference` is the track's first key (unused for bool).
template <class Blending, class T, class Value>
void blend_variant_value(variant_slot<Value>& t, const T& sampled, const T* reference, float weight, bool additive,
                         bool step) {
    T* value = std::get_if<T>(&t.value);
    if (additive) {
        if (t.written && value) {
            if constexpr (std::is_same_v<T, bool>)
                (void)reference;  // bool has no difference to add
            else
                Blending::add(*value, sampled, *reference, weight, variant_tag{});
        }
    } else if (!t.written || !value) {
        if (value)
            *value = sampled;
        else
            t.value.template emplace<T>(sampled);
        t.finite = &variant_value_finite<T, Value>;
        t.written = true;
    } else {
        Blending::lerp(*value, sampled, weight, step, variant_tag{});
    }
}

}  // namespace anim::detail
