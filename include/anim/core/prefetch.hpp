// SPDX-License-Identifier: MIT
#pragma once
// Cache prefetch hints. With thousands of characters a character's per-frame state (its
// controller, instances, block maps, key hints, bone index list) is out of the cache at the
// start of its update, spread over separate heap blocks; asking for those lines up front lets
// their misses overlap instead of stalling one after another (docs/benchmarks.md, "Crowd
// (2026-12-25)"). A hint changes no value and never faults; where the compiler offers no
// prefetch it does nothing.

#include <anim/core/config.hpp>

#include <cstddef>
#include <cstdint>

#if !defined(__GNUC__) && !defined(__clang__) && defined(_MSC_VER) && (defined(_M_X64) || defined(_M_IX86))
#include <xmmintrin.h>
#define ANIM_PREFETCH_MM 1
#endif

namespace anim::detail {

inline constexpr std::size_t prefetch_line_bytes = 64;

/// Asks for every cache line of [p, p + bytes) to be brought in for reading.
ANIM_INLINE void prefetch_lines(const void* p, std::size_t bytes) noexcept {
    if (p == nullptr || bytes == 0) return;
    const std::uintptr_t first = reinterpret_cast<std::uintptr_t>(p) & ~std::uintptr_t{prefetch_line_bytes - 1};
    const std::uintptr_t last = reinterpret_cast<std::uintptr_t>(p) + bytes - 1;
    for (std::uintptr_t a = first; a <= last; a += prefetch_line_bytes) {
#if defined(__GNUC__) || defined(__clang__)
        __builtin_prefetch(reinterpret_cast<const void*>(a), 0, 3);
#elif defined(ANIM_PREFETCH_MM)
        _mm_prefetch(reinterpret_cast<const char*>(a), _MM_HINT_T0);
#endif
    }
}

/// The lines of one object.
template <class T>
ANIM_INLINE void prefetch_object(const T& v) noexcept {
    prefetch_lines(&v, sizeof(T));
}

/// The lines of a contiguous container's elements (a std::vector, std::span, ...).
template <class Container>
ANIM_INLINE void prefetch_elements(const Container& c) noexcept {
    prefetch_lines(c.data(), c.size() * sizeof(*c.data()));
}

}  // namespace anim::detail
