// SPDX-License-Identifier: MIT
#pragma once
// Build configuration shared by every anim header.

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define ANIM_HAS_EXCEPTIONS 1
#else
#define ANIM_HAS_EXCEPTIONS 0
#endif

// Hot per-frame helpers that the optimiser should inline, and rare paths it should keep out
// of them (docs/benchmarks.md explains where each pays).
#if defined(__GNUC__) || defined(__clang__)
#define ANIM_INLINE inline __attribute__((always_inline))
#define ANIM_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define ANIM_INLINE __forceinline
#define ANIM_NOINLINE __declspec(noinline)
#else
#define ANIM_INLINE inline
#define ANIM_NOINLINE
#endif

// Build modes (docs/build_modes.md). Header-only by default. With ANIM_SEPARATE_COMPILATION
// defined in every unit, the headers declare the instantiations for the default value types
// and policies `extern template`; the one unit that defines ANIM_IMPLEMENTATION instantiates
// them (the anim::anim_compiled CMake target builds that unit). ANIM_DEFAULT_INSTANTIATION is
// what precedes each of those instantiations, and is undefined in header-only mode.
#if defined(ANIM_IMPLEMENTATION)
#define ANIM_DEFAULT_INSTANTIATION template
#elif defined(ANIM_SEPARATE_COMPILATION)
#define ANIM_DEFAULT_INSTANTIATION extern template
#endif

// The file formats' code that does not depend on the user's types (docs/build_modes.md, "What
// is compiled where"): inline in header-only mode; in separate mode declared in every unit
// and defined once, in the implementation unit, so that the other units do not parse it.
// ANIM_COMPILED_DEFINITIONS is 1 where those definitions are seen; ANIM_COMPILED_INLINE is
// what precedes them (`inline` only in header-only mode, where every unit defines them).
#if defined(ANIM_IMPLEMENTATION)
#define ANIM_COMPILED_DEFINITIONS 1
#define ANIM_COMPILED_INLINE
#elif defined(ANIM_SEPARATE_COMPILATION)
#define ANIM_COMPILED_DEFINITIONS 0
#define ANIM_COMPILED_INLINE
#else
#define ANIM_COMPILED_DEFINITIONS 1
#define ANIM_COMPILED_INLINE inline
#endif

#include <cstddef>
#include <cstdint>

namespace anim {

/// Returned by lookups that find nothing (instance indices, key indices, type indices).
inline constexpr std::size_t npos = static_cast<std::size_t>(-1);

}  // namespace anim
