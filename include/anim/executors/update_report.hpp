// SPDX-License-Identifier: MIT
#pragma once
// What updating many controllers at once reports (docs/design.md, "Updating many
// controllers"): how many update() calls failed and the error of the failing controller with
// the lowest position in the range, which does not depend on how the jobs were scheduled.

#include <anim/core/config.hpp>
#include <anim/core/status.hpp>

#include <atomic>
#include <cstddef>
#include <utility>

namespace anim {

namespace detail {
struct update_collector;
}

class [[nodiscard]] update_report {
public:
    /// ok() when every controller's update() succeeded.
    bool ok() const noexcept { return failed_ == 0; }
    explicit operator bool() const noexcept { return ok(); }
    /// How many controllers' update() returned an error.
    std::size_t failed() const noexcept { return failed_; }
    /// Position in the range of the failing controller that comes first, npos if none failed.
    std::size_t first_failed() const noexcept { return first_failed_; }
    /// The status that controller's update() returned (ok if none failed).
    const status& first_error() const noexcept { return first_error_; }
    /// Says that ignoring the outcome is meant (each controller also keeps its own error in
    /// last_error() and passes it to its error callback).
    void ignore() const noexcept {}

private:
    friend struct detail::update_collector;

    std::size_t failed_ = 0;
    std::size_t first_failed_ = npos;
    status first_error_;
};

namespace detail {

/// Collects the failures of concurrent update() calls without allocating: a counter, and a
/// spin lock held only while the lowest failing position and its status are moved in.
struct update_collector {
    std::atomic<std::size_t> failed{0};
    std::atomic_flag busy = ATOMIC_FLAG_INIT;
    std::size_t first = npos;
    status error;

    void record(std::size_t position, status s) noexcept {
        failed.fetch_add(1, std::memory_order_relaxed);
        while (busy.test_and_set(std::memory_order_acquire)) busy.wait(true, std::memory_order_relaxed);
        if (position < first) {
            first = position;
            error = std::move(s);
        }
        busy.clear(std::memory_order_release);
        busy.notify_one();
    }

    /// Only once every job has finished (the executor's run() has returned).
    update_report report() noexcept {
        update_report r;
        r.failed_ = failed.load(std::memory_order_relaxed);
        r.first_failed_ = first;
        r.first_error_ = std::move(error);
        return r;
    }
};

}  // namespace detail
}  // namespace anim
