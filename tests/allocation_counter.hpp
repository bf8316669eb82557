#pragma once
// The test executable replaces global operator new (in controller_allocation_test.cpp) and
// counts the allocations made, on any thread, while counting_allocations() is set.

#include <atomic>
#include <cstddef>

namespace anim_test {
std::atomic<bool>& counting_allocations() noexcept;
std::atomic<std::size_t>& allocation_count() noexcept;
}  // namespace anim_test
