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

#include <algorithm>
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

/// How many consecutive controllers one job of update_each takes: a job prefetches its next
/// controllers' state while it updates one, which is safe only for controllers of its own
/// (another job's may be changing them). 16 from 1,024 controllers on, fewer below; below 128
/// one, without prefetching: so few characters' state stays in the cache between frames, and
/// the hints would only add instructions (docs/benchmarks.md, "Crowd (2026-12-25)").
inline std::size_t prefetch_group(std::size_t count) noexcept { return std::clamp<std::size_t>(count / 64, 1, 16); }

template <bool WithBones, class Range, class Executor>
update_report update_each(Range& controllers, float dt, Executor& executor) {
    const auto first = std::begin(controllers);
    const auto count = static_cast<std::size_t>(std::size(controllers));
    const auto at = [first](std::size_t i) -> auto& { return deref(first[static_cast<std::ptrdiff_t>(i)]); };
    const std::size_t group = prefetch_group(count);
    update_collector failures;
    executor.run((count + group - 1) / group, [&](std::size_t g) {
        const std::size_t begin = g * group, end = std::min(count, begin + group);
        for (std::size_t i = begin; i < end; ++i) {
            auto& controller = at(i);
            if constexpr (requires { controller.prefetch_state(); }) {
                // The pipeline: the controller two ahead is asked for by address only (nothing
                // of it is read, so also past the group's end); the next one of this group,
                // whose own lines were asked for a step ago, asks for its instances and bone
                // list; this one, for the blocks its instances point to.
                if (group > 1) {
                    if (i + 2 < count) prefetch_object(at(i + 2));
                    if (i + 1 < end) at(i + 1).prefetch_state();
                    controller.prefetch_instances();
                }
            }
            if (status s = controller.update(dt); !s) failures.record(i, std::move(s));
            if constexpr (WithBones && evaluates_bones_separately<std::remove_cvref_t<decltype(controller)>>())
                controller.evaluate_bones();
        }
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
