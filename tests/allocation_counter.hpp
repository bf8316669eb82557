#pragma once
// The test executable replaces global operator new (in controller_allocation_test.cpp) and
// counts the allocations made, on any thread, while counting_allocations() is set.

#include <atomic>
#include <cstddef>

namespace anim_test {
std::atomic<bool>& counting_allocations() noexcept;
std::atomic<std::size_t>& allocation_count() noexcept;
/// Bytes requested by the allocations allocation_count() counts.
std::atomic<std::size_t>& allocation_bytes() noexcept;
}  // namespace anim_test
