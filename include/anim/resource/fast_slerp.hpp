// SPDX-License-Identifier: MIT
#pragma once
// Fast shortest-path rotation interpolation: a normalised lerp whose factor is corrected so
// that the result follows slerp's constant angular velocity, without acos or sin. Its error
// against exact slerp is bounded for every pair of unit quaternions and factor in [0, 1];
// the bound, how it was found and how it is tested are in docs/resource.md.

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>

#include <cmath>

// ANIM_FAST_SLERP_SSE selects the SSE2 forms here and the 4-wide sampling of
// pose_accumulator.hpp; defining it to 0 before the first include forces the scalar forms
// (they give the same results; the tests run both, docs/resource.md).
#ifndef ANIM_FAST_SLERP_SSE
#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#define ANIM_FAST_SLERP_SSE 1
#else
#define ANIM_FAST_SLERP_SSE 0
#endif
#endif
#if ANIM_FAST_SLERP_SSE
#include <emmintrin.h>
#endif

// ANIM_FAST_SLERP_AVX: the eight-wide form below, compiled for AVX whatever the build's
// flags and used only where the processor has it (detail::use_avx, asked once at start-up).
// GCC and clang on x86 only; defining it to 0 before the first include leaves it out.
#ifndef ANIM_FAST_SLERP_AVX
#if ANIM_FAST_SLERP_SSE && (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
#define ANIM_FAST_SLERP_AVX 1
#else
#define ANIM_FAST_SLERP_AVX 0
#endif
#endif
#include <anim/core/avx8.hpp>

namespace anim {

/// Largest rotation error of fast_slerp against exact slerp over all pairs of unit
/// quaternions and factors in [0, 1], in degrees (measured; tests/resource_fast_slerp_test.cpp
/// checks it). The accuracy contract is 0.05 degrees.
inline constexpr float fast_slerp_max_error_degrees = 0.004f;

namespace detail {

/// k's fitted coefficients: row i those of d^i, column j those of u^2j.
inline constexpr float fast_slerp_k[4][3] = {{0.85936787f, 0.81026364f, 1.21045540f},
                                             {-1.14297405f, -1.94222283f, -5.00042990f},
                                             {0.39747871f, 1.40866326f, 7.37278594f},
                                             {-0.11704061f, -0.26526471f, -3.71430529f}};

/// The corrected factor t' of fast_slerp for |a.b| = d (see fast_slerp), summed as
/// ((t + b0) + d b1) + d^2 (b2 + d b3) with b_i = t u (t - 1) a_i and a_i the polynomials in
/// u^2 (k_i0 + u^2 (k_i1 + u^2 k_i2)): the b_i depend on t alone, so from d, which comes
/// last (it needs the rotations), to t' is four dependent steps, where Horner's scheme in d,
/// then in u^2, then the product with t u (t - 1) took twelve (docs/benchmarks.md, "Node
/// scenario (2026-12-25)").
ANIM_INLINE float fast_slerp_factor(float d, float t) noexcept {
    if (!(d < 0.995f)) return t;
    const float u = t - 0.5f;
    const float u2 = u * u;
    const float s = t * u * (t - 1.0f);
    float b[4];
    for (int i = 0; i < 4; ++i) b[i] = s * (fast_slerp_k[i][0] + u2 * (fast_slerp_k[i][1] + u2 * fast_slerp_k[i][2]));
    return ((t + b[0]) + d * b[1]) + (d * d) * (b[2] + d * b[3]);
}

/// fast_slerp without SIMD: the fallback, and the reference the SIMD form is tested against.
ANIM_INLINE glm::quat fast_slerp_scalar(const glm::quat& a, const glm::quat& b_in, float t) noexcept {
    const float d = glm::dot(a, b_in);
    const float tc = detail::fast_slerp_factor(std::fabs(d), t);
    const float wa = 1.0f - tc;
    const float wb = d < 0.0f ? -tc : tc;
    const glm::quat q(wa * a.w + wb * b_in.w, wa * a.x + wb * b_in.x, wa * a.y + wb * b_in.y, wa * a.z + wb * b_in.z);
    return q * (1.0f / std::sqrt(glm::dot(q, q)));
}

#if ANIM_FAST_SLERP_SSE
/// The sum of the four lanes, in every lane.
ANIM_INLINE __m128 sum_lanes(__m128 v) noexcept {
    v = _mm_add_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
    return _mm_add_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
}

/// Four quaternions, one per lane: c[i] holds component i (in glm::quat's memory order) of
/// each of them.
struct quat4 {
    __m128 c[4];
};

/// fast_slerp4's constants, four equal lanes per row: 1/2, 1, 0.995, then fast_slerp_k row
/// by row (built from it, so the scalar and four-wide forms cannot drift apart).
struct fast_slerp4_table {
    alignas(16) float rows[15][4];
};
inline constexpr fast_slerp4_table fast_slerp4_rows = [] {
    fast_slerp4_table t{};
    for (int l = 0; l < 4; ++l) {
        t.rows[0][l] = 0.5f;
        t.rows[1][l] = 1.0f;
        t.rows[2][l] = 0.995f;
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 3; ++j) t.rows[3 + 3 * i + j][l] = fast_slerp_k[i][j];
    }
    return t;
}();

/// fast_slerp4_rows through a pointer the compiler cannot see into. GCC otherwise builds
/// each vector of four equal constants from one float at every use (movss and shufps,
/// again after every spill); read through this pointer, each constant is an operand of
/// the instruction that uses it (docs/benchmarks.md, "Node scenario (2026-12-20, second
/// pass)"). The values and the arithmetic are the same.
ANIM_INLINE const float* fast_slerp4_constants() noexcept {
    const float* rows = &fast_slerp4_rows.rows[0][0];
#if defined(__GNUC__)
    __asm__("" : "+r"(rows));
#endif
    return rows;
}

/// fast_slerp on four pairs at once, lane by lane, with a factor per lane. Every step is
/// the one fast_slerp takes, in the same order (the dot product as (c0 c0' + c1 c1') +
/// (c2 c2' + c3 c3'), then fast_slerp_factor, the weighted sum and the product with the
/// reciprocal of the length), so each lane's result equals fast_slerp's to the bit.
ANIM_INLINE quat4 fast_slerp4(const quat4& a, const quat4& b, __m128 t) noexcept {
    const float* rows = fast_slerp4_constants();
    const auto row = [rows](int r) { return _mm_load_ps(rows + 4 * r); };
    const __m128 cosine = _mm_add_ps(_mm_add_ps(_mm_mul_ps(a.c[0], b.c[0]), _mm_mul_ps(a.c[1], b.c[1])),
                                     _mm_add_ps(_mm_mul_ps(a.c[2], b.c[2]), _mm_mul_ps(a.c[3], b.c[3])));
    const __m128 sign = _mm_set1_ps(-0.0f);
    const __m128 d = _mm_andnot_ps(sign, cosine);
    const __m128 far = _mm_cmplt_ps(d, row(2));  // d < 0.995: false for NaN, as in the scalar test
    __m128 tc = t;
    if (_mm_movemask_ps(far) != 0) {  // keys close together (every lane near) need no correction
        const __m128 u = _mm_sub_ps(t, row(0));
        const __m128 u2 = _mm_mul_ps(u, u);
        // fast_slerp_factor's b_i = t u (t - 1) (k_i0 + u^2 (k_i1 + u^2 k_i2)), then ((t + b0)
        // + d b1) + d^2 (b2 + d b3), in its order; k_i0 is row 3 + 3 i.
        const __m128 s = _mm_mul_ps(_mm_mul_ps(t, u), _mm_sub_ps(t, row(1)));
        __m128 bi[4];
        for (int i = 0; i < 4; ++i)
            bi[i] = _mm_mul_ps(
                s,
                _mm_add_ps(row(3 + 3 * i), _mm_mul_ps(u2, _mm_add_ps(row(4 + 3 * i), _mm_mul_ps(u2, row(5 + 3 * i))))));
        const __m128 corrected = _mm_add_ps(_mm_add_ps(_mm_add_ps(t, bi[0]), _mm_mul_ps(d, bi[1])),
                                            _mm_mul_ps(_mm_mul_ps(d, d), _mm_add_ps(bi[2], _mm_mul_ps(d, bi[3]))));
        tc = _mm_or_ps(_mm_and_ps(far, corrected), _mm_andnot_ps(far, t));
    }
    const __m128 wa = _mm_sub_ps(row(1), tc);
    const __m128 wb = _mm_xor_ps(tc, _mm_and_ps(_mm_cmplt_ps(cosine, _mm_setzero_ps()), sign));
    quat4 q;
    for (int i = 0; i < 4; ++i) q.c[i] = _mm_add_ps(_mm_mul_ps(wa, a.c[i]), _mm_mul_ps(wb, b.c[i]));
    const __m128 length = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(q.c[0], q.c[0]), _mm_mul_ps(q.c[1], q.c[1])),
                                                 _mm_add_ps(_mm_mul_ps(q.c[2], q.c[2]), _mm_mul_ps(q.c[3], q.c[3]))));
    // One division and four products rather than four divisions: a quarter of the
    // divider's work (docs/benchmarks.md, "Node scenario (2026-12-25)").
    const __m128 scale = _mm_div_ps(row(1), length);
    for (int i = 0; i < 4; ++i) q.c[i] = _mm_mul_ps(q.c[i], scale);
    return q;
}
#endif

#if ANIM_FAST_SLERP_AVX
/// Eight quaternions, one per lane, as quat4 holds four.
struct quat8 {
    avx::f8 c[4];
};

/// Row r of fast_slerp4_constants' table in all eight lanes (a function, since a lambda would not be
/// compiled for AVX).
ANIM_AVX avx::f8 row8(const float* rows, int r) noexcept { return avx::splat(rows[4 * r]); }

/// fast_slerp4 on eight lanes: the same steps in the same order on each lane, so each
/// lane's result equals fast_slerp's to the bit (the correction is computed for every lane
/// when some lane needs it, and kept only in those, as fast_slerp4 does on four).
ANIM_AVX quat8 fast_slerp8(const quat8& a, const quat8& b, avx::f8 t) noexcept {
    const float* rows = fast_slerp4_constants();
    const avx::f8 cosine = avx::add(avx::add(avx::mul(a.c[0], b.c[0]), avx::mul(a.c[1], b.c[1])),
                                    avx::add(avx::mul(a.c[2], b.c[2]), avx::mul(a.c[3], b.c[3])));
    const avx::f8 sign = avx::splat(-0.0f);
    const avx::f8 d = avx::and_not(sign, cosine);
    const avx::f8 far = avx::less(d, row8(rows, 2));
    avx::f8 tc = t;
    if (avx::sign_bits(far) != 0) {
        const avx::f8 u = avx::sub(t, row8(rows, 0));
        const avx::f8 u2 = avx::mul(u, u);
        const avx::f8 s = avx::mul(avx::mul(t, u), avx::sub(t, row8(rows, 1)));
        avx::f8 bi[4];
        for (int i = 0; i < 4; ++i)
            bi[i] = avx::mul(
                s, avx::add(row8(rows, 3 + 3 * i),
                            avx::mul(u2, avx::add(row8(rows, 4 + 3 * i), avx::mul(u2, row8(rows, 5 + 3 * i))))));
        const avx::f8 corrected = avx::add(avx::add(avx::add(t, bi[0]), avx::mul(d, bi[1])),
                                           avx::mul(avx::mul(d, d), avx::add(bi[2], avx::mul(d, bi[3]))));
        tc = avx::select(t, corrected, far);
    }
    const avx::f8 wa = avx::sub(row8(rows, 1), tc);
    const avx::f8 wb = avx::bit_xor(tc, avx::bit_and(avx::less(cosine, avx::zero()), sign));
    quat8 q;
    for (int i = 0; i < 4; ++i) q.c[i] = avx::add(avx::mul(wa, a.c[i]), avx::mul(wb, b.c[i]));
    const avx::f8 length = avx::sqrt(avx::add(avx::add(avx::mul(q.c[0], q.c[0]), avx::mul(q.c[1], q.c[1])),
                                              avx::add(avx::mul(q.c[2], q.c[2]), avx::mul(q.c[3], q.c[3]))));
    const avx::f8 scale = avx::div(row8(rows, 1), length);
    for (int i = 0; i < 4; ++i) q.c[i] = avx::mul(q.c[i], scale);
    return q;
}
#endif

}  // namespace detail

/// Shortest-path interpolation of unit quaternions a and b at t in [0, 1].
///
/// nlerp(a, b, t') equals slerp(a, b, t) when t' = sin(t th) / (sin(t th) + sin((1-t) th)),
/// th = acos|a.b|. That t' is approximated by t + t (t - 1/2)(t - 1) k(u^2, d), u = t - 1/2,
/// d = |a.b|: exact at t = 0, 1/2 and 1 and symmetric under t -> 1-t, with k a polynomial
/// of degree 3 in d and 2 in u^2 whose coefficients were fitted (weighted minimax) to the
/// rotation angle error over d in [0, 1]. Keys close together (d >= 0.995, rotations up to
/// 11.4 degrees apart, the usual case between neighbouring keys) skip the correction: plain
/// nlerp is within 0.0019 degrees there, inside the same bound (docs/resource.md).
ANIM_INLINE glm::quat fast_slerp(const glm::quat& a, const glm::quat& b_in, float t) noexcept {
#if ANIM_FAST_SLERP_SSE
    // The same arithmetic on the four components at once (the order of the components in
    // memory does not matter: every step is per component or a sum over all four).
    static_assert(sizeof(glm::quat) == 4 * sizeof(float));
    const __m128 va = _mm_loadu_ps(reinterpret_cast<const float*>(&a));
    const __m128 vb = _mm_loadu_ps(reinterpret_cast<const float*>(&b_in));
    const float cosine = _mm_cvtss_f32(detail::sum_lanes(_mm_mul_ps(va, vb)));
    const float tc = detail::fast_slerp_factor(std::fabs(cosine), t);
    const __m128 wa = _mm_set1_ps(1.0f - tc);
    const __m128 wb = _mm_set1_ps(cosine < 0.0f ? -tc : tc);
    const __m128 q = _mm_add_ps(_mm_mul_ps(wa, va), _mm_mul_ps(wb, vb));
    // |q| >= cos(45 deg) for unit inputs (the chord midpoint at the widest angle), so the
    // division is safe. Scaled by 1 / |q| as fast_slerp4 does (one division, not four).
    const __m128 r = _mm_mul_ps(q, _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(detail::sum_lanes(_mm_mul_ps(q, q)))));
    glm::quat out;
    _mm_storeu_ps(reinterpret_cast<float*>(&out), r);
    return out;
#else
    return detail::fast_slerp_scalar(a, b_in, t);
#endif
}

}  // namespace anim
