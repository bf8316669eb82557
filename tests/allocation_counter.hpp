#pragma once
// The test executable replaces global operator new (in controller_allocation_test.cpp) and
// counts the allocations made, on any thread, while counting_allocations() is set.

#include <atomic>
#include <cstddef>

namespace anim_test {
std::atomic<bool>& counting_allocations() noexcept;
std::atomic<std::size_t>& allocation_count() noexcept;
/// Bytes requested by the allocations allocation_count() counts (frees are not subtracted):
/// bounds what a call allocates. Two names for one counter (both are used by the tests).
std::atomic<std::size_t>& allocation_bytes() noexcept;
std::atomic<std::size_t>& allocated_bytes() noexcept;
}  // namespace anim_test
