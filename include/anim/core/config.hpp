#pragma once
// Build configuration shared by every anim header.

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define ANIM_HAS_EXCEPTIONS 1
#else
#define ANIM_HAS_EXCEPTIONS 0
#endif

#include <cstddef>
#include <cstdint>

namespace anim {

/// Returned by lookups that find nothing (instance indices, key indices, type indices).
inline constexpr std::size_t npos = static_cast<std::size_t>(-1);

}  // namespace anim
