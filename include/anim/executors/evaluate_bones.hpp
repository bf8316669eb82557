// SPDX-License-Identifier: MIT
#pragma once
// Evaluates the bone tracks of many controllers through an executor, e.g. a thread pool.
//
// An executor is any object with `run(count, job)` that calls job(i) exactly once for every
// i in [0, count) and returns when all calls have finished; the calls may run concurrently.
// Each controller's evaluate_bones() reads only its own instances and writes only its own
// skeleton, so the result is identical to serial evaluation whatever the schedule.

#include <anim/executors/serial_executor.hpp>

#include <cstddef>
#include <iterator>
#include <memory>
#include <type_traits>

namespace anim {

namespace detail {
/// The kind of job evaluate_bones hands out: a lambda with captures, not a function pointer,
/// so an executor whose run() takes only `void (*)(std::size_t)` is rejected here.
struct capturing_bone_job {
    void* state;
    void operator()(std::size_t) const noexcept {}
};
}  // namespace detail

/// An executor: `run(count, job)` calls job(i) once for each i in [0, count) and returns when
/// all calls are done (docs/design.md, "Bone evaluation"). The job is a callable with state.
template <class E>
concept bone_executor = requires(E& e, const detail::capturing_bone_job& job) {
    e.run(std::size_t{}, job);
};

namespace detail {
template <class T>
decltype(auto) deref(T& v) {
    if constexpr (std::is_pointer_v<std::remove_cvref_t<T>> || requires {
                      v.get();
                      *v;
                  })
        return *v;
    else
        return (v);
}
}  // namespace detail

/// `controllers`: a random-access range of controllers, pointers or smart pointers to them
/// (typically of controllers whose policies set defer_bone_evaluation).
template <class Range, class Executor = serial_executor>
requires bone_executor<std::remove_cvref_t<Executor>>
void evaluate_bones(Range& controllers, Executor&& executor = {}) {
    const auto first = std::begin(controllers);
    const auto count = static_cast<std::size_t>(std::size(controllers));
    executor.run(count, [&](std::size_t i) { detail::deref(first[static_cast<std::ptrdiff_t>(i)]).evaluate_bones(); });
}

}  // namespace anim
