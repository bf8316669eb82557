// SPDX-License-Identifier: MIT
#pragma once
// Updates many controllers through an executor, e.g. a thread pool (docs/design.md,
// "Updating many controllers"), optionally evaluating each one's bones in the same job so
// that a character is one job and its data stays in one core's cache.
//
// Concurrent updates are safe only for controllers that animate disjoint parts of the scene
// and while nothing else changes the scene's structure or the animations they play; the rule
// is spelled out in the docs. Failures are counted, the others still update.

#include <anim/executors/evaluate_bones.hpp>
#include <anim/executors/serial_executor.hpp>
#include <anim/executors/update_report.hpp>
#include <anim/core/prefetch.hpp>

#include <cstddef>
#include <iterator>
#include <type_traits>

namespace anim {

namespace detail {
/// Whether update_and_evaluate_bones has to call evaluate_bones() itself: not for controllers
/// whose update() already evaluates the bones (their policies do not defer it).
template <class Controller>
constexpr bool evaluates_bones_separately() {
    if constexpr (requires { Controller::policies::defer_bone_evaluation; })
        return Controller::policies::defer_bone_evaluation;
    else
        return true;
}

template <bool WithBones, class Range, class Executor>
update_report update_each(Range& controllers, float dt, Executor& executor) {
    const auto first = std::begin(controllers);
    const auto count = static_cast<std::size_t>(std::size(controllers));
    update_collector failures;
    executor.run(count, [&](std::size_t i) {
        // The next controller's own lines are asked for now, to be in the cache when its job
        // starts (core/prefetch.hpp; only its address is computed, nothing of it is read).
        if (i + 1 < count) prefetch_object(deref(first[static_cast<std::ptrdiff_t>(i + 1)]));
        auto& controller = deref(first[static_cast<std::ptrdiff_t>(i)]);
        if (status s = controller.update(dt); !s) failures.record(i, std::move(s));
        if constexpr (WithBones && evaluates_bones_separately<std::remove_cvref_t<decltype(controller)>>())
            controller.evaluate_bones();
    });
    return failures.report();
}
}  // namespace detail

/// Calls update(dt) once on every controller of `controllers` (a random-access range of
/// controllers, or of pointers or smart pointers to them), through `executor`. A controller
/// whose update() fails changes as that call documents (usually not at all) and the others
/// still update; the report counts the failures and holds the error of the first failing
/// position.
template <class Range, class Executor = serial_executor>
requires bone_executor<std::remove_cvref_t<Executor>> update_report update_controllers(Range& controllers, float dt,
                                                                                       Executor&& executor = {}) {
    return detail::update_each<false>(controllers, dt, executor);
}

/// update(dt) and then evaluate_bones() for each controller in one job: the same poses as
/// update_controllers followed by evaluate_bones (bones are evaluated also when update()
/// failed, as evaluate_bones would), with one pass over the range instead of two.
template <class Range, class Executor = serial_executor>
requires bone_executor<std::remove_cvref_t<Executor>> update_report
update_and_evaluate_bones(Range& controllers, float dt, Executor&& executor = {}) {
    return detail::update_each<true>(controllers, dt, executor);
}

}  // namespace anim
