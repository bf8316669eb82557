// SPDX-License-Identifier: MIT
#pragma once
// Concepts for the controller's policy bundle and each policy in it (docs/design.md,
// "Policies"). The controller checks its bundle where it is declared, so a policy with a
// wrong signature fails with one message naming the missing member, not deep inside the
// blending code.

#include <anim/core/math.hpp>
#include <anim/core/type_list.hpp>
#include <anim/policies/channel_tag.hpp>
#include <anim/policies/scheduling.hpp>

#include <concepts>
#include <cstddef>
#include <vector>

namespace anim {

/// Time stepping: `static time_step advance(Params&, float dt)` and
/// `static void order(std::vector<std::size_t>& order, LayerOf layer_of)` (stable by layer).
template <class P, class Params>
concept scheduling_policy = requires(Params& p, float dt, std::vector<std::size_t>& order,
                                     unsigned (*layer_of)(std::size_t)) {
    { P::advance(p, dt) } -> std::same_as<time_step>;
    P::order(order, layer_of);
};

/// The weight ramp: `static void update_weight(Params&, float dt)` and
/// `static void begin_auto_fade_out(Params&, float overtime)`.
template <class P, class Params>
concept fading_policy = requires(Params& p, float dt) {
    P::update_weight(p, dt);
    P::begin_auto_fade_out(p, dt);
};

/// Blending of one value type T on one channel (its tag, channel_tag.hpp):
/// `static void lerp(T& current, const T& sample, float weight, bool step, Channel)` and
/// `static void add(T& current, const T& sample, const T& reference, float weight, Channel)`.
template <class P, class T, class Channel = variant_tag>
concept blends = requires(T& current, const T& value, float weight, bool step) {
    P::lerp(current, value, weight, step, Channel{});
    P::add(current, value, value, weight, Channel{});
};

namespace detail {
template <class P, class List>
struct blends_all;
template <class P, class... Ts>
struct blends_all<P, type_list<Ts...>> {
    static constexpr bool value = (blends<P, Ts> && ...);
};
}  // namespace detail

/// Blending of every value type of variant tracks (ValueTypes, variant_tag) and of the
/// transform channels (glm::vec3 with position_tag and scale_tag, glm::quat with rotation_tag).
template <class P, class ValueTypes>
concept blending_policy = blends<P, glm::vec3, position_tag> && blends<P, glm::vec3, scale_tag> &&
    blends<P, glm::quat, rotation_tag> && detail::blends_all<P, ValueTypes>::value;

/// A complete bundle: member types `scheduling`, `fading`, `blending` and a
/// `static constexpr bool defer_bone_evaluation`.
template <class P, class Params, class ValueTypes>
concept controller_policies = requires {
    typename P::scheduling;
    typename P::fading;
    typename P::blending;
    { P::defer_bone_evaluation } -> std::convertible_to<bool>;
}
&&scheduling_policy<typename P::scheduling, Params>&& fading_policy<typename P::fading, Params>&&
    blending_policy<typename P::blending, ValueTypes>;

namespace detail {
template <class>
inline constexpr bool dependent_false = false;

/// One static_assert per requirement, each saying what is missing; `if constexpr` stops at
/// the first failure so a missing member type does not cascade into further errors.
template <class P, class Params, class ValueTypes>
constexpr bool check_policies() {
    if constexpr (!requires { typename P::scheduling; }) {
        static_assert(dependent_false<P>, "anim: the policy bundle has no member type 'scheduling'");
    } else if constexpr (!requires { typename P::fading; }) {
        static_assert(dependent_false<P>, "anim: the policy bundle has no member type 'fading'");
    } else if constexpr (!requires { typename P::blending; }) {
        static_assert(dependent_false<P>, "anim: the policy bundle has no member type 'blending'");
    } else if constexpr (!requires {
                             { P::defer_bone_evaluation } -> std::convertible_to<bool>;
                         }) {
        static_assert(dependent_false<P>,
                      "anim: the policy bundle has no 'static constexpr bool defer_bone_evaluation'");
    } else if constexpr (!requires(Params & p, float dt) {
                             { P::scheduling::advance(p, dt) } -> std::same_as<time_step>;
                         }) {
        static_assert(dependent_false<P>,
                      "anim: scheduling policy needs 'static time_step advance(Params&, float dt)'");
    } else if constexpr (!requires(std::vector<std::size_t> & order, unsigned (*layer_of)(std::size_t)) {
                             P::scheduling::order(order, layer_of);
                         }) {
        static_assert(dependent_false<P>,
                      "anim: scheduling policy needs 'static void order(std::vector<std::size_t>&, LayerOf)'");
    } else if constexpr (!requires(Params & p, float dt) { P::fading::update_weight(p, dt); }) {
        static_assert(dependent_false<P>, "anim: fading policy needs 'static void update_weight(Params&, float dt)'");
    } else if constexpr (!requires(Params & p, float t) { P::fading::begin_auto_fade_out(p, t); }) {
        static_assert(dependent_false<P>,
                      "anim: fading policy needs 'static void begin_auto_fade_out(Params&, float overtime)'");
    } else if constexpr (
        !requires(glm::vec3 & c, const glm::vec3& v, float w, bool s) {
            P::blending::lerp(c, v, w, s, position_tag{});
            P::blending::lerp(c, v, w, s, scale_tag{});
        } ||
        !requires(glm::quat & c, const glm::quat& v, float w, bool s) {
            P::blending::lerp(c, v, w, s, rotation_tag{});
        }) {
        static_assert(dependent_false<P>,
                      "anim: blending policy needs 'static void lerp(T& current, const T& "
                      "sample, float weight, bool step, Channel)' for glm::vec3 with "
                      "position_tag and scale_tag and glm::quat with rotation_tag");
    } else if constexpr (
        !requires(glm::vec3 & c, const glm::vec3& v, float w) {
            P::blending::add(c, v, v, w, position_tag{});
            P::blending::add(c, v, v, w, scale_tag{});
        } ||
        !requires(glm::quat & c, const glm::quat& v, float w) { P::blending::add(c, v, v, w, rotation_tag{}); }) {
        static_assert(dependent_false<P>,
                      "anim: blending policy needs 'static void add(T& current, const T& "
                      "sample, const T& reference, float weight, Channel)' for glm::vec3 with "
                      "position_tag and scale_tag and glm::quat with rotation_tag");
    } else if constexpr (!detail::blends_all<typename P::blending, ValueTypes>::value) {
        static_assert(dependent_false<P>,
                      "anim: blending policy needs lerp(T&, const T&, float, bool, variant_tag) "
                      "and add(T&, const T&, const T&, float, variant_tag) for every type of "
                      "the value type list");
    }
    return true;
}
}  // namespace detail

}  // namespace anim
