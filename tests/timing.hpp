#pragma once
// Linear-time checks that a shared machine does not fail. A test compares the same work at
// sizes n and 4n (never against a fixed time): quadratic work costs 16x, linear about 4x. A
// burst of other work (CI runs the tests two at a time) can spoil one comparison, so a
// comparison is measured again, a few times, before the check fails; quadratic work fails
// every time.

#include <algorithm>
#include <chrono>

namespace anim_test {

/// Seconds taken by the fastest of `runs` calls of f (the one least disturbed by other work).
template <class F>
double fastest_seconds(F&& f, int runs = 3) {
    double best = 1e30;
    for (int run = 0; run < runs; ++run) {
        const auto start = std::chrono::steady_clock::now();
        f();
        const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
        best = std::min(best, took.count());
    }
    return best;
}

/// Whether `measure()` (which times both sizes and compares them) holds on one of `tries`
/// attempts.
template <class Measure>
bool holds_on_some_try(Measure&& measure, int tries = 4) {
    for (int attempt = 0; attempt < tries; ++attempt)
        if (measure()) return true;
    return false;
}

}  // namespace anim_test
