// SPDX-License-Identifier: MIT
#pragma once
// The executor over oneTBB (docs/executors.md). Optional: it includes TBB's headers, so
// neither the umbrella header nor the single header includes it; a program that includes it
// links TBB (CMake: TBB::tbb).

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>

namespace anim {

/// Runs anim's multi-controller calls on TBB's worker threads:
/// anim::evaluate_bones(controllers, anim::tbb_executor{}). Each job index runs exactly once;
/// TBB carries the first exception of a job to the caller (and cancels the jobs not started).
struct tbb_executor {
    /// Smallest number of consecutive jobs TBB hands to one task; 1 lets TBB split as it likes.
    std::size_t grain_size = 1;

    template <class Job>
    void run(std::size_t count, Job&& job) const {
        if (count == 0) return;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, grain_size == 0 ? 1 : grain_size),
                          [&job](const tbb::blocked_range<std::size_t>& range) {
                              for (std::size_t i = range.begin(); i != range.end(); ++i) job(i);
                          });
    }
};

}  // namespace anim
