// SPDX-License-Identifier: MIT
#pragma once
// Eight floats in one AVX register, for the eight-wide rotation blend (resource/fast_slerp.hpp,
// controller/pose_accumulator.hpp). Written with the compilers' vector extensions instead of
// <immintrin.h>: that header declares every instruction set up to AVX-512 (about 36,000 lines
// in each unit that includes it, +25 % compile time of a typical unit), and these few
// operations are all the library needs (docs/benchmarks.md, "Node scenario (2026-12-25,
// second pass)"). Every operation is one AVX instruction with the rounding of its SSE2
// twin, so a lane computes what the four-wide form computes, to the bit. No product and sum
// is fused: the functions are compiled for "avx" only, which has no FMA.
//
// resource/fast_slerp.hpp decides ANIM_FAST_SLERP_AVX (GCC and clang on x86 with SSE2;
// defining it to 0 before the first include leaves these out) and includes this header; the
// processor is asked once at start-up whether it runs AVX (detail::use_avx).

#include <anim/core/config.hpp>

#include <cstddef>

#if ANIM_FAST_SLERP_AVX
#include <emmintrin.h>

/// A function compiled for AVX whatever the build's flags; the helpers it calls are inlined
/// into it.
#define ANIM_AVX __attribute__((target("avx"), always_inline)) inline
#define ANIM_AVX_ENTRY __attribute__((target("avx"), noinline))

namespace anim::detail {

/// Whether the eight-wide forms are used: whether this processor and its operating system
/// run AVX, asked once at start-up (a reading before then gives false: the SSE2 forms, with
/// the same results). The tests set it to false to run the SSE2 forms on the same machine.
inline bool use_avx = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx") != 0;
}();

namespace avx {

using f8 = float __attribute__((vector_size(32)));
using i8 = int __attribute__((vector_size(32)));
using f4 = float __attribute__((vector_size(16)));

ANIM_AVX f8 splat(float x) noexcept { return f8{x, x, x, x, x, x, x, x}; }
ANIM_AVX f8 zero() noexcept { return f8{}; }
ANIM_AVX f8 add(f8 a, f8 b) noexcept { return a + b; }
ANIM_AVX f8 sub(f8 a, f8 b) noexcept { return a - b; }
ANIM_AVX f8 mul(f8 a, f8 b) noexcept { return a * b; }
ANIM_AVX f8 div(f8 a, f8 b) noexcept { return a / b; }
ANIM_AVX f8 sqrt(f8 a) noexcept { return __builtin_ia32_sqrtps256(a); }
/// All bits set in the lanes where a < b (ordered: false when either is NaN), else zero.
ANIM_AVX f8 less(f8 a, f8 b) noexcept { return __builtin_bit_cast(f8, a < b); }
ANIM_AVX f8 bit_and(f8 a, f8 b) noexcept {
    return __builtin_bit_cast(f8, __builtin_bit_cast(i8, a) & __builtin_bit_cast(i8, b));
}
/// ~a & b, bit by bit.
ANIM_AVX f8 and_not(f8 a, f8 b) noexcept {
    return __builtin_bit_cast(f8, ~__builtin_bit_cast(i8, a) & __builtin_bit_cast(i8, b));
}
ANIM_AVX f8 bit_xor(f8 a, f8 b) noexcept {
    return __builtin_bit_cast(f8, __builtin_bit_cast(i8, a) ^ __builtin_bit_cast(i8, b));
}
/// b where `mask` (a comparison's result) is set, a elsewhere.
ANIM_AVX f8 select(f8 a, f8 b, f8 mask) noexcept {
    const i8 m = __builtin_bit_cast(i8, mask);
    return __builtin_bit_cast(f8, (__builtin_bit_cast(i8, a) & ~m) | (__builtin_bit_cast(i8, b) & m));
}
/// One bit per lane: its sign bit (lane 0 in bit 0).
ANIM_AVX int sign_bits(f8 a) noexcept { return __builtin_ia32_movmskps256(a); }
/// Two four-lane vectors side by side: `low` in lanes 0-3.
ANIM_AVX f8 join(__m128 low, __m128 high) noexcept {
    return __builtin_shufflevector(static_cast<f4>(low), static_cast<f4>(high), 0, 1, 2, 3, 4, 5, 6, 7);
}
/// Lanes 0-3 (h == 0) or 4-7 (h == 1).
ANIM_AVX __m128 half(f8 v, std::size_t h) noexcept {
    return h == 0 ? static_cast<__m128>(__builtin_shufflevector(v, v, 0, 1, 2, 3))
                  : static_cast<__m128>(__builtin_shufflevector(v, v, 4, 5, 6, 7));
}

}  // namespace avx
}  // namespace anim::detail
#endif
