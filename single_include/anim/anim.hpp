// SPDX-License-Identifier: MIT
// anim 0.1.0 - header-only C++20 animation playback, single-header edition.
// Copyright (c) 2026 the anim authors. MIT licence: see LICENSE in the repository.
//
// GENERATED FILE - DO NOT EDIT. It was produced from include/anim/anim.hpp (96 headers)
// by running, from the repository root:
//
//     cmake -P scripts/amalgamate.cmake
//
// Edit the headers under include/anim/ and run that command again; the ctest test
// `single_include_fresh` (cmake -DCHECK=ON -P scripts/amalgamate.cmake) fails while this
// file is stale. Needs GLM and Boost (headers only) on the include path, like include/.
#pragma once

// ---- begin anim/anim.hpp ----
// anim: header-only animation playback for game engines. Umbrella header.

// ---- begin anim/core/config.hpp ----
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
// ---- end anim/core/config.hpp ----
// ---- begin anim/core/hash.hpp ----
// Precomputed name hashes so that nothing hashes strings per frame.

#include <cstdint>
#include <string_view>

namespace anim {

using name_hash = std::uint32_t;

/// 32-bit FNV-1a; constexpr so hashes of literal names fold at compile time.
constexpr name_hash hash_name(std::string_view name) noexcept {
    std::uint32_t hash = 2166136261u;
    for (char c : name) {
        hash ^= static_cast<std::uint8_t>(c);
        hash *= 16777619u;
    }
    return hash;
}

}  // namespace anim
// ---- end anim/core/hash.hpp ----
// ---- begin anim/core/integer_blend.hpp ----
// Interpolating and adding integers of any width exactly where the result is exact: the
// integer part of every step is integer arithmetic, only the fraction goes through double.
// A round trip through double would lose the low bits of 64-bit values above 2^53, and a
// plain sum would wrap (docs/resource.md, "Interpolation").

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <type_traits>

namespace anim::detail {

/// |a - b| as the unsigned type of the same width: exact for every pair of values.
template <std::integral T>
constexpr std::make_unsigned_t<T> integer_distance(T a, T b) noexcept {
    using U = std::make_unsigned_t<T>;
    return a < b ? static_cast<U>(static_cast<U>(b) - static_cast<U>(a))
                 : static_cast<U>(static_cast<U>(a) - static_cast<U>(b));
}

/// `from` moved by `steps` upward (`up`) or downward, saturated to T's range.
template <std::integral T>
constexpr T integer_move(T from, std::make_unsigned_t<T> steps, bool up) noexcept {
    using U = std::make_unsigned_t<T>;
    if (up) {
        if (steps > integer_distance(std::numeric_limits<T>::max(), from)) return std::numeric_limits<T>::max();
        return static_cast<T>(static_cast<U>(static_cast<U>(from) + steps));  // modular, in range
    }
    if (steps > integer_distance(from, std::numeric_limits<T>::min())) return std::numeric_limits<T>::min();
    return static_cast<T>(static_cast<U>(static_cast<U>(from) - steps));
}

template <std::integral T>
constexpr bool integer_negative(T v) noexcept {
    if constexpr (std::is_signed_v<T>)
        return v < 0;
    else
        return (void)v, false;
}

/// `from` moved by `distance` (>= 0, in units of T) upward or downward, rounded half away
/// from zero and saturated to T's range. Whole steps are counted in the unsigned type, so a
/// whole `distance` (weight 1) moves exactly.
template <std::integral T>
T integer_move_rounded(T from, double distance, bool up) noexcept {
    using U = std::make_unsigned_t<T>;
    const double whole = std::floor(distance);
    const double fraction = distance - whole;  // exact: whole and distance share their exponent
    // 2^bits of U as a double (exact); U's maximum itself may round up to it.
    constexpr double limit = static_cast<double>(std::numeric_limits<U>::max() / 2 + 1) * 2.0;
    if (!(whole < limit)) return up ? std::numeric_limits<T>::max() : std::numeric_limits<T>::min();
    const T moved = integer_move(from, static_cast<U>(whole), up);
    // Half away from zero: the value lies at moved +- 0.5; the neighbour in the direction of
    // travel is farther from zero when `moved` is on that side of zero (or is zero).
    const bool next = fraction > 0.5 ||
                      (fraction == 0.5 && (up ? !integer_negative(moved) : moved == T{0} || integer_negative(moved)));
    return next ? integer_move(moved, U{1}, up) : moved;
}

/// a + (b - a) * t for t in [0, 1], rounded half away from zero; a at t <= 0 and b at t >= 1
/// exactly. The result always lies between a and b.
template <std::integral T>
T integer_lerp(T a, T b, float t) noexcept {
    if (!(t > 0.0f)) return a;
    if (t >= 1.0f) return b;
    const auto span = integer_distance(a, b);
    // span * t < span, so the result stays between a and b; it only needs the clamp below
    // when span does not fit a double exactly and rounds up.
    const double distance = std::min(static_cast<double>(span) * static_cast<double>(t), static_cast<double>(span));
    const T r = integer_move_rounded(a, distance, a < b);
    return a < b ? std::min(r, b) : std::max(r, b);
}

/// base + (sample - reference) * w, rounded half away from zero and saturated to T's range;
/// exact whenever w is 1 (or 0).
template <std::integral T>
T integer_add_difference(T base, T sample, T reference, float w) noexcept {
    if (w == 0.0f || std::isnan(w) || sample == reference) return base;
    const auto difference = integer_distance(sample, reference);
    const bool up = (sample > reference) == (w > 0.0f);
    if (w == 1.0f || w == -1.0f) return integer_move(base, difference, up);
    return integer_move_rounded(base, static_cast<double>(difference) * static_cast<double>(std::fabs(w)), up);
}

}  // namespace anim::detail
// ---- end anim/core/integer_blend.hpp ----
// ---- begin anim/core/math.hpp ----
// Math types (GLM) plus the few helpers every part of the library shares.

// Only the GLM parts the library uses (vectors, 3x3/4x4 matrices and their functions,
// quaternions), not all of <glm/glm.hpp>: see docs/benchmarks.md, "Compile time".
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cmath>
#include <iosfwd>

namespace anim {

/// Linear RGBA colour; a distinct type so that variant tracks can tell it from glm::vec4.
struct colour {
    float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;

    friend constexpr colour operator+(colour x, colour y) noexcept {
        return {x.r + y.r, x.g + y.g, x.b + y.b, x.a + y.a};
    }
    friend constexpr colour operator-(colour x, colour y) noexcept {
        return {x.r - y.r, x.g - y.g, x.b - y.b, x.a - y.a};
    }
    friend constexpr colour operator*(colour x, float s) noexcept { return {x.r * s, x.g * s, x.b * s, x.a * s}; }
    friend constexpr colour operator*(float s, colour x) noexcept { return x * s; }
    friend constexpr bool operator==(colour, colour) noexcept = default;
    // A template on the stream so that only <iosfwd> is needed here; the body is compiled
    // where a program prints, which has <ostream> by then.
    template <class Char, class Traits>
    friend std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, colour c) {
        return os << "colour(" << c.r << ", " << c.g << ", " << c.b << ", " << c.a << ")";
    }
};

/// Local transform of a node or bone.
struct transform {
    glm::vec3 position{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 scale{1.0f};

    friend bool operator==(const transform&, const transform&) = default;
};

inline bool is_finite(float v) noexcept { return std::isfinite(v); }
inline bool is_finite(double v) noexcept { return std::isfinite(v); }
template <glm::length_t L, class T, glm::qualifier Q>
bool is_finite(const glm::vec<L, T, Q>& v) noexcept {
    for (glm::length_t i = 0; i < L; ++i)
        if (!std::isfinite(static_cast<double>(v[i]))) return false;
    return true;
}
inline bool is_finite(const glm::quat& q) noexcept {
    return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}
inline bool is_finite(const colour& c) noexcept {
    return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a);
}

/// Shortest-path spherical interpolation. Chosen over nlerp because it keeps constant angular
/// velocity, so sampled rotations match keyed motion exactly; falls back to nlerp when the
/// quaternions are nearly parallel, where slerp's division becomes unstable.
/// Both operands by reference: passing a glm::quat by value here made sampling 2x slower
/// with g++ 12 (measured in benchmarks/sampling_bench.cpp).
inline glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b_in, float t) {
    glm::quat b = b_in;
    float cos_theta = glm::dot(a, b);
    if (cos_theta < 0.0f) {
        b = -b;
        cos_theta = -cos_theta;
    }
    if (cos_theta > 0.9995f) return glm::normalize(a + (b - a) * t);
    const float theta = std::acos(cos_theta);
    return (a * std::sin((1.0f - t) * theta) + b * std::sin(t * theta)) / std::sin(theta);
}

/// The identity rotation.
inline constexpr glm::quat identity_rotation() noexcept { return glm::quat(1.0f, 0.0f, 0.0f, 0.0f); }

}  // namespace anim

namespace glm {
// doctest and iostream-based diagnostics print GLM values through these.
template <class Char, class Traits, length_t L, class T, qualifier Q>
std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, const vec<L, T, Q>& v) {
    os << "vec" << L << "(";
    for (length_t i = 0; i < L; ++i) os << (i ? ", " : "") << v[i];
    return os << ")";
}
template <class Char, class Traits, class T, qualifier Q>
std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, const qua<T, Q>& q) {
    return os << "quat(w=" << q.w << ", " << q.x << ", " << q.y << ", " << q.z << ")";
}
}  // namespace glm
// ---- end anim/core/math.hpp ----
// ---- begin anim/core/status.hpp ----
// Error reporting that works with and without exceptions: every fallible call returns a
// status (or result<T>) carrying a code and a message that says what and where.


#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

#if ANIM_HAS_EXCEPTIONS
#include <stdexcept>
#endif

namespace anim {

enum class errc : std::uint8_t {
    ok = 0,
    invalid_argument,    ///< a value is outside its allowed domain (negative length, fade, ...)
    non_finite,          ///< NaN or infinity where a finite number is required
    out_of_range,        ///< index past the end
    type_mismatch,       ///< a value of another type than the track/attribute holds
    duplicate_name,      ///< a track of another type already uses the name
    empty_track,         ///< a track without keys
    invalid_state,       ///< the call is not allowed in the current state
    unresolved_binding,  ///< a track name that does not resolve in the scene
    parse_error,         ///< malformed text or file
};

inline const char* to_string(errc code) noexcept {
    switch (code) {
    case errc::ok: return "ok";
    case errc::invalid_argument: return "invalid argument";
    case errc::non_finite: return "non-finite value";
    case errc::out_of_range: return "out of range";
    case errc::type_mismatch: return "type mismatch";
    case errc::duplicate_name: return "duplicate name";
    case errc::empty_track: return "empty track";
    case errc::invalid_state: return "invalid state";
    case errc::unresolved_binding: return "unresolved binding";
    case errc::parse_error: return "parse error";
    }
    return "unknown";
}

#if ANIM_HAS_EXCEPTIONS
/// Thrown only by the explicit throwing helpers (status::throw_if_error, result::value).
class error : public std::runtime_error {
public:
    error(errc code, const std::string& message) : std::runtime_error(message), code_(code) {}
    errc code() const noexcept { return code_; }

private:
    errc code_;
};
#endif

/// [[nodiscard]]: dropping a status silently drops an error; `.ignore()` says it is meant
/// (docs/design.md).
class [[nodiscard]] status {
public:
    status() = default;
    status(errc code, std::string message) : code_(code), message_(std::move(message)) {}

    static status success() { return {}; }

    bool ok() const noexcept { return code_ == errc::ok; }
    explicit operator bool() const noexcept { return ok(); }
    errc code() const noexcept { return code_; }
    const std::string& message() const noexcept { return message_; }

    /// Marks a status as deliberately ignored.
    void ignore() const noexcept {}

#if ANIM_HAS_EXCEPTIONS
    void throw_if_error() const {
        if (!ok()) throw error(code_, message_);
    }
#endif

private:
    errc code_ = errc::ok;
    std::string message_;
};

namespace detail {

/// The parts of an error message joined into one string. Error paths call this once, out of
/// line, instead of compiling a chain of std::string operator+ (an allocation and its cleanup
/// per step) where they stand (docs/benchmarks.md, "Compile time (2026-12-25, second pass)").
ANIM_NOINLINE inline std::string join_text(std::initializer_list<std::string_view> parts) {
    std::size_t size = 0;
    for (const std::string_view part : parts) size += part.size();
    std::string text;
    text.reserve(size);
    for (const std::string_view part : parts) text.append(part);
    return text;
}

}  // namespace detail

/// A value or the status explaining why there is none.
template <class T>
class [[nodiscard]] result {
public:
    result(T value) : value_(std::move(value)), has_value_(true) {}
    result(status error) : status_(std::move(error)) {}

    bool ok() const noexcept { return has_value_; }
    explicit operator bool() const noexcept { return has_value_; }
    const status& error() const noexcept { return status_; }

    /// Precondition: ok(). With exceptions enabled a failed result throws anim::error.
    T& value() {
        check();
        return value_;
    }
    const T& value() const {
        check();
        return value_;
    }
    T& operator*() { return value(); }
    const T& operator*() const { return value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

private:
    void check() const {
#if ANIM_HAS_EXCEPTIONS
        if (!has_value_) throw anim::error(status_.code(), status_.message());
#endif
    }

    T value_{};
    status status_;
    bool has_value_ = false;
};

}  // namespace anim
// ---- end anim/core/status.hpp ----
// ---- begin anim/core/transform_math.hpp ----
// Matrix maths on anim::transform: the T * R * S matrix of a local transform and the
// component-wise composition of a parent's transform with a child's (docs/scene_adapter.md).


namespace anim::detail {

/// T * R * S as a matrix.
inline glm::mat4 to_matrix(const transform& t) noexcept {
    glm::mat4 m = glm::mat4_cast(t.rotation);
    m[0] *= t.scale.x;
    m[1] *= t.scale.y;
    m[2] *= t.scale.z;
    m[3] = glm::vec4(t.position, 1.0f);
    return m;
}

/// `child` expressed in the space `parent` lives in, component-wise. Exact when the parent's
/// scale is uniform (otherwise a rotated child would need shear, which a transform cannot hold).
inline transform compose(const transform& parent, const transform& child) noexcept {
    transform out;
    out.position = parent.position + parent.rotation * (parent.scale * child.position);
    out.rotation = parent.rotation * child.rotation;
    out.scale = parent.scale * child.scale;
    return out;
}

}  // namespace anim::detail
// ---- end anim/core/transform_math.hpp ----
// ---- begin anim/core/type_list.hpp ----
// Compile-time list of value types that variant tracks, node variables and attributes use.

// Plain folds rather than Boost.Hana: the list is on every translation unit's path, and Hana's
// headers cost about a quarter of a second per unit (docs/benchmarks.md, "Compile time").

#include <cstddef>
#include <type_traits>
#include <variant>

namespace anim {

namespace detail {
/// Position of the first `true` in `matches`, or the number of entries when there is none.
template <std::size_t N>
constexpr std::size_t first_match(const bool (&matches)[N]) noexcept {
    for (std::size_t i = 0; i < N; ++i)
        if (matches[i]) return i;
    return N;
}
}  // namespace detail

template <class... Ts>
struct type_list {
    static constexpr std::size_t size = sizeof...(Ts);

    using variant = std::variant<Ts...>;

    template <class T>
    static constexpr bool contains = (std::is_same_v<T, Ts> || ...);

    /// Position of T in the list (its first occurrence); the list's size when T is absent.
    template <class T>
    static constexpr std::size_t index_of = [] {
        if constexpr (sizeof...(Ts) == 0) {
            return std::size_t{0};
        } else {
            constexpr bool matches[] = {std::is_same_v<T, Ts>...};
            return detail::first_match(matches);
        }
    }();

    /// The list extended by user types: `anim::default_value_types::append<my_type>`.
    template <class... Us>
    using append = type_list<Ts..., Us...>;
};

template <class List>
struct is_type_list : std::false_type {};
template <class... Ts>
struct is_type_list<type_list<Ts...>> : std::true_type {};

/// A type list that std::variant can index unambiguously: no duplicates.
template <class List>
concept value_type_list = is_type_list<List>::value && [] {
    bool unique = true;
    [&]<class... Ts>(type_list<Ts...>*) {
        std::size_t i = 0;
        ((unique = unique && (List::template index_of<Ts> == i++)), ...);
    }(static_cast<List*>(nullptr));
    return unique;
}();

}  // namespace anim
// ---- end anim/core/type_list.hpp ----

// ---- begin anim/resource/animation.hpp ----
// The Animation resource: a name, a length and two families of named tracks. It has no
// playback logic; it only samples. Share it as std::shared_ptr<const basic_animation> and do
// not modify it while it plays. Tracks are read through const views; the only way to change
// one is the reference add_*_track returns (docs/resource.md).

// ---- begin anim/resource/transform_plan.hpp ----
// The per-frame digest of an animation's transform tracks, shared by every instance that
// plays it: which tracks the controller may sample directly (every sampled channel linear,
// one set of key times), the arrays and weights they are sampled from, and which tracks have
// the same key times as the one before, so that one key search serves a run of them. Made
// lazily from the tracks and checked against their revisions before use, so a track changed
// while it plays is never read through a stale digest (docs/benchmarks.md, "What changed,
// and why this way"; docs/resource.md, "Revisions").

// ---- begin anim/resource/fast_slerp.hpp ----
// Fast shortest-path rotation interpolation: a normalised lerp whose factor is corrected so
// that the result follows slerp's constant angular velocity, without acos or sin. Its error
// against exact slerp is bounded for every pair of unit quaternions and factor in [0, 1];
// the bound, how it was found and how it is tested are in docs/resource.md.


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
// ---- begin anim/core/avx8.hpp ----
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
// ---- end anim/core/avx8.hpp ----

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
// ---- end anim/resource/fast_slerp.hpp ----
// ---- begin anim/resource/transform_track.hpp ----
// Transform track: keyed position / rotation / scale of one node or bone. Each channel has its
// own key times, values, optional tangents and interpolation mode, as glTF, FBX and assimp key
// them; sampling searches each channel with its own cached hint. See docs/resource.md.

// ---- begin anim/resource/interpolation.hpp ----
// Interpolation modes and the evaluation of one channel of keys at a segment found by
// find_segment. Shared by transform and variant tracks so that every value type
// interpolates by the same rules (docs/resource.md).

// ---- begin anim/resource/key_search.hpp ----
// The key search shared by all track kinds: which two keys surround a sample time, with a
// per-instance hint that makes forward playback O(1). Looping rules in docs/resource.md.


#include <algorithm>
#include <cstdint>
#include <span>

namespace anim {

/// Per-instance cache of the last key found on a track: makes forward playback O(1).
struct frame_hint {
    std::uint32_t index = 0;
};

/// The two keys around a sample time and how far between them the time lies.
struct key_segment {
    std::uint32_t first = 0;
    std::uint32_t second = 0;
    float factor = 0.0f;    ///< 0 at `first`, 1 at `second`
    float duration = 0.0f;  ///< seconds between the keys (through `length` for the wrap segment)
    bool wraps = false;     ///< the looped segment from the last key to the first
};

namespace detail {

/// Index of the last key whose time is <= t, or npos when t precedes every key. Uses and
/// updates the hint: forward steps and small backward steps cost O(1), jumps O(log n).
inline std::size_t find_key(std::span<const float> times, float t, frame_hint& hint) noexcept {
    const std::size_t n = times.size();
    if (n == 0 || t < times[0]) {
        hint.index = 0;
        return npos;
    }
    std::size_t k = std::min<std::size_t>(hint.index, n - 1);
    if (times[k] <= t) {
        // Forward playback advances by at most a couple of keys per frame.
        for (int step = 0; step < 2; ++step) {
            if (k + 1 < n && times[k + 1] <= t)
                ++k;
            else {
                hint.index = static_cast<std::uint32_t>(k);
                return k;
            }
        }
        if (k + 1 < n && times[k + 1] <= t)
            k = static_cast<std::size_t>(
                    std::upper_bound(times.begin() + static_cast<std::ptrdiff_t>(k), times.end(), t) - times.begin()) -
                1;
    } else if (k > 0 && times[k - 1] <= t) {
        --k;
    } else {
        k = static_cast<std::size_t>(
                std::upper_bound(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(k), t) - times.begin()) -
            1;
    }
    hint.index = static_cast<std::uint32_t>(k);
    return k;
}

}  // namespace detail

/// Finds the segment to interpolate at time t (clamped to [0, length]). Looped tracks wrap
/// from the last key through `length` to the first key; non-looped tracks hold the end keys.
inline key_segment find_segment(std::span<const float> times, float t, float length, bool looped,
                                frame_hint& hint) noexcept {
    key_segment seg;
    const std::size_t n = times.size();
    if (n <= 1) return seg;
    // Written so that NaN lands on 0 (std::clamp would pass it through into the factor).
    t = t > 0.0f ? std::min(t, length) : 0.0f;
    const std::size_t last = n - 1;
    const std::size_t k = detail::find_key(times, t, hint);

    auto wrap_segment = [&](float elapsed) {
        const float duration = (length - times[last]) + times[0];
        seg.first = static_cast<std::uint32_t>(last);
        if (!(duration > 0.0f)) {
            seg.second = seg.first;
            return;
        }
        seg.second = 0;
        seg.duration = duration;
        seg.wraps = true;
        seg.factor = std::clamp(elapsed / duration, 0.0f, 1.0f);
    };

    if (k == npos) {  // before the first key
        if (looped) wrap_segment(t + (length - times[last]));
        return seg;  // otherwise hold the first key: first = second = 0
    }
    if (k == last) {  // at or after the last key
        if (looped && t > times[last])
            wrap_segment(t - times[last]);
        else
            seg.first = seg.second = static_cast<std::uint32_t>(last);
        return seg;
    }
    seg.first = static_cast<std::uint32_t>(k);
    seg.second = static_cast<std::uint32_t>(k + 1);
    seg.duration = times[k + 1] - times[k];
    seg.factor = seg.duration > 0.0f ? (t - times[k]) / seg.duration : 0.0f;
    return seg;
}

/// The last segment found during one sampling pass (one instance, one time), offered to the
/// next channel: channels and tracks of a clip usually share their key times, and then one
/// search serves them all (docs/benchmarks.md, "Sharing the key search"). Reuse is checked,
/// not assumed: the times must agree at every key the segment depends on.
struct segment_memo {
    const float* times = nullptr;  ///< the array the segment was found on; nullptr: none yet
    std::size_t size = 0;
    float t = 0.0f, length = 0.0f;
    bool looped = false;
    std::uint32_t hint_index = 0;
    key_segment seg;
};

/// find_segment, reusing `memo` when it was found at the same time on an array whose times
/// equal these at the first and last keys and at the segment's keys. Since the times are
/// sorted, those keys alone decide the search (the last key <= t), so the result and the
/// hint are exactly what find_segment would give.
ANIM_INLINE key_segment find_segment(std::span<const float> times, float t, float length, bool looped, frame_hint& hint,
                                     segment_memo& memo) noexcept {
    const std::size_t n = times.size();
    if (memo.times && memo.size == n && memo.t == t && memo.length == length && memo.looped == looped) {
        const float* other = memo.times;
        const float* own = times.data();
        if (own == other ||
            (own[0] == other[0] && own[n - 1] == other[n - 1] && own[memo.seg.first] == other[memo.seg.first] &&
             own[memo.seg.second] == other[memo.seg.second])) {
            hint.index = memo.hint_index;
            return memo.seg;
        }
    }
    const key_segment seg = find_segment(times, t, length, looped, hint);
    if (n > 1) memo = {times.data(), n, t, length, looped, hint.index, seg};
    return seg;
}

}  // namespace anim
// ---- end anim/resource/key_search.hpp ----
// ---- begin anim/resource/value_traits.hpp ----
// The customisation point for value types. Sampling and blending ask value_traits<T> how to
// interpolate, blend and add values of T. Specialise anim::value_traits for your own type to
// change how it animates; nothing in the library has to be edited.
//
// Members every specialisation provides:
//   static constexpr bool interpolable;  // linear interpolation is meaningful
//   static constexpr bool cubic;         // Hermite (cubic) interpolation is meaningful
//   static constexpr bool additive;      // additive blending is meaningful
//   static T lerp(const T& a, const T& b, float t);
//   static T hermite(const T& p0, const T& m0, const T& p1, const T& m1, float s);  // if cubic
//   static T add_difference(const T& base, const T& sample, const T& reference, float w);
//       // base + (sample - reference) * w; only called when additive
//   static bool finite(const T&);
//   static constexpr const char* name;


#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <string>
#include <type_traits>

namespace anim {

/// Largest magnitude of a key time or animation length, in seconds. With it, key intervals
/// and wrap durations stay far from overflow (docs/resource.md, "Limits").
inline constexpr float max_key_time = 1e9f;
/// Largest magnitude of each component of a floating-point key value (except rotations,
/// which are normalised) and of every tangent. Tangent x interval stays below 2e27 and
/// blends of any practical number of layers stay finite.
inline constexpr float max_key_magnitude = 1e18f;

namespace detail {

inline bool within_time_bound(float t) noexcept { return std::fabs(t) <= max_key_time; }

/// Whether every floating-point component of v lies within +-max_key_magnitude. Types the
/// library does not know (user types, integers, strings) have no bound.
template <class T>
bool within_key_bound(const T& v) noexcept {
    constexpr auto ok = [](auto x) { return std::fabs(x) <= static_cast<decltype(x)>(max_key_magnitude); };
    if constexpr (std::is_floating_point_v<T>)
        return ok(v);
    else if constexpr (std::is_same_v<T, glm::quat>)
        return ok(v.w) && ok(v.x) && ok(v.y) && ok(v.z);
    else if constexpr (std::is_same_v<T, colour>)
        return ok(v.r) && ok(v.g) && ok(v.b) && ok(v.a);
    else if constexpr (requires {
                           typename T::value_type;
                           T::length();
                       }) {
        if constexpr (std::is_floating_point_v<typename T::value_type>) {
            for (glm::length_t i = 0; i < T::length(); ++i)
                if (!ok(v[i])) return false;
        }
        return true;
    } else {
        return true;
    }
}

template <class T>
concept linear_space = requires(const T& a, const T& b, float s) {
    { a + b } -> std::convertible_to<T>;
    { a - b } -> std::convertible_to<T>;
    { a* s } -> std::convertible_to<T>;
};

template <class T>
constexpr void hermite_weights(T s, T& h00, T& h10, T& h01, T& h11) {
    const T s2 = s * s;
    const T s3 = s2 * s;
    h00 = T(2) * s3 - T(3) * s2 + T(1);
    h10 = s3 - T(2) * s2 + s;
    h01 = T(-2) * s3 + T(3) * s2;
    h11 = s3 - s2;
}

/// q scaled to unit length; q must be finite and non-zero. Quaternions whose squared length
/// overflows or underflows (components near 3e38 or 1e-20) are first scaled by their largest
/// component, so (3e38, 0, 0, 0) becomes (1, 0, 0, 0) instead of 0 / inf.
inline glm::quat normalize_rotation(const glm::quat& q) noexcept {
    const float len2 = glm::dot(q, q);
    if (std::isfinite(len2) && len2 > 1e-30f) return q / std::sqrt(len2);
    const float m = std::max(std::max(std::fabs(q.w), std::fabs(q.x)), std::max(std::fabs(q.y), std::fabs(q.z)));
    const glm::quat s = q / m;  // largest component now +-1, so the length lies in [1, 2]
    return s / glm::length(s);
}

template <class T>
bool finite_value(const T& v) {
    if constexpr (requires { anim::is_finite(v); })
        return anim::is_finite(v);
    else
        return true;
}

}  // namespace detail

/// Primary template: types with +, - and * float (vectors, colours, user math types) get
/// full interpolation and additive blending; anything else is step-only and not additive.
template <class T>
struct value_traits {
    static constexpr bool interpolable = detail::linear_space<T>;
    static constexpr bool cubic = interpolable;
    static constexpr bool additive = interpolable;
    static constexpr const char* name = "user type";

    static T lerp(const T& a, const T& b, float t) {
        if constexpr (interpolable)
            return static_cast<T>(a + (b - a) * t);
        else
            return t < 1.0f ? a : b;
    }
    static T hermite(const T& p0, const T& m0, const T& p1, const T& m1, float s) {
        if constexpr (cubic) {
            float h00, h10, h01, h11;
            detail::hermite_weights(s, h00, h10, h01, h11);
            return static_cast<T>(p0 * h00 + m0 * h10 + p1 * h01 + m1 * h11);
        } else {
            (void)m0, (void)p1, (void)m1, (void)s;
            return p0;
        }
    }
    static T add_difference(const T& base, const T& sample, const T& reference, float w) {
        if constexpr (additive)
            return static_cast<T>(base + (sample - reference) * w);
        else {
            (void)sample, (void)reference, (void)w;
            return base;
        }
    }
    static bool finite(const T& v) { return detail::finite_value(v); }
};

/// float and double: everything, in their own precision.
template <std::floating_point T>
struct value_traits<T> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = true;
    static constexpr bool additive = true;
    static constexpr const char* name = sizeof(T) == sizeof(float) ? "float" : "double";

    static T lerp(T a, T b, float t) { return a + (b - a) * static_cast<T>(t); }
    static T hermite(T p0, T m0, T p1, T m1, float s) {
        T h00, h10, h01, h11;
        detail::hermite_weights(static_cast<T>(s), h00, h10, h01, h11);
        return p0 * h00 + m0 * h10 + p1 * h01 + m1 * h11;
    }
    static T add_difference(T base, T sample, T reference, float w) {
        return base + (sample - reference) * static_cast<T>(w);
    }
    static bool finite(T v) { return std::isfinite(v); }
};

/// Integers interpolate linearly and round half away from zero; additive blending saturates
/// to the type's range; cubic falls back to step. Exact wherever the result is (whole steps
/// never go through double, see core/integer_blend.hpp).
template <class T>
requires(std::integral<T> && !std::same_as<T, bool>) struct value_traits<T> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = false;
    static constexpr bool additive = true;
    static constexpr const char* name = sizeof(T) == 8 ? "int64" : "int";

    static T lerp(T a, T b, float t) { return detail::integer_lerp(a, b, t); }
    static T hermite(T p0, T, T, T, float) { return p0; }
    static T add_difference(T base, T sample, T reference, float w) {
        return detail::integer_add_difference(base, sample, reference, w);
    }
    static bool finite(T) { return true; }
};

/// Integer vectors: like integers, per component.
template <glm::length_t L, glm::qualifier Q>
struct value_traits<glm::vec<L, int, Q>> {
    using V = glm::vec<L, int, Q>;
    static constexpr bool interpolable = true;
    static constexpr bool cubic = false;
    static constexpr bool additive = true;
    static constexpr const char* name = L == 2 ? "ivec2" : L == 3 ? "ivec3" : "ivec4";

    static V lerp(const V& a, const V& b, float t) {
        V r;
        for (glm::length_t i = 0; i < L; ++i) r[i] = value_traits<int>::lerp(a[i], b[i], t);
        return r;
    }
    static V hermite(const V& p0, const V&, const V&, const V&, float) { return p0; }
    static V add_difference(const V& base, const V& sample, const V& reference, float w) {
        V r;
        for (glm::length_t i = 0; i < L; ++i)
            r[i] = value_traits<int>::add_difference(base[i], sample[i], reference[i], w);
        return r;
    }
    static bool finite(const V&) { return true; }
};

/// Rotations: shortest-path fast_slerp (within fast_slerp_max_error_degrees of exact slerp),
/// normalised Hermite, additive as slerp(identity, sample * inverse(reference), w) * base.
/// exact_lerp / exact_add_difference are the acos/sin versions (interpolation::linear_exact,
/// anim::exact_rotation_blending).
template <>
struct value_traits<glm::quat> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = true;
    static constexpr bool additive = true;
    static constexpr const char* name = "quat";

    ANIM_INLINE static glm::quat lerp(const glm::quat& a, const glm::quat& b, float t) { return fast_slerp(a, b, t); }
    static glm::quat exact_lerp(const glm::quat& a, const glm::quat& b, float t) { return slerp_shortest(a, b, t); }
    static glm::quat hermite(const glm::quat& p0, const glm::quat& m0, const glm::quat& p1, const glm::quat& m1,
                             float s) {
        float h00, h10, h01, h11;
        detail::hermite_weights(s, h00, h10, h01, h11);
        const glm::quat q = p0 * h00 + m0 * h10 + p1 * h01 + m1 * h11;
        // Large tangents make |q|^2 overflow; normalize_rotation scales first.
        if (!is_finite(q) || q == glm::quat(0.0f, 0.0f, 0.0f, 0.0f)) return p0;
        return detail::normalize_rotation(q);
    }
    static glm::quat add_difference(const glm::quat& base, const glm::quat& sample, const glm::quat& reference,
                                    float w) {
        const glm::quat delta = sample * glm::inverse(reference);
        return glm::normalize(fast_slerp(identity_rotation(), delta, w) * base);
    }
    static glm::quat exact_add_difference(const glm::quat& base, const glm::quat& sample, const glm::quat& reference,
                                          float w) {
        const glm::quat delta = sample * glm::inverse(reference);
        return glm::normalize(slerp_shortest(identity_rotation(), delta, w) * base);
    }
    static bool finite(const glm::quat& q) { return is_finite(q); }
};

template <>
struct value_traits<bool> {
    static constexpr bool interpolable = false;
    static constexpr bool cubic = false;
    static constexpr bool additive = false;
    static constexpr const char* name = "bool";
    static bool lerp(bool a, bool b, float t) { return t < 1.0f ? a : b; }
    static bool hermite(bool p0, bool, bool, bool, float) { return p0; }
    static bool add_difference(bool base, bool, bool, float) { return base; }
    static bool finite(bool) { return true; }
};

template <>
struct value_traits<std::string> {
    static constexpr bool interpolable = false;
    static constexpr bool cubic = false;
    static constexpr bool additive = false;
    static constexpr const char* name = "string";
    static const std::string& lerp(const std::string& a, const std::string& b, float t) { return t < 1.0f ? a : b; }
    static const std::string& hermite(const std::string& p0, const std::string&, const std::string&, const std::string&,
                                      float) {
        return p0;
    }
    static const std::string& add_difference(const std::string& base, const std::string&, const std::string&, float) {
        return base;
    }
    static bool finite(const std::string&) { return true; }
};

namespace detail {
template <class T>
inline constexpr const char* glm_name = nullptr;
template <>
inline constexpr const char* glm_name<glm::vec2> = "vec2";
template <>
inline constexpr const char* glm_name<glm::vec3> = "vec3";
template <>
inline constexpr const char* glm_name<glm::vec4> = "vec4";
template <>
inline constexpr const char* glm_name<colour> = "colour";
}  // namespace detail

/// Human-readable type name for error messages.
template <class T>
constexpr const char* value_type_name() {
    if constexpr (detail::glm_name<T> != nullptr)
        return detail::glm_name<T>;
    else
        return value_traits<T>::name;
}

/// Name of the type at `index` of a type list, for error messages.
template <class... Ts>
const char* value_type_name_at(const type_list<Ts...>*, std::size_t index) noexcept {
    static constexpr const char* names[] = {value_type_name<Ts>()...};
    return index < sizeof...(Ts) ? names[index] : "invalid type";
}

}  // namespace anim
// ---- end anim/resource/value_traits.hpp ----

#include <cstdint>
#include <span>
#include <type_traits>

namespace anim {

enum class interpolation : std::uint8_t {
    step,            ///< value of the key at or before t
    linear,          ///< lerp; rotations: shortest-path fast_slerp (bounded error, no acos/sin)
    cubic,           ///< Hermite with explicit tangents, glTF 2.0 convention (tangent * key interval)
    tension_spline,  ///< Hermite with tangents derived from neighbours: tension * (next - prev)
    linear_exact,    ///< like linear, but rotations use exact slerp (acos/sin)
};

inline const char* to_string(interpolation mode) noexcept {
    switch (mode) {
    case interpolation::step: return "step";
    case interpolation::linear: return "linear";
    case interpolation::cubic: return "cubic";
    case interpolation::tension_spline: return "tension_spline";
    case interpolation::linear_exact: return "linear_exact";
    }
    return "unknown";
}

/// The mode a track of T really uses: types that cannot interpolate fall back to step, and
/// types without a meaningful cubic (integers) fall back to step for the cubic modes.
template <class T>
constexpr interpolation effective_interpolation(interpolation requested) noexcept {
    using traits = value_traits<T>;
    if (requested == interpolation::step || !traits::interpolable) return interpolation::step;
    if (requested == interpolation::linear) return interpolation::linear;
    if (requested == interpolation::linear_exact)
        return std::is_same_v<T, glm::quat> ? interpolation::linear_exact : interpolation::linear;
    return traits::cubic ? requested : interpolation::step;
}

namespace detail {

template <class T>
T align_hemisphere(const T& reference, const T& v) {
    if constexpr (std::is_same_v<T, glm::quat>)
        return glm::dot(reference, v) < 0.0f ? -v : v;
    else {
        (void)reference;
        return v;
    }
}

/// The tangent `m` of key `v`, for when `v` is moved into the hemisphere of `reference`: a
/// tangent belongs to its key's sign, so it flips with it (q and -q are the same rotation and
/// must give the same curve).
/// v * f without a silent float-to-double promotion when T is double.
template <class T>
T scaled(const T& v, float f) {
    if constexpr (std::is_floating_point_v<T>)
        return v * static_cast<T>(f);
    else
        return static_cast<T>(v * f);
}

template <class T>
T align_tangent(const T& reference, const T& v, const T& m) {
    if constexpr (std::is_same_v<T, glm::quat>)
        return glm::dot(reference, v) < 0.0f ? -m : m;
    else {
        (void)reference, (void)v;
        return m;
    }
}

/// Tension-spline tangent at key i, in units of "value per segment": tension * (next - prev).
/// Open (non-looped) curves get zero tangents at their end keys; looped curves use the keys
/// across the wrap as neighbours.
template <class T>
T spline_tangent(std::span<const T> values, std::size_t i, float tension, bool looped) {
    const std::size_t n = values.size();
    const T zero = static_cast<T>(values[i] - values[i]);
    std::size_t prev, next;
    if (i == 0) {
        if (!looped) return zero;
        prev = n - 1;
        next = 1 % n;
    } else if (i == n - 1) {
        if (!looped) return zero;
        prev = i - 1;
        next = 0;
    } else {
        prev = i - 1;
        next = i + 1;
    }
    // Neighbours in key i's hemisphere, so that the tangent does not depend on their signs.
    return scaled(static_cast<T>(align_hemisphere(values[i], values[next]) - align_hemisphere(values[i], values[prev])),
                  tension);
}

}  // namespace detail

/// Value of a channel at `seg`. `in_tangents`/`out_tangents` are only read for
/// interpolation::cubic and may be empty (then treated as zero tangents).
template <class T>
T sample_channel(std::span<const T> values, std::span<const T> in_tangents, std::span<const T> out_tangents,
                 interpolation mode, float tension, bool looped, const key_segment& seg) {
    using traits = value_traits<T>;
    const T& a = values[seg.first];
    if (seg.first == seg.second || mode == interpolation::step) return a;
    const T& b = values[seg.second];
    switch (mode) {
    case interpolation::linear: return traits::lerp(a, b, seg.factor);
    case interpolation::linear_exact:
        if constexpr (std::is_same_v<T, glm::quat>)
            return slerp_shortest(a, b, seg.factor);
        else
            return traits::lerp(a, b, seg.factor);
    case interpolation::cubic:
        if constexpr (traits::cubic) {
            if (in_tangents.empty() || out_tangents.empty()) {
                const T zero = static_cast<T>(a - a);
                return traits::hermite(a, zero, detail::align_hemisphere(a, b), zero, seg.factor);
            }
            // glTF 2.0: tangents are per second, so they are scaled by the key interval.
            return traits::hermite(
                a, detail::scaled(out_tangents[seg.first], seg.duration), detail::align_hemisphere(a, b),
                detail::scaled(detail::align_tangent(a, b, in_tangents[seg.second]), seg.duration), seg.factor);
        }
        break;
    case interpolation::tension_spline:
        if constexpr (traits::cubic) {
            return traits::hermite(
                a, detail::spline_tangent(values, seg.first, tension, looped), detail::align_hemisphere(a, b),
                detail::align_tangent(a, b, detail::spline_tangent(values, seg.second, tension, looped)), seg.factor);
        }
        break;
    case interpolation::step: break;
    }
    return a;
}

}  // namespace anim
// ---- end anim/resource/interpolation.hpp ----

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace anim {

enum class channel : std::uint8_t { none = 0, position = 1, rotation = 2, scale = 4, all = 7 };
using channel_mask = channel;
constexpr channel operator|(channel a, channel b) noexcept {
    return static_cast<channel>(static_cast<std::uint8_t>(a) | static_cast<std::uint8_t>(b));
}
constexpr channel operator&(channel a, channel b) noexcept {
    return static_cast<channel>(static_cast<std::uint8_t>(a) & static_cast<std::uint8_t>(b));
}
constexpr bool has_channel(channel mask, channel c) noexcept { return (mask & c) != channel::none; }

/// One key on all three channels at once (see transform_track::add_key).
struct transform_key {
    float time = 0.0f;
    glm::vec3 position{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 scale{1.0f};
};

/// In/out tangents of one key for interpolation::cubic, in value units per second (glTF).
struct transform_tangents {
    glm::vec3 in_position{0.0f}, out_position{0.0f};
    glm::quat in_rotation{0.0f, 0.0f, 0.0f, 0.0f}, out_rotation{0.0f, 0.0f, 0.0f, 0.0f};
    glm::vec3 in_scale{0.0f}, out_scale{0.0f};
};

/// Per-instance cache of the last key found on each channel of a transform track: forward
/// playback costs O(1) per channel.
struct transform_hint {
    frame_hint position, rotation, scale;
};

/// Read-only view of one channel's keys. Tangent spans are empty when the channel has none.
template <class T>
struct channel_keys {
    std::span<const float> times;
    std::span<const T> values;
    std::span<const T> in_tangents, out_tangents;
    interpolation mode = interpolation::linear;

    std::size_t size() const noexcept { return times.size(); }
    bool empty() const noexcept { return times.empty(); }
    bool has_tangents() const noexcept { return !in_tangents.empty(); }
};

namespace detail {

/// Identifies one state of a track: a new number, unique in the program, after every change
/// and for every copy, so that a cache made from a track (transform_plan.hpp) can tell cheaply
/// whether it still describes it (docs/resource.md, "Revisions").
class track_revision {
public:
    track_revision() noexcept : value_(next()) {}
    track_revision(const track_revision&) noexcept : value_(next()) {}
    track_revision& operator=(const track_revision&) noexcept {
        value_ = next();
        return *this;
    }
    /// A track's end counts as a change too, so that while latest() stays the same no track
    /// anywhere was made, changed or destroyed.
    ~track_revision() { (void)next(); }
    void bump() noexcept { value_ = next(); }
    std::uint64_t value() const noexcept { return value_; }

    /// The newest revision handed out in the program: a controller that found its plan
    /// current at this value need not check the tracks again until it moves.
    static std::uint64_t latest() noexcept { return counter().load(std::memory_order_relaxed); }

private:
    static std::atomic<std::uint64_t>& counter() noexcept {
        static std::atomic<std::uint64_t> value{0};
        return value;
    }
    static std::uint64_t next() noexcept { return counter().fetch_add(1, std::memory_order_relaxed) + 1; }
    std::uint64_t value_;
};

template <class T>
T zero_tangent() {
    if constexpr (std::is_same_v<T, glm::quat>)
        return glm::quat(0.0f, 0.0f, 0.0f, 0.0f);
    else
        return T(0.0f);
}

/// Storage of one channel: times sorted ascending, values (and tangents, if any) parallel.
template <class T>
struct key_channel {
    std::vector<float> times;
    std::vector<T> values;
    std::vector<T> in, out;  // empty, or one per key
    interpolation mode = interpolation::linear;

    bool has_tangents() const noexcept { return !in.empty(); }

    /// Inserts after the keys at the same time. Pass both tangents or neither.
    void insert(float time, const T& value, const T* in_tangent, const T* out_tangent) {
        // Appending in time order is the common case; test the end first to keep it O(1).
        const std::size_t at =
            times.empty() || times.back() <= time
                ? times.size()
                : static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), time) - times.begin());
        const auto pos = [at](auto& v) { return v.begin() + static_cast<std::ptrdiff_t>(at); };
        if (in_tangent && !has_tangents()) {
            // Keys added before the first tangent get zero tangents.
            in.assign(times.size(), zero_tangent<T>());
            out.assign(times.size(), zero_tangent<T>());
        }
        if (in_tangent || has_tangents()) {
            in.insert(pos(in), in_tangent ? *in_tangent : zero_tangent<T>());
            out.insert(pos(out), out_tangent ? *out_tangent : zero_tangent<T>());
        }
        times.insert(pos(times), time);
        values.insert(pos(values), value);
    }

    void clear() noexcept {
        times.clear();
        values.clear();
        in.clear();
        out.clear();
    }

    channel_keys<T> view() const noexcept { return {times, values, in, out, mode}; }
};

}  // namespace detail

class transform_track {
public:
    explicit transform_track(std::string name, channel_mask channels = channel::all)
        : name_(std::move(name)), hash_(hash_name(name_)), channels_(channels) {}

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }

    /// The channels this track applies. Per-channel adders do not change it.
    channel_mask channels() const noexcept { return channels_; }
    void set_channels(channel_mask mask) noexcept {
        channels_ = mask;
        revision_.bump();
    }
    /// Changes with every modification of the track (keys, modes, weights, channels) and for
    /// every copy; equal values mean an unchanged track (docs/resource.md, "Revisions").
    std::uint64_t revision() const noexcept { return revision_.value(); }
    /// Whether every channel with keys has the same key times (false may also mean "not
    /// known"): then one key search serves all channels.
    bool keyed_channels_share_times() const noexcept { return shared_times_; }
    /// The channels that are applied and have at least one key: what sampling writes.
    channel_mask keyed_channels() const noexcept { return keyed_ & channels_; }

    /// Sets the interpolation of every channel.
    void set_interpolation(interpolation mode) noexcept {
        position_.mode = rotation_.mode = scale_.mode = mode;
        revision_.bump();
    }
    /// Sets the interpolation of the channels in `c` (glTF samplers differ per channel).
    void set_interpolation(channel c, interpolation mode) noexcept {
        if (has_channel(c, channel::position)) position_.mode = mode;
        if (has_channel(c, channel::rotation)) rotation_.mode = mode;
        if (has_channel(c, channel::scale)) scale_.mode = mode;
        revision_.bump();
    }
    /// The interpolation of channel `c` (of the first channel in `c` for a combined mask).
    interpolation mode(channel c) const noexcept {
        if (has_channel(c, channel::position)) return position_.mode;
        if (has_channel(c, channel::rotation)) return rotation_.mode;
        return scale_.mode;
    }

    float tension() const noexcept { return tension_; }
    status set_tension(float tension) {
        if (!is_finite(tension)) return error("tension", "is not finite", errc::non_finite);
        tension_ = tension;
        revision_.bump();
        return {};
    }

    /// Blend weight of one channel in [0, 1] (default 1); scales the instance weight.
    float weight(channel c) const noexcept { return weights_[slot(c)]; }
    status set_weight(channel c, float w) {
        if (!(w >= 0.0f && w <= 1.0f)) return error("weight", "must lie in [0, 1]");  // also rejects NaN
        if (c == channel::all)
            weights_[0] = weights_[1] = weights_[2] = w;
        else
            weights_[slot(c)] = w;
        revision_.bump();
        return {};
    }

    /// True when no channel has a key.
    bool empty() const noexcept { return position_.times.empty() && rotation_.times.empty() && scale_.times.empty(); }
    /// Number of keys of channel `c` (the largest among the channels of a combined mask).
    std::size_t size(channel c) const noexcept {
        std::size_t n = 0;
        if (has_channel(c, channel::position)) n = std::max(n, position_.times.size());
        if (has_channel(c, channel::rotation)) n = std::max(n, rotation_.times.size());
        if (has_channel(c, channel::scale)) n = std::max(n, scale_.times.size());
        return n;
    }
    /// Whether any channel in `c` has tangents.
    bool has_tangents(channel c = channel::all) const noexcept {
        return (has_channel(c, channel::position) && position_.has_tangents()) ||
               (has_channel(c, channel::rotation) && rotation_.has_tangents()) ||
               (has_channel(c, channel::scale) && scale_.has_tangents());
    }

    std::span<const float> position_times() const noexcept { return position_.times; }
    std::span<const glm::vec3> positions() const noexcept { return position_.values; }
    std::span<const float> rotation_times() const noexcept { return rotation_.times; }
    std::span<const glm::quat> rotations() const noexcept { return rotation_.values; }
    std::span<const float> scale_times() const noexcept { return scale_.times; }
    std::span<const glm::vec3> scales() const noexcept { return scale_.values; }
    /// The times of one channel (`c` must be a single channel).
    std::span<const float> times(channel c) const noexcept {
        return c == channel::rotation ? rotation_times() : c == channel::scale ? scale_times() : position_times();
    }

    channel_keys<glm::vec3> position_keys() const noexcept { return position_.view(); }
    channel_keys<glm::quat> rotation_keys() const noexcept { return rotation_.view(); }
    channel_keys<glm::vec3> scale_keys() const noexcept { return scale_.view(); }

    /// Adds one key at k.time to every channel in channels(), keeping each sorted (a key at
    /// an existing time goes after it). Rejects non-finite components and zero rotations;
    /// the track is unchanged on error.
    status add_key(const transform_key& k) { return insert_all(k, nullptr); }
    status add_key(const transform_key& k, const transform_tangents& t) { return insert_all(k, &t); }

    /// One key on one channel. Rotations are normalised on entry.
    status add_position_key(float time, const glm::vec3& value) {
        return insert_one(position_, "position", time, value, nullptr, nullptr);
    }
    status add_position_key(float time, const glm::vec3& value, const glm::vec3& in_tangent,
                            const glm::vec3& out_tangent) {
        return insert_one(position_, "position", time, value, &in_tangent, &out_tangent);
    }
    status add_rotation_key(float time, const glm::quat& value) {
        return insert_one(rotation_, "rotation", time, value, nullptr, nullptr);
    }
    status add_rotation_key(float time, const glm::quat& value, const glm::quat& in_tangent,
                            const glm::quat& out_tangent) {
        return insert_one(rotation_, "rotation", time, value, &in_tangent, &out_tangent);
    }
    status add_scale_key(float time, const glm::vec3& value) {
        return insert_one(scale_, "scale", time, value, nullptr, nullptr);
    }
    status add_scale_key(float time, const glm::vec3& value, const glm::vec3& in_tangent,
                         const glm::vec3& out_tangent) {
        return insert_one(scale_, "scale", time, value, &in_tangent, &out_tangent);
    }

    /// Replaces one channel's keys. Input in any order: stable-sorted by time and validated
    /// once (O(n log n)); on any error nothing changes. Tangent spans are empty (no tangents;
    /// if only one is empty it means zeros) or as long as `times`.
    status set_position_keys(std::span<const float> times, std::span<const glm::vec3> values,
                             std::span<const glm::vec3> in_tangents = {},
                             std::span<const glm::vec3> out_tangents = {}) {
        return assign(position_, "position", times, values, in_tangents, out_tangents);
    }
    status set_rotation_keys(std::span<const float> times, std::span<const glm::quat> values,
                             std::span<const glm::quat> in_tangents = {},
                             std::span<const glm::quat> out_tangents = {}) {
        return assign(rotation_, "rotation", times, values, in_tangents, out_tangents);
    }
    status set_scale_keys(std::span<const float> times, std::span<const glm::vec3> values,
                          std::span<const glm::vec3> in_tangents = {}, std::span<const glm::vec3> out_tangents = {}) {
        return assign(scale_, "scale", times, values, in_tangents, out_tangents);
    }

    /// Removes every key of every channel (modes, weights and the mask stay).
    void clear() noexcept {
        position_.clear();
        rotation_.clear();
        scale_.clear();
        shared_times_ = true;
        keyed_ = channel::none;
        revision_.bump();
    }

    /// Samples the channels in `mask` that this track applies and that have keys into `out`;
    /// others are left untouched. Each channel finds its own segment (docs/resource.md).
    void sample(float t, float length, bool looped, transform_hint& hint, transform& out,
                channel_mask mask = channel::all) const {
        segment_memo memo;
        sample(t, length, looped, hint, out, mask, memo);
    }

    /// Same, offering each channel the segment found last (on this track or, within one
    /// sampling pass at one time, on an earlier one): channels keyed at the same times share
    /// one key search.
    ANIM_INLINE void sample(float t, float length, bool looped, transform_hint& hint, transform& out, channel_mask mask,
                            segment_memo& memo) const {
        mask = mask & channels_;
        if (shared_times_) {
            // Every keyed channel has the same times: one search serves all three.
            const channel keyed = mask & keyed_;
            if (keyed == channel::none) return;
            const channel first = first_channel(keyed);
            frame_hint& first_hint = hint_of(hint, first);
            const key_segment seg = find_segment(times(first), t, length, looped, first_hint, memo);
            const std::uint32_t index = first_hint.index;
            if (has_channel(keyed, channel::position)) {
                hint.position.index = index;
                out.position = interpolate(position_, seg, looped);
            }
            if (has_channel(keyed, channel::rotation)) {
                hint.rotation.index = index;
                out.rotation = interpolate(rotation_, seg, looped);
            }
            if (has_channel(keyed, channel::scale)) {
                hint.scale.index = index;
                out.scale = interpolate(scale_, seg, looped);
            }
            return;
        }
        if (has_channel(mask, channel::position) && !position_.times.empty())
            out.position = sample_keys(position_, t, length, looped, hint.position, memo);
        if (has_channel(mask, channel::rotation) && !rotation_.times.empty())
            out.rotation = sample_keys(rotation_, t, length, looped, hint.rotation, memo);
        if (has_channel(mask, channel::scale) && !scale_.times.empty())
            out.scale = sample_keys(scale_, t, length, looped, hint.scale, memo);
    }

    transform sample(float t, float length, bool looped, transform_hint& hint) const {
        transform out;
        sample(t, length, looped, hint, out);
        return out;
    }

    /// The first key of each channel: the reference pose that additive blending subtracts.
    /// A channel without keys contributes the identity value.
    transform reference() const {
        transform r;
        if (!position_.values.empty()) r.position = position_.values.front();
        if (!rotation_.values.empty()) r.rotation = rotation_.values.front();
        if (!scale_.values.empty()) r.scale = scale_.values.front();
        return r;
    }

private:
    template <class T>
    T sample_keys(const detail::key_channel<T>& c, float t, float length, bool looped, frame_hint& hint,
                  segment_memo& memo) const {
        return interpolate(c, find_segment(c.times, t, length, looped, hint, memo), looped);
    }

    template <class T>
    ANIM_INLINE T interpolate(const detail::key_channel<T>& c, const key_segment& seg, bool looped) const {
        const T& a = c.values[seg.first];
        if (seg.first == seg.second || c.mode == interpolation::step) return a;
        if (c.mode == interpolation::linear) {
            // The common case, kept free of the generic dispatch.
            if constexpr (std::is_same_v<T, glm::quat>)
                return fast_slerp(a, c.values[seg.second], seg.factor);
            else
                return a + (c.values[seg.second] - a) * seg.factor;
        }
        return interpolate_generic(c, seg, looped);
    }
    template <class T>
    ANIM_NOINLINE T interpolate_generic(const detail::key_channel<T>& c, const key_segment& seg, bool looped) const {
        return sample_channel<T>(c.values, c.in, c.out, c.mode, tension_, looped, seg);
    }

    void update_keyed() noexcept {
        revision_.bump();  // every change of keys comes through here
        keyed_ = channel::none;
        if (!position_.times.empty()) keyed_ = keyed_ | channel::position;
        if (!rotation_.times.empty()) keyed_ = keyed_ | channel::rotation;
        if (!scale_.times.empty()) keyed_ = keyed_ | channel::scale;
    }
    static frame_hint& hint_of(transform_hint& hint, channel c) noexcept {
        return c == channel::rotation ? hint.rotation : c == channel::scale ? hint.scale : hint.position;
    }

    /// Whether every channel with keys has the same key times (kept up to date by every
    /// change of keys; false may also mean "not known", which only costs separate searches).
    bool keyed_times_equal() const noexcept {
        const std::vector<float>* first = nullptr;
        for (const std::vector<float>* t : {&position_.times, &rotation_.times, &scale_.times}) {
            if (t->empty()) continue;
            if (!first)
                first = t;
            else if (*t != *first)
                return false;
        }
        return true;
    }
    std::size_t keyed_count() const noexcept {
        return std::size_t{!position_.times.empty()} + std::size_t{!rotation_.times.empty()} +
               std::size_t{!scale_.times.empty()};
    }

    static constexpr std::size_t slot(channel c) noexcept {
        return c == channel::rotation ? 1 : c == channel::scale ? 2 : 0;
    }

    status error(std::string_view what, std::string_view why, errc code = errc::invalid_argument) const {
        return {code, "transform track '" + name_ + "': " + std::string(what) + " " + std::string(why)};
    }

    /// "transform track 'hips': rotation key #3 (time 0.5) has a zero rotation quaternion"
    status key_error(errc code, std::string_view which, std::size_t index, float time, std::string_view why) const {
        const bool timed = is_finite(time);
        return {code, detail::join_text({"transform track '", name_, "': ", which, which.empty() ? "" : " ", "key #",
                                         std::to_string(index), timed ? " (time " : "",
                                         timed ? std::to_string(time) : std::string(), timed ? ")" : "", " ", why})};
    }

    // Why a key is unacceptable, or nullptr. `kind` names the channel. The bounds keep every
    // product sampling and blending form finite (docs/resource.md, "Limits").
    static const char* check_time(float time) noexcept {
        if (!is_finite(time)) return "has a non-finite time";
        return detail::within_time_bound(time) ? nullptr : "has a time beyond +-1e9 s";
    }
    static const char* check_value(const glm::vec3& v, const char* kind) noexcept {
        const bool scale = kind[0] == 's';
        if (!is_finite(v)) return scale ? "has a non-finite scale" : "has a non-finite position";
        if (!detail::within_key_bound(v))
            return scale ? "has a scale component beyond +-1e18" : "has a position component beyond +-1e18";
        return nullptr;
    }
    static const char* check_value(const glm::quat& q, const char*) noexcept {
        if (!is_finite(q)) return "has a non-finite rotation";
        if (q.w == 0.0f && q.x == 0.0f && q.y == 0.0f && q.z == 0.0f) return "has a zero rotation quaternion";
        return nullptr;  // any other finite quaternion normalises safely
    }
    template <class T>
    static const char* check_tangents(const T* in, const T* out) noexcept {
        if ((in && !is_finite(*in)) || (out && !is_finite(*out))) return "has a non-finite tangent";
        if ((in && !detail::within_key_bound(*in)) || (out && !detail::within_key_bound(*out)))
            return "has a tangent component beyond +-1e18";
        return nullptr;
    }

    static glm::vec3 stored(const glm::vec3& v) noexcept { return v; }
    static glm::quat stored(const glm::quat& q) noexcept { return detail::normalize_rotation(q); }

    template <class T>
    status insert_one(detail::key_channel<T>& c, const char* kind, float time, const T& value,
                      const std::type_identity_t<T>* in, const std::type_identity_t<T>* out);

    // A template only so that separate compilation can declare its instantiation extern
    // (docs/build_modes.md); Key is always transform_key.
    template <class Key>
    status insert_all(const Key& k, const transform_tangents* t);

    template <class T>
    status assign(detail::key_channel<T>& c, const char* kind, std::span<const float> times, std::span<const T> values,
                  std::span<const T> in, std::span<const T> out);

    static errc errc_of(const char* why) noexcept {
        const std::string_view w(why);
        if (w.find("non-finite") != std::string_view::npos) return errc::non_finite;
        if (w.find("beyond") != std::string_view::npos) return errc::out_of_range;
        return errc::invalid_argument;
    }
    static channel first_channel(channel mask) noexcept {
        return has_channel(mask, channel::position)   ? channel::position
               : has_channel(mask, channel::rotation) ? channel::rotation
                                                      : channel::scale;
    }

    std::string name_;
    name_hash hash_;
    channel_mask channels_;
    float tension_ = 0.5f;
    float weights_[3] = {1.0f, 1.0f, 1.0f};
    detail::key_channel<glm::vec3> position_;
    detail::key_channel<glm::quat> rotation_;
    detail::key_channel<glm::vec3> scale_;
    bool shared_times_ = true;       ///< see keyed_times_equal()
    channel keyed_ = channel::none;  ///< the channels with at least one key
    detail::track_revision revision_;
};

// Adding keys is defined out of the class body, so that separate compilation can leave it to
// the implementation unit (docs/build_modes.md).
template <class T>
status transform_track::insert_one(detail::key_channel<T>& c, const char* kind, float time, const T& value,
                                   const std::type_identity_t<T>* in, const std::type_identity_t<T>* out) {
    const char* why = check_time(time);
    if (!why) why = check_value(value, kind);
    if (!why) why = check_tangents(in, out);
    if (why) return key_error(errc_of(why), kind, c.times.size(), time, why);
    c.insert(time, stored(value), in, out);
    update_keyed();
    shared_times_ = keyed_count() <= 1;  // conservative: an exact check would cost O(n) per key
    return {};
}

template <class Key>
status transform_track::insert_all(const Key& k, const transform_tangents* t) {
    // The index reported is the key's number on the first channel it goes to.
    const std::size_t index = size(first_channel(channels_));
    const char* why = check_time(k.time);
    if (!why) why = check_value(k.position, "position");
    if (!why) why = check_value(k.rotation, "rotation");
    if (!why) why = check_value(k.scale, "scale");
    if (!why && t) why = check_tangents(&t->in_position, &t->out_position);
    if (!why && t) why = check_tangents(&t->in_rotation, &t->out_rotation);
    if (!why && t) why = check_tangents(&t->in_scale, &t->out_scale);
    if (why) return key_error(errc_of(why), "", index, k.time, why);
    // Equal time arrays stay equal when the same time goes into each of them.
    const channel keyed_before = keyed_;
    const bool stays_shared =
        shared_times_ && (keyed_before == channel::none || keyed_before == (channels_ & channel::all));
    if (has_channel(channels_, channel::position))
        position_.insert(k.time, k.position, t ? &t->in_position : nullptr, t ? &t->out_position : nullptr);
    if (has_channel(channels_, channel::rotation))
        rotation_.insert(k.time, stored(k.rotation), t ? &t->in_rotation : nullptr, t ? &t->out_rotation : nullptr);
    if (has_channel(channels_, channel::scale))
        scale_.insert(k.time, k.scale, t ? &t->in_scale : nullptr, t ? &t->out_scale : nullptr);
    update_keyed();
    shared_times_ = stays_shared || keyed_count() <= 1;
    return {};
}

template <class T>
status transform_track::assign(detail::key_channel<T>& c, const char* kind, std::span<const float> times,
                               std::span<const T> values, std::span<const T> in, std::span<const T> out) {
    const std::size_t n = times.size();
    if (values.size() != n || (!in.empty() && in.size() != n) || (!out.empty() && out.size() != n))
        return error(std::string(kind) + " keys:", std::to_string(n) + " times, " + std::to_string(values.size()) +
                                                       " values, " + std::to_string(in.size()) + " in and " +
                                                       std::to_string(out.size()) +
                                                       " out tangents (tangents must be absent or one per key)");
    if (n > 0xFFFFFFFEu) return error(std::string(kind) + " keys:", "too many keys for 32-bit key indices");
    // Validate in input order, so the error names the key as the caller numbered it.
    for (std::size_t i = 0; i < n; ++i) {
        const char* why = check_time(times[i]);
        if (!why) why = check_value(values[i], kind);
        if (!why) why = check_tangents(in.empty() ? nullptr : &in[i], out.empty() ? nullptr : &out[i]);
        if (why) return key_error(errc_of(why), kind, i, times[i], why);
    }
    // Sort a permutation once (stable: keys at equal times keep their input order).
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    if (!std::is_sorted(times.begin(), times.end()))
        std::stable_sort(order.begin(), order.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return times[a] < times[b]; });
    detail::key_channel<T> next;
    next.mode = c.mode;
    next.times.reserve(n);
    next.values.reserve(n);
    const bool tangents = !in.empty() || !out.empty();
    if (tangents) {
        next.in.reserve(n);
        next.out.reserve(n);
    }
    for (const std::uint32_t i : order) {
        next.times.push_back(times[i]);
        next.values.push_back(stored(values[i]));
        if (tangents) {
            next.in.push_back(in.empty() ? detail::zero_tangent<T>() : in[i]);
            next.out.push_back(out.empty() ? detail::zero_tangent<T>() : out[i]);
        }
    }
    c = std::move(next);
    update_keyed();
    shared_times_ = keyed_times_equal();  // O(n), within the O(n log n) of the bulk path
    return {};
}

#ifdef ANIM_DEFAULT_INSTANTIATION
ANIM_DEFAULT_INSTANTIATION status transform_track::insert_all<transform_key>(const transform_key&,
                                                                             const transform_tangents*);
ANIM_DEFAULT_INSTANTIATION status transform_track::insert_one<glm::vec3>(detail::key_channel<glm::vec3>&, const char*,
                                                                         float, const glm::vec3&, const glm::vec3*,
                                                                         const glm::vec3*);
ANIM_DEFAULT_INSTANTIATION status transform_track::insert_one<glm::quat>(detail::key_channel<glm::quat>&, const char*,
                                                                         float, const glm::quat&, const glm::quat*,
                                                                         const glm::quat*);
ANIM_DEFAULT_INSTANTIATION status transform_track::assign<glm::vec3>(detail::key_channel<glm::vec3>&, const char*,
                                                                     std::span<const float>, std::span<const glm::vec3>,
                                                                     std::span<const glm::vec3>,
                                                                     std::span<const glm::vec3>);
ANIM_DEFAULT_INSTANTIATION status transform_track::assign<glm::quat>(detail::key_channel<glm::quat>&, const char*,
                                                                     std::span<const float>, std::span<const glm::quat>,
                                                                     std::span<const glm::quat>,
                                                                     std::span<const glm::quat>);
#endif

}  // namespace anim
// ---- end anim/resource/transform_track.hpp ----

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <deque>
#include <memory>
#include <vector>

namespace anim::detail {

/// One track as the plan sees it, valid while the track's revision equals `revision`.
struct planned_track {
    const transform_track* track = nullptr;
    std::uint64_t revision = 0;
    /// True when the plan's loop may sample the track: all sampled channels linear (fast_slerp
    /// for rotations) on one set of key times. Otherwise the track samples itself.
    bool direct = false;
    /// Index of the first track of the run of consecutive direct tracks with the same key
    /// times as this one (its own index when it starts the run): one search per run.
    std::uint32_t times_group = 0;
    const float* times = nullptr;
    std::uint32_t key_count = 0;
    /// Values of the sampled channels; nullptr for a channel that is not sampled (unkeyed,
    /// not applied or of weight 0).
    const glm::vec3* positions = nullptr;
    const glm::quat* rotations = nullptr;
    const glm::vec3* scales = nullptr;
    float position_weight = 0.0f, rotation_weight = 0.0f, scale_weight = 0.0f;
    /// On the first track of a block (soa_block), the block's index in transform_plan::blocks;
    /// no_block on every other track.
    std::uint32_t block = no_block;
    static constexpr std::uint32_t no_block = 0xFFFFFFFFu;

    bool current(const transform_track& t) const noexcept { return track == &t && revision == t.revision(); }
};

/// One row of a block's keys: one float of each of four tracks (a lane per track).
struct alignas(16) soa_row {
    float lane[4];
};

/// Up to four consecutive direct tracks of one run (equal key times), sampled and blended
/// four at once (docs/benchmarks.md, "What changed, and why this way"). Their keys are the
/// plan's own copy, transposed: key k is the ten rows keys + 10 k .. keys + 10 k + 9, row r
/// holding float r of anim::transform (position, rotation in glm::quat's memory order,
/// scale) of each lane. Lanes past `lanes`, and channels a lane does not sample, hold the
/// identity and weight 0.
struct soa_block {
    std::uint32_t first_track = 0;  ///< index in transform_plan::tracks of lane 0
    std::uint32_t lanes = 0;        ///< 1 to 4
    std::uint32_t times_group = 0;  ///< the run's times_group
    std::uint32_t key_count = 0;
    std::size_t times = 0;  ///< offset of the run's key times in transform_plan::block_times
    std::size_t keys = 0;   ///< offset of key 0's first row in transform_plan::block_keys
    /// Channel weights per lane (position, rotation, scale); 0 where the channel is not sampled.
    soa_row weights[3] = {};
};

struct transform_plan {
    std::vector<planned_track> tracks;
    std::vector<soa_block> blocks;
    std::vector<float> block_times;   ///< a copy of each run's key times
    std::vector<soa_row> block_keys;  ///< the blocks' transposed keys

    static planned_track plan_one(const transform_track& t) {
        planned_track p;
        p.track = &t;
        p.revision = t.revision();
        const channel keyed = t.keyed_channels();
        if (keyed == channel::none || !t.keyed_channels_share_times()) return p;
        for (const channel c : {channel::position, channel::rotation, channel::scale})
            if (has_channel(keyed, c) && t.mode(c) != interpolation::linear) return p;
        p.direct = true;
        // Every keyed channel has the same times; the first one's serve all.
        const channel first = has_channel(keyed, channel::position)   ? channel::position
                              : has_channel(keyed, channel::rotation) ? channel::rotation
                                                                      : channel::scale;
        const auto times = t.times(first);
        p.times = times.data();
        p.key_count = static_cast<std::uint32_t>(times.size());
        if (has_channel(keyed, channel::position) && t.weight(channel::position) > 0.0f) {
            p.positions = t.positions().data();
            p.position_weight = t.weight(channel::position);
        }
        if (has_channel(keyed, channel::rotation) && t.weight(channel::rotation) > 0.0f) {
            p.rotations = t.rotations().data();
            p.rotation_weight = t.weight(channel::rotation);
        }
        if (has_channel(keyed, channel::scale) && t.weight(channel::scale) > 0.0f) {
            p.scales = t.scales().data();
            p.scale_weight = t.weight(channel::scale);
        }
        return p;
    }

    explicit transform_plan(const std::deque<transform_track>& all) {
        tracks.reserve(all.size());
        for (const auto& t : all) {
            planned_track p = plan_one(t);
            p.times_group = static_cast<std::uint32_t>(tracks.size());
            if (p.direct && !tracks.empty()) {
                const planned_track& before = tracks.back();
                if (before.direct && before.key_count == p.key_count &&
                    (before.times == p.times || std::equal(p.times, p.times + p.key_count, before.times)))
                    p.times_group = before.times_group;
            }
            tracks.push_back(p);
        }
#if ANIM_FAST_SLERP_SSE
        make_blocks();  // only the SSE2 path samples blocks
#endif
    }

    /// Cuts every run of direct tracks into blocks of four and copies their keys. The copy
    /// doubles the key memory of direct tracks; it is what lets one plan serve any number of
    /// instances from contiguous rows (docs/resource.md, "Revisions and the sampling plan").
    void make_blocks() {
        std::size_t rows = 0, times_total = 0;
        for (std::size_t i = 0; i < tracks.size(); ++i)
            if (tracks[i].direct) {
                if (tracks[i].times_group == i) times_total += tracks[i].key_count;
                const std::size_t in_run = i - tracks[i].times_group;
                if (in_run % 4 == 0) rows += std::size_t{10} * tracks[i].key_count;
            }
        block_keys.reserve(rows);
        block_times.reserve(times_total);
        for (std::size_t i = 0; i < tracks.size();) {
            if (!tracks[i].direct) {
                ++i;
                continue;
            }
            const std::uint32_t group = tracks[i].times_group;
            const std::size_t times_at = block_times.size();
            block_times.insert(block_times.end(), tracks[i].times, tracks[i].times + tracks[i].key_count);
            for (; i < tracks.size() && tracks[i].direct && tracks[i].times_group == group;) {
                soa_block b;
                b.first_track = static_cast<std::uint32_t>(i);
                b.times_group = group;
                b.key_count = tracks[i].key_count;
                b.times = times_at;
                b.keys = block_keys.size();
                while (b.lanes < 4 && i + b.lanes < tracks.size() && tracks[i + b.lanes].direct &&
                       tracks[i + b.lanes].times_group == group)
                    ++b.lanes;
                const transform identity;
                block_keys.resize(block_keys.size() + std::size_t{10} * b.key_count);
                for (std::uint32_t lane = 0; lane < b.lanes; ++lane) {
                    const planned_track& p = tracks[i + lane];
                    b.weights[0].lane[lane] = p.positions ? p.position_weight : 0.0f;
                    b.weights[1].lane[lane] = p.rotations ? p.rotation_weight : 0.0f;
                    b.weights[2].lane[lane] = p.scales ? p.scale_weight : 0.0f;
                }
                for (std::uint32_t k = 0; k < b.key_count; ++k) {
                    soa_row* key = block_keys.data() + b.keys + std::size_t{10} * k;
                    for (std::uint32_t lane = 0; lane < 4; ++lane) {
                        transform value = identity;
                        if (lane < b.lanes) {
                            const planned_track& p = tracks[i + lane];
                            if (p.positions) value.position = p.positions[k];
                            if (p.rotations) value.rotation = p.rotations[k];
                            if (p.scales) value.scale = p.scales[k];
                        }
                        float f[10];
                        static_assert(sizeof(transform) == sizeof f);
                        std::memcpy(f, &value, sizeof f);
                        for (int r = 0; r < 10; ++r) key[r].lane[lane] = f[r];
                    }
                }
                tracks[i].block = static_cast<std::uint32_t>(blocks.size());
                blocks.push_back(b);
                i += b.lanes;
            }
        }
    }

    /// Whether the plan still describes `all` exactly.
    bool current(const std::deque<transform_track>& all) const noexcept {
        if (all.size() != tracks.size()) return false;
        const planned_track* p = tracks.data();
        for (const auto& t : all)
            if (!(p++)->current(t)) return false;
        return true;
    }
};

/// An animation's plan, made on first request and again after a track changed. Requests from
/// several threads (controllers updating in parallel) are serialised; a plan handed out stays
/// alive while an instance holds it. Copies of the cache start empty.
/// The lock is an atomic flag that waits (C++20 atomic wait) rather than a std::mutex: it is
/// taken at bind time only, and <mutex> would add about 1,800 lines to every unit that
/// includes the library (docs/benchmarks.md, "Compile time (2026-12-25)").
class transform_plan_cache {
public:
    transform_plan_cache() = default;
    transform_plan_cache(const transform_plan_cache&) noexcept {}
    transform_plan_cache& operator=(const transform_plan_cache&) noexcept {
        const lock_guard lock(busy_);
        plan_.reset();
        return *this;
    }

    std::shared_ptr<const transform_plan> get(const std::deque<transform_track>& tracks) const {
        const lock_guard lock(busy_);
        if (!plan_ || !plan_->current(tracks)) plan_ = std::make_shared<const transform_plan>(tracks);
        return plan_;
    }

private:
    /// Holds `flag` while alive; a thread that finds it held sleeps until it is released.
    /// Unlocked also when the plan's construction throws.
    class lock_guard {
    public:
        explicit lock_guard(std::atomic_flag& flag) noexcept : flag_(flag) {
            while (flag_.test_and_set(std::memory_order_acquire)) flag_.wait(true, std::memory_order_relaxed);
        }
        lock_guard(const lock_guard&) = delete;
        lock_guard& operator=(const lock_guard&) = delete;
        ~lock_guard() {
            flag_.clear(std::memory_order_release);
            flag_.notify_one();
        }

    private:
        std::atomic_flag& flag_;
    };

    mutable std::atomic_flag busy_;  // clear: C++20 value-initialises it
    mutable std::shared_ptr<const transform_plan> plan_;
};

}  // namespace anim::detail
// ---- end anim/resource/transform_plan.hpp ----
// ---- begin anim/resource/track_name_index.hpp ----
// Lookup of an animation's tracks by name hash in O(1), so that building an animation of n
// tracks (an importer adds them one by one, each first looking for its name) is O(n), not
// O(n^2) (docs/resource.md, "Tracks and storage").


#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace anim::detail {

/// Positions of tracks in their family's list, chained per hash in the order they were added
/// (names whose hashes collide keep that order, so the first track of a hash stays the one a
/// lookup by hash alone finds).
class track_name_index {
public:
    static constexpr std::uint32_t none = 0xFFFFFFFFu;

    /// The first track with hash `h`, or `none`.
    std::uint32_t first(name_hash h) const {
        const auto it = chains_.find(h);
        return it == chains_.end() ? none : it->second.head;
    }
    /// The track after `i` with the same hash, or `none`.
    std::uint32_t next(std::uint32_t i) const noexcept { return next_[i]; }

    /// Records the track at position size() (the one just appended) under `h`. Allocates
    /// first and links last, so a failed allocation leaves the index as it was.
    void add(name_hash h) {
        const auto i = static_cast<std::uint32_t>(next_.size());
        // Geometric growth (reserving one more each time would copy the array per track).
        if (next_.size() == next_.capacity()) next_.reserve(next_.empty() ? 8 : 2 * next_.size());
        const auto [it, created] = chains_.try_emplace(h, chain{i, i});
        next_.push_back(none);
        if (!created) {
            next_[it->second.tail] = i;
            it->second.tail = i;
        }
    }
    /// Forgets the track added last (rolls back an add whose track could not be appended).
    void remove_last(name_hash h) noexcept {
        const auto i = static_cast<std::uint32_t>(next_.size() - 1);
        next_.pop_back();
        const auto it = chains_.find(h);
        if (it->second.head == i) {
            chains_.erase(it);
            return;
        }
        // The chain is in position order: its element before `i` is the new tail.
        std::uint32_t p = it->second.head;
        while (next_[p] != i) p = next_[p];
        next_[p] = none;
        it->second.tail = p;
    }

    std::size_t size() const noexcept { return next_.size(); }

private:
    struct chain {
        std::uint32_t head, tail;
    };
    std::unordered_map<name_hash, chain> chains_;
    std::vector<std::uint32_t> next_;  ///< per track
};

}  // namespace anim::detail
// ---- end anim/resource/track_name_index.hpp ----
// ---- begin anim/resource/sync_marker.hpp ----
// Sync markers: named points of an animation's cycle ("left foot down") by which the followers
// of a sync group line up with their leader (docs/sync.md, "Sync markers").


#include <algorithm>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim {

struct sync_marker {
    std::string name;
    name_hash hash = hash_name("");  ///< of name, computed when added so that nothing hashes per frame
    float time = 0.0f;
};

namespace detail {

/// Markers kept sorted by time; at equal times in the order added.
class sync_marker_list {
public:
    /// `owner` names the animation in errors; `length` is its current length.
    status add(std::string_view owner, std::string_view name, float time, float length) {
        const auto who = [&] {
            return std::string("animation '").append(owner).append("': sync marker '").append(name).append("'");
        };
        if (name.empty())
            return {errc::invalid_argument,
                    std::string("animation '").append(owner).append("': a sync marker needs a name")};
        if (!is_finite(time)) return {errc::non_finite, who().append(" has a non-finite time")};
        if (time < 0.0f || time > length)
            return {errc::out_of_range, who()
                                            .append(" at time ")
                                            .append(std::to_string(time))
                                            .append(" lies outside [0, ")
                                            .append(std::to_string(length))
                                            .append("]")};
        const auto at = std::upper_bound(markers_.begin(), markers_.end(), time,
                                         [](float t, const sync_marker& m) { return t < m.time; });
        markers_.insert(at, sync_marker{std::string(name), hash_name(name), time});
        return {};
    }
    /// For animation::validate(): every marker still inside [0, length].
    status check(std::string_view owner, float length) const {
        for (const auto& m : markers_)
            if (m.time < 0.0f || m.time > length)
                return {errc::out_of_range, std::string("animation '")
                                                .append(owner)
                                                .append("': sync marker '")
                                                .append(m.name)
                                                .append("' at time ")
                                                .append(std::to_string(m.time))
                                                .append(" lies outside [0, ")
                                                .append(std::to_string(length))
                                                .append("]")};
        return {};
    }
    std::span<const sync_marker> view() const noexcept { return markers_; }

private:
    std::vector<sync_marker> markers_;
};

}  // namespace detail
}  // namespace anim
// ---- end anim/resource/sync_marker.hpp ----
// ---- begin anim/resource/trigger.hpp ----
// Trigger points: payloads attached to times that fire when playback crosses them.

#include <algorithm>
#include <span>
#include <vector>

namespace anim {

template <class Payload>
struct trigger {
    float time = 0.0f;
    Payload payload{};
};

namespace detail {

/// Calls f(trigger) for every trigger whose time lies in the interval travelled from `from`
/// to `to` (from excluded, to included). `wrapped` means the step crossed the loop seam
/// (moving forward past `max` back to `min`, or backward past `min` to `max`); a step of a
/// whole cycle or more (`full_cycle`) crosses every trigger, each reported once.
template <class Payload, class F>
void for_each_crossed(std::span<const trigger<Payload>> triggers, float from, float to, bool forward, bool wrapped,
                      bool full_cycle, float min, float max, F&& f) {
    auto in_open_closed = [](float t, float lo, float hi) { return t > lo && t <= hi; };
    auto in_closed_open = [](float t, float lo, float hi) { return t >= lo && t < hi; };
    for (const auto& tr : triggers) {
        const float t = tr.time;
        bool hit;
        if (full_cycle) {
            hit = t >= min && t <= max;
        } else if (forward) {
            hit = wrapped ? (in_open_closed(t, from, max) || (t >= min && t <= to)) : in_open_closed(t, from, to);
        } else {
            hit = wrapped ? (in_closed_open(t, min, from) || (t >= to && t <= max)) : in_closed_open(t, to, from);
        }
        if (hit) f(tr);
    }
}

/// A ping-pong step that bounced once (docs/sync.md, "Ping-pong"): from -> `end` in the
/// direction `forward`, then back from `end` to `to`. A trigger passed on both legs is
/// reported once, on the first, so a step still reports each trigger at most once.
template <class Payload, class F>
void for_each_crossed_bounce(std::span<const trigger<Payload>> triggers, float from, float end, float to, bool forward,
                             F&& f) {
    for (const auto& tr : triggers) {
        const float t = tr.time;
        const bool first = forward ? (t > from && t <= end) : (t >= end && t < from);
        const bool second = forward ? (t >= to && t < end) : (t > end && t <= to);
        if (first || second) f(tr);
    }
}

}  // namespace detail

}  // namespace anim
// ---- end anim/resource/trigger.hpp ----
// ---- begin anim/resource/variant_track.hpp ----
// Variant track: keys {time, value} whose values all share one type from a compile-time list.
// Values live in one contiguous std::vector<T> inside a std::variant of vectors, so a track
// costs one allocation per array and sampling never converts types. The work that depends on
// the value type (sampling, blending, reading keys) goes through a small table of functions
// per type, made where a track of that type is created: a unit that never creates a string
// track never compiles string sampling (docs/benchmarks.md, "Compile time"). For the same
// reason the key arrays are not a std::variant of vectors: they live in raw storage that the
// table creates, copies and destroys, so destroying an animation does not compile the
// destruction of 13 kinds of vector either.

// ---- begin anim/resource/variant_blend.hpp ----
// Blending one sampled variant-track value into the slot of its target: the step every
// variant track takes per frame, written once for one value type. Variant tracks call it
// through their per-type operations (resource/variant_track.hpp), so a unit compiles it only
// for the value types whose tracks it creates (docs/benchmarks.md, "Compile time").

// ---- begin anim/policies/blending.hpp ----
// Blending policy: how a sampled value combines with what earlier instances wrote (docs/controller.md, "Applying to the scene").
// The default defers to value_traits<T>, the customisation point for user types.

// ---- begin anim/policies/channel_tag.hpp ----
// Which channel a blending policy is combining: position and scale are both glm::vec3, so the
// policy receives one of these tags as its last argument and may treat them differently
// (docs/controller.md, "Policies").

namespace anim {

struct position_tag {};  ///< a transform track's position
struct rotation_tag {};  ///< a transform track's rotation
struct scale_tag {};     ///< a transform track's scale
struct variant_tag {};   ///< a variant track's value (any type of the value type list)

}  // namespace anim
// ---- end anim/policies/channel_tag.hpp ----

#include <type_traits>

namespace anim {

/// Every function takes the channel's tag (channel_tag.hpp) last; the defaults treat all
/// channels alike.
struct default_blending {
    /// Lerp blend of a later instance. Values that cannot interpolate are replaced whenever the
    /// weight is positive, like step tracks.
    template <class T, class Channel>
    ANIM_INLINE static void lerp(T& current, const T& sample, float weight, bool step, Channel) {
        if (weight >= 1.0f || step || !value_traits<T>::interpolable)
            current = sample;
        else
            current = value_traits<T>::lerp(current, sample, weight);
    }

    /// Additive blend: current + (sample - reference) * weight. Types without a meaningful
    /// addition (bool, string) are left unchanged.
    template <class T, class Channel>
    static void add(T& current, const T& sample, const T& reference, float weight, Channel) {
        if constexpr (value_traits<T>::additive)
            current = value_traits<T>::add_difference(current, sample, reference, weight);
    }
};

/// default_blending with exact slerp for rotations (the default uses fast_slerp, see
/// docs/resource.md): `struct my_policies : anim::default_policies { using blending =
/// anim::exact_rotation_blending; };`
struct exact_rotation_blending : default_blending {
    template <class T, class Channel>
    static void lerp(T& current, const T& sample, float weight, bool step, Channel c) {
        if constexpr (std::is_same_v<T, glm::quat>) {
            if (weight >= 1.0f || step)
                current = sample;
            else
                current = value_traits<glm::quat>::exact_lerp(current, sample, weight);
        } else {
            default_blending::lerp(current, sample, weight, step, c);
        }
    }
    template <class T, class Channel>
    static void add(T& current, const T& sample, const T& reference, float weight, Channel c) {
        if constexpr (std::is_same_v<T, glm::quat>)
            current = value_traits<glm::quat>::exact_add_difference(current, sample, reference, weight);
        else
            default_blending::add(current, sample, reference, weight, c);
    }
};

}  // namespace anim
// ---- end anim/policies/blending.hpp ----

#include <type_traits>
#include <variant>

namespace anim::detail {

/// One variant target's value being accumulated this pass.
template <class Value>
struct variant_slot {
    Value value;
    Value scratch;  ///< the sampled value; kept across frames so strings keep their storage
    /// value_traits<T>::finite for the type `value` holds, set by the track that wrote it.
    bool (*finite)(const Value&) = nullptr;
    bool written = false;
    bool reported = false;  ///< a non-finite result was reported already
};

/// value_traits<T>::finite of a variant that holds a T.
template <class T, class Value>
bool variant_value_finite(const Value& v) {
    return value_traits<T>::finite(*std::get_if<T>(&v));
}

/// The blending policies whose variant blending the tracks' per-type operations carry
/// (index into them); -1 for any other policy, which the controller dispatches itself.
template <class Blending>
inline constexpr int builtin_blending_index = -1;
template <>
inline constexpr int builtin_blending_index<default_blending> = 0;
template <>
inline constexpr int builtin_blending_index<exact_rotation_blending> = 1;
inline constexpr int builtin_blending_count = 2;

/// Blends `sampled` into the slot: the pass's first writer (or a writer of another type)
/// copies, later ones blend with the policy's lerp; additive tracks add sample - reference
/// to what an earlier track wrote. `reference` is the track's first key (unused for bool).
template <class Blending, class T, class Value>
void blend_variant_value(variant_slot<Value>& t, const T& sampled, const T* reference, float weight, bool additive,
                         bool step) {
    T* value = std::get_if<T>(&t.value);
    if (additive) {
        if (t.written && value) {
            if constexpr (std::is_same_v<T, bool>)
                (void)reference;  // bool has no difference to add
            else
                Blending::add(*value, sampled, *reference, weight, variant_tag{});
        }
    } else if (!t.written || !value) {
        if (value)
            *value = sampled;
        else
            t.value.template emplace<T>(sampled);
        t.finite = &variant_value_finite<T, Value>;
        t.written = true;
    } else {
        Blending::lerp(*value, sampled, weight, step, variant_tag{});
    }
}

}  // namespace anim::detail
// ---- end anim/resource/variant_blend.hpp ----

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace anim {

template <class ValueTypes>
class basic_variant_track;

template <class... Ts>
class basic_variant_track<type_list<Ts...>> {
    struct ops_type;  // the operations of one value type (below)

public:
    using value_types = type_list<Ts...>;
    using value_type = std::variant<Ts...>;

    template <class T>
    static constexpr bool holds_type = value_types::template contains<T>;

    /// Creates a track whose keys have the type at `type_index` in the list (every type's
    /// operations are compiled where this is used; prefer the typed constructor).
    basic_variant_track(std::string name, std::size_t type_index, interpolation mode = interpolation::linear)
        : basic_variant_track(std::move(name), value_kind::at(type_index), mode) {}

    /// One type of the list, as a run-time value that carries the type's operations:
    /// value_kind::of<T>() compiles only T's, value_kind::at(index) every type's.
    class value_kind {
    public:
        template <class T>
        requires holds_type<T>
        static value_kind of() noexcept { return value_kind(ops_for<T>()); }
        /// An index past the list gives the first type (a programming error).
        static value_kind at(std::size_t index) noexcept { return value_kind(ops_at(index)); }
        std::size_t index() const noexcept { return ops_->index; }

    private:
        friend basic_variant_track;
        explicit value_kind(const ops_type* ops) noexcept : ops_(ops) {}
        const ops_type* ops_;
    };
    /// Creates a track whose keys have the type `kind` names.
    basic_variant_track(std::string name, value_kind kind, interpolation mode = interpolation::linear)
        : name_(std::move(name)), hash_(hash_name(name_)), mode_(mode), ops_(kind.ops_) {
        ops_->construct(*this);
    }
    /// Creates a track whose keys have type T.
    template <class T>
    requires holds_type<T> basic_variant_track(std::string name, std::in_place_type_t<T>,
                                               interpolation mode = interpolation::linear)
        : basic_variant_track(std::move(name), value_kind::template of<T>(), mode) {}

    basic_variant_track(const basic_variant_track& other);
    basic_variant_track(basic_variant_track&& other) noexcept;
    basic_variant_track& operator=(const basic_variant_track& other);
    basic_variant_track& operator=(basic_variant_track&& other) noexcept;
    ~basic_variant_track() { ops_->destroy(*this); }

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }
    std::size_t type_index() const noexcept { return ops_->index; }
    const char* type_name() const noexcept { return type_name_of(ops_->index); }
    template <class T>
    bool holds() const noexcept {
        static_assert(holds_type<T>, "T is not in this track's value type list");
        return ops_->index == value_types::template index_of<T>;
    }

    interpolation mode() const noexcept { return mode_; }
    void set_interpolation(interpolation mode) noexcept { mode_ = mode; }
    /// The mode used after falling back for types that cannot interpolate.
    interpolation effective_mode() const noexcept { return ops_->effective_mode(mode_); }
    float tension() const noexcept { return tension_; }
    status set_tension(float tension) {
        if (!is_finite(tension)) return {errc::non_finite, "variant track '" + name_ + "': tension is not finite"};
        tension_ = tension;
        return {};
    }

    float weight() const noexcept { return weight_; }
    status set_weight(float w) {
        if (!(w >= 0.0f && w <= 1.0f))  // also rejects NaN
            return {errc::invalid_argument, "variant track '" + name_ + "': weight must lie in [0, 1]"};
        weight_ = w;
        return {};
    }

    std::size_t size() const noexcept { return times_.size(); }
    bool empty() const noexcept { return times_.empty(); }
    std::span<const float> times() const noexcept { return times_; }

    /// Typed view of the values; precondition holds<T>(). For bool this is the
    /// std::vector<bool> itself: it is bit-packed, so no span can view it.
    template <class T>
    decltype(auto) values() const noexcept {
        static_assert(holds_type<T>, "T is not in this track's value type list");
        if (!holds<T>()) bad_type_access();
        const auto& v = typed_values<T>();
        if constexpr (std::is_same_v<T, bool>)
            return (v);
        else
            return std::span<const T>(v);
    }

    value_type value(std::size_t i) const { return ops_->value(*this, i); }

    /// True once a key was added with tangents (interpolation::cubic uses them).
    bool has_tangents() const noexcept { return has_tangents_; }
    /// Tangents of key `i` (value per second), read-only; a track without tangents gives the
    /// type's zero, which is what cubic sampling uses for it. Precondition: i < size().
    value_type in_tangent(std::size_t i) const { return ops_->tangent(*this, in_tangents_, i); }
    value_type out_tangent(std::size_t i) const { return ops_->tangent(*this, out_tangents_, i); }

    /// Adds a key of statically known type; a run-time type mismatch is an error.
    template <class T>
    requires holds_type<T> status add_key(float time, const T& value) {
        return insert<T>(time, value, nullptr, nullptr);
    }
    /// Adds a key with glTF-style in/out tangents (per second) for interpolation::cubic.
    template <class T>
    requires holds_type<T> status add_key(float time, const T& value, const T& in_tangent, const T& out_tangent) {
        return insert<T>(time, value, &in_tangent, &out_tangent);
    }
    /// Adds a key whose type is known only at run time.
    status add_key(float time, const value_type& value) {
        return std::visit([&]<class T>(const T& v) { return insert<T>(time, v, nullptr, nullptr); }, value);
    }
    /// Convenience for string tracks.
    status add_key(float time, const char* text) requires holds_type<std::string> {
        return insert<std::string>(time, std::string(text), nullptr, nullptr);
    }

    /// Replaces all keys with `times` / `values` (and optional tangents, empty or one per
    /// key). Input in any order: stable-sorted by time and validated once (O(n log n)); on
    /// any error nothing changes and the message names the key by its index in the input.
    template <class T>
    requires holds_type<T> status set_keys(std::span<const float> times, std::span<const T> values,
                                           std::span<const T> in_tangents = {}, std::span<const T> out_tangents = {}) {
        return assign<T>(times, values, in_tangents, out_tangents);
    }
    /// The same bulk path for values whose type is known only at run time (a reader's): every
    /// value and tangent must hold the track's type, else errc::type_mismatch naming the key.
    /// Compiles every type's key adding, like add_key(float, const value_type&).
    status set_keys(std::span<const float> times, std::span<const value_type> values,
                    std::span<const value_type> in_tangents = {}, std::span<const value_type> out_tangents = {});

    /// Samples into `out`, reusing its storage when it already holds the track's type (no
    /// allocation per frame for strings once their capacity suffices).
    void sample(float t, float length, bool looped, frame_hint& hint, value_type& out) const {
        if (times_.empty()) return;
        ops_->sample(*this, find_segment(times_, t, length, looped, hint), looped, out);
    }

    /// What the controller calls per frame and track: samples at `t` and blends the value
    /// into `slot` with the built-in blending policy `blending`
    /// (detail::builtin_blending_index). Precondition: !empty().
    void blend_into(int blending, float t, float length, bool looped, frame_hint& hint,
                    detail::variant_slot<value_type>& slot, float weight, bool additive) const {
        ops_->blend[blending](*this, find_segment(times_, t, length, looped, hint), looped, slot, weight, additive);
    }

    template <class T>
    T sample_as(float t, float length, bool looped, frame_hint& hint) const {
        static_assert(holds_type<T>, "T is not in this track's value type list");
        if (!holds<T>()) bad_type_access();
        const auto& values = typed_values<T>();
        return sample_typed<T>(values, find_segment(times_, t, length, looped, hint), looped);
    }

    value_type sample(float t, float length, bool looped, frame_hint& hint) const {
        value_type out;
        sample(t, length, looped, hint, out);
        return out;
    }

    /// The first key's value: the reference that additive blending subtracts.
    value_type reference() const { return times_.empty() ? value_type{} : value(0); }

    static const char* type_name_of(std::size_t index) noexcept {
        return value_type_name_at(static_cast<const value_types*>(nullptr), index);
    }

private:
    /// Room for one std::vector<T> of the track's type, built and destroyed by ops_.
    struct vector_storage {
        alignas(std::max({alignof(std::vector<Ts>)...})) unsigned char bytes[std::max({sizeof(std::vector<Ts>)...})];
    };
    using tangent_storage = vector_storage;

    template <class T>
    static std::vector<T>& as(vector_storage& s) noexcept {
        return *std::launder(reinterpret_cast<std::vector<T>*>(s.bytes));
    }
    template <class T>
    static const std::vector<T>& as(const vector_storage& s) noexcept {
        return *std::launder(reinterpret_cast<const std::vector<T>*>(s.bytes));
    }

    /// What std::get does for a type the variant does not hold.
    [[noreturn]] static void bad_type_access() {
#if ANIM_HAS_EXCEPTIONS
        throw std::bad_variant_access();
#else
        std::abort();
#endif
    }

    /// The operations that depend on the track's value type, one table per type.
    struct ops_type {
        std::size_t index;                        ///< of the type in the list
        void (*construct)(basic_variant_track&);  ///< empty keys, no tangents
        /// Builds `to`'s arrays as copies of `from`'s (has_tangents_ already copied).
        void (*copy)(basic_variant_track& to, const basic_variant_track& from);
        void (*move)(basic_variant_track& to, basic_variant_track& from) noexcept;
        void (*destroy)(basic_variant_track&) noexcept;
        interpolation (*effective_mode)(interpolation requested) noexcept;
        void (*sample)(const basic_variant_track&, const key_segment&, bool looped, value_type& out);
        value_type (*value)(const basic_variant_track&, std::size_t i);
        value_type (*tangent)(const basic_variant_track&, const tangent_storage&, std::size_t i);
        void (*blend[detail::builtin_blending_count])(const basic_variant_track&, const key_segment&, bool looped,
                                                      detail::variant_slot<value_type>&, float weight, bool additive);
    };

    template <class T>
    const std::vector<T>& typed_values() const noexcept {
        return as<T>(values_);
    }

    template <class T>
    static void construct_of(basic_variant_track& track) {
        ::new (static_cast<void*>(track.values_.bytes)) std::vector<T>();
    }
    template <class T>
    static void copy_of(basic_variant_track& to, const basic_variant_track& from) {
        // Copies first, so that a failed allocation leaves nothing half built.
        std::vector<T> values(as<T>(from.values_)), in, out;
        if (from.has_tangents_) {
            in = as<T>(from.in_tangents_);
            out = as<T>(from.out_tangents_);
        }
        ::new (static_cast<void*>(to.values_.bytes)) std::vector<T>(std::move(values));
        if (from.has_tangents_) {
            ::new (static_cast<void*>(to.in_tangents_.bytes)) std::vector<T>(std::move(in));
            ::new (static_cast<void*>(to.out_tangents_.bytes)) std::vector<T>(std::move(out));
        }
    }
    template <class T>
    static void move_of(basic_variant_track& to, basic_variant_track& from) noexcept {
        ::new (static_cast<void*>(to.values_.bytes)) std::vector<T>(std::move(as<T>(from.values_)));
        if (from.has_tangents_) {
            ::new (static_cast<void*>(to.in_tangents_.bytes)) std::vector<T>(std::move(as<T>(from.in_tangents_)));
            ::new (static_cast<void*>(to.out_tangents_.bytes)) std::vector<T>(std::move(as<T>(from.out_tangents_)));
        }
    }
    template <class T>
    static void destroy_of(basic_variant_track& track) noexcept {
        using vector = std::vector<T>;
        as<T>(track.values_).~vector();
        if (track.has_tangents_) {
            as<T>(track.in_tangents_).~vector();
            as<T>(track.out_tangents_).~vector();
        }
    }

    template <class T>
    static interpolation effective_mode_of(interpolation requested) noexcept {
        return effective_interpolation<T>(requested);
    }
    template <class T>
    static void sample_of(const basic_variant_track& track, const key_segment& seg, bool looped, value_type& out) {
        const auto& values = track.typed_values<T>();
        T* slot = std::get_if<T>(&out);
        if (!slot) slot = &out.template emplace<T>();
        // Copy-assigning a key reuses the slot's storage (strings); building a new value
        // through sample_typed would allocate every frame.
        if (seg.first == seg.second || effective_interpolation<T>(track.mode_) == interpolation::step)
            *slot = values[seg.first];
        else
            *slot = track.sample_typed<T>(values, seg, looped);
    }
    template <class T>
    static value_type value_of(const basic_variant_track& track, std::size_t i) {
        return value_type(std::in_place_type<T>, track.typed_values<T>()[i]);
    }
    template <class T>
    static value_type tangent_of(const basic_variant_track& track, const tangent_storage& tangents, std::size_t i) {
        if (track.has_tangents_) return value_type(std::in_place_type<T>, T(as<T>(tangents)[i]));
        return value_type(std::in_place_type<T>, zero_of(T(track.typed_values<T>()[i])));
    }
    template <class Blending, class T>
    static void blend_of(const basic_variant_track& track, const key_segment& seg, bool looped,
                         detail::variant_slot<value_type>& slot, float weight, bool additive) {
        sample_of<T>(track, seg, looped, slot.scratch);
        const T* reference = nullptr;
        if constexpr (!std::is_same_v<T, bool>) reference = track.typed_values<T>().data();
        detail::blend_variant_value<Blending>(slot, *std::get_if<T>(&slot.scratch), reference, weight, additive,
                                              effective_interpolation<T>(track.mode_) == interpolation::step);
    }
    /// exact_rotation_blending differs from the default only for rotations.
    template <class T>
    static constexpr auto exact_blend_of() noexcept {
        if constexpr (std::is_same_v<T, glm::quat>)
            return &blend_of<exact_rotation_blending, T>;
        else
            return &blend_of<default_blending, T>;
    }
    static_assert(detail::builtin_blending_index<default_blending> == 0 &&
                  detail::builtin_blending_index<exact_rotation_blending> == 1);
    /// The table of T. A function defined out of the class body, so that separate
    /// compilation can declare it extern for the default value types (resource/animation.hpp):
    /// a unit that creates a track then compiles none of its functions (docs/build_modes.md).
    template <class T>
    static const ops_type* ops_for() noexcept;

    template <class T>
    T sample_typed(const std::vector<T>& values, const key_segment& seg, bool looped) const {
        // std::vector<bool> is bit-packed and cannot become a span; bool always samples as
        // step, which is the key at the segment start.
        if constexpr (std::is_same_v<T, bool>) {
            (void)looped;
            return values[seg.first];
        } else {
            std::span<const T> in, out;
            if (has_tangents_) {
                in = as<T>(in_tangents_);
                out = as<T>(out_tangents_);
            }
            return sample_channel<T>(values, in, out, effective_interpolation<T>(mode_), tension_, looped, seg);
        }
    }

    static const ops_type* ops_at(std::size_t index) noexcept {
        // Reaching an index past the list is a programming error: fall back to the first type.
        if (index >= sizeof...(Ts)) index = 0;
        const ops_type* found = nullptr;
        std::size_t i = 0;
        ((found = i++ == index ? ops_for<Ts>() : found), ...);
        return found;
    }

    /// "variant track 'x': key #3 (time 0.5) has a non-finite value"
    status key_error(errc code, std::size_t index, float time, std::string_view why) const {
        const bool timed = is_finite(time);
        return {code,
                detail::join_text({"variant track '", name_, "': key #", std::to_string(index), timed ? " (time " : "",
                                   timed ? std::to_string(time) : std::string(), timed ? ")" : "", " ", why})};
    }

    template <class T>
    status type_error(std::size_t index) const {
        return {errc::type_mismatch,
                detail::join_text({"variant track '", name_, "': key #", std::to_string(index), " has type ",
                                   value_type_name<T>(), " but the track holds ", type_name()})};
    }

    /// The first problem of one key, or ok.
    template <class T>
    status check_key(std::size_t index, float time, const T& value, const T* in_tangent, const T* out_tangent) const {
        // The bounds keep every product sampling and blending form finite (docs/resource.md).
        if (!is_finite(time)) return key_error(errc::non_finite, index, time, "has a non-finite time");
        if (!detail::within_time_bound(time))
            return key_error(errc::out_of_range, index, time, "has a time beyond +-1e9 s");
        if (!value_traits<T>::finite(value)) return key_error(errc::non_finite, index, time, "has a non-finite value");
        if constexpr (std::is_same_v<T, glm::quat>) {
            if (value == glm::quat(0.0f, 0.0f, 0.0f, 0.0f))
                return key_error(errc::invalid_argument, index, time, "has a zero rotation quaternion");
        } else if (!detail::within_key_bound(value)) {
            return key_error(errc::out_of_range, index, time, "has a value component beyond +-1e18");
        }
        if ((in_tangent && !value_traits<T>::finite(*in_tangent)) ||
            (out_tangent && !value_traits<T>::finite(*out_tangent)))
            return key_error(errc::non_finite, index, time, "has a non-finite tangent");
        if ((in_tangent && !detail::within_key_bound(*in_tangent)) ||
            (out_tangent && !detail::within_key_bound(*out_tangent)))
            return key_error(errc::out_of_range, index, time, "has a tangent component beyond +-1e18");
        return {};
    }

    /// The value as stored: rotations are normalised, everything else is kept.
    template <class T>
    static T stored(const T& value) {
        if constexpr (std::is_same_v<T, glm::quat>)
            return detail::normalize_rotation(value);
        else
            return value;
    }

    template <class T>
    status assign(std::span<const float> times, std::span<const T> values, std::span<const T> in,
                  std::span<const T> out);

    template <class T>
    status insert(float time, const T& value_in, const T* in_tangent, const T* out_tangent);

    template <class T>
    status assign_variants(std::span<const float> times, std::span<const value_type> values,
                           std::span<const value_type> in, std::span<const value_type> out);

    template <class T>
    static T zero_of(const T& v) {
        if constexpr (detail::linear_space<T>)
            return static_cast<T>(v - v);
        else
            return T{};
    }

    std::string name_;
    name_hash hash_;
    interpolation mode_;
    float tension_ = 0.5f;
    float weight_ = 1.0f;
    std::vector<float> times_;
    const ops_type* ops_;  ///< of the track's value type; builds and destroys the arrays below
    vector_storage values_;
    // Tangents exist only once a key was added with them (same type as values_).
    vector_storage in_tangents_, out_tangents_;
    bool has_tangents_ = false;
};

template <class... Ts>
template <class T>
auto basic_variant_track<type_list<Ts...>>::ops_for() noexcept -> const ops_type* {
    static constexpr ops_type ops{value_types::template index_of<T>,
                                  &construct_of<T>,
                                  &copy_of<T>,
                                  &move_of<T>,
                                  &destroy_of<T>,
                                  &effective_mode_of<T>,
                                  &sample_of<T>,
                                  &value_of<T>,
                                  &tangent_of<T>,
                                  {&blend_of<default_blending, T>, exact_blend_of<T>()}};
    return &ops;
}

template <class... Ts>
basic_variant_track<type_list<Ts...>>::basic_variant_track(const basic_variant_track& other)
    : name_(other.name_),
      hash_(other.hash_),
      mode_(other.mode_),
      tension_(other.tension_),
      weight_(other.weight_),
      times_(other.times_),
      ops_(other.ops_),
      has_tangents_(other.has_tangents_) {
    ops_->copy(*this, other);
}

template <class... Ts>
basic_variant_track<type_list<Ts...>>::basic_variant_track(basic_variant_track&& other) noexcept
    : name_(std::move(other.name_)),
      hash_(other.hash_),
      mode_(other.mode_),
      tension_(other.tension_),
      weight_(other.weight_),
      times_(std::move(other.times_)),
      ops_(other.ops_),
      has_tangents_(other.has_tangents_) {
    ops_->move(*this, other);
}

template <class... Ts>
auto basic_variant_track<type_list<Ts...>>::operator=(const basic_variant_track& other) -> basic_variant_track& {
    if (this != &other) *this = basic_variant_track(other);
    return *this;
}

template <class... Ts>
auto basic_variant_track<type_list<Ts...>>::operator=(basic_variant_track&& other) noexcept -> basic_variant_track& {
    if (this == &other) return *this;
    ops_->destroy(*this);
    name_ = std::move(other.name_);
    hash_ = other.hash_;
    mode_ = other.mode_;
    tension_ = other.tension_;
    weight_ = other.weight_;
    times_ = std::move(other.times_);
    ops_ = other.ops_;
    has_tangents_ = other.has_tangents_;
    ops_->move(*this, other);
    return *this;
}

// Adding keys is defined out of the class body, so that separate compilation can leave it to
// the implementation unit for the default value types (docs/build_modes.md).
template <class... Ts>
template <class T>
status basic_variant_track<type_list<Ts...>>::assign(std::span<const float> times, std::span<const T> values,
                                                     std::span<const T> in, std::span<const T> out) {
    if (!holds<T>()) return type_error<T>(0);
    auto* current = &as<T>(values_);
    const std::size_t n = times.size();
    if (values.size() != n || (!in.empty() && in.size() != n) || (!out.empty() && out.size() != n))
        return {errc::invalid_argument, "variant track '" + name_ + "': set_keys got " + std::to_string(n) +
                                            " times, " + std::to_string(values.size()) + " values, " +
                                            std::to_string(in.size()) + " in and " + std::to_string(out.size()) +
                                            " out tangents (tangents must be absent or one per key)"};
    if (n > 0xFFFFFFFEu)
        return {errc::invalid_argument, "variant track '" + name_ + "': too many keys for 32-bit key indices"};
    for (std::size_t i = 0; i < n; ++i)
        if (auto s =
                check_key<T>(i, times[i], values[i], in.empty() ? nullptr : &in[i], out.empty() ? nullptr : &out[i]);
            !s)
            return s;
    // One stable sort of a permutation: keys at equal times keep their input order.
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    if (!std::is_sorted(times.begin(), times.end()))
        std::stable_sort(order.begin(), order.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return times[a] < times[b]; });
    std::vector<float> new_times;
    std::vector<T> new_values;
    new_times.reserve(n);
    new_values.reserve(n);
    for (const std::uint32_t i : order) {
        new_times.push_back(times[i]);
        new_values.push_back(stored(values[i]));
    }
    const bool tangents = !in.empty() || !out.empty();
    std::vector<T> new_in, new_out;
    if (tangents) {
        new_in.reserve(n);
        new_out.reserve(n);
        for (const std::uint32_t i : order) {
            new_in.push_back(in.empty() ? zero_of(values[i]) : in[i]);
            new_out.push_back(out.empty() ? zero_of(values[i]) : out[i]);
        }
    }
    // Everything is built: commit.
    times_ = std::move(new_times);
    *current = std::move(new_values);
    if (tangents && has_tangents_) {
        as<T>(in_tangents_) = std::move(new_in);
        as<T>(out_tangents_) = std::move(new_out);
    } else if (tangents) {
        ::new (static_cast<void*>(in_tangents_.bytes)) std::vector<T>(std::move(new_in));
        ::new (static_cast<void*>(out_tangents_.bytes)) std::vector<T>(std::move(new_out));
        has_tangents_ = true;
    } else if (has_tangents_) {
        using vector = std::vector<T>;
        as<T>(in_tangents_).~vector();
        as<T>(out_tangents_).~vector();
        has_tangents_ = false;
    }
    return {};
}

template <class... Ts>
status basic_variant_track<type_list<Ts...>>::set_keys(std::span<const float> times, std::span<const value_type> values,
                                                       std::span<const value_type> in,
                                                       std::span<const value_type> out) {
    status result;
    const std::size_t index = ops_->index;
    std::size_t i = 0;
    ((i++ == index ? (void)(result = assign_variants<Ts>(times, values, in, out)) : (void)0), ...);
    return result;
}

template <class... Ts>
template <class T>
status basic_variant_track<type_list<Ts...>>::assign_variants(std::span<const float> times,
                                                              std::span<const value_type> values,
                                                              std::span<const value_type> in,
                                                              std::span<const value_type> out) {
    // Unpacked into typed arrays (one copy, O(n)), then the typed bulk path checks the rest.
    // bool has no contiguous std::vector, so its arrays are plain ones.
    using array = std::conditional_t<std::is_same_v<T, bool>, std::unique_ptr<bool[]>, std::vector<T>>;
    const auto unpack = [&](std::span<const value_type> from, array& to, const char* what) -> status {
        if constexpr (std::is_same_v<T, bool>)
            to = std::make_unique<bool[]>(from.size());
        else
            to.reserve(from.size());
        for (std::size_t k = 0; k < from.size(); ++k) {
            const T* v = std::get_if<T>(&from[k]);
            if (!v)
                return {errc::type_mismatch, "variant track '" + name_ + "': " + what + " #" + std::to_string(k) +
                                                 " has type " + type_name_of(from[k].index()) +
                                                 " but the track holds " + type_name()};
            if constexpr (std::is_same_v<T, bool>)
                to[k] = *v;
            else
                to.push_back(*v);
        }
        return {};
    };
    const auto view = [](const array& a, std::size_t n) {
        if constexpr (std::is_same_v<T, bool>) {
            return std::span<const bool>(a.get(), n);
        } else {
            (void)n;
            return std::span<const T>(a);
        }
    };
    array typed_values, typed_in, typed_out;
    if (auto s = unpack(values, typed_values, "key"); !s) return s;
    if (auto s = unpack(in, typed_in, "key in-tangent"); !s) return s;
    if (auto s = unpack(out, typed_out, "key out-tangent"); !s) return s;
    return assign<T>(times, view(typed_values, values.size()), view(typed_in, in.size()), view(typed_out, out.size()));
}

template <class... Ts>
template <class T>
status basic_variant_track<type_list<Ts...>>::insert(float time, const T& value_in, const T* in_tangent,
                                                     const T* out_tangent) {
    if (!holds<T>()) return type_error<T>(times_.size());
    auto* values = &as<T>(values_);
    if (auto s = check_key<T>(times_.size(), time, value_in, in_tangent, out_tangent); !s) return s;
    const T value = stored(value_in);

    // Appending in time order is the common case; test the end first to keep it O(1).
    const auto at =
        times_.empty() || times_.back() <= time
            ? static_cast<std::ptrdiff_t>(times_.size())
            : static_cast<std::ptrdiff_t>(std::upper_bound(times_.begin(), times_.end(), time) - times_.begin());
    const bool with_tangents = in_tangent != nullptr;
    if (with_tangents && !has_tangents_) {
        // First key with tangents: earlier keys get zero tangents.
        const T zero = zero_of(value);
        std::vector<T> in(times_.size(), zero), out(times_.size(), zero);
        ::new (static_cast<void*>(in_tangents_.bytes)) std::vector<T>(std::move(in));
        ::new (static_cast<void*>(out_tangents_.bytes)) std::vector<T>(std::move(out));
        has_tangents_ = true;
    }
    auto* ins = has_tangents_ ? &as<T>(in_tangents_) : nullptr;
    times_.insert(times_.begin() + at, time);
    values->insert(values->begin() + at, value);
    if (ins) {
        auto& outs = as<T>(out_tangents_);
        ins->insert(ins->begin() + at, in_tangent ? *in_tangent : zero_of(value));
        outs.insert(outs.begin() + at, out_tangent ? *out_tangent : zero_of(value));
    }
    return {};
}

/// A variant track whose value type is known at compile time: add_key only accepts exactly
/// T, so adding a key of another type does not compile.
template <class T, class Track>
class typed_variant_track {
public:
    explicit typed_variant_track(Track* track = nullptr) noexcept : track_(track) {}

    template <class U>
    requires std::same_as<std::remove_cvref_t<U>, T> status add_key(float time, U&& value) {
        return track_->template add_key<T>(time, value);
    }
    template <class U>
    requires std::same_as<std::remove_cvref_t<U>, T> status add_key(float time, U&& value, const T& in_tangent,
                                                                    const T& out_tangent) {
        return track_->template add_key<T>(time, value, in_tangent, out_tangent);
    }

    /// Bulk path: replaces all keys (see basic_variant_track::set_keys).
    status set_keys(std::span<const float> times, std::span<const T> values, std::span<const T> in_tangents = {},
                    std::span<const T> out_tangents = {}) {
        return track_->template set_keys<T>(times, values, in_tangents, out_tangents);
    }

    Track& track() const noexcept { return *track_; }
    Track* operator->() const noexcept { return track_; }

private:
    Track* track_;
};

}  // namespace anim
// ---- end anim/resource/variant_track.hpp ----

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <iterator>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

class compact_animation;    // resource/compact/compact_animation.hpp
struct compact_context;     // resource/compact/compact_animation.hpp
struct compact_lane_block;  // resource/compact/compact_animation.hpp
namespace detail {
struct compact_form_access;  // resource/compact/attach_compact.hpp

/// How a controller samples a compact form: through pointers, set by attach_compact, so that
/// only a unit that attaches a compact form compiles its decoding (docs/compact_clips.md,
/// "Cost"). The one instance is detail::compact_decoding (resource/compact/attach_compact.hpp);
/// each call is the compact_animation member of the same name and returns whether it sampled.
struct compact_sampler {
    bool (*sample)(const compact_animation& form, compact_context& context, std::span<transform> out, float time,
                   bool looped);
    bool (*sample_track)(const compact_animation& form, std::size_t track, float time, bool looped, transform& out);
    bool (*sample_lanes)(const compact_animation& form, compact_context& context, const soa_block* blocks,
                         compact_lane_block* out, std::size_t count, float time, bool looped);
    /// Sizes `context` and `lanes` for the blocks of `plan` (bind time); false if a block lies
    /// beyond the form's tracks (nothing changed).
    bool (*make_lanes)(const compact_animation& form, const transform_plan& plan, compact_context& context,
                       std::vector<compact_lane_block>& lanes);
};
}  // namespace detail

/// The value types variant tracks, node variables and attributes support by default. Extend
/// it with `default_value_types::append<my_type>`.
using default_value_types = type_list<float, double, int, std::int64_t, bool, glm::vec2, glm::vec3, glm::vec4,
                                      glm::ivec2, glm::ivec3, glm::quat, colour, std::string>;

template <class ValueTypes = default_value_types>
class basic_animation {
    static_assert(value_type_list<ValueTypes>, "ValueTypes must be an anim::type_list<...> without duplicates");

public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using variant_track = basic_variant_track<ValueTypes>;
    using trigger_type = trigger<value_type>;

    basic_animation() = default;
    explicit basic_animation(std::string name);
    basic_animation(const basic_animation&) = default;
    basic_animation(basic_animation&&) = default;
    basic_animation& operator=(const basic_animation&) = default;
    basic_animation& operator=(basic_animation&&) = default;
    ~basic_animation();

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }
    void set_name(std::string name) {
        name_ = std::move(name);
        hash_ = hash_name(name_);
    }

    float length() const noexcept { return length_; }
    status set_length(float length);

    // --- transform tracks --------------------------------------------------------------

    /// Creates the track, or returns the existing one of that name. References stay valid
    /// while tracks are added.
    transform_track& add_transform_track(std::string_view name, channel_mask channels = channel::all);
    const transform_track* find_transform_track(std::string_view name) const {
        return find_in(transform_tracks_, transform_index_, hash_name(name), name);
    }
    const transform_track* find_transform_track(name_hash hash) const {
        return find_in(transform_tracks_, transform_index_, hash);
    }
    const std::deque<transform_track>& transform_tracks() const noexcept { return transform_tracks_; }
    /// What controllers sample the transform tracks through (resource/transform_plan.hpp):
    /// made on first use and again after a track changed; safe to call from several threads.
    std::shared_ptr<const detail::transform_plan> sampling_plan() const { return plan_cache_.get(transform_tracks_); }

    // --- variant tracks ----------------------------------------------------------------

    /// Creates a track of type T (or returns the existing one of that name and type). A
    /// track of another type with that name is an error.
    template <class T>
    result<typed_variant_track<T, variant_track>> add_variant_track(std::string_view name,
                                                                    interpolation mode = interpolation::linear) {
        static_assert(ValueTypes::template contains<T>, "T is not in the animation's value type list");
        // Only T's sampling and blending are compiled here (resource/variant_track.hpp).
        auto track = add_variant_track_of_kind(name, variant_track::value_kind::template of<T>(), mode);
        if (!track) return track.error();
        return typed_variant_track<T, variant_track>(*track);
    }

    /// Run-time typed variant: `type_index` is the position in the value type list.
    result<variant_track*> add_variant_track(std::string_view name, std::size_t type_index,
                                             interpolation mode = interpolation::linear);
    const variant_track* find_variant_track(std::string_view name) const {
        return find_in(variant_tracks_, variant_index_, hash_name(name), name);
    }
    const variant_track* find_variant_track(name_hash hash) const {
        return find_in(variant_tracks_, variant_index_, hash);
    }
    const std::deque<variant_track>& variant_tracks() const noexcept { return variant_tracks_; }

    // --- triggers ------------------------------------------------------------------------

    status add_trigger(float time, value_type payload);
    /// Bulk path: adds all of `triggers` in one step, sorted once (O(n log n) for any input
    /// order). The result equals adding them one by one in input order: at equal times the
    /// existing triggers come first, then the new ones in input order. Atomic: on an error
    /// (naming the trigger by its index in `triggers`) nothing changes.
    status add_triggers(std::vector<trigger_type> triggers);
    std::span<const trigger_type> triggers() const noexcept { return triggers_; }

    // --- sync markers (docs/sync.md, "Sync markers") ----------------------------------------

    /// Adds a named marker at `time`, which must be finite and within [0, length]; the list
    /// stays sorted by time (equal times keep the order added). Nothing changes on error.
    status add_sync_marker(std::string_view name, float time) { return markers_.add(name_, name, time, length_); }
    std::span<const sync_marker> sync_markers() const noexcept { return markers_.view(); }

    /// Checks the whole resource: every track has keys (a transform track on at least one
    /// channel) and every key time and trigger lies in [0, length]. Returns the first problem found, naming the track and key.
    status validate() const;

    /// The quantised form of the transform tracks that controllers sample instead of them,
    /// or null; set only through anim::attach_compact, which checks it against the tracks
    /// (docs/compact_clips.md, "Playing compact clips").
    const std::shared_ptr<const compact_animation>& compact_form() const noexcept { return compact_; }
    /// How controllers sample compact_form(): null exactly when it is null.
    const detail::compact_sampler* compact_sampler() const noexcept { return compact_ ? compact_sampler_ : nullptr; }

private:
    friend struct detail::compact_form_access;
    transform_track* find_transform_track_mutable(name_hash hash, std::string_view name) {
        return const_cast<transform_track*>(find_in(transform_tracks_, transform_index_, hash, name));
    }

    static const char* channel_label(channel c) noexcept {
        return c == channel::rotation ? "rotation " : c == channel::scale ? "scale " : "position ";
    }

    /// `keys` prefixes the key number ("rotation " for a transform channel, "" otherwise);
    /// an empty list is an error only when `keys` is empty (a transform channel may be unkeyed).
    status check_times(const char* family, const std::string& track, std::span<const float> times,
                       const char* keys = "") const {
        const std::string where = std::string(family) + " '" + track + "' of animation '" + name_ + "'";
        if (times.empty() && keys[0] == '\0') return {errc::empty_track, where + " has no keys"};
        for (std::size_t i = 0; i < times.size(); ++i)
            if (times[i] < 0.0f || times[i] > length_)
                return {errc::out_of_range, where + ": " + keys + "key #" + std::to_string(i) + " at time " +
                                                std::to_string(times[i]) + " lies outside [0, " +
                                                std::to_string(length_) + "]"};
        return {};
    }

    // O(1) through the index, whatever the number of tracks (docs/resource.md).
    template <class Track>
    static const Track* find_in(const std::deque<Track>& tracks, const detail::track_name_index& index, name_hash hash,
                                std::string_view name) {
        for (auto i = index.first(hash); i != detail::track_name_index::none; i = index.next(i))
            if (tracks[i].name() == name) return &tracks[i];
        return nullptr;
    }
    template <class Track>
    static const Track* find_in(const std::deque<Track>& tracks, const detail::track_name_index& index,
                                name_hash hash) {
        const auto i = index.first(hash);
        return i == detail::track_name_index::none ? nullptr : &tracks[i];
    }
    /// Appends a track and indexes it; on failure neither changes.
    template <class Track, class... Args>
    static Track& append(std::deque<Track>& tracks, detail::track_name_index& index, name_hash hash, Args&&... args) {
        index.add(hash);
#if ANIM_HAS_EXCEPTIONS
        try {
            return tracks.emplace_back(std::forward<Args>(args)...);
        } catch (...) {
            index.remove_last(hash);
            throw;
        }
#else
        return tracks.emplace_back(std::forward<Args>(args)...);
#endif
    }

    std::string name_;
    name_hash hash_ = hash_name("");
    float length_ = 0.0f;
    std::deque<transform_track> transform_tracks_;
    std::deque<variant_track> variant_tracks_;
    detail::track_name_index transform_index_, variant_index_;  ///< positions in the deques by name hash

    result<variant_track*> add_variant_track_of_kind(std::string_view name, typename variant_track::value_kind kind,
                                                     interpolation mode);
    std::vector<trigger_type> triggers_;
    detail::sync_marker_list markers_;
    detail::transform_plan_cache plan_cache_;  ///< copies start empty
    /// The compact form (attach_compact.hpp); copies share it, it is immutable.
    std::shared_ptr<const compact_animation> compact_;
    const detail::compact_sampler* compact_sampler_ = nullptr;  ///< set with compact_
};

// Defined out of the class body, like the other calls that do work below, so that separate
// compilation leaves them to the implementation unit (docs/build_modes.md).
template <class ValueTypes>
basic_animation<ValueTypes>::basic_animation(std::string name) : name_(std::move(name)), hash_(hash_name(name_)) {}

template <class ValueTypes>
basic_animation<ValueTypes>::~basic_animation() = default;

template <class ValueTypes>
status basic_animation<ValueTypes>::set_length(float length) {
    if (!is_finite(length)) return {errc::non_finite, "animation '" + name_ + "': length is not finite"};
    if (length < 0.0f)
        return {errc::invalid_argument, "animation '" + name_ + "': length " + std::to_string(length) + " is negative"};
    if (length > max_key_time)  // the bound of key times (docs/resource.md, "Limits")
        return {errc::out_of_range, "animation '" + name_ + "': length " + std::to_string(length) + " is beyond 1e9 s"};
    length_ = length;
    return {};
}

template <class ValueTypes>
auto basic_animation<ValueTypes>::add_transform_track(std::string_view name, channel_mask channels)
    -> transform_track& {
    const name_hash hash = hash_name(name);
    if (auto* existing = find_transform_track_mutable(hash, name)) return *existing;
    return append(transform_tracks_, transform_index_, hash, std::string(name), channels);
}

template <class ValueTypes>
status basic_animation<ValueTypes>::add_trigger(float time, value_type payload) {
    if (!is_finite(time))
        return {errc::non_finite,
                "animation '" + name_ + "': trigger #" + std::to_string(triggers_.size()) + " has a non-finite time"};
    auto at = std::upper_bound(triggers_.begin(), triggers_.end(), time,
                               [](float t, const trigger_type& tr) { return t < tr.time; });
    triggers_.insert(at, trigger_type{time, std::move(payload)});
    return {};
}

template <class ValueTypes>
status basic_animation<ValueTypes>::add_triggers(std::vector<trigger_type> triggers) {
    for (std::size_t i = 0; i < triggers.size(); ++i)
        if (!is_finite(triggers[i].time))
            return {errc::non_finite, "animation '" + name_ + "': add_triggers: trigger #" + std::to_string(i) +
                                          " has a non-finite time"};
    const auto by_time = [](const trigger_type& a, const trigger_type& b) { return a.time < b.time; };
    std::stable_sort(triggers.begin(), triggers.end(), by_time);
    triggers_.reserve(triggers_.size() + triggers.size());  // the only step that may fail
    const auto old_end = static_cast<std::ptrdiff_t>(triggers_.size());
    std::move(triggers.begin(), triggers.end(), std::back_inserter(triggers_));
    // Stable: at equal times the existing triggers stay before the new ones.
    std::inplace_merge(triggers_.begin(), triggers_.begin() + old_end, triggers_.end(), by_time);
    return {};
}

template <class ValueTypes>
status basic_animation<ValueTypes>::validate() const {
    for (const auto& t : transform_tracks_) {
        if (t.empty())
            return {errc::empty_track, "transform track '" + t.name() + "' of animation '" + name_ + "' has no keys"};
        for (const channel c : {channel::position, channel::rotation, channel::scale})
            if (auto s = check_times("transform track", t.name(), t.times(c), channel_label(c)); !s) return s;
    }
    for (const auto& t : variant_tracks_)
        if (auto s = check_times("variant track", t.name(), t.times()); !s) return s;
    for (std::size_t i = 0; i < triggers_.size(); ++i)
        if (triggers_[i].time < 0.0f || triggers_[i].time > length_)
            return {errc::out_of_range, "animation '" + name_ + "': trigger #" + std::to_string(i) + " at time " +
                                            std::to_string(triggers_[i].time) + " lies outside [0, " +
                                            std::to_string(length_) + "]"};
    return markers_.check(name_, length_);
}

template <class ValueTypes>
auto basic_animation<ValueTypes>::add_variant_track(std::string_view name, std::size_t type_index, interpolation mode)
    -> result<variant_track*> {
    if (type_index >= ValueTypes::size)
        return status{errc::out_of_range, "variant track '" + std::string(name) + "': type index " +
                                              std::to_string(type_index) + " is not in the value type list"};
    return add_variant_track_of_kind(name, variant_track::value_kind::at(type_index), mode);
}

template <class ValueTypes>
auto basic_animation<ValueTypes>::add_variant_track_of_kind(std::string_view name,
                                                            typename variant_track::value_kind kind, interpolation mode)
    -> result<variant_track*> {
    const std::size_t type_index = kind.index();
    const name_hash hash = hash_name(name);
    if (auto* existing = const_cast<variant_track*>(find_in(variant_tracks_, variant_index_, hash, name))) {
        if (existing->type_index() != type_index)
            return status{errc::duplicate_name, "variant track '" + std::string(name) + "' already exists with type " +
                                                    existing->type_name() + ", requested " +
                                                    variant_track::type_name_of(type_index)};
        return existing;
    }
    return &append(variant_tracks_, variant_index_, hash, std::string(name), kind, mode);
}

using animation = basic_animation<>;

#ifdef ANIM_DEFAULT_INSTANTIATION
ANIM_DEFAULT_INSTANTIATION class basic_animation<default_value_types>;
ANIM_DEFAULT_INSTANTIATION class basic_variant_track<default_value_types>;
// Adding keys of each default value type to a variant track (add_key<T>, set_keys<T>), and the
// table of each type's sampling and blending; the list repeats default_value_types above.
static_assert(default_value_types::size == 13, "list every default value type below");
#define ANIM_VARIANT_TRACK_KEYS(T)                                                                                   \
    ANIM_DEFAULT_INSTANTIATION status basic_variant_track<default_value_types>::insert<T>(float, const T&, const T*, \
                                                                                          const T*);                 \
    ANIM_DEFAULT_INSTANTIATION status basic_variant_track<default_value_types>::assign<T>(                           \
        std::span<const float>, std::span<const T>, std::span<const T>, std::span<const T>);                         \
    ANIM_DEFAULT_INSTANTIATION const basic_variant_track<default_value_types>::ops_type*                             \
    basic_variant_track<default_value_types>::ops_for<T>() noexcept
ANIM_VARIANT_TRACK_KEYS(float);
ANIM_VARIANT_TRACK_KEYS(double);
ANIM_VARIANT_TRACK_KEYS(int);
ANIM_VARIANT_TRACK_KEYS(std::int64_t);
ANIM_VARIANT_TRACK_KEYS(bool);
ANIM_VARIANT_TRACK_KEYS(glm::vec2);
ANIM_VARIANT_TRACK_KEYS(glm::vec3);
ANIM_VARIANT_TRACK_KEYS(glm::vec4);
ANIM_VARIANT_TRACK_KEYS(glm::ivec2);
ANIM_VARIANT_TRACK_KEYS(glm::ivec3);
ANIM_VARIANT_TRACK_KEYS(glm::quat);
ANIM_VARIANT_TRACK_KEYS(colour);
ANIM_VARIANT_TRACK_KEYS(std::string);
#undef ANIM_VARIANT_TRACK_KEYS
#endif

}  // namespace anim
// ---- end anim/resource/animation.hpp ----
// ---- begin anim/resource/compact/attach_compact.hpp ----
// Attaching a compact clip to the float clip it was built from, so that controllers sample the
// compact form of the transform tracks (docs/compact_clips.md, "Playing compact clips").

// ---- begin anim/resource/compact/compact_animation.hpp ----
// A clip in quantised storage, sampled straight from its 16-bit codes: channels that kept the
// same frames share one frame list (a group) and one key search per sample, values are packed
// per channel kind, keys in forward order (docs/compact_clips.md, "Quantised storage" and
// "Sampling").

// ---- begin anim/resource/compact/quantize.hpp ----
// Quantisation of compact clips: rotations as smallest-three in 48 bits, vectors as 16 bits
// per component against a range (docs/compact_clips.md, "Quantised storage").


#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace anim::compact {

/// Largest value of a 15-bit rotation component code, and of a 16-bit vector code.
inline constexpr std::uint16_t rotation_code_max = 32766;  // even: 0 is exact
inline constexpr std::uint16_t vector_code_max = 65535;
/// The three smallest components of a unit quaternion lie in [-1/sqrt2, 1/sqrt2].
inline constexpr float smallest_three_bound = 0.70710678f;

/// One rotation in three 16-bit words: words 0..2 hold the three smaller components in
/// 15 bits each (in x, y, z, w order, skipping the largest); bit 15 of words 0 and 1 holds
/// the index (0..3) of the largest component, high bit first; bit 15 of word 2 is 0. The
/// largest component is made positive (q and -q are the same rotation), so it needs no sign.
using packed_rotation = std::array<std::uint16_t, 3>;

ANIM_INLINE std::uint16_t encode_unit(float v, float lo, float extent, std::uint16_t code_max) noexcept {
    if (!(extent > 0.0f)) return 0;
    const float f = (v - lo) / extent * static_cast<float>(code_max);
    // NaN and out-of-range values land on the nearest end (written so NaN gives 0).
    const float c = f > 0.0f ? std::min(f, static_cast<float>(code_max)) : 0.0f;
    return static_cast<std::uint16_t>(c + 0.5f);
}
ANIM_INLINE float decode_unit(std::uint16_t code, float lo, float extent, std::uint16_t code_max) noexcept {
    return lo + static_cast<float>(code) * (extent / static_cast<float>(code_max));
}

inline packed_rotation encode_rotation(glm::quat q) noexcept {
    const float c[4] = {q.x, q.y, q.z, q.w};
    std::uint16_t largest = 0;
    for (std::uint16_t i = 1; i < 4; ++i)
        if (std::abs(c[i]) > std::abs(c[largest])) largest = i;
    const float sign = c[largest] < 0.0f ? -1.0f : 1.0f;
    packed_rotation out{};
    std::size_t w = 0;
    for (std::size_t i = 0; i < 4; ++i) {
        if (i == largest) continue;
        out[w++] = encode_unit(sign * c[i], -smallest_three_bound, 2.0f * smallest_three_bound, rotation_code_max);
    }
    out[0] = static_cast<std::uint16_t>(out[0] | ((largest >> 1) << 15));
    out[1] = static_cast<std::uint16_t>(out[1] | ((largest & 1u) << 15));
    return out;
}

/// Any three words decode to a unit quaternion: the largest component is rebuilt as
/// sqrt(1 - a^2 - b^2 - c^2), which makes the four unit-length by construction; only a sum of
/// squares above 1 (damaged words: the largest becomes 0) needs the normalisation, so a damaged
/// clip cannot produce NaN either (docs/compact_clips.md, "Quantised storage").
ANIM_INLINE glm::quat decode_rotation(const std::uint16_t* words) noexcept {
    const unsigned largest = (static_cast<unsigned>(words[0] >> 15) << 1) | static_cast<unsigned>(words[1] >> 15);
    constexpr float step = 2.0f * smallest_three_bound / static_cast<float>(rotation_code_max);
    const float a = static_cast<float>(words[0] & 0x7fffu) * step - smallest_three_bound;
    const float b = static_cast<float>(words[1] & 0x7fffu) * step - smallest_three_bound;
    const float c = static_cast<float>(words[2] & 0x7fffu) * step - smallest_three_bound;
    const float rest = 1.0f - (a * a + b * b + c * c);
    glm::quat q;
    if (rest > 0.0f) {
        const float big = std::sqrt(rest);
        switch (largest) {
        case 0: q = glm::quat(c, big, a, b); break;
        case 1: q = glm::quat(c, a, big, b); break;
        case 2: q = glm::quat(c, a, b, big); break;
        default: q = glm::quat(big, a, b, c); break;
        }
        return q;
    }
    // The sum of squares is at least 1 (never 0): normalise the three, the largest is 0.
    const float inv = 1.0f / std::sqrt(1.0f - rest);
    switch (largest) {
    case 0: q = glm::quat(c * inv, 0.0f, a * inv, b * inv); break;
    case 1: q = glm::quat(c * inv, a * inv, 0.0f, b * inv); break;
    case 2: q = glm::quat(c * inv, a * inv, b * inv, 0.0f); break;
    default: q = glm::quat(0.0f, a * inv, b * inv, c * inv); break;
    }
    return q;
}

/// Angle between two rotations in radians, accurate down to 1e-7 rad (an acos of the dot
/// product in float loses everything below ~7e-4 rad, where quantisation errors lie).
inline float rotation_error(const glm::quat& a, const glm::quat& b) noexcept {
    const glm::dquat d = glm::conjugate(glm::dquat(a)) * glm::dquat(b);
    const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    return static_cast<float>(2.0 * std::atan2(v, std::abs(d.w)));
}

}  // namespace anim::compact
// ---- end anim/resource/compact/quantize.hpp ----

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

/// One list of key frames, shared by every channel that kept exactly these frames:
/// `count` frame indices from `first` of compact_parts::frames, in time order.
struct compact_group {
    std::uint32_t first = 0;
    std::uint32_t count = 0;
};

/// Marks a channel without keys (compact_channel::group).
inline constexpr std::uint32_t compact_no_group = 0xffffffffu;

/// One channel of one compact track: the keys of frame group `group`, whose values are
/// `count` keys from index `first` of the clip's value array for that channel kind.
/// Positions and scales decode against `min` and `extent`.
struct compact_channel {
    std::uint32_t group = compact_no_group;  ///< compact_no_group: not keyed (sampling leaves it untouched)
    std::uint32_t first = 0;
    std::uint32_t count = 0;  ///< the group's key count (0 when not keyed); set by from_parts
    bool step = false;        ///< hold each key (interpolation::step) instead of interpolating
    glm::vec3 min{0.0f};
    glm::vec3 extent{0.0f};
    glm::vec3 unit{0.0f};  ///< extent / 65535, one code step; set by from_parts, not stored
};

struct compact_track {
    std::string name;
    compact_channel position, rotation, scale;
};

/// Everything a compact clip stores, as the binary form lays it out (docs/compact_clips.md,
/// "Binary form"). Frames are key times in frames of `frame_rate`, one list per group;
/// values are three 16-bit words per key (compact::encode_rotation, compact::encode_unit).
struct compact_parts {
    std::string name;
    float length = 0.0f;
    float frame_rate = 30.0f;
    float error_bound = 0.0f;
    float quantisation_error = 0.0f;
    std::vector<compact_track> tracks;
    std::vector<compact_group> groups;
    std::vector<std::uint16_t> frames;
    std::vector<std::uint16_t> positions, rotations, scales;
};

/// Where one instance stands in one frame group: the last key found (forward playback
/// continues from it) and the segment of the latest sample, which every channel of the
/// group reads; `fresh` when that segment differs from the sample before (its channels
/// decode their keys again), `shifted` when it starts at the key the one before ended at
/// (forward playback: the channels decode only the new second key).
struct compact_cursor {
    std::uint32_t index = 0;
    std::uint32_t a = 0xffffffffu, b = 0xffffffffu;  ///< no segment yet: the first sample decodes
    float factor = 0.0f;
    bool fresh = true;
    bool shifted = false;
    /// Frame positions in [start, next) stay in this segment, at factor (f - origin) *
    /// inv_span (an empty range for a wrap segment and before the first sample; a held key
    /// has inv_span 0 and an infinite end).
    float start = 0.0f, next = -1.0f, origin = 0.0f, inv_span = 0.0f;
};

/// The two decoded keys of the current segment of one track's channels.
struct compact_track_keys {
    glm::vec3 position[2]{};
    glm::quat rotation[2]{};
    glm::vec3 scale[2]{};
};

/// What one playing instance of one compact clip keeps between samples
/// (docs/compact_clips.md, "Sampling"): a cursor per frame group and the decoded keys of
/// every track's current segment, so that a sample in the same segment as the one before
/// only interpolates. compact_animation::make_context() sizes it; it belongs to that clip
/// (sampling another clip with it starts it afresh).
struct compact_context {
    std::vector<compact_cursor> cursors;
    std::vector<compact_track_keys> keys;
    const void* clip = nullptr;  ///< the clip the cached keys come from
    bool looped = false;         ///< the mode of the latest sample (a held key's shortcut depends on it)
    /// For sample_lanes: per block of `blocks`, the one frame group that all its channels of
    /// more than one key are in (compact_block_static: none has more than one key;
    /// compact_no_group: no such group), as compact_animation::block_groups gives it; empty:
    /// every block takes the lane-by-lane path (docs/compact_clips.md, "Block frames").
    std::vector<std::uint32_t> block_groups;
    const void* blocks = nullptr;  ///< the blocks block_groups was made for
    bool single_fresh = true;      ///< a group of one key moved this sample (its lanes decode)
};

/// compact_context::block_groups of a block whose channels all hold one key (or none).
inline constexpr std::uint32_t compact_block_static = 0xfffffffeu;

/// The decoded keys of the current segments of the four tracks of one sampling-plan block
/// (resource/transform_plan.hpp), lane l for the block's track l, in the block's row layout
/// (row r: float r of anim::transform), with each lane's factor per channel: what the
/// controller's four-wide paths interpolate instead of the plan's float keys
/// (docs/compact_clips.md, "Playing compact clips"). A lane without a track or a channel
/// without keys holds the identity at factor 0; `hold` is all ones where the rotation keeps
/// key 0 (a step channel or a held key), as compact_animation::sample does.
struct alignas(16) compact_lane_block {
    detail::soa_row key[2][10];
    detail::soa_row factor[3];  ///< position, rotation, scale
    alignas(16) std::int32_t hold[4];

    compact_lane_block() noexcept {
        const transform identity;
        float f[10];
        static_assert(sizeof(transform) == sizeof f);
        std::memcpy(f, &identity, sizeof f);
        for (int r = 0; r < 10; ++r)
            for (int l = 0; l < 4; ++l) key[0][r].lane[l] = key[1][r].lane[l] = f[r];
        for (auto& row : factor)
            for (float& x : row.lane) x = 0.0f;
        for (std::int32_t& h : hold) h = -1;
    }
};

class compact_animation {
public:
    compact_animation() = default;

    /// Checks every size, index and value of `parts` (so that sampling can trust them) and
    /// takes them over. An error says what and where.
    static result<compact_animation> from_parts(compact_parts parts) {
        const auto bad = [](std::string what) {
            return status{errc::invalid_argument, "compact clip: " + std::move(what)};
        };
        if (!(parts.length >= 0.0f) || !std::isfinite(parts.length)) return bad("length is not finite and >= 0");
        if (!(parts.frame_rate > 0.0f) || !std::isfinite(parts.frame_rate))
            return bad("frame rate is not finite and positive");
        // Frame positions up to the length must stay finite and within the 16-bit index.
        if (!(parts.length * parts.frame_rate <= 65535.0f)) return bad("length exceeds frame index 65535");
        if (!(parts.error_bound >= 0.0f) || !std::isfinite(parts.error_bound) || !(parts.quantisation_error >= 0.0f) ||
            !std::isfinite(parts.quantisation_error))
            return bad("error bound is not finite and >= 0");
        const std::vector<std::uint16_t>* values[3] = {&parts.positions, &parts.rotations, &parts.scales};
        static constexpr const char* kinds[3] = {"position", "rotation", "scale"};
        for (std::size_t c = 0; c < 3; ++c)
            if (values[c]->size() % 3 != 0) return bad(std::string(kinds[c]) + " values are not three words per key");
        for (std::size_t k = 0; k < parts.rotations.size() / 3; ++k)
            if (parts.rotations[3 * k + 2] & 0x8000u)
                return bad(std::string("rotation key ").append(std::to_string(k)).append(" has its spare bit set"));
        for (std::size_t g = 0; g < parts.groups.size(); ++g) {
            const compact_group& group = parts.groups[g];
            const std::string where = std::string("frame group ").append(std::to_string(g));
            if (std::uint64_t{group.first} + group.count > parts.frames.size())
                return bad(where + ": frames " + std::to_string(group.first) + ".." +
                           std::to_string(std::uint64_t{group.first} + group.count) + " beyond the " +
                           std::to_string(parts.frames.size()) + " stored");
            if (group.count == 0) return bad(where + " has no frames");
            for (std::size_t k = 1; k < group.count; ++k)
                if (parts.frames[group.first + k] < parts.frames[group.first + k - 1])
                    return bad(where + ": key " + std::to_string(k) + " precedes the key before it");
        }
        for (std::size_t t = 0; t < parts.tracks.size(); ++t) {
            compact_track& track = parts.tracks[t];
            compact_channel* channels[3] = {&track.position, &track.rotation, &track.scale};
            for (std::size_t c = 0; c < 3; ++c) {
                compact_channel& ch = *channels[c];
                const std::string where = std::string("track ")
                                              .append(std::to_string(t))
                                              .append(" ('")
                                              .append(track.name)
                                              .append("') ")
                                              .append(kinds[c]);
                if (ch.group == compact_no_group) {
                    ch.count = 0;
                } else {
                    if (ch.group >= parts.groups.size())
                        return bad(where + ": frame group " + std::to_string(ch.group) + " of " +
                                   std::to_string(parts.groups.size()));
                    ch.count = parts.groups[ch.group].count;
                }
                const std::size_t stored = values[c]->size() / 3;
                if (std::uint64_t{ch.first} + ch.count > stored)
                    return bad(where + ": keys " + std::to_string(ch.first) + ".." +
                               std::to_string(std::uint64_t{ch.first} + ch.count) + " beyond the " +
                               std::to_string(stored) + " stored");
                for (int i = 0; i < 3; ++i)
                    if (!std::isfinite(ch.min[i]) || !(ch.extent[i] >= 0.0f) || !std::isfinite(ch.extent[i]) ||
                        !std::isfinite(ch.min[i] + ch.extent[i]))
                        return bad(where + ": range is not finite");
                // The same division compact::decode_unit makes, once: decoding stays bit-identical.
                ch.unit = ch.extent / static_cast<float>(compact::vector_code_max);
            }
        }
        compact_animation out;
        out.parts_ = std::move(parts);
        return out;
    }

    const compact_parts& parts() const noexcept { return parts_; }
    const std::string& name() const noexcept { return parts_.name; }
    float length() const noexcept { return parts_.length; }
    float frame_rate() const noexcept { return parts_.frame_rate; }
    std::size_t track_count() const noexcept { return parts_.tracks.size(); }
    std::size_t group_count() const noexcept { return parts_.groups.size(); }
    const compact_track& track(std::size_t i) const noexcept { return parts_.tracks[i]; }
    /// Index of the first track of this name, or npos (a search: resolve at bind time).
    std::size_t find_track(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < parts_.tracks.size(); ++i)
            if (parts_.tracks[i].name == name) return i;
        return npos;
    }
    /// Keys of all channels (a key of a channel in a shared group counts once per channel).
    std::size_t key_count() const noexcept {
        return (parts_.positions.size() + parts_.rotations.size() + parts_.scales.size()) / 3;
    }
    /// Largest model-space position error against the clip it was built from: the reduction's
    /// share plus quantisation_error() (docs/compact_clips.md, "The error budget").
    float error_bound() const noexcept { return parts_.error_bound; }
    /// The part of error_bound() that the quantisation of the kept keys accounts for.
    float quantisation_error() const noexcept { return parts_.quantisation_error; }

    /// Storage in bytes, headers and names included: exactly the size of the binary form.
    std::size_t bytes() const noexcept {
        std::size_t n = header_bytes + parts_.name.size() + group_bytes * parts_.groups.size() +
                        frame_bytes * parts_.frames.size() + value_bytes * key_count();
        for (const compact_track& t : parts_.tracks) n += track_bytes + t.name.size();
        return n;
    }
    /// Fixed sizes of the binary form (docs/compact_clips.md, "Binary form").
    static constexpr std::size_t header_bytes = 56;
    static constexpr std::size_t track_bytes = 79;
    static constexpr std::size_t group_bytes = 8;
    static constexpr std::size_t frame_bytes = 2;
    static constexpr std::size_t value_bytes = 6;

    /// The state of one playing instance, for sample(): keep one per instance.
    compact_context make_context() const {
        compact_context c;
        c.cursors.resize(parts_.groups.size());
        c.keys.resize(parts_.tracks.size());
        c.clip = this;
        return c;
    }

    /// Samples every track at `time` into `out[track]` (channels without keys are left as they
    /// are). The keys around the time are found once per frame group, from the context's
    /// cursor (O(1) for forward playback); a channel whose group moved to another segment
    /// decodes its two keys into the context, then every channel interpolates its two keys.
    /// Looping and clamping follow the float tracks (docs/resource.md). No allocation unless
    /// refused; a context of the wrong size is refused before anything is written.
    status sample(float time, compact_context& context, std::span<transform> out, bool looped = false) const {
        if (context.cursors.size() != parts_.groups.size() || context.keys.size() != parts_.tracks.size() ||
            out.size() != parts_.tracks.size())
            return {errc::out_of_range,
                    "compact_animation::sample: a context of " + std::to_string(context.cursors.size()) +
                        " cursors and " + std::to_string(context.keys.size()) + " tracks and " +
                        std::to_string(out.size()) + " transforms for " + std::to_string(parts_.groups.size()) +
                        " frame groups and " + std::to_string(parts_.tracks.size()) + " tracks"};
        advance(time, context, looped);
        const compact_cursor* cursors = context.cursors.data();
        compact_track_keys* keys = context.keys.data();
        for (std::size_t t = 0; t < parts_.tracks.size(); ++t)
            sample_cached(parts_.tracks[t], cursors, keys[t], out[t]);
        return {};
    }

    /// One track, searching from scratch: for tests, tools and the controller's root motion.
    /// No allocation unless refused; an index out of range is refused.
    result<transform> sample_track(std::size_t track, float time, bool looped = false) const {
        if (track >= parts_.tracks.size())
            return status{errc::out_of_range, "compact_animation::sample_track: track " + std::to_string(track) +
                                                  " of " + std::to_string(parts_.tracks.size())};
        const compact_track& tr = parts_.tracks[track];
        const float f = frame_of(time);
        const float end = parts_.length * parts_.frame_rate;
        // Local cursors for this track's (at most three) groups, indexed through a remapped copy
        // of its channels (not its name: the controller's root motion calls this every step,
        // docs/compact_clips.md, "Playing compact clips", so it must not allocate).
        compact_track local;
        local.position = tr.position;
        local.rotation = tr.rotation;
        local.scale = tr.scale;
        compact_cursor cursors[3];
        compact_channel* channels[3] = {&local.position, &local.rotation, &local.scale};
        for (std::uint32_t c = 0; c < 3; ++c) {
            if (channels[c]->group == compact_no_group) continue;
            const compact_group& group = parts_.groups[channels[c]->group];
            find(parts_.frames.data() + group.first, group.count, f, end, looped, cursors[c]);
            channels[c]->group = c;
        }
        transform out;
        sample_one(local, cursors, out);
        return out;
    }

    /// For compact_context::block_groups: per block of `blocks` (each within the tracks), the
    /// frame group that every channel of more than one key of its lanes is in, none of them
    /// a step channel; compact_block_static when none has more than one key; compact_no_group
    /// otherwise. share_block_frames (compact_build.hpp) makes the first the usual case.
    void block_groups(const detail::soa_block* blocks, std::size_t count, std::vector<std::uint32_t>& out) const {
        out.assign(count, compact_no_group);
        for (std::size_t i = 0; i < count; ++i) {
            std::uint32_t shared = compact_block_static;
            bool one = true;
            for (std::uint32_t l = 0; l < blocks[i].lanes && one; ++l) {
                const compact_track& track = parts_.tracks[blocks[i].first_track + l];
                for (const compact_channel* c : {&track.position, &track.rotation, &track.scale}) {
                    if (c->group == compact_no_group || c->count <= 1) continue;
                    if (c->step || (shared != compact_block_static && shared != c->group)) {
                        one = false;
                        break;
                    }
                    shared = c->group;
                }
            }
            if (one) out[i] = shared;
        }
    }

    /// As sample(), into the lanes of `count` plan blocks (compact_lane_block): for each block,
    /// its tracks' keys decoded where their group moved to another segment and every lane's
    /// factors, so that interpolating a block four-wide gives each lane what sample() gives
    /// its track, to the bit. `context` serves this call only (its `keys` may be empty): its
    /// cursors say what the lanes hold. No allocation; a context of the wrong size or a block
    /// beyond the tracks is refused before anything is written.
    bool sample_lanes(float time, compact_context& context, const detail::soa_block* blocks, compact_lane_block* out,
                      std::size_t count, bool looped) const {
        if (context.cursors.size() != parts_.groups.size()) return false;
        for (std::size_t i = 0; i < count; ++i)
            if (std::size_t{blocks[i].first_track} + blocks[i].lanes > parts_.tracks.size() || blocks[i].lanes > 4)
                return false;
        advance(time, context, looped);
        const compact_cursor* cursors = context.cursors.data();
        // Blocks on one frame group (block_groups): one cursor serves all their lanes.
        const std::uint32_t* shared =
            context.blocks == blocks && context.block_groups.size() == count && !context.single_fresh
                ? context.block_groups.data()
                : nullptr;
        for (std::size_t i = 0; i < count; ++i) {
            compact_lane_block& lanes = out[i];
            if (shared && shared[i] != compact_no_group) {
                if (shared[i] == compact_block_static) continue;  // decoded by an earlier sample
                const compact_cursor& s = cursors[shared[i]];
                if (!s.fresh || s.shifted) {
                    shared_block(blocks[i], s, shared[i], lanes);
                    continue;
                }
            }
            for (std::uint32_t l = 0; l < blocks[i].lanes; ++l) {
                const compact_track& track = parts_.tracks[blocks[i].first_track + l];
                if (track.position.group != compact_no_group)
                    lane_vector(track.position, parts_.positions.data(), cursors[track.position.group], lanes, 0, l);
                if (track.rotation.group != compact_no_group) {
                    const compact_channel& c = track.rotation;
                    const compact_cursor& s = cursors[c.group];
                    lanes.factor[1].lane[l] = s.factor;
                    if (s.fresh) {
                        const std::uint16_t* base = parts_.rotations.data() + 3 * std::size_t{c.first};
                        float q[4];
                        if (s.shifted) {
                            for (int r = 0; r < 4; ++r) lanes.key[0][3 + r].lane[l] = lanes.key[1][3 + r].lane[l];
                        } else {
                            const glm::quat a = compact::decode_rotation(base + 3 * std::size_t{s.a});
                            std::memcpy(q, &a, sizeof q);  // glm::quat's memory order, as the rows
                            for (int r = 0; r < 4; ++r) lanes.key[0][3 + r].lane[l] = q[r];
                        }
                        const glm::quat b = compact::decode_rotation(base + 3 * std::size_t{s.b});
                        std::memcpy(q, &b, sizeof q);
                        for (int r = 0; r < 4; ++r) lanes.key[1][3 + r].lane[l] = q[r];
                        lanes.hold[l] = c.step || s.a == s.b ? -1 : 0;
                    }
                }
                if (track.scale.group != compact_no_group)
                    lane_vector(track.scale, parts_.scales.data(), cursors[track.scale.group], lanes, 7, l);
            }
        }
        return true;
    }

private:
    /// sample_lanes on a block whose lanes' channels of more than one key are all in group
    /// `g`, its cursor `s` not fresh or shifted: the one factor in every lane (a channel of
    /// one key, or none, holds two equal keys, which any factor gives to the bit); when
    /// shifted, key 1 becomes key 0 in every row and the new key 1 is decoded.
    ANIM_INLINE void shared_block(const detail::soa_block& block, const compact_cursor& s, std::uint32_t g,
                                  compact_lane_block& lanes) const noexcept {
        for (auto& row : lanes.factor)
            for (float& x : row.lane) x = s.factor;
        if (!s.fresh) return;
        for (int r = 0; r < 10; ++r) lanes.key[0][r] = lanes.key[1][r];
        for (std::uint32_t l = 0; l < block.lanes; ++l) {
            const compact_track& track = parts_.tracks[block.first_track + l];
            if (track.position.group == g) {
                const compact_channel& c = track.position;
                const glm::vec3 b = decode_vector(parts_.positions.data() + 3 * (std::size_t{c.first} + s.b), c);
                for (int r = 0; r < 3; ++r) lanes.key[1][r].lane[l] = b[r];
            }
            if (track.rotation.group == g) {
                const compact_channel& c = track.rotation;
                const glm::quat b =
                    compact::decode_rotation(parts_.rotations.data() + 3 * (std::size_t{c.first} + s.b));
                float q[4];
                std::memcpy(q, &b, sizeof q);
                for (int r = 0; r < 4; ++r) lanes.key[1][3 + r].lane[l] = q[r];
                lanes.hold[l] = s.a == s.b ? -1 : 0;
            }
            if (track.scale.group == g) {
                const compact_channel& c = track.scale;
                const glm::vec3 b = decode_vector(parts_.scales.data() + 3 * (std::size_t{c.first} + s.b), c);
                for (int r = 0; r < 3; ++r) lanes.key[1][7 + r].lane[l] = b[r];
            }
        }
    }

    /// Moves every group's cursor to the frame of `time` (sample's first half): a search only
    /// where the time left the cursor's segment; `fresh` and `shifted` say what changed.
    ANIM_INLINE void advance(float time, compact_context& context, bool looped) const noexcept {
        if (context.clip != this) {
            // Keys cached from another clip (or a copy of this one): start afresh.
            for (compact_cursor& c : context.cursors) c = compact_cursor{};
            context.clip = this;
        }
        if (context.looped != looped) {
            // Before the first key and after the last, a looped sample wraps where another
            // holds: no cursor may take its shortcut from the other mode.
            for (compact_cursor& c : context.cursors) c.next = -1.0f;
            context.looped = looped;
        }
        const float f = frame_of(time);
        const float end = parts_.length * parts_.frame_rate;
        const std::uint16_t* frames = parts_.frames.data();
        compact_cursor* cursors = context.cursors.data();
        bool single_fresh = false;
        for (std::size_t g = 0; g < parts_.groups.size(); ++g) {
            const compact_group& group = parts_.groups[g];
            compact_cursor& c = cursors[g];
            if (f >= c.start && f < c.next) {
                // Still in the same segment (the usual case of forward playback): no search.
                c.factor = (f - c.origin) * c.inv_span;
                c.fresh = false;
                continue;
            }
            const std::uint32_t a = c.a, b = c.b;
            find(frames + group.first, group.count, f, end, looped, c);
            c.fresh = c.a != a || c.b != b;
            c.shifted = c.a == b;
            single_fresh = single_fresh || (c.fresh && group.count <= 1);
        }
        context.single_fresh = single_fresh;
    }

    /// One vector channel of sample_lanes into rows `row` .. `row` + 2 of lane `l`. A step
    /// channel gets key 0 twice: the lerp then gives key 0 to the bit (decoded values are
    /// finite and never -0, docs/compact_clips.md).
    ANIM_INLINE static void lane_vector(const compact_channel& c, const std::uint16_t* values, const compact_cursor& s,
                                        compact_lane_block& lanes, int row, std::uint32_t l) noexcept {
        lanes.factor[row == 0 ? 0 : 2].lane[l] = s.factor;
        if (!s.fresh) return;
        const std::uint16_t* base = values + 3 * std::size_t{c.first};
        if (!s.shifted) {
            const glm::vec3 a = decode_vector(base + 3 * std::size_t{s.a}, c);
            for (int r = 0; r < 3; ++r) lanes.key[0][row + r].lane[l] = a[r];
        } else {
            for (int r = 0; r < 3; ++r) lanes.key[0][row + r].lane[l] = lanes.key[1][row + r].lane[l];
        }
        if (c.step) {
            for (int r = 0; r < 3; ++r) lanes.key[1][row + r].lane[l] = lanes.key[0][row + r].lane[l];
            return;
        }
        const glm::vec3 b = decode_vector(base + 3 * std::size_t{s.b}, c);
        for (int r = 0; r < 3; ++r) lanes.key[1][row + r].lane[l] = b[r];
    }

    float frame_of(float time) const noexcept {
        // Written so that NaN lands on 0, as the float tracks do.
        const float t = time > 0.0f ? std::min(time, parts_.length) : 0.0f;
        return t * parts_.frame_rate;
    }

    /// The keys around frame position `f` of one frame group (key_search.hpp's rules, on
    /// frame indices), into `s.a`, `s.b`, `s.factor`; `s.index` gives forward playback O(1).
    ANIM_INLINE static void find(const std::uint16_t* frames, std::uint32_t n, float f, float end, bool looped,
                                 compact_cursor& s) noexcept {
        constexpr float inf = std::numeric_limits<float>::infinity();
        s.a = s.b = 0;
        s.factor = 0.0f;
        s.inv_span = 0.0f;
        s.origin = 0.0f;
        s.start = 0.0f;
        s.next = -1.0f;  // no shortcut unless set below
        if (n <= 1) {
            s.start = -inf;  // one key holds at every time
            s.next = inf;
            return;
        }
        const std::uint32_t last = n - 1;
        std::uint32_t k = std::min(s.index, last);
        const auto later = [](float v, std::uint16_t x) { return v < static_cast<float>(x); };
        if (static_cast<float>(frames[k]) <= f) {
            // Forward playback advances by a key or two per frame; further is a jump.
            for (int step = 0; k < last && static_cast<float>(frames[k + 1]) <= f; ++step) {
                if (step == 2) {
                    k = static_cast<std::uint32_t>(std::upper_bound(frames + k, frames + n, f, later) - frames) - 1;
                    break;
                }
                ++k;
            }
        } else if (static_cast<float>(frames[0]) > f) {
            s.index = 0;
            if (looped) {
                wrap(frames, last, f + (end - static_cast<float>(frames[last])), end, s);
            } else {
                s.start = -inf;  // the first key holds until its frame
                s.next = static_cast<float>(frames[0]);
            }
            return;
        } else {
            k = static_cast<std::uint32_t>(std::upper_bound(frames, frames + k, f, later) - frames) - 1;
        }
        s.index = k;
        if (k == last) {
            if (looped && f > static_cast<float>(frames[last])) {
                wrap(frames, last, f - static_cast<float>(frames[last]), end, s);
            } else {
                s.a = s.b = last;
                if (!looped) {
                    s.start = static_cast<float>(frames[last]);  // the last key holds from its frame on
                    s.next = inf;
                }
            }
            return;
        }
        s.a = k;
        s.b = k + 1;
        s.start = static_cast<float>(frames[k]);
        s.next = static_cast<float>(frames[k + 1]);
        s.origin = s.start;
        const float span = s.next - s.start;
        s.inv_span = span > 0.0f ? 1.0f / span : 0.0f;
        s.factor = (f - s.origin) * s.inv_span;
    }
    static void wrap(const std::uint16_t* frames, std::uint32_t last, float elapsed, float end,
                     compact_cursor& s) noexcept {
        const float span = (end - static_cast<float>(frames[last])) + static_cast<float>(frames[0]);
        s.a = s.b = last;
        if (!(span > 0.0f)) return;
        s.b = 0;
        s.factor = std::clamp(elapsed / span, 0.0f, 1.0f);
    }

    ANIM_INLINE static glm::vec3 decode_vector(const std::uint16_t* w, const compact_channel& c) noexcept {
        return {c.min.x + static_cast<float>(w[0]) * c.unit.x, c.min.y + static_cast<float>(w[1]) * c.unit.y,
                c.min.z + static_cast<float>(w[2]) * c.unit.z};
    }

    ANIM_INLINE static glm::vec3 sample_vector(const compact_channel& c, const std::uint16_t* values,
                                               const compact_cursor& s) noexcept {
        const std::uint16_t* base = values + 3 * std::size_t{c.first};
        const glm::vec3 a = decode_vector(base + 3 * std::size_t{s.a}, c);
        if (s.a == s.b || c.step) return a;
        const glm::vec3 b = decode_vector(base + 3 * std::size_t{s.b}, c);
        return a + (b - a) * s.factor;
    }

    /// As sample_one, through the decoded keys of `keys`, refreshed where the group moved.
    ANIM_INLINE void sample_cached(const compact_track& track, const compact_cursor* cursors, compact_track_keys& keys,
                                   transform& out) const noexcept {
        if (track.position.group != compact_no_group) {
            const compact_channel& c = track.position;
            const compact_cursor& s = cursors[c.group];
            if (s.fresh) decode_pair(c, parts_.positions.data(), s, keys.position);
            out.position =
                c.step ? keys.position[0] : keys.position[0] + (keys.position[1] - keys.position[0]) * s.factor;
        }
        if (track.rotation.group != compact_no_group) {
            const compact_channel& c = track.rotation;
            const compact_cursor& s = cursors[c.group];
            if (s.fresh) {
                const std::uint16_t* base = parts_.rotations.data() + 3 * std::size_t{c.first};
                // The segment's first key is the one before's second when playback moved on by one.
                keys.rotation[0] = s.shifted ? keys.rotation[1] : compact::decode_rotation(base + 3 * std::size_t{s.a});
                keys.rotation[1] = compact::decode_rotation(base + 3 * std::size_t{s.b});
            }
            out.rotation =
                c.step || s.a == s.b ? keys.rotation[0] : fast_slerp(keys.rotation[0], keys.rotation[1], s.factor);
        }
        if (track.scale.group != compact_no_group) {
            const compact_channel& c = track.scale;
            const compact_cursor& s = cursors[c.group];
            if (s.fresh) decode_pair(c, parts_.scales.data(), s, keys.scale);
            out.scale = c.step ? keys.scale[0] : keys.scale[0] + (keys.scale[1] - keys.scale[0]) * s.factor;
        }
    }
    ANIM_INLINE static void decode_pair(const compact_channel& c, const std::uint16_t* values, const compact_cursor& s,
                                        glm::vec3* pair) noexcept {
        const std::uint16_t* base = values + 3 * std::size_t{c.first};
        pair[0] = s.shifted ? pair[1] : decode_vector(base + 3 * std::size_t{s.a}, c);
        pair[1] = decode_vector(base + 3 * std::size_t{s.b}, c);
    }

    ANIM_INLINE void sample_one(const compact_track& track, const compact_cursor* cursors,
                                transform& out) const noexcept {
        if (track.position.group != compact_no_group)
            out.position = sample_vector(track.position, parts_.positions.data(), cursors[track.position.group]);
        if (track.rotation.group != compact_no_group) {
            const compact_channel& c = track.rotation;
            const compact_cursor& s = cursors[c.group];
            const std::uint16_t* base = parts_.rotations.data() + 3 * std::size_t{c.first};
            const glm::quat a = compact::decode_rotation(base + 3 * std::size_t{s.a});
            out.rotation = s.a == s.b || c.step
                               ? a
                               : fast_slerp(a, compact::decode_rotation(base + 3 * std::size_t{s.b}), s.factor);
        }
        if (track.scale.group != compact_no_group)
            out.scale = sample_vector(track.scale, parts_.scales.data(), cursors[track.scale.group]);
    }

    compact_parts parts_;
};

}  // namespace anim
// ---- end anim/resource/compact/compact_animation.hpp ----

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace anim {

namespace detail {

/// The controller's calls into a compact form (resource/animation.hpp, compact_sampler),
/// which attach_compact gives the animation: defined here so that only units that attach a
/// form compile the decoding (docs/compact_clips.md, "Cost").
struct compact_decoder {
    static bool sample(const compact_animation& form, compact_context& context, std::span<transform> out, float time,
                       bool looped) {
        return form.sample(time, context, out, looped).ok();
    }
    static bool sample_track(const compact_animation& form, std::size_t track, float time, bool looped,
                             transform& out) {
        auto sampled = form.sample_track(track, time, looped);
        if (!sampled) return false;
        out = *sampled;
        return true;
    }
    static bool sample_lanes(const compact_animation& form, compact_context& context, const soa_block* blocks,
                             compact_lane_block* out, std::size_t count, float time, bool looped) {
        return form.sample_lanes(time, context, blocks, out, count, looped);
    }
    static bool make_lanes(const compact_animation& form, const transform_plan& plan, compact_context& context,
                           std::vector<compact_lane_block>& lanes) {
        for (const soa_block& b : plan.blocks)
            if (std::size_t{b.first_track} + b.lanes > form.track_count()) return false;
        lanes.assign(plan.blocks.size(), compact_lane_block{});
        form.block_groups(plan.blocks.data(), plan.blocks.size(), context.block_groups);
        context.blocks = plan.blocks.data();
        context.cursors.assign(form.group_count(), compact_cursor{});
        context.keys.clear();
        context.clip = nullptr;  // the first sample starts every cursor afresh
        return true;
    }
};
inline constexpr compact_sampler compact_decoding{&compact_decoder::sample, &compact_decoder::sample_track,
                                                  &compact_decoder::sample_lanes, &compact_decoder::make_lanes};

/// The one writer of basic_animation's compact form (a friend of it).
struct compact_form_access {
    template <class ValueTypes>
    static void set(basic_animation<ValueTypes>& clip, std::shared_ptr<const compact_animation> form) noexcept {
        clip.compact_sampler_ = form ? &compact_decoding : nullptr;
        clip.compact_ = std::move(form);
    }
};

/// The channels of a compact track that have keys, as transform_track::keyed_channels says it.
inline channel_mask compact_keyed_channels(const compact_track& t) noexcept {
    channel_mask out = channel::none;
    if (t.position.group != compact_no_group) out = out | channel::position;
    if (t.rotation.group != compact_no_group) out = out | channel::rotation;
    if (t.scale.group != compact_no_group) out = out | channel::scale;
    return out;
}

}  // namespace detail

/// Whether `form` can stand for the transform tracks of `clip`: the same length, the same
/// number of tracks with the same names in the same order and the same keyed channels
/// (docs/compact_clips.md, "Playing compact clips", "Rules"). The error names the first
/// difference.
template <class ValueTypes>
status check_compact(const basic_animation<ValueTypes>& clip, const compact_animation& form) {
    const std::string where = "attach_compact: animation '" + clip.name() + "'";
    const auto& tracks = clip.transform_tracks();
    if (form.track_count() != tracks.size())
        return {errc::invalid_argument, where + " has " + std::to_string(tracks.size()) +
                                            " transform tracks, the compact clip '" + form.name() + "' " +
                                            std::to_string(form.track_count())};
    if (form.length() != clip.length())
        return {errc::invalid_argument, where + " is " + std::to_string(clip.length()) + " s long, the compact clip '" +
                                            form.name() + "' " + std::to_string(form.length()) + " s"};
    for (std::size_t t = 0; t < tracks.size(); ++t) {
        const compact_track& c = form.track(t);
        if (c.name != tracks[t].name())
            return {errc::invalid_argument, where + ": transform track " + std::to_string(t) + " is '" +
                                                tracks[t].name() + "', in the compact clip '" + c.name + "'"};
        if (detail::compact_keyed_channels(c) != tracks[t].keyed_channels())
            return {errc::invalid_argument, where + ": transform track " + std::to_string(t) + " ('" + c.name +
                                                "') has other keyed channels than in the compact clip"};
    }
    return {};
}

/// Attaches `form` to `clip`: from the next binding on, controllers sample it instead of the
/// clip's transform tracks (variant tracks, triggers, sync markers and the tracks' weights
/// still come from `clip`). Checked with check_compact; on an error (or a null `form`)
/// nothing changes.
template <class ValueTypes>
status attach_compact(basic_animation<ValueTypes>& clip, std::shared_ptr<const compact_animation> form) {
    if (!form)
        return {errc::invalid_argument, "attach_compact: animation '" + clip.name() + "': no compact clip given"};
    if (status s = check_compact(clip, *form); !s) return s;
    detail::compact_form_access::set(clip, std::move(form));
    return {};
}
template <class ValueTypes>
status attach_compact(basic_animation<ValueTypes>& clip, compact_animation form) {
    if (status s = check_compact(clip, form); !s) return s;
    detail::compact_form_access::set(clip, std::make_shared<const compact_animation>(std::move(form)));
    return {};
}

/// Removes the compact form: controllers sample the float tracks again.
template <class ValueTypes>
void detach_compact(basic_animation<ValueTypes>& clip) noexcept {
    detail::compact_form_access::set(clip, nullptr);
}

}  // namespace anim
// ---- end anim/resource/compact/attach_compact.hpp ----
// ---- begin anim/resource/compact/compact_build.hpp ----
// Building a compact clip from a float clip: key reduction, then quantisation, within one
// model-space error budget (docs/compact_clips.md, "The error budget").

// ---- begin anim/resource/key_reduction.hpp ----
// Key reduction at build time: removes the keys of linear channels that the kept neighbours
// reproduce within a tolerance measured as position error in model space, for the joint and
// every point within a radius of it and of its descendants (docs/compact_clips.md, "Key
// reduction").


#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <deque>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim {

struct key_reduction_settings {
    /// Largest position error allowed anywhere on the character, in scene units (1 mm when
    /// the scene is in metres).
    float tolerance = 0.001f;
    /// How far from a joint its skin reaches: a leaf's rotation error moves points at this
    /// distance (ozz's optimiser calls it the joint's distance).
    float joint_radius = 0.1f;
    /// A kept key is never further than this many keys from the previous kept one: bounds
    /// the build cost at O(keys * max_span) for very long linear runs.
    std::size_t max_span = 512;
};

/// Keys of one track before and after, per channel (position, rotation, scale).
struct key_reduction_track {
    std::string name;
    std::array<std::size_t, 3> keys_before{};
    std::array<std::size_t, 3> keys_after{};
    /// The skeleton had no joint of this name: reduced as a leaf at the root (no
    /// descendants), which may understate the error of joints bound below it.
    bool unmatched = false;
};

struct key_reduction_report {
    std::vector<key_reduction_track> tracks;
    std::size_t keys_before = 0;
    std::size_t keys_after = 0;
    /// Animated joints on the longest chain: the tolerance is split evenly among them.
    std::size_t chain_length = 0;
};

namespace detail {

/// Angle between two rotations, in radians (0..pi).
inline float rotation_angle(const glm::quat& a, const glm::quat& b) noexcept {
    const float d = std::min(1.0f, std::abs(glm::dot(glm::normalize(a), glm::normalize(b))));
    return 2.0f * std::acos(d);
}

inline float max_abs_component(const glm::vec3& v) noexcept {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

/// What the model-space bound needs to know of the skeleton a clip plays on
/// (docs/compact_clips.md, "The error it bounds"): which joint each track drives, each
/// joint's reach, largest scale, magnification by its ancestors, and the longest chain of
/// animated joints.
struct joint_reach {
    std::vector<std::size_t> parents;
    std::vector<std::size_t> joint_of_track;  ///< npos: the track matches no joint
    std::vector<std::size_t> track_of_joint;  ///< npos: the joint has no track
    std::vector<float> reach, scale, magnification;
    std::vector<std::size_t> depth;  ///< animated joints from the root down to this one
    std::size_t chain = 0;
};

/// measure_reach once the joints' records are read: `parents` and `rests` are moved from.
ANIM_COMPILED_INLINE status measure_reach_of(const std::deque<transform_track>& tracks,
                                             std::span<const std::string_view> names, std::vector<std::size_t>& parents,
                                             std::vector<transform>& rests, float joint_radius,
                                             joint_reach& result_out);

/// The channels of one track reduced into `out` (reduce_keys, below); `entry` counts the keys.
ANIM_COMPILED_INLINE status reduce_track(const transform_track& track, transform_track& out, float budget,
                                         float own_reach, float own_scale, const key_reduction_settings& settings,
                                         key_reduction_track& entry);

template <class ValueTypes, class Joints>
status measure_reach(const basic_animation<ValueTypes>& clip, const Joints& joints, float joint_radius,
                     joint_reach& result_out) {
    const std::size_t count = static_cast<std::size_t>(std::size(joints));
    std::vector<std::string_view> names;
    std::vector<std::size_t> parents;
    std::vector<transform> rests;
    names.reserve(count);
    parents.reserve(count);
    rests.reserve(count);
    for (const auto& j : joints) {
        const std::size_t i = names.size();
        if (j.parent != npos && j.parent >= i)
            return status{errc::invalid_argument, "joint " + std::to_string(i) + " ('" + std::string(j.name) +
                                                      "') has a parent that is not an earlier joint"};
        names.emplace_back(j.name);
        parents.push_back(j.parent);
        rests.push_back(j.rest);
    }

    return measure_reach_of(clip.transform_tracks(), names, parents, rests, joint_radius, result_out);
}

}  // namespace detail

/// Reduces the keys of `clip` in place. `joints` is the skeleton the clip plays on: a range of
/// records with `name`, `parent` (index of an earlier record, or anim::npos) and `rest`
/// (anim::transform), such as io::file_skeleton::nodes. Only channels with linear
/// interpolation and no tangents lose keys (step channels lose repeated values; cubic and
/// spline channels are kept as they are). On an error nothing changes.
template <class ValueTypes, class Joints>
result<key_reduction_report> reduce_keys(basic_animation<ValueTypes>& clip, const Joints& joints,
                                         const key_reduction_settings& settings = {}) {
    const auto bad = [](std::string what) { return status{errc::invalid_argument, "reduce_keys: " + std::move(what)}; };
    if (!(settings.tolerance > 0.0f) || !std::isfinite(settings.tolerance))
        return bad("tolerance must be finite and positive");
    if (!(settings.joint_radius >= 0.0f) || !std::isfinite(settings.joint_radius))
        return bad("joint radius must be finite and not negative");
    if (settings.max_span < 1) return bad("max span must be at least 1");

    detail::joint_reach skeleton;
    if (status s = detail::measure_reach(clip, joints, settings.joint_radius, skeleton); !s) return bad(s.message());
    const auto& tracks = clip.transform_tracks();
    const std::vector<std::size_t>& joint_of_track = skeleton.joint_of_track;
    const std::vector<float>& reach = skeleton.reach;
    const std::vector<float>& scale = skeleton.scale;
    const std::vector<float>& magnification = skeleton.magnification;
    const std::size_t chain = skeleton.chain;
    const float share = settings.tolerance / static_cast<float>(std::max<std::size_t>(chain, 1));

    key_reduction_report report;
    report.chain_length = chain;
    basic_animation<ValueTypes> reduced = clip;  // on an error the clip stays as it was
    for (std::size_t t = 0; t < tracks.size(); ++t) {
        const transform_track& track = tracks[t];
        const std::size_t j = joint_of_track[t];
        key_reduction_track entry;
        entry.name = track.name();
        entry.unmatched = j == npos;
        // The error budget of this joint, and its distances (see above).
        const float budget = share / (j == npos ? 1.0f : std::max(magnification[j], 1e-30f));
        const float own_reach = j == npos ? settings.joint_radius : reach[j];
        const float own_scale = j == npos ? 1.0f : scale[j];
        transform_track& out = reduced.add_transform_track(track.name());
        if (status s = detail::reduce_track(track, out, budget, own_reach, own_scale, settings, entry); !s)
            return bad("track '" + track.name() + "': " + s.message());
        for (std::size_t k = 0; k < 3; ++k) {
            report.keys_before += entry.keys_before[k];
            report.keys_after += entry.keys_after[k];
        }
        report.tracks.push_back(std::move(entry));
    }
    clip = std::move(reduced);
    return report;
}

}  // namespace anim

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::detail {

/// Whether the linear channel `values` (on `times`) between keys a and b is reproduced by
/// interpolating them, within `error(value, reproduced) <= 1`: every key in between and the
/// half-way points between neighbouring keys (between two original keys the original is
/// itself interpolated). keep_linear_keys' test, and compact_build's for shared frames.
template <class T, class Interpolate, class Error>
bool segment_reproduces(std::span<const float> times, std::span<const T> values, std::size_t a, std::size_t b,
                        Interpolate interpolate, Error error) {
    const float span = times[b] - times[a];
    for (std::size_t k = a; k < b; ++k) {
        if (k > a) {
            const float f = span > 0.0f ? (times[k] - times[a]) / span : 0.0f;
            if (error(values[k], interpolate(values[a], values[b], f)) > 1.0f) return false;
        }
        const float mid = 0.5f * (times[k] + times[k + 1]);
        const T original = interpolate(values[k], values[k + 1], 0.5f);
        const float f = span > 0.0f ? (mid - times[a]) / span : 0.0f;
        if (error(original, interpolate(values[a], values[b], f)) > 1.0f) return false;
    }
    return true;
}

/// Indices of the keys to keep on one linear channel: greedy, from each kept key extend as
/// far as the straight (or slerped) line to a later key reproduces every key in between,
/// and the half-way points between them, within `error(value, reproduced) <= 1`.
template <class T, class Interpolate, class Error>
std::vector<std::size_t> keep_linear_keys(std::span<const float> times, std::span<const T> values, std::size_t max_span,
                                          Interpolate interpolate, Error error) {
    const std::size_t n = times.size();
    std::vector<std::size_t> kept;
    if (n == 0) return kept;
    // A channel whose every key matches the first needs only that one.
    bool constant = true;
    for (std::size_t k = 1; k < n && constant; ++k) constant = error(values[k], values[0]) <= 1.0f;
    kept.push_back(0);
    if (constant || n == 1) return kept;
    const auto reproduces = [&](std::size_t a, std::size_t b) {
        return segment_reproduces<T>(times, values, a, b, interpolate, error);
    };
    std::size_t a = 0;
    while (a + 1 < n) {
        std::size_t b = a + 1;
        while (b + 1 < n && b + 1 - a <= max_span && reproduces(a, b + 1)) ++b;
        kept.push_back(b);
        a = b;
    }
    return kept;
}

/// Step channels: a key equal to the one before it changes nothing.
template <class T>
std::vector<std::size_t> keep_step_keys(std::span<const T> values) {
    std::vector<std::size_t> kept;
    for (std::size_t k = 0; k < values.size(); ++k)
        if (k == 0 || !(values[k] == values[k - 1])) kept.push_back(k);
    return kept;
}

template <class T>
std::vector<T> pick(std::span<const T> all, const std::vector<std::size_t>& kept) {
    std::vector<T> out;
    out.reserve(kept.size());
    for (std::size_t i : kept) out.push_back(all[i]);
    return out;
}

ANIM_COMPILED_INLINE status measure_reach_of(const std::deque<transform_track>& tracks,
                                             std::span<const std::string_view> names, std::vector<std::size_t>& parents,
                                             std::vector<transform>& rests, float joint_radius,
                                             joint_reach& result_out) {
    const std::size_t count = names.size();
    // Which track drives which joint (first joint of the name, as binding does).
    std::vector<std::size_t> joint_of_track(tracks.size(), npos);
    std::vector<std::size_t> track_of_joint(count, npos);
    for (std::size_t t = 0; t < tracks.size(); ++t)
        for (std::size_t j = 0; j < count; ++j)
            if (track_of_joint[j] == npos && names[j] == tracks[t].name()) {
                joint_of_track[t] = j;
                track_of_joint[j] = t;
                break;
            }

    // Per joint: longest translation and largest scale over the rest pose and the keys.
    std::vector<float> length(count), scale(count);
    for (std::size_t j = 0; j < count; ++j) {
        length[j] = glm::length(rests[j].position);
        scale[j] = detail::max_abs_component(rests[j].scale);
        if (const std::size_t t = track_of_joint[j]; t != npos) {
            for (const glm::vec3& p : tracks[t].positions()) length[j] = std::max(length[j], glm::length(p));
            for (const glm::vec3& s : tracks[t].scales()) scale[j] = std::max(scale[j], detail::max_abs_component(s));
        }
    }
    // Reach: how far from a joint (in its own space, before its scale) the points it moves
    // can be; children come after parents, so one backward pass suffices.
    std::vector<float> reach(count, joint_radius);
    for (std::size_t j = count; j-- > 0;)
        if (parents[j] != npos) reach[parents[j]] = std::max(reach[parents[j]], length[j] + scale[j] * reach[j]);
    // Magnification by the ancestors' scales, and animated joints along the chains.
    const auto animated = [&](std::size_t j) {
        const std::size_t t = track_of_joint[j];
        if (t == npos) return false;
        for (channel c : {channel::position, channel::rotation, channel::scale})
            if (tracks[t].size(c) > 1) return true;
        return false;
    };
    std::vector<float> magnification(count, 1.0f);
    std::vector<std::size_t> depth(count, 0);
    std::size_t chain = 0;
    for (std::size_t j = 0; j < count; ++j) {
        const std::size_t p = parents[j];
        magnification[j] = p == npos ? 1.0f : magnification[p] * scale[p];
        depth[j] = (p == npos ? 0 : depth[p]) + (animated(j) ? 1 : 0);
        chain = std::max(chain, depth[j]);
    }
    for (std::size_t t = 0; t < tracks.size(); ++t)
        if (joint_of_track[t] == npos) chain = std::max<std::size_t>(chain, 1);

    result_out.parents = std::move(parents);
    result_out.joint_of_track = std::move(joint_of_track);
    result_out.track_of_joint = std::move(track_of_joint);
    result_out.reach = std::move(reach);
    result_out.scale = std::move(scale);
    result_out.magnification = std::move(magnification);
    result_out.depth = std::move(depth);
    result_out.chain = chain;
    return {};
}

ANIM_COMPILED_INLINE status reduce_track(const transform_track& track, transform_track& out, float budget,
                                         float own_reach, float own_scale, const key_reduction_settings& settings,
                                         key_reduction_track& entry) {
    for (channel c : {channel::position, channel::rotation, channel::scale}) {
        const std::size_t slot = c == channel::position ? 0 : c == channel::rotation ? 1 : 2;
        entry.keys_before[slot] = entry.keys_after[slot] = track.size(c);
        if (track.size(c) < 2 || track.has_tangents(c)) continue;
        const interpolation mode = track.mode(c);
        if (mode != interpolation::linear && mode != interpolation::step) continue;
        const std::span<const float> times = track.times(c);
        status s;
        if (c == channel::rotation) {
            const auto values = track.rotations();
            std::vector<std::size_t> kept;
            if (mode == interpolation::step) {
                kept = detail::keep_step_keys(values);
            } else {
                // Moves points at own_reach (times the joint's scale) by angle * distance.
                const float allowed = budget / std::max(own_reach * own_scale, 1e-30f);
                kept = detail::keep_linear_keys<glm::quat>(
                    times, values, settings.max_span,
                    [](const glm::quat& a, const glm::quat& b, float f) { return fast_slerp(a, b, f); },
                    [allowed](const glm::quat& a, const glm::quat& b) {
                        return detail::rotation_angle(a, b) / allowed;
                    });
            }
            entry.keys_after[slot] = kept.size();
            if (kept.size() != values.size())
                s = out.set_rotation_keys(detail::pick(times, kept), detail::pick(values, kept));
        } else {
            const auto values = c == channel::position ? track.positions() : track.scales();
            // A position error moves everything below by itself; a scale error moves
            // points at own_reach by its largest component times the distance.
            const float allowed = c == channel::position ? budget : budget / std::max(own_reach, 1e-30f);
            std::vector<std::size_t> kept;
            if (mode == interpolation::step)
                kept = detail::keep_step_keys(values);
            else
                kept = detail::keep_linear_keys<glm::vec3>(
                    times, values, settings.max_span,
                    [](const glm::vec3& a, const glm::vec3& b, float f) { return a + (b - a) * f; },
                    [allowed, c](const glm::vec3& a, const glm::vec3& b) {
                        return (c == channel::position ? glm::length(a - b) : detail::max_abs_component(a - b)) /
                               allowed;
                    });
            entry.keys_after[slot] = kept.size();
            if (kept.size() != values.size()) {
                const auto picked_times = detail::pick(times, kept);
                const auto picked_values = detail::pick(values, kept);
                s = c == channel::position ? out.set_position_keys(picked_times, picked_values)
                                           : out.set_scale_keys(picked_times, picked_values);
            }
        }
        if (!s) return s;
    }
    return {};
}

}  // namespace anim::detail
#endif
// ---- end anim/resource/key_reduction.hpp ----

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace anim {

struct compact_settings {
    /// Largest position error allowed anywhere on the character, in scene units, for the
    /// reduction and the quantisation together.
    float tolerance = 0.001f;
    /// How far from a joint its skin reaches (as key_reduction_settings::joint_radius).
    float joint_radius = 0.1f;
    /// Key times are stored as frame indices at this rate; every key must lie on its grid.
    float frame_rate = 30.0f;
    /// As key_reduction_settings::max_span.
    std::size_t max_span = 512;
    /// Reduce the linear channels of each four-track block of the sampling plan together, so
    /// that they keep the same frames and share one frame group: one cursor and one key
    /// search per block when played, for somewhat more keys (docs/compact_clips.md, "Block
    /// frames"). The error bound is the same either way.
    bool share_block_frames = true;
};

namespace detail {

/// Range of one vector channel: per component min and max - min over its keys.
inline void compact_range(std::span<const glm::vec3> keys, compact_channel& c) noexcept {
    glm::vec3 lo(0.0f), hi(0.0f);
    if (!keys.empty()) lo = hi = keys[0];
    for (const glm::vec3& v : keys) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
    }
    c.min = lo;
    c.extent = hi - lo;
}

inline std::array<std::uint16_t, 3> compact_encode(const glm::vec3& v, const compact_channel& c) noexcept {
    return {compact::encode_unit(v.x, c.min.x, c.extent.x, compact::vector_code_max),
            compact::encode_unit(v.y, c.min.y, c.extent.y, compact::vector_code_max),
            compact::encode_unit(v.z, c.min.z, c.extent.z, compact::vector_code_max)};
}

inline glm::vec3 compact_decode(const std::array<std::uint16_t, 3>& w, const compact_channel& c) noexcept {
    return {compact::decode_unit(w[0], c.min.x, c.extent.x, compact::vector_code_max),
            compact::decode_unit(w[1], c.min.y, c.extent.y, compact::vector_code_max),
            compact::decode_unit(w[2], c.min.z, c.extent.z, compact::vector_code_max)};
}

/// The settings and the channels make_compact_animation (below) refuses; the message says what and where.
ANIM_COMPILED_INLINE status check_compactable(const std::deque<transform_track>& tracks, float length,
                                              const compact_settings& settings);

/// Each track's ranges into `layout`, and the quantisation's model-space bound; an error if
/// that alone reaches the tolerance.
ANIM_COMPILED_INLINE status measure_quantisation(const std::deque<transform_track>& tracks, const joint_reach& skeleton,
                                                 const compact_settings& settings, std::vector<compact_track>& layout,
                                                 float& quantisation);

/// With settings.share_block_frames: the linear channels of every block of four tracks that
/// the sampling plan makes of `tracks` (resource/transform_plan.hpp: runs of tracks on the
/// same key times) reduced again, together, into `kept` (the tracks as reduce_keys left
/// them): a frame is kept when any of the block's channels needs it, by reduce_keys' own
/// test with each channel's own budget, so the error bound holds as it did. A channel that
/// reduce_keys left with one key (constant within its budget) keeps it. `report`, when
/// given, counts the keys kept.
ANIM_COMPILED_INLINE status share_block_frames(const std::deque<transform_track>& tracks,
                                               std::deque<transform_track>& kept, const joint_reach& skeleton,
                                               float tolerance, const compact_settings& settings,
                                               key_reduction_report* report);

/// The compact form of the reduced tracks `kept`, laid out as `layout` says.
ANIM_COMPILED_INLINE result<compact_animation> assemble_compact(std::string name, float length,
                                                                const std::deque<transform_track>& kept,
                                                                std::vector<compact_track> layout, float quantisation,
                                                                float reduction_tolerance,
                                                                const compact_settings& settings);

}  // namespace detail

/// Builds the compact form of `clip` for the skeleton `joints` (records with `name`, `parent`
/// and `rest`, as reduce_keys takes). The quantisation error of every key is measured first
/// and its model-space bound set aside; the reduction gets the rest of the tolerance. Refused
/// with a status saying what and where: bad settings, an empty clip, cubic or tangent
/// channels, key times off the frame grid or beyond frame 65535, a quantisation error alone
/// above the tolerance. `report`, when given, receives the reduction's report.
template <class ValueTypes, class Joints>
result<compact_animation> make_compact_animation(const basic_animation<ValueTypes>& clip, const Joints& joints,
                                                 const compact_settings& settings = {},
                                                 key_reduction_report* report = nullptr) {
    const auto bad = [&clip](std::string what) {
        return status{errc::invalid_argument, "make_compact_animation('" + clip.name() + "'): " + std::move(what)};
    };
    if (status s = detail::check_compactable(clip.transform_tracks(), clip.length(), settings); !s)
        return bad(s.message());

    detail::joint_reach skeleton;
    if (status s = detail::measure_reach(clip, joints, settings.joint_radius, skeleton); !s) return bad(s.message());

    std::vector<compact_track> layout;
    float quantisation = 0.0f;
    if (status s = detail::measure_quantisation(clip.transform_tracks(), skeleton, settings, layout, quantisation); !s)
        return bad(s.message());

    basic_animation<ValueTypes> reduced = clip;
    key_reduction_settings reduction;
    reduction.tolerance = settings.tolerance - quantisation;
    reduction.joint_radius = settings.joint_radius;
    reduction.max_span = settings.max_span;
    auto reduced_report = reduce_keys(reduced, joints, reduction);
    if (!reduced_report) return bad(reduced_report.error().message());
    if (!settings.share_block_frames) {
        if (report) *report = std::move(*reduced_report);
        return detail::assemble_compact(clip.name(), clip.length(), reduced.transform_tracks(), std::move(layout),
                                        quantisation, reduction.tolerance, settings);
    }
    std::deque<transform_track> kept = reduced.transform_tracks();
    if (status s = detail::share_block_frames(clip.transform_tracks(), kept, skeleton, reduction.tolerance, settings,
                                              &*reduced_report);
        !s)
        return bad(s.message());
    if (report) *report = std::move(*reduced_report);
    return detail::assemble_compact(clip.name(), clip.length(), kept, std::move(layout), quantisation,
                                    reduction.tolerance, settings);
}

}  // namespace anim

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::detail {

/// The error of check_compactable and measure_quantisation; make_compact_animation names the clip.
ANIM_COMPILED_INLINE status detail_bad(std::string what) { return status{errc::invalid_argument, std::move(what)}; }

ANIM_COMPILED_INLINE status check_compactable(const std::deque<transform_track>& tracks, float length,
                                              const compact_settings& settings) {
    if (!(settings.tolerance > 0.0f) || !std::isfinite(settings.tolerance))
        return detail_bad("tolerance must be finite and positive");
    if (!(settings.joint_radius >= 0.0f) || !std::isfinite(settings.joint_radius))
        return detail_bad("joint radius must be finite and not negative");
    if (!(settings.frame_rate > 0.0f) || !std::isfinite(settings.frame_rate))
        return detail_bad("frame rate must be finite and positive");
    if (settings.max_span < 1) return detail_bad("max span must be at least 1");
    if (tracks.empty()) return detail_bad("the clip has no transform tracks");
    const float frames_long = length * settings.frame_rate;
    if (!(frames_long <= 65535.0f))
        return detail_bad(std::string("the clip is ")
                              .append(std::to_string(frames_long))
                              .append(" frames long at ")
                              .append(std::to_string(settings.frame_rate))
                              .append(" Hz; frame indices reach 65535"));

    // Every channel must be linear or step, on the frame grid (snapped within 1/1000 of a frame).
    static constexpr channel kinds[3] = {channel::position, channel::rotation, channel::scale};
    static constexpr const char* labels[3] = {"position", "rotation", "scale"};
    for (const transform_track& track : tracks)
        for (std::size_t c = 0; c < 3; ++c) {
            if (!has_channel(track.keyed_channels(), kinds[c])) continue;
            const std::string where = "track '" + track.name() + "' " + labels[c];
            const interpolation mode = track.mode(kinds[c]);
            if (track.has_tangents(kinds[c]) || (mode != interpolation::linear && mode != interpolation::step))
                return detail_bad(where + ": only linear and step channels without tangents can be compacted");
            const std::span<const float> times = track.times(kinds[c]);
            for (std::size_t k = 0; k < times.size(); ++k) {
                const float f = times[k] * settings.frame_rate;
                if (!(std::abs(f - std::round(f)) <= 0.001f) || !(f <= 65535.0f) || !(f >= 0.0f))
                    return detail_bad(where + " key " + std::to_string(k) + " at " + std::to_string(times[k]) +
                                      " s is not on the " + std::to_string(settings.frame_rate) + " Hz frame grid");
            }
        }

    return {};
}

ANIM_COMPILED_INLINE status measure_quantisation(const std::deque<transform_track>& tracks, const joint_reach& skeleton,
                                                 const compact_settings& settings, std::vector<compact_track>& layout,
                                                 float& quantisation) {
    // Ranges from every original key (the kept keys are among them), and the largest
    // quantisation error per track: position distance, rotation angle, scale component.
    layout.assign(tracks.size(), compact_track{});
    std::vector<float> contribution(tracks.size(), 0.0f);
    for (std::size_t t = 0; t < tracks.size(); ++t) {
        const transform_track& track = tracks[t];
        compact_track& out = layout[t];
        out.name = track.name();
        detail::compact_range(track.positions(), out.position);
        detail::compact_range(track.scales(), out.scale);
        float position_error = 0.0f, angle_error = 0.0f, scale_error = 0.0f;
        for (const glm::vec3& p : track.positions())
            position_error = std::max(
                position_error,
                glm::length(detail::compact_decode(detail::compact_encode(p, out.position), out.position) - p));
        for (const glm::vec3& v : track.scales())
            scale_error = std::max(
                scale_error,
                detail::max_abs_component(detail::compact_decode(detail::compact_encode(v, out.scale), out.scale) - v));
        for (const glm::quat& q : track.rotations()) {
            const compact::packed_rotation w = compact::encode_rotation(q);
            angle_error = std::max(angle_error, compact::rotation_error(compact::decode_rotation(w.data()), q));
        }
        // The distances each error moves points by, as the reduction counts them.
        const std::size_t j = skeleton.joint_of_track[t];
        const float reach = j == npos ? settings.joint_radius : skeleton.reach[j];
        const float scale = j == npos ? 1.0f : skeleton.scale[j];
        const float magnification = j == npos ? 1.0f : skeleton.magnification[j];
        contribution[t] = magnification * (position_error + angle_error * reach * scale + scale_error * reach);
    }
    // Errors add along a chain: the quantisation bound is the largest sum from a root down.
    quantisation = 0.0f;
    std::vector<float> along(skeleton.parents.size(), 0.0f);
    for (std::size_t j = 0; j < along.size(); ++j) {
        const std::size_t p = skeleton.parents[j];
        const std::size_t t = skeleton.track_of_joint[j];
        along[j] = (p == npos ? 0.0f : along[p]) + (t == npos ? 0.0f : contribution[t]);
        quantisation = std::max(quantisation, along[j]);
    }
    for (std::size_t t = 0; t < tracks.size(); ++t)
        if (skeleton.joint_of_track[t] == npos) quantisation = std::max(quantisation, contribution[t]);
    if (!(quantisation < settings.tolerance))
        return detail_bad("quantisation alone may move points by " + std::to_string(quantisation) +
                          ", not below the tolerance " + std::to_string(settings.tolerance));

    return {};
}

ANIM_COMPILED_INLINE status share_block_frames(const std::deque<transform_track>& tracks,
                                               std::deque<transform_track>& kept, const joint_reach& skeleton,
                                               float tolerance, const compact_settings& settings,
                                               key_reduction_report* report) {
    // The plan's blocks: runs of direct tracks on equal key times, cut into fours from each
    // run's start (transform_plan::make_blocks).
    std::vector<planned_track> planned;
    planned.reserve(tracks.size());
    for (const transform_track& t : tracks) planned.push_back(transform_plan::plan_one(t));
    const auto same_times = [&](std::size_t i, std::size_t j) {
        return planned[i].direct && planned[j].direct && planned[i].key_count == planned[j].key_count &&
               std::equal(planned[i].times, planned[i].times + planned[i].key_count, planned[j].times);
    };
    const float share = tolerance / static_cast<float>(std::max<std::size_t>(skeleton.chain, 1));
    // One channel of a block: its track and kind (0 position, 1 rotation, 2 scale) and the
    // error that counts as 1, as reduce_keys sets them.
    struct joint_channel {
        std::size_t track;
        int kind;
        float allowed;
    };
    std::vector<joint_channel> channels;
    std::vector<std::size_t> frames;
    static constexpr channel kinds[3] = {channel::position, channel::rotation, channel::scale};
    for (std::size_t first = 0; first < tracks.size();) {
        if (!planned[first].direct) {
            ++first;
            continue;
        }
        std::size_t end = first + 1;
        while (end < tracks.size() && same_times(first, end)) ++end;
        for (std::size_t b = first; b < end; b += 4) {
            const std::size_t lanes = std::min<std::size_t>(4, end - b);
            const std::span<const float> times(planned[b].times, planned[b].key_count);
            const std::size_t n = times.size();
            channels.clear();
            for (std::size_t t = b; t < b + lanes; ++t) {
                const std::size_t j = skeleton.joint_of_track[t];
                const float budget = share / (j == npos ? 1.0f : std::max(skeleton.magnification[j], 1e-30f));
                const float reach = j == npos ? settings.joint_radius : skeleton.reach[j];
                const float scale = j == npos ? 1.0f : skeleton.scale[j];
                for (int c = 0; c < 3; ++c) {
                    // Direct tracks are linear without tangents; one kept key: constant.
                    if (!has_channel(tracks[t].keyed_channels(), kinds[c]) || kept[t].size(kinds[c]) < 2) continue;
                    const float allowed = c == 0   ? budget
                                          : c == 1 ? budget / std::max(reach * scale, 1e-30f)
                                                   : budget / std::max(reach, 1e-30f);
                    channels.push_back({t, c, allowed});
                }
            }
            if (channels.size() < 2 || n < 2) continue;  // nothing to share
            const auto reproduced = [&](std::size_t a, std::size_t z) {
                for (const joint_channel& ch : channels) {
                    const transform_track& track = tracks[ch.track];
                    const float allowed = ch.allowed;
                    bool ok;
                    if (ch.kind == 1)
                        ok = segment_reproduces<glm::quat>(
                            times, track.rotations(), a, z,
                            [](const glm::quat& p, const glm::quat& q, float f) { return fast_slerp(p, q, f); },
                            [allowed](const glm::quat& p, const glm::quat& q) {
                                return rotation_angle(p, q) / allowed;
                            });
                    else
                        ok = segment_reproduces<glm::vec3>(
                            times, ch.kind == 0 ? track.positions() : track.scales(), a, z,
                            [](const glm::vec3& p, const glm::vec3& q, float f) { return p + (q - p) * f; },
                            [allowed, &ch](const glm::vec3& p, const glm::vec3& q) {
                                return (ch.kind == 0 ? glm::length(p - q) : max_abs_component(p - q)) / allowed;
                            });
                    if (!ok) return false;
                }
                return true;
            };
            // keep_linear_keys' greedy walk, every channel of the block at once.
            frames.assign(1, 0);
            for (std::size_t a = 0; a + 1 < n;) {
                std::size_t z = a + 1;
                while (z + 1 < n && z + 1 - a <= settings.max_span && reproduced(a, z + 1)) ++z;
                frames.push_back(z);
                a = z;
            }
            for (const joint_channel& ch : channels) {
                const transform_track& from = tracks[ch.track];
                transform_track& to = kept[ch.track];
                const auto picked_times = pick(times, frames);
                status s = ch.kind == 0   ? to.set_position_keys(picked_times, pick(from.positions(), frames))
                           : ch.kind == 1 ? to.set_rotation_keys(picked_times, pick(from.rotations(), frames))
                                          : to.set_scale_keys(picked_times, pick(from.scales(), frames));
                if (!s) return detail_bad("track '" + from.name() + "': " + s.message());
                if (report && ch.track < report->tracks.size()) {
                    std::size_t& after = report->tracks[ch.track].keys_after[static_cast<std::size_t>(ch.kind)];
                    report->keys_after = report->keys_after - after + frames.size();
                    after = frames.size();
                }
            }
        }
        first = end;
    }
    return {};
}

ANIM_COMPILED_INLINE result<compact_animation> assemble_compact(std::string name, float length,
                                                                const std::deque<transform_track>& kept,
                                                                std::vector<compact_track> layout, float quantisation,
                                                                float reduction_tolerance,
                                                                const compact_settings& settings) {
    compact_parts parts;
    parts.name = std::move(name);
    parts.length = length;
    parts.frame_rate = settings.frame_rate;
    parts.quantisation_error = quantisation;
    parts.error_bound = reduction_tolerance + quantisation;
    const auto frame = [&settings](float time) {
        return static_cast<std::uint16_t>(std::lround(time * settings.frame_rate));
    };
    // Channels that kept the same frames share one frame list and one key search per sample
    // (docs/compact_clips.md, "Frame groups"); groups are numbered in the order playback meets
    // them.
    std::map<std::vector<std::uint16_t>, std::uint32_t> group_of;
    std::vector<std::uint16_t> frames;
    const auto group_for = [&](std::span<const float> times) {
        frames.clear();
        for (float time : times) frames.push_back(frame(time));
        const auto [it, added] = group_of.try_emplace(frames, static_cast<std::uint32_t>(parts.groups.size()));
        if (added) {
            parts.groups.push_back(
                {static_cast<std::uint32_t>(parts.frames.size()), static_cast<std::uint32_t>(frames.size())});
            parts.frames.insert(parts.frames.end(), frames.begin(), frames.end());
        }
        return it->second;
    };
    for (std::size_t t = 0; t < kept.size(); ++t) {
        const transform_track& track = kept[t];
        compact_track& out = layout[t];
        const channel keyed = track.keyed_channels();
        if (has_channel(keyed, channel::position) && !track.positions().empty()) {
            out.position.group = group_for(track.position_times());
            out.position.first = static_cast<std::uint32_t>(parts.positions.size() / 3);
            out.position.step = track.mode(channel::position) == interpolation::step;
            for (const glm::vec3& v : track.positions())
                for (std::uint16_t w : detail::compact_encode(v, out.position)) parts.positions.push_back(w);
        }
        if (has_channel(keyed, channel::rotation) && !track.rotations().empty()) {
            out.rotation.group = group_for(track.rotation_times());
            out.rotation.first = static_cast<std::uint32_t>(parts.rotations.size() / 3);
            out.rotation.step = track.mode(channel::rotation) == interpolation::step;
            for (const glm::quat& q : track.rotations())
                for (std::uint16_t w : compact::encode_rotation(q)) parts.rotations.push_back(w);
        }
        if (has_channel(keyed, channel::scale) && !track.scales().empty()) {
            out.scale.group = group_for(track.scale_times());
            out.scale.first = static_cast<std::uint32_t>(parts.scales.size() / 3);
            out.scale.step = track.mode(channel::scale) == interpolation::step;
            for (const glm::vec3& v : track.scales())
                for (std::uint16_t w : detail::compact_encode(v, out.scale)) parts.scales.push_back(w);
        }
    }
    parts.tracks = std::move(layout);
    return compact_animation::from_parts(std::move(parts));
}

}  // namespace anim::detail
#endif
// ---- end anim/resource/compact/compact_build.hpp ----

// ---- begin anim/parameters/animation_parameters.hpp ----
// How one instance of an animation plays (docs/parameters.md). Plain data with chainable builders; the
// controller validates it when it is added or updated.

// ---- begin anim/parameters/blend_mode.hpp ----

#include <cstdint>
#include <iosfwd>

namespace anim {

/// How an instance combines with what earlier instances produced (docs/controller.md, "Applying to the scene").
enum class blend_mode : std::uint8_t {
    lerp,      ///< move toward the sample by the weight; the first writer sets the value
    additive,  ///< add (sample - first key) * weight; no effect without an earlier writer
};

inline const char* to_string(blend_mode mode) noexcept { return mode == blend_mode::lerp ? "lerp" : "additive"; }
// A template on the stream so that <iosfwd> suffices here (docs/benchmarks.md, "Compile time").
template <class Char, class Traits>
std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, blend_mode mode) {
    return os << to_string(mode);
}

}  // namespace anim
// ---- end anim/parameters/blend_mode.hpp ----
// ---- begin anim/parameters/bone_mask.hpp ----
// A per-bone weight mask: which part of a skeleton (or node tree) an instance or a layer
// animates, and how strongly (docs/masks.md). Plain data with chainable builders; names are
// resolved to targets when the controller binds, never per frame.


#include <cmath>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace anim {

class bone_mask {
public:
    /// One rule: `weight` for the bone named `bone`, and with `subtree` also for every node
    /// below it.
    struct entry {
        std::string bone;
        float weight = 1.0f;
        bool subtree = false;
        friend bool operator==(const entry&, const entry&) = default;
    };

    /// A mask whose bones not named by any entry get `default_weight` (1: a mask without
    /// entries changes nothing; docs/masks.md, "Rules").
    explicit bone_mask(float default_weight = 1.0f) noexcept : default_weight_(default_weight) {}

    /// `weight` for the bone (or node) `name` alone.
    bone_mask& set(std::string name, float weight) {
        entries_.push_back({std::move(name), weight, false});
        return *this;
    }
    /// `weight` for the bone `name` and everything below it.
    bone_mask& set_subtree(std::string name, float weight) {
        entries_.push_back({std::move(name), weight, true});
        return *this;
    }
    bone_mask& set_default(float weight) noexcept { return default_weight_ = weight, *this; }

    float default_weight() const noexcept { return default_weight_; }
    /// The rules in the order they were added: a later one overrides an earlier one for the
    /// bones both cover (docs/masks.md, "Rules").
    const std::vector<entry>& entries() const noexcept { return entries_; }

    /// Every weight finite and in [0, 1], every name non-empty. Builders cannot fail, so the
    /// calls that receive a mask check it (docs/masks.md, "Validation").
    status validate() const {
        const auto bad = [](float w) { return !std::isfinite(w) || w < 0.0f || w > 1.0f; };
        if (bad(default_weight_))
            return {std::isfinite(default_weight_) ? errc::out_of_range : errc::non_finite,
                    "bone mask: default weight " + std::to_string(default_weight_) + " is not a number in [0, 1]"};
        for (std::size_t i = 0; i < entries_.size(); ++i) {
            const entry& e = entries_[i];
            if (e.bone.empty())
                return {errc::invalid_argument,
                        detail::join_text({"bone mask: entry #", std::to_string(i), " has an empty bone name"})};
            if (bad(e.weight))
                return {std::isfinite(e.weight) ? errc::out_of_range : errc::non_finite,
                        detail::join_text({"bone mask: entry #", std::to_string(i), " ('", e.bone, "'): weight ",
                                           std::to_string(e.weight), " is not a number in [0, 1]"})};
        }
        return {};
    }

    friend bool operator==(const bone_mask&, const bone_mask&) = default;

    template <class Char, class Traits>
    friend std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, const bone_mask& m) {
        os << "{default=" << m.default_weight_;
        for (const entry& e : m.entries_) os << (e.subtree ? " subtree '" : " bone '") << e.bone << "'=" << e.weight;
        return os << "}";
    }

private:
    float default_weight_ = 1.0f;
    std::vector<entry> entries_;
};

/// A shared, immutable mask as parameters hold it: cheap to copy with the parameters, and
/// compared by content (a snapshot round trip makes a new mask equal to the old one).
class bone_mask_ref {
public:
    bone_mask_ref() = default;
    bone_mask_ref(std::shared_ptr<const bone_mask> mask) noexcept : mask_(std::move(mask)) {}     // NOLINT: implicit
    bone_mask_ref(bone_mask mask) : mask_(std::make_shared<const bone_mask>(std::move(mask))) {}  // NOLINT

    const bone_mask* get() const noexcept { return mask_.get(); }
    const std::shared_ptr<const bone_mask>& shared() const noexcept { return mask_; }
    explicit operator bool() const noexcept { return mask_ != nullptr; }
    const bone_mask& operator*() const noexcept { return *mask_; }
    const bone_mask* operator->() const noexcept { return mask_.get(); }

    friend bool operator==(const bone_mask_ref& a, const bone_mask_ref& b) noexcept {
        return a.mask_ == b.mask_ || (a.mask_ && b.mask_ && *a.mask_ == *b.mask_);
    }

    template <class Char, class Traits>
    friend std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, const bone_mask_ref& m) {
        if (!m.mask_) return os << "none";
        return os << *m.mask_;
    }

private:
    std::shared_ptr<const bone_mask> mask_;
};

}  // namespace anim
// ---- end anim/parameters/bone_mask.hpp ----

#include <algorithm>
#include <cmath>
#include <memory>
#include <iosfwd>
#include <string>
#include <string_view>

namespace anim {

template <class Animation>
class basic_animation_parameters {
public:
    using animation_type = Animation;
    using animation_ptr = std::shared_ptr<const Animation>;

    basic_animation_parameters() = default;
    /// Plays `animation` with the defaults of docs/parameters.md; the time range is [0, length].
    explicit basic_animation_parameters(animation_ptr animation)
        : animation_(std::move(animation)),
          animation_name_hash_(animation_ ? animation_->hash() : hash_name("")),
          time_max_(animation_ ? animation_->length() : 0.0f) {}

    const animation_ptr& animation() const noexcept { return animation_; }
    name_hash animation_name_hash() const noexcept { return animation_name_hash_; }

    // --- fields (docs/parameters.md; defaults in the initialisers) ----------------------------------
    std::size_t instance_index = 0;  ///< assigned by the controller
    bool looped = false;
    bool remove_on_completion = true;
    unsigned layer = 0;
    anim::blend_mode blend_mode = anim::blend_mode::lerp;
    std::string start_bone;
    float auto_fade_out_time = 0.0f;
    float speed = 1.0f;
    bool remove_on_zero_weight = true;
    float weight = 1.0f;
    float target_weight = 1.0f;
    float target_weight_delay = 0.0f;
    /// Per-bone weights on top of `weight`, shared and compared by content; none by default
    /// (docs/masks.md).
    bone_mask_ref mask;
    // --- synchronised playback (docs/sync.md) ---------------------------------------------------
    /// When looped, bounce at the ends instead of wrapping (docs/sync.md, "Ping-pong").
    bool ping_pong = false;
    /// Ping-pong direction state: true while travelling against the sign of `speed`. Flipped
    /// by the scheduling policy at each bounce; snapshots and replication carry it.
    bool ping_pong_reversed = false;
    /// Name of the sync group this instance follows; empty = not synchronised (docs/sync.md).
    std::string sync_group;

    // --- time, always inside [time_min, time_max] ------------------------------------------
    // Kept in double so that hours of playback in small steps advance exactly; get_time()
    // rounds to float, get_time_precise() is the stored value (docs/controller.md, "Time").
    float get_time() const noexcept { return static_cast<float>(time_); }
    double get_time_precise() const noexcept { return time_; }
    float time_min() const noexcept { return time_min_; }
    float time_max() const noexcept { return time_max_; }

    /// Sets the time clamped into [time_min, time_max]. A non-finite time is kept as given,
    /// not clamped, so that the controller rejects the parameters (validate() names it).
    basic_animation_parameters& set_time(float t) noexcept { return set_time_precise(static_cast<double>(t)); }
    /// Same, keeping double precision (what the scheduling policy and snapshots use).
    basic_animation_parameters& set_time_precise(double t) noexcept {
        const bool clamp = std::isfinite(t) && time_min_ <= time_max_;  // else validate() rejects
        time_ = clamp ? std::clamp(t, static_cast<double>(time_min_), static_cast<double>(time_max_)) : t;
        return *this;
    }
    /// Sets the range and clamps the time into it. A range the animation cannot play (not
    /// within [0, length], min > max, not finite) is kept as given and the time is left
    /// alone, so that the call that later receives the parameters rejects them, naming itself
    /// (docs/parameters.md, "Validation"); builders cannot fail.
    basic_animation_parameters& set_time_range(float min, float max) noexcept {
        time_min_ = min;
        time_max_ = max;
        if (min <= max) return set_time_precise(time_);  // false for NaN too: clamp needs order
        return *this;
    }

    // --- chainable builders (docs/parameters.md, "Builders") ----------------------------------------------------
    basic_animation_parameters& set_looped(bool value = true) noexcept { return looped = value, *this; }
    basic_animation_parameters& set_layer(unsigned value) noexcept { return layer = value, *this; }
    basic_animation_parameters& set_additive(bool value = true) noexcept {
        return blend_mode = value ? anim::blend_mode::additive : anim::blend_mode::lerp, *this;
    }
    /// Sets both the weight and the target weight.
    basic_animation_parameters& set_weight(float value) noexcept {
        weight = target_weight = value;
        return *this;
    }
    basic_animation_parameters& set_speed(float value) noexcept { return speed = value, *this; }
    basic_animation_parameters& set_start_bone(std::string name) { return start_bone = std::move(name), *this; }
    /// Masks the instance's transform tracks (docs/masks.md); an empty reference clears it.
    basic_animation_parameters& set_mask(bone_mask_ref value) noexcept { return mask = std::move(value), *this; }
    basic_animation_parameters& clear_mask() noexcept { return mask = {}, *this; }
    basic_animation_parameters& set_auto_fade_out(float seconds) noexcept {
        return auto_fade_out_time = seconds, *this;
    }
    basic_animation_parameters& set_keep_on_completion(bool value = true) noexcept {
        return remove_on_completion = !value, *this;
    }
    basic_animation_parameters& set_keep_on_zero_weight(bool value = true) noexcept {
        return remove_on_zero_weight = !value, *this;
    }
    /// Bounce at the ends when looped (docs/sync.md, "Ping-pong"); clears the direction state.
    basic_animation_parameters& set_ping_pong(bool value = true) noexcept {
        ping_pong = value;
        ping_pong_reversed = false;
        return *this;
    }
    basic_animation_parameters& set_sync_group(std::string name) { return sync_group = std::move(name), *this; }

    /// Checks every field; the controller calls it before accepting parameters.
    status validate() const {
        // The message is built only on failure, in one out-of-line join (detail::join_text).
        const std::string_view name = animation_ ? std::string_view(animation_->name()) : std::string_view();
        const auto fail = [name](errc code, std::string_view what, std::string_view more = {},
                                 std::string_view tail = {}) -> status {
            return {code, detail::join_text({"animation parameters of '", name, "': ", what, more, tail})};
        };
        if (!animation_) return fail(errc::invalid_argument, "animation is null");
        if (!std::isfinite(time_)) return fail(errc::non_finite, "time is not finite");
        for (auto [v, field] : {std::pair{time_min_, "time min"},
                                {time_max_, "time max"},
                                {speed, "speed"},
                                {weight, "weight"},
                                {target_weight, "target weight"},
                                {target_weight_delay, "target weight delay"},
                                {auto_fade_out_time, "auto fade-out time"}})
            if (!std::isfinite(v)) return fail(errc::non_finite, field, " is not finite");
        if (time_min_ > time_max_ || time_min_ < 0.0f || time_max_ > animation_->length()) {
            const std::string range =
                detail::join_text({"time range [", std::to_string(time_min_), ", ", std::to_string(time_max_), "] "});
            if (time_min_ > time_max_) return fail(errc::invalid_argument, range, "has its minimum above its maximum");
            return fail(errc::out_of_range, range, "lies outside the animation's [0, ",
                        detail::join_text({std::to_string(animation_->length()), "]"}));
        }
        if (target_weight_delay < 0.0f) return fail(errc::invalid_argument, "target weight delay is negative");
        if (auto_fade_out_time < 0.0f) return fail(errc::invalid_argument, "auto fade-out time is negative");
        if (mask)
            if (auto s = mask->validate(); !s) return fail(s.code(), s.message());
        return {};
    }

    friend bool operator==(const basic_animation_parameters&, const basic_animation_parameters&) = default;

    template <class Char, class Traits>
    friend std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os,
                                                        const basic_animation_parameters& p) {
        os << "{animation=" << (p.animation_ ? "'" + p.animation_->name() + "'" : std::string("null"))
           << " instance_index=" << p.instance_index << " looped=" << p.looped
           << " remove_on_completion=" << p.remove_on_completion << " layer=" << p.layer
           << " blend_mode=" << p.blend_mode << " start_bone='" << p.start_bone << "'"
           << " auto_fade_out_time=" << p.auto_fade_out_time << " time=" << p.time_ << " [" << p.time_min_ << ", "
           << p.time_max_ << "] speed=" << p.speed << " remove_on_zero_weight=" << p.remove_on_zero_weight
           << " weight=" << p.weight << " target_weight=" << p.target_weight
           << " target_weight_delay=" << p.target_weight_delay << " mask=" << p.mask << " ping_pong=" << p.ping_pong
           << " ping_pong_reversed=" << p.ping_pong_reversed << " sync_group='" << p.sync_group << "'}";
        return os;
    }

private:
    template <class, class>
    friend class basic_animation_controller;

    animation_ptr animation_;
    name_hash animation_name_hash_ = hash_name("");
    double time_ = 0.0;
    float time_min_ = 0.0f;
    float time_max_ = 0.0f;
};

using animation_parameters = basic_animation_parameters<animation>;

}  // namespace anim
// ---- end anim/parameters/animation_parameters.hpp ----
// ---- begin anim/parameters/identical.hpp ----
// Bit-for-bit equality of two parameter sets: what "restores bit-identically" means for
// snapshots and replication. Unlike operator== it tells -0 from +0 and compares time at
// double precision.

#include <bit>
#include <cstdint>

namespace anim {

template <class Parameters>
bool identical(const Parameters& a, const Parameters& b) noexcept {
    const auto same = [](float x, float y) {
        return std::bit_cast<std::uint32_t>(x) == std::bit_cast<std::uint32_t>(y);
    };
    return a.animation() == b.animation() && a.animation_name_hash() == b.animation_name_hash() &&
           a.instance_index == b.instance_index && a.looped == b.looped &&
           a.remove_on_completion == b.remove_on_completion && a.layer == b.layer && a.blend_mode == b.blend_mode &&
           a.start_bone == b.start_bone && same(a.auto_fade_out_time, b.auto_fade_out_time) &&
           std::bit_cast<std::uint64_t>(a.get_time_precise()) == std::bit_cast<std::uint64_t>(b.get_time_precise()) &&
           same(a.time_min(), b.time_min()) && same(a.time_max(), b.time_max()) && same(a.speed, b.speed) &&
           a.remove_on_zero_weight == b.remove_on_zero_weight && same(a.weight, b.weight) &&
           same(a.target_weight, b.target_weight) && same(a.target_weight_delay, b.target_weight_delay) &&
           a.mask == b.mask &&  // by content (docs/masks.md)
           a.ping_pong == b.ping_pong && a.ping_pong_reversed == b.ping_pong_reversed && a.sync_group == b.sync_group;
}

}  // namespace anim
// ---- end anim/parameters/identical.hpp ----
// ---- begin anim/parameters/parameters_lookup.hpp ----
// The result of looking up an instance's parameters: the parameters, or "none" when nothing
// plays at that index. It reads both like the parameters themselves (`p.weight`) and like
// an optional (`p.has_value()`, `if (p)`, `*p`, `p->weight`), so either habit works. "None"
// holds default parameters with a null animation, never garbage.

namespace anim {

template <class Parameters>
class parameters_lookup : public Parameters {
public:
    /// "None".
    parameters_lookup() = default;
    explicit parameters_lookup(const Parameters& found) : Parameters(found), found_(true) {}

    bool has_value() const noexcept { return found_; }
    explicit operator bool() const noexcept { return found_; }
    const Parameters& value() const noexcept { return *this; }
    const Parameters& operator*() const noexcept { return *this; }
    const Parameters* operator->() const noexcept { return this; }

private:
    bool found_ = false;
};

}  // namespace anim
// ---- end anim/parameters/parameters_lookup.hpp ----

// ---- begin anim/policies/default_policies.hpp ----
// The policy bundle a controller is templated on. Replace one policy by deriving:
//   struct my_policies : anim::default_policies { using fading = my_fading; };

// ---- begin anim/executors/serial_executor.hpp ----
// Bone-evaluation executors run independent jobs [0, count). The serial default runs them in
// order on the calling thread; a thread-pool executor only has to provide the same call.

#include <cstddef>

namespace anim {

struct serial_executor {
    template <class Job>
    void run(std::size_t count, Job&& job) const {
        for (std::size_t i = 0; i < count; ++i) job(i);
    }
};

}  // namespace anim
// ---- end anim/executors/serial_executor.hpp ----
// ---- begin anim/policies/fading.hpp ----
// Fading policy: the weight ramp (docs/controller_api.md, "One update", steps 2 and 3).

#include <algorithm>

namespace anim {

struct linear_fading {
    /// Moves weight toward target so that it arrives exactly when the delay runs out:
    /// lerp by dt / delay each step gives a linear ramp.
    template <class Params>
    static void update_weight(Params& p, float dt) {
        if (p.target_weight_delay <= 0.0f) {
            p.weight = p.target_weight;
            return;
        }
        const double f = std::min(1.0, static_cast<double>(dt) / static_cast<double>(p.target_weight_delay));
        // In double: target - weight overflows float for weights near +-3e38; the result lies
        // between weight and target, so it is a finite float again.
        const double w = static_cast<double>(p.weight);
        p.weight = static_cast<float>(std::clamp(w + (static_cast<double>(p.target_weight) - w) * f,
                                                 std::min(w, static_cast<double>(p.target_weight)),
                                                 std::max(w, static_cast<double>(p.target_weight))));
        p.target_weight_delay = std::max(0.0f, p.target_weight_delay - dt);
    }

    /// Called when a non-looped instance completes with auto fade-out set: the fade starts at
    /// the moment of completion, so the overtime is already part of it.
    template <class Params>
    static void begin_auto_fade_out(Params& p, float overtime) {
        if (!(p.auto_fade_out_time > 0.0f) || p.target_weight == 0.0f) return;
        p.target_weight = 0.0f;
        p.target_weight_delay = std::max(0.0f, p.auto_fade_out_time - overtime);
        p.remove_on_zero_weight = true;
        p.weight = p.weight * (1.0f - std::min(1.0f, overtime / p.auto_fade_out_time));
    }
};

}  // namespace anim
// ---- end anim/policies/fading.hpp ----
// ---- begin anim/policies/root_motion.hpp ----
// Root-motion policy: which part of the root bone's local transform becomes the character's
// motion, and what stays in the pose when the root is kept in place (docs/root_motion.md).
// The settings, the per-update delta and its composition live here too, so that a policy
// replacement sees the whole vocabulary in one header.


#include <cmath>
#include <cstdint>
#include <string>

namespace anim {

/// Which components of the root's motion are extracted; combine with `|`.
enum class root_motion_mode : std::uint8_t {
    none = 0,
    ground_translation = 1,    ///< translation in the plane perpendicular to the up axis
    vertical_translation = 2,  ///< translation along the up axis
    full_translation = 3,      ///< both
    yaw = 4,                   ///< rotation about the up axis (the heading)
    full_rotation = 8,         ///< the whole rotation (includes the yaw)
};

constexpr root_motion_mode operator|(root_motion_mode a, root_motion_mode b) noexcept {
    return static_cast<root_motion_mode>(static_cast<std::uint8_t>(a) | static_cast<std::uint8_t>(b));
}
constexpr root_motion_mode operator&(root_motion_mode a, root_motion_mode b) noexcept {
    return static_cast<root_motion_mode>(static_cast<std::uint8_t>(a) & static_cast<std::uint8_t>(b));
}
constexpr bool has_mode(root_motion_mode set, root_motion_mode m) noexcept {
    return (set & m) != root_motion_mode::none;
}

/// What controller.set_root_motion() takes (docs/root_motion.md, "Settings").
struct root_motion_settings {
    /// The transform track (and so the node or bone) whose motion is extracted; "" is the
    /// controller's own node, as for any transform track.
    std::string bone;
    root_motion_mode mode = root_motion_mode::ground_translation | root_motion_mode::yaw;
    /// Remove the extracted components from the root's pose, so the character does not move
    /// twice (once by the pose, once by the user applying the delta).
    bool keep_root_in_place = true;
    /// The scene's up axis, in the root's parent space; normalised by set_root_motion().
    glm::vec3 up{0.0f, 1.0f, 0.0f};
};

/// A rigid motion: first translate by `translation`, then turn by `rotation`, both expressed
/// in the frame the motion starts from (docs/root_motion.md, "The delta").
struct root_motion_delta {
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};

    /// This motion followed by `next` (whose frame is where this one ends).
    root_motion_delta then(const root_motion_delta& next) const noexcept {
        return {translation + rotation * next.translation, glm::normalize(rotation * next.rotation)};
    }
    /// The motion that undoes this one.
    root_motion_delta inverse() const noexcept {
        const glm::quat back = glm::conjugate(rotation);
        return {back * -translation, back};
    }
    friend bool operator==(const root_motion_delta&, const root_motion_delta&) = default;
};

/// Moves a character's transform (in its parent's space) by one delta: what a character
/// controller does with controller.root_motion() each frame.
inline void apply_root_motion(transform& character, const root_motion_delta& d) noexcept {
    character.position += character.rotation * (character.scale * d.translation);
    character.rotation = glm::normalize(character.rotation * d.rotation);
}

/// The stock policy. A replacement provides the same two static functions:
///   `root_motion_delta extract(const transform& local, const root_motion_settings&)` — the
///   extracted part of one sample of the root, as a pose relative to the parent's origin;
///   `void keep_in_place(transform& local, const root_motion_settings&)` — removes that part.
struct default_root_motion {
    /// The rotation about `up` contained in q (its "twist"); identity when q turns `up`
    /// upside down (no heading is defined then).
    static glm::quat yaw_of(const glm::quat& q, const glm::vec3& up) noexcept {
        const float along = q.x * up.x + q.y * up.y + q.z * up.z;
        glm::quat twist(q.w, up.x * along, up.y * along, up.z * along);
        const float length2 = glm::dot(twist, twist);
        if (!(length2 > 1e-12f)) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
        return twist * (1.0f / std::sqrt(length2));
    }

    static root_motion_delta extract(const transform& local, const root_motion_settings& s) noexcept {
        root_motion_delta d;
        const glm::vec3 vertical = s.up * glm::dot(local.position, s.up);
        if (has_mode(s.mode, root_motion_mode::ground_translation)) d.translation += local.position - vertical;
        if (has_mode(s.mode, root_motion_mode::vertical_translation)) d.translation += vertical;
        if (has_mode(s.mode, root_motion_mode::full_rotation))
            d.rotation = local.rotation;
        else if (has_mode(s.mode, root_motion_mode::yaw))
            d.rotation = yaw_of(local.rotation, s.up);
        return d;
    }

    /// Extracted translation components become 0 (the vertical bob stays in ground-plane
    /// mode); an extracted yaw is taken off the rotation (tilt and roll stay), a full rotation
    /// becomes identity (docs/root_motion.md, "Keeping the root in place").
    static void keep_in_place(transform& local, const root_motion_settings& s) noexcept {
        const glm::vec3 vertical = s.up * glm::dot(local.position, s.up);
        if (has_mode(s.mode, root_motion_mode::ground_translation)) local.position = vertical;
        if (has_mode(s.mode, root_motion_mode::vertical_translation)) local.position -= vertical;
        if (has_mode(s.mode, root_motion_mode::full_rotation))
            local.rotation = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
        else if (has_mode(s.mode, root_motion_mode::yaw))
            local.rotation = glm::normalize(glm::conjugate(yaw_of(local.rotation, s.up)) * local.rotation);
    }
};

}  // namespace anim
// ---- end anim/policies/root_motion.hpp ----
// ---- begin anim/policies/scheduling.hpp ----
// Scheduling policy: how one instance's time advances in update(dt) (docs/controller_api.md, "One update", step 1).
// A replacement provides the same static `advance` and `order` functions.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace anim {

/// What one time step did; the controller uses it for completion, auto fade-out and triggers.
struct time_step {
    float from = 0.0f;        ///< time before the step
    float to = 0.0f;          ///< time after the step
    bool moved = false;       ///< time changed or wrapped
    bool forward = true;      ///< direction of travel
    bool wrapped = false;     ///< crossed the loop seam
    bool full_cycle = false;  ///< travelled at least one whole loop
    bool completed = false;   ///< non-looped instance reached its end in this step
    float overtime = 0.0f;    ///< real seconds past the end (unscaled by speed)
    /// How often a looped step crossed the seam (0 when not wrapped); root motion adds a
    /// whole cycle for each crossing after the first (docs/root_motion.md, "Loops").
    std::uint64_t wraps = 0;
    /// Ping-pong (docs/sync.md, "Ping-pong"): how many ends the step bounced off (0, 1, or 2
    /// for two or more, which also sets full_cycle) and the end it first bounced off. With
    /// one bounce the step travelled from -> bounce_at in `forward`'s direction, then back
    /// to `to`; `wrapped` stays false.
    unsigned bounces = 0;
    float bounce_at = 0.0f;
};

struct default_scheduling {
    /// Advances the time of `p` by dt * speed. Looped time wraps in O(1) with fmod in double
    /// precision, so huge steps neither loop nor lose the fractional part.
    template <class Params>
    static time_step advance(Params& p, float dt) {
        time_step step;
        const double now = p.get_time_precise();
        step.from = step.to = static_cast<float>(now);
        const double s = static_cast<double>(dt) * static_cast<double>(p.speed);
        if (s == 0.0) return step;
        step.forward = s > 0.0;
        const double min = static_cast<double>(p.time_min()), max = static_cast<double>(p.time_max());
        const double range = max - min;
        const double t = now + s;
        // The end is reached when the result, as the float get_time() reports, is at the end:
        // a step that lands on max up to float rounding wraps or completes in that step.
        const bool past_max = s > 0.0 && static_cast<float>(t) >= p.time_max();
        const bool past_min = s < 0.0 && static_cast<float>(t) <= p.time_min();
        if constexpr (requires { p.ping_pong; }) {
            if (p.looped && p.ping_pong) return bounce(p, step, s, min, range);
        }
        if (p.looped) {
            if (range <= 1e-6) return step;  // degenerate range: time stays
            double next = t;
            // Crossings: the one at the end, then one per whole range beyond it (as fmod
            // counts them), capped where a double stops counting exactly.
            const auto crossings = [range](double past) {
                return static_cast<std::uint64_t>(1.0 + std::min(std::floor(past / range), 9.0e15));
            };
            if (past_max) {
                next = min + std::fmod(std::max(0.0, t - max), range);
                step.wrapped = true;
                step.wraps = crossings(std::max(0.0, t - max));
            } else if (past_min) {
                next = max - std::fmod(std::max(0.0, min - t), range);
                step.wrapped = true;
                step.wraps = crossings(std::max(0.0, min - t));
            }
            step.full_cycle = std::abs(s) >= range;
            p.set_time_precise(next);
        } else {
            const double rate = std::abs(static_cast<double>(p.speed));
            // Seconds past the end; a tiny speed could make it exceed the float range.
            const auto overtime = [rate](double past) {
                return static_cast<float>(
                    std::min(past / rate, static_cast<double>(std::numeric_limits<float>::max())));
            };
            if (past_max) {
                step.completed = true;
                step.overtime = overtime(std::max(0.0, t - max));
                p.set_time_precise(max);
            } else if (past_min) {
                step.completed = true;
                step.overtime = overtime(std::max(0.0, min - t));
                p.set_time_precise(min);
            } else {
                p.set_time_precise(std::clamp(t, min, max));
            }
        }
        step.to = p.get_time();
        step.moved = step.wrapped || p.get_time_precise() != now;
        return step;
    }

    /// Ping-pong: the time moves on a sawtooth unfolded to [0, 2 range): u in [0, range] is
    /// travelling towards max, u in [range, 2 range] back towards min. One fmod keeps any
    /// step O(1); landing exactly on an end counts as bouncing off it (docs/sync.md).
    template <class Params>
    static time_step bounce(Params& p, time_step step, double s, double min, double range) {
        if (range <= 1e-6) return step;  // degenerate range: time stays, as for looping
        const double now = p.get_time_precise();
        const double x = std::clamp(now - min, 0.0, range);
        // At an end the direction is already the one away from it (an end is never a start).
        const double u0 = std::fmod((s > 0.0) != p.ping_pong_reversed ? x : 2.0 * range - x, 2.0 * range);
        const bool up = u0 < range;  // travelling towards max
        const double u1 = u0 + std::abs(s);
        const double ends = std::floor(u1 / range) - std::floor(u0 / range);  // multiples of range in (u0, u1]
        const double u = std::fmod(u1, 2.0 * range);
        const bool up_after = u < range;
        step.forward = up;
        step.bounces = ends >= 2.0 ? 2u : (ends >= 1.0 ? 1u : 0u);
        step.bounce_at = static_cast<float>(up ? min + range : min);
        step.full_cycle = step.bounces >= 2;
        p.ping_pong_reversed = up_after != (s > 0.0);
        p.set_time_precise(min + (up_after ? u : 2.0 * range - u));
        step.to = p.get_time();
        step.moved = step.bounces > 0 || p.get_time_precise() != now;
        return step;
    }

    /// Application order: sorts `order` (the controller passes positions into its instance
    /// list, which itself is never reordered) stably by layer_of(element), so insertion
    /// order is kept within a layer. Insertion sort by rotation: stable, in place and
    /// allocation-free (std::stable_sort may allocate), and O(n) for an already-sorted range.
    template <class Order, class LayerOf>
    static void order(Order& order, LayerOf layer_of) {
        const auto less = [&](const auto& a, const auto& b) { return layer_of(a) < layer_of(b); };
        for (auto it = order.begin(); it != order.end(); ++it) {
            const auto pos = std::upper_bound(order.begin(), it, *it, less);
            if (pos != it) std::rotate(pos, it, it + 1);
        }
    }
};

}  // namespace anim
// ---- end anim/policies/scheduling.hpp ----

namespace anim {

struct default_policies {
    using scheduling = default_scheduling;
    using fading = linear_fading;
    using blending = default_blending;
    /// Optional in a bundle: one without it gets default_root_motion (docs/root_motion.md).
    using root_motion = default_root_motion;
    /// When true, update() leaves bone tracks for evaluate_bones(), which may run many
    /// controllers' skeletons on a thread pool; when false, update() evaluates them serially.
    static constexpr bool defer_bone_evaluation = false;
};

}  // namespace anim
// ---- end anim/policies/default_policies.hpp ----
// ---- begin anim/policies/policy_concepts.hpp ----
// Concepts for the controller's policy bundle and each policy in it (docs/design.md,
// "Policies"). The controller checks its bundle where it is declared, so a policy with a
// wrong signature fails with one message naming the missing member, not deep inside the
// blending code.


#include <concepts>
#include <cstddef>
#include <vector>

namespace anim {

/// Time stepping: `static time_step advance(Params&, float dt)` and
/// `static void order(std::vector<std::size_t>& order, LayerOf layer_of)` (stable by layer).
template <class P, class Params>
concept scheduling_policy = requires(Params& p, float dt, std::vector<std::size_t>& order,
                                     unsigned (*layer_of)(std::size_t)) {
    { P::advance(p, dt) } -> std::same_as<time_step>;
    P::order(order, layer_of);
};

/// The weight ramp: `static void update_weight(Params&, float dt)` and
/// `static void begin_auto_fade_out(Params&, float overtime)`.
template <class P, class Params>
concept fading_policy = requires(Params& p, float dt) {
    P::update_weight(p, dt);
    P::begin_auto_fade_out(p, dt);
};

/// Blending of one value type T on one channel (its tag, channel_tag.hpp):
/// `static void lerp(T& current, const T& sample, float weight, bool step, Channel)` and
/// `static void add(T& current, const T& sample, const T& reference, float weight, Channel)`.
template <class P, class T, class Channel = variant_tag>
concept blends = requires(T& current, const T& value, float weight, bool step) {
    P::lerp(current, value, weight, step, Channel{});
    P::add(current, value, value, weight, Channel{});
};

namespace detail {
template <class P, class List>
struct blends_all;
template <class P, class... Ts>
struct blends_all<P, type_list<Ts...>> {
    static constexpr bool value = (blends<P, Ts> && ...);
};
}  // namespace detail

/// Blending of every value type of variant tracks (ValueTypes, variant_tag) and of the
/// transform channels (glm::vec3 with position_tag and scale_tag, glm::quat with rotation_tag).
template <class P, class ValueTypes>
concept blending_policy = blends<P, glm::vec3, position_tag> && blends<P, glm::vec3, scale_tag> &&
    blends<P, glm::quat, rotation_tag> && detail::blends_all<P, ValueTypes>::value;

/// A complete bundle: member types `scheduling`, `fading`, `blending` and a
/// `static constexpr bool defer_bone_evaluation`.
template <class P, class Params, class ValueTypes>
concept controller_policies = requires {
    typename P::scheduling;
    typename P::fading;
    typename P::blending;
    { P::defer_bone_evaluation } -> std::convertible_to<bool>;
}
&&scheduling_policy<typename P::scheduling, Params>&& fading_policy<typename P::fading, Params>&&
    blending_policy<typename P::blending, ValueTypes>;

namespace detail {
template <class>
inline constexpr bool dependent_false = false;

/// One static_assert per requirement, each saying what is missing; `if constexpr` stops at
/// the first failure so a missing member type does not cascade into further errors.
template <class P, class Params, class ValueTypes>
constexpr bool check_policies() {
    if constexpr (!requires { typename P::scheduling; }) {
        static_assert(dependent_false<P>, "anim: the policy bundle has no member type 'scheduling'");
    } else if constexpr (!requires { typename P::fading; }) {
        static_assert(dependent_false<P>, "anim: the policy bundle has no member type 'fading'");
    } else if constexpr (!requires { typename P::blending; }) {
        static_assert(dependent_false<P>, "anim: the policy bundle has no member type 'blending'");
    } else if constexpr (!requires {
                             { P::defer_bone_evaluation } -> std::convertible_to<bool>;
                         }) {
        static_assert(dependent_false<P>,
                      "anim: the policy bundle has no 'static constexpr bool defer_bone_evaluation'");
    } else if constexpr (!requires(Params & p, float dt) {
                             { P::scheduling::advance(p, dt) } -> std::same_as<time_step>;
                         }) {
        static_assert(dependent_false<P>,
                      "anim: scheduling policy needs 'static time_step advance(Params&, float dt)'");
    } else if constexpr (!requires(std::vector<std::size_t> & order, unsigned (*layer_of)(std::size_t)) {
                             P::scheduling::order(order, layer_of);
                         }) {
        static_assert(dependent_false<P>,
                      "anim: scheduling policy needs 'static void order(std::vector<std::size_t>&, LayerOf)'");
    } else if constexpr (!requires(Params & p, float dt) { P::fading::update_weight(p, dt); }) {
        static_assert(dependent_false<P>, "anim: fading policy needs 'static void update_weight(Params&, float dt)'");
    } else if constexpr (!requires(Params & p, float t) { P::fading::begin_auto_fade_out(p, t); }) {
        static_assert(dependent_false<P>,
                      "anim: fading policy needs 'static void begin_auto_fade_out(Params&, float overtime)'");
    } else if constexpr (
        !requires(glm::vec3 & c, const glm::vec3& v, float w, bool s) {
            P::blending::lerp(c, v, w, s, position_tag{});
            P::blending::lerp(c, v, w, s, scale_tag{});
        } ||
        !requires(glm::quat & c, const glm::quat& v, float w, bool s) {
            P::blending::lerp(c, v, w, s, rotation_tag{});
        }) {
        static_assert(dependent_false<P>,
                      "anim: blending policy needs 'static void lerp(T& current, const T& "
                      "sample, float weight, bool step, Channel)' for glm::vec3 with "
                      "position_tag and scale_tag and glm::quat with rotation_tag");
    } else if constexpr (
        !requires(glm::vec3 & c, const glm::vec3& v, float w) {
            P::blending::add(c, v, v, w, position_tag{});
            P::blending::add(c, v, v, w, scale_tag{});
        } ||
        !requires(glm::quat & c, const glm::quat& v, float w) { P::blending::add(c, v, v, w, rotation_tag{}); }) {
        static_assert(dependent_false<P>,
                      "anim: blending policy needs 'static void add(T& current, const T& "
                      "sample, const T& reference, float weight, Channel)' for glm::vec3 with "
                      "position_tag and scale_tag and glm::quat with rotation_tag");
    } else if constexpr (!detail::blends_all<typename P::blending, ValueTypes>::value) {
        static_assert(dependent_false<P>,
                      "anim: blending policy needs lerp(T&, const T&, float, bool, variant_tag) "
                      "and add(T&, const T&, const T&, float, variant_tag) for every type of "
                      "the value type list");
    }
    return true;
}
}  // namespace detail

}  // namespace anim
// ---- end anim/policies/policy_concepts.hpp ----

// ---- begin anim/executors/evaluate_bones.hpp ----
// Evaluates the bone tracks of many controllers through an executor, e.g. a thread pool.
//
// An executor is any object with `run(count, job)` that calls job(i) exactly once for every
// i in [0, count) and returns when all calls have finished; the calls may run concurrently.
// Each controller's evaluate_bones() reads only its own instances and writes only its own
// skeleton, so the result is identical to serial evaluation whatever the schedule.


#include <cstddef>
#include <iterator>
#include <memory>
#include <type_traits>

namespace anim {

namespace detail {
/// The kind of job evaluate_bones hands out: a lambda with captures, not a function pointer,
/// so an executor whose run() takes only `void (*)(std::size_t)` is rejected here.
struct capturing_bone_job {
    void* state;
    void operator()(std::size_t) const noexcept {}
};
}  // namespace detail

/// An executor: `run(count, job)` calls job(i) once for each i in [0, count) and returns when
/// all calls are done (docs/design.md, "Bone evaluation"). The job is a callable with state.
template <class E>
concept bone_executor = requires(E& e, const detail::capturing_bone_job& job) {
    e.run(std::size_t{}, job);
};

namespace detail {
template <class T>
decltype(auto) deref(T& v) {
    if constexpr (std::is_pointer_v<std::remove_cvref_t<T>> || requires {
                      v.get();
                      *v;
                  })
        return *v;
    else
        return (v);
}
}  // namespace detail

/// `controllers`: a random-access range of controllers, pointers or smart pointers to them
/// (typically of controllers whose policies set defer_bone_evaluation).
template <class Range, class Executor = serial_executor>
requires bone_executor<std::remove_cvref_t<Executor>>
void evaluate_bones(Range& controllers, Executor&& executor = {}) {
    const auto first = std::begin(controllers);
    const auto count = static_cast<std::size_t>(std::size(controllers));
    executor.run(count, [&](std::size_t i) { detail::deref(first[static_cast<std::ptrdiff_t>(i)]).evaluate_bones(); });
}

}  // namespace anim
// ---- end anim/executors/evaluate_bones.hpp ----
// ---- begin anim/executors/update_report.hpp ----
// What updating many controllers at once reports (docs/design.md, "Updating many
// controllers"): how many update() calls failed and the error of the failing controller with
// the lowest position in the range, which does not depend on how the jobs were scheduled.


#include <atomic>
#include <cstddef>
#include <utility>

namespace anim {

namespace detail {
struct update_collector;
}

class [[nodiscard]] update_report {
public:
    /// ok() when every controller's update() succeeded.
    bool ok() const noexcept { return failed_ == 0; }
    explicit operator bool() const noexcept { return ok(); }
    /// How many controllers' update() returned an error.
    std::size_t failed() const noexcept { return failed_; }
    /// Position in the range of the failing controller that comes first, npos if none failed.
    std::size_t first_failed() const noexcept { return first_failed_; }
    /// The status that controller's update() returned (ok if none failed).
    const status& first_error() const noexcept { return first_error_; }
    /// Says that ignoring the outcome is meant (each controller also keeps its own error in
    /// last_error() and passes it to its error callback).
    void ignore() const noexcept {}

private:
    friend struct detail::update_collector;

    std::size_t failed_ = 0;
    std::size_t first_failed_ = npos;
    status first_error_;
};

namespace detail {

/// Collects the failures of concurrent update() calls without allocating: a counter, and a
/// spin lock held only while the lowest failing position and its status are moved in.
struct update_collector {
    std::atomic<std::size_t> failed{0};
    std::atomic_flag busy = ATOMIC_FLAG_INIT;
    std::size_t first = npos;
    status error;

    void record(std::size_t position, status s) noexcept {
        failed.fetch_add(1, std::memory_order_relaxed);
        while (busy.test_and_set(std::memory_order_acquire)) busy.wait(true, std::memory_order_relaxed);
        if (position < first) {
            first = position;
            error = std::move(s);
        }
        busy.clear(std::memory_order_release);
        busy.notify_one();
    }

    /// Only once every job has finished (the executor's run() has returned).
    update_report report() noexcept {
        update_report r;
        r.failed_ = failed.load(std::memory_order_relaxed);
        r.first_failed_ = first;
        r.first_error_ = std::move(error);
        return r;
    }
};

}  // namespace detail
}  // namespace anim
// ---- end anim/executors/update_report.hpp ----
// ---- begin anim/executors/update_controllers.hpp ----
// Updates many controllers through an executor, e.g. a thread pool (docs/design.md,
// "Updating many controllers"), optionally evaluating each one's bones in the same job so
// that a character is one job and its data stays in one core's cache.
//
// Concurrent updates are safe only for controllers that animate disjoint parts of the scene
// and while nothing else changes the scene's structure or the animations they play; the rule
// is spelled out in the docs. Failures are counted, the others still update.

// ---- begin anim/core/prefetch.hpp ----
// Cache prefetch hints. With thousands of characters a character's per-frame state (its
// controller, instances, block maps, key hints, bone index list) is out of the cache at the
// start of its update, spread over separate heap blocks; asking for those lines up front lets
// their misses overlap instead of stalling one after another (docs/benchmarks.md, "Crowd
// (2026-12-25)"). A hint changes no value and never faults; where the compiler offers no
// prefetch it does nothing.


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
// ---- end anim/core/prefetch.hpp ----

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <type_traits>

namespace anim {

namespace detail {
/// Whether update_and_evaluate_bones has to call evaluate_bones() itself: not for controllers
/// whose update() already evaluates the bones (their policies do not defer it).
template <class Controller>
constexpr bool evaluates_bones_separately() {
    if constexpr (requires { Controller::policies::defer_bone_evaluation; })
        return Controller::policies::defer_bone_evaluation;
    else
        return true;
}

/// How many consecutive controllers one job of update_each takes: a job prefetches its next
/// controllers' state while it updates one, which is safe only for controllers of its own
/// (another job's may be changing them). 16 from 1,024 controllers on, fewer below; below 128
/// one, without prefetching: so few characters' state stays in the cache between frames, and
/// the hints would only add instructions (docs/benchmarks.md, "Crowd (2026-12-25)").
inline std::size_t prefetch_group(std::size_t count) noexcept { return std::clamp<std::size_t>(count / 64, 1, 16); }

template <bool WithBones, class Range, class Executor>
update_report update_each(Range& controllers, float dt, Executor& executor) {
    const auto first = std::begin(controllers);
    const auto count = static_cast<std::size_t>(std::size(controllers));
    const auto at = [first](std::size_t i) -> auto& { return deref(first[static_cast<std::ptrdiff_t>(i)]); };
    const std::size_t group = prefetch_group(count);
    update_collector failures;
    executor.run((count + group - 1) / group, [&](std::size_t g) {
        const std::size_t begin = g * group, end = std::min(count, begin + group);
        for (std::size_t i = begin; i < end; ++i) {
            auto& controller = at(i);
            if constexpr (requires { controller.prefetch_state(); }) {
                // The pipeline: the controller two ahead is asked for by address only (nothing
                // of it is read, so also past the group's end); the next one of this group,
                // whose own lines were asked for a step ago, asks for its instances and bone
                // list; this one, for the blocks its instances point to.
                if (group > 1) {
                    if (i + 2 < count) prefetch_object(at(i + 2));
                    if (i + 1 < end) at(i + 1).prefetch_state();
                    controller.prefetch_instances();
                }
            }
            if (status s = controller.update(dt); !s) failures.record(i, std::move(s));
            if constexpr (WithBones && evaluates_bones_separately<std::remove_cvref_t<decltype(controller)>>())
                controller.evaluate_bones();
        }
    });
    return failures.report();
}
}  // namespace detail

/// Calls update(dt) once on every controller of `controllers` (a random-access range of
/// controllers, or of pointers or smart pointers to them), through `executor`. A controller
/// whose update() fails changes as that call documents (usually not at all) and the others
/// still update; the report counts the failures and holds the error of the first failing
/// position.
template <class Range, class Executor = serial_executor>
requires bone_executor<std::remove_cvref_t<Executor>> update_report update_controllers(Range& controllers, float dt,
                                                                                       Executor&& executor = {}) {
    return detail::update_each<false>(controllers, dt, executor);
}

/// update(dt) and then evaluate_bones() for each controller in one job: the same poses as
/// update_controllers followed by evaluate_bones (bones are evaluated also when update()
/// failed, as evaluate_bones would), with one pass over the range instead of two.
template <class Range, class Executor = serial_executor>
requires bone_executor<std::remove_cvref_t<Executor>> update_report
update_and_evaluate_bones(Range& controllers, float dt, Executor&& executor = {}) {
    return detail::update_each<true>(controllers, dt, executor);
}

}  // namespace anim
// ---- end anim/executors/update_controllers.hpp ----

// ---- begin anim/scene/attribute_path.hpp ----
// Parses variant track names of the form
//   [path/to/node/]@[Component[#Index]]/Attribute[/sub...]
// once, when bindings are resolved; nothing here runs per frame.


#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace anim {

struct attribute_path {
    std::vector<std::string_view> nodes;  ///< child names from the controller's node, in order
    std::string_view component;           ///< empty: the node itself
    std::size_t component_index = 0;      ///< 0-based among components of that type
    std::string_view attribute;           ///< may contain spaces
    std::string_view sub;                 ///< rest after the attribute ("NAME" of Variables/NAME, "3" of Morphs/3)
};

/// Views in the result point into `name`, which must outlive it.
inline result<attribute_path> parse_attribute_path(std::string_view name) {
    auto fail = [&](std::string why) {
        return status{errc::parse_error, "variant track '" + std::string(name) + "': " + std::move(why)};
    };
    const std::size_t at = name.find('@');
    if (at == std::string_view::npos) return fail("no '@' separating node path and attribute");
    attribute_path path;
    std::string_view nodes = name.substr(0, at);
    if (!nodes.empty()) {
        if (nodes.back() != '/') return fail("node path must end with '/' before '@'");
        nodes.remove_suffix(1);
        while (true) {
            const std::size_t slash = nodes.find('/');
            const std::string_view part = nodes.substr(0, slash);
            if (part.empty()) return fail("empty node name in path");
            path.nodes.push_back(part);
            if (slash == std::string_view::npos) break;
            nodes.remove_prefix(slash + 1);
        }
    }
    std::string_view rest = name.substr(at + 1);
    const std::size_t slash = rest.find('/');
    if (slash == std::string_view::npos) return fail("no '/' before the attribute name");
    std::string_view component = rest.substr(0, slash);
    rest.remove_prefix(slash + 1);
    if (const std::size_t hash = component.find('#'); hash != std::string_view::npos) {
        const std::string_view index = component.substr(hash + 1);
        const auto [end, ec] = std::from_chars(index.data(), index.data() + index.size(), path.component_index);
        if (index.empty() || ec != std::errc{} || end != index.data() + index.size())
            return fail("component index '" + std::string(index) + "' is not a non-negative integer");
        component = component.substr(0, hash);
        if (component.empty()) return fail("component index without a component name");
    }
    path.component = component;
    const std::size_t sub = rest.find('/');
    path.attribute = rest.substr(0, sub);
    if (sub != std::string_view::npos) path.sub = rest.substr(sub + 1);
    if (path.attribute.empty()) return fail("empty attribute name");
    return path;
}

}  // namespace anim
// ---- end anim/scene/attribute_path.hpp ----
// ---- begin anim/scene/scene_adapter.hpp ----
// The scene-adapter concept: everything the controller needs from a scene graph. Write an
// adapter for your engine's scene graph and the controller drives it; the library's own
// embedded scene graph (embedded_scene.hpp) is just one such adapter.
//
// Requirements on an adapter type A (see docs/scene_adapter.md):
//   A::node_handle        cheap to copy; value-initialised = "no node"; == comparable
//   A::skeleton_handle    same, for the skeleton of an animated model
//   A::attribute_handle   a resolved variant target (copyable)
//   A::value_types        anim::type_list of attribute value types (usually the animation's)
//
//   a.name(n)                 -> string_view    node name
//   a.parent(n)               -> node_handle    null for a root
//   a.child_count(n)          -> size_t
//   a.child(n, i)             -> node_handle    children in order
//   a.local_transform(n)      -> anim::transform
//   a.set_local_transform(n, t)
//   a.skeleton(n)             -> skeleton_handle  animated model on node n (null if none)
//   a.bone_count(s)           -> size_t
//   a.bone_node(s, i)         -> node_handle    the node that represents bone i
//   a.bone_pose(s, i)         -> anim::transform
//   a.set_bone_pose(s, i, t)  must be safe to call concurrently for different skeletons
//   a.resolve_attribute(n, path, type_index) -> anim::result<attribute_handle>
//        path: anim::attribute_path with `nodes` already walked (n is the target node);
//        type_index: index of the track's type in value_types. Errors carry the reason.
//   a.write_attribute(h, const value_type&)
//   a.structure_version()     -> uint64_t, changes whenever nodes, names, components or
//                                skeletons change, so cached bindings can be re-resolved


#include <concepts>
#include <cstdint>
#include <string_view>

namespace anim {

template <class A>
concept scene_adapter = requires {
    typename A::node_handle;
    typename A::skeleton_handle;
    typename A::attribute_handle;
    typename A::value_types;
}
&&is_type_list<typename A::value_types>::value&& std::regular<typename A::node_handle>&&
    std::equality_comparable<typename A::skeleton_handle>&& std::copyable<typename A::attribute_handle>&& requires(
        A& a, const A& ca, typename A::node_handle n, typename A::skeleton_handle s, typename A::attribute_handle h,
        std::size_t i, const transform& t, const attribute_path& path, const typename A::value_types::variant& value) {
    { ca.name(n) } -> std::convertible_to<std::string_view>;
    { ca.parent(n) } -> std::same_as<typename A::node_handle>;
    { ca.child_count(n) } -> std::convertible_to<std::size_t>;
    { ca.child(n, i) } -> std::same_as<typename A::node_handle>;
    { ca.local_transform(n) } -> std::convertible_to<transform>;
    a.set_local_transform(n, t);
    { ca.skeleton(n) } -> std::same_as<typename A::skeleton_handle>;
    { ca.bone_count(s) } -> std::convertible_to<std::size_t>;
    { ca.bone_node(s, i) } -> std::same_as<typename A::node_handle>;
    { ca.bone_pose(s, i) } -> std::convertible_to<transform>;
    a.set_bone_pose(s, i, t);
    { a.resolve_attribute(n, path, i) } -> std::same_as<result<typename A::attribute_handle>>;
    a.write_attribute(h, value);
    { ca.structure_version() } -> std::convertible_to<std::uint64_t>;
};

}  // namespace anim
// ---- end anim/scene/scene_adapter.hpp ----
// ---- begin anim/scene/reflected_member.hpp ----
// Animating the members of a user's own struct by name, through Boost.Hana reflection: a
// struct declared with BOOST_HANA_DEFINE_STRUCT (or adapted with BOOST_HANA_ADAPT_STRUCT)
// needs no hand-written attribute resolver. The embedded scene uses it for reflected
// components; foreign adapters call anim::reflect_member in their resolve_attribute
// (docs/scene_adapter.md, "Reflected structs").


#include <boost/hana/accessors.hpp>
#include <boost/hana/concept/struct.hpp>
#include <boost/hana/first.hpp>
#include <boost/hana/for_each.hpp>
#include <boost/hana/second.hpp>
#include <boost/hana/string.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

namespace anim {

/// A struct whose members Boost.Hana can enumerate by name.
template <class S>
concept reflected_struct = boost::hana::Struct<S>::value;

/// One member of a reflected struct, resolved once at bind time: its address and a writer for
/// its type, so a frame's write is an indirect call with no name lookup.
template <class ValueTypes>
struct reflected_member {
    using value_type = typename ValueTypes::variant;

    void* address = nullptr;
    std::size_t type_index = 0;  ///< position of the member's type in ValueTypes
    void (*write)(void* address, const value_type& value) noexcept = nullptr;

    /// Writes `value` if it holds the member's type; other values are dropped.
    void assign(const value_type& value) const noexcept {
        if (address && write) write(address, value);
    }
    friend bool operator==(const reflected_member&, const reflected_member&) = default;
};

namespace detail {
template <class ValueTypes, class Member>
void write_member(void* address, const typename ValueTypes::variant& value) noexcept {
    if (const auto* v = std::get_if<Member>(&value)) *static_cast<Member*>(address) = *v;
}
}  // namespace detail

/// The names of the members of S, comma-separated (for error messages).
template <reflected_struct S>
std::string reflected_member_names() {
    std::string names;
    boost::hana::for_each(boost::hana::accessors<S>(), [&](auto pair) {
        if (!names.empty()) names += ", ";
        names += boost::hana::to<const char*>(boost::hana::first(pair));
    });
    return names;
}

/// Resolves member `name` of `object` for a track whose value type is at `type_index` in
/// ValueTypes. Errors: no member of that name (the message lists the members), a member type
/// that is not in ValueTypes, or a type other than the track's. `what` names the object in
/// messages (e.g. "component 'Light' #0 of node 'Lamp'").
template <class ValueTypes, reflected_struct S>
result<reflected_member<ValueTypes>> reflect_member(S& object, std::string_view name, std::size_t type_index,
                                                    std::string_view what = "struct") {
    result<reflected_member<ValueTypes>> found =
        status{errc::unresolved_binding, std::string(what) + " has no member '" + std::string(name) +
                                             "' (members: " + reflected_member_names<S>() + ")"};
    boost::hana::for_each(boost::hana::accessors<S>(), [&](auto pair) {
        if (std::string_view(boost::hana::to<const char*>(boost::hana::first(pair))) != name) return;
        auto& member = boost::hana::second(pair)(object);
        using member_type = std::remove_cvref_t<decltype(member)>;
        const std::string where = "member '" + std::string(name) + "' of " + std::string(what);
        if constexpr (!ValueTypes::template contains<member_type>) {
            found = status{errc::type_mismatch, where + " has type " + std::string(value_type_name<member_type>()) +
                                                    ", which is not in the value type list"};
        } else if (ValueTypes::template index_of<member_type> != type_index) {
            found =
                status{errc::type_mismatch,
                       where + " has type " + std::string(value_type_name<member_type>()) + " but the track has type " +
                           value_type_name_at(static_cast<const ValueTypes*>(nullptr), type_index)};
        } else {
            found = reflected_member<ValueTypes>{static_cast<void*>(&member), type_index,
                                                 &detail::write_member<ValueTypes, member_type>};
        }
    });
    return found;
}

}  // namespace anim
// ---- end anim/scene/reflected_member.hpp ----
// ---- begin anim/scene/node_attribute.hpp ----
// The attributes a node has by itself, without a component (`@/Position`, `@/Rotation`,
// `@/Scale`, `@/Name`): their path names, in one table, and their value types. Adapters
// resolve the node part of an attribute path with resolve_node_attribute and check the
// track's type with check_node_attribute_type, so every adapter spells and reports them
// alike (docs/scene_adapter.md, "Node attributes").


#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace anim {

enum class node_attribute : std::uint8_t {
    position,  ///< local position, glm::vec3
    rotation,  ///< local rotation, glm::quat
    scale,     ///< local scale, glm::vec3
    name,      ///< the node's name, std::string
};

/// A set of node attributes, for adapters that support only some (bit i = enumerator i).
using node_attribute_set = std::uint8_t;

constexpr node_attribute_set node_attribute_bit(node_attribute a) noexcept {
    return static_cast<node_attribute_set>(1u << static_cast<unsigned>(a));
}
/// Position, rotation and scale: what every scene graph with local transforms has.
inline constexpr node_attribute_set transform_attributes = node_attribute_bit(node_attribute::position) |
                                                           node_attribute_bit(node_attribute::rotation) |
                                                           node_attribute_bit(node_attribute::scale);
inline constexpr node_attribute_set all_node_attributes =
    transform_attributes | node_attribute_bit(node_attribute::name);

struct node_attribute_entry {
    std::string_view name;  ///< as written in attribute paths
    node_attribute attribute;
};

/// The one place where node attribute names are spelt.
inline constexpr node_attribute_entry node_attribute_table[] = {
    {"Position", node_attribute::position},
    {"Rotation", node_attribute::rotation},
    {"Scale", node_attribute::scale},
    {"Name", node_attribute::name},
};

/// The entry called `name`, or null.
constexpr const node_attribute_entry* find_node_attribute(std::string_view name) noexcept {
    for (const node_attribute_entry& e : node_attribute_table)
        if (e.name == name) return &e;
    return nullptr;
}

constexpr std::string_view node_attribute_name(node_attribute a) noexcept {
    for (const node_attribute_entry& e : node_attribute_table)
        if (e.attribute == a) return e.name;
    return "none";
}

/// The value type of each node attribute.
template <node_attribute A>
struct node_attribute_value {
    using type = glm::vec3;
};
template <>
struct node_attribute_value<node_attribute::rotation> {
    using type = glm::quat;
};
template <>
struct node_attribute_value<node_attribute::name> {
    using type = std::string;
};

namespace detail {

/// "attribute 'Position' of node 'x'": how errors name a node attribute.
inline std::string describe_node_attribute(std::string_view attribute, std::string_view where) {
    std::string text = "attribute '";
    text.append(attribute).append("' of ").append(where);
    return text;
}

/// The error of check_value_type: attribute type `type` against the track's `track_type`
/// (null: `type` is not in the value type list). One body for every type, kept out of line:
/// it is bind-time error reporting (docs/benchmarks.md, "Compile time (2026-12-25, second pass)").
ANIM_NOINLINE inline status node_attribute_type_error(std::string_view attribute, std::string_view where,
                                                      const char* type, const char* track_type) {
    std::string text = describe_node_attribute(attribute, where);
    text.append(" has type ").append(type);
    if (track_type)
        text.append(" but the track has type ").append(track_type);
    else
        text.append(", which is not in the value type list");
    return {errc::type_mismatch, std::move(text)};
}

template <class T, class ValueTypes>
status check_value_type(std::string_view attribute, std::string_view where, std::size_t type_index) {
    if constexpr (ValueTypes::template contains<T>) {
        if (type_index == ValueTypes::template index_of<T>) return {};
        return node_attribute_type_error(attribute, where, value_type_name<T>(),
                                         value_type_name_at(static_cast<const ValueTypes*>(nullptr), type_index));
    } else {
        return node_attribute_type_error(attribute, where, value_type_name<T>(), nullptr);
    }
}

}  // namespace detail

/// The node attribute that `path` names (its component must be empty), if it is one of
/// `supported`. `where` names the node in messages ("node 'Hips'"); `listing` says what the
/// node has instead, e.g. "node attributes: Position, Rotation, Scale".
inline result<node_attribute> resolve_node_attribute(const attribute_path& path, std::string_view where,
                                                     node_attribute_set supported, std::string_view listing) {
    const node_attribute_entry* e = find_node_attribute(path.attribute);
    if (!e || !(supported & node_attribute_bit(e->attribute))) {
        std::string text(where);
        text.append(" has no attribute '").append(path.attribute).append("' (").append(listing).append(")");
        return status{errc::unresolved_binding, std::move(text)};
    }
    if (!path.sub.empty())
        return status{errc::unresolved_binding, detail::describe_node_attribute(path.attribute, where) +
                                                    " has no sub-attribute '" + std::string(path.sub) + "'"};
    return e->attribute;
}

/// Whether a track whose type is at `type_index` in ValueTypes may animate attribute `a`.
template <class ValueTypes>
status check_node_attribute_type(node_attribute a, std::string_view where, std::size_t type_index) {
    const std::string_view name = node_attribute_name(a);
    switch (a) {
    case node_attribute::position:
        return detail::check_value_type<node_attribute_value<node_attribute::position>::type, ValueTypes>(name, where,
                                                                                                          type_index);
    case node_attribute::rotation:
        return detail::check_value_type<node_attribute_value<node_attribute::rotation>::type, ValueTypes>(name, where,
                                                                                                          type_index);
    case node_attribute::scale:
        return detail::check_value_type<node_attribute_value<node_attribute::scale>::type, ValueTypes>(name, where,
                                                                                                       type_index);
    case node_attribute::name:
        return detail::check_value_type<node_attribute_value<node_attribute::name>::type, ValueTypes>(name, where,
                                                                                                      type_index);
    }
    return {errc::invalid_argument, "unknown node attribute"};
}

}  // namespace anim
// ---- end anim/scene/node_attribute.hpp ----
// ---- begin anim/scene/scene_fwd.hpp ----
// Declarations of the embedded scene's classes (their default value types are declared once,
// here): scene.hpp, scene_node.hpp, component.hpp, animated_model.hpp, embedded_adapter.hpp.


namespace anim {

template <class ValueTypes = default_value_types>
class basic_scene;
template <class ValueTypes = default_value_types>
class basic_scene_node;
template <class ValueTypes = default_value_types>
class basic_component;
template <class ValueTypes = default_value_types>
class basic_animated_model;
template <class ValueTypes = default_value_types>
class basic_embedded_adapter;

}  // namespace anim
// ---- end anim/scene/scene_fwd.hpp ----
// ---- begin anim/scene/component.hpp ----
// A node's generic component of the embedded scene: a type name plus named attributes.

// ---- begin anim/scene/detail/named_values.hpp ----
// Values by name with stable addresses: node variables and component attributes.

#include <map>  // also declares std::less<>, the transparent comparator used here
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace anim::detail {

/// Values by name, shared by node variables and component attributes. Ordered and
/// node-based, so the adapter's pointers to values survive insertions.
template <class Value>
class named_values {
public:
    using map = std::map<std::string, Value, std::less<>>;

    /// Creates or overwrites; true when an existing entry changed its type, which the owner
    /// reports as a structure change (bindings were type-checked against the old type).
    bool set(std::string name, Value value) {
        if (auto it = values_.find(name); it != values_.end()) {
            const bool retyped = it->second.index() != value.index();
            it->second = std::move(value);
            return retyped;
        }
        values_.emplace(std::move(name), std::move(value));
        return false;
    }
    const Value* find(std::string_view name) const {
        const auto it = values_.find(name);
        return it == values_.end() ? nullptr : &it->second;
    }
    Value* find(std::string_view name) { return const_cast<Value*>(std::as_const(*this).find(name)); }
    template <class T>
    const T* find_as(std::string_view name) const {
        const Value* v = find(name);
        return v ? std::get_if<T>(v) : nullptr;
    }
    /// True when something was removed (a structure change: bindings may point at it).
    bool erase(std::string_view name) {
        const auto it = values_.find(name);
        if (it == values_.end()) return false;
        values_.erase(it);
        return true;
    }
    /// The entry, created as `make()` if missing.
    template <class Make>
    Value& ensure(std::string_view name, Make make) {
        if (Value* v = find(name)) return *v;
        return values_.emplace(std::string(name), make()).first->second;
    }
    const map& entries() const noexcept { return values_; }

private:
    map values_;
};

}  // namespace anim::detail
// ---- end anim/scene/detail/named_values.hpp ----

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

namespace anim {

/// A generic component: a type name ("CollisionShape", "Light", ...) plus named attributes of
/// the scene's value types. Attribute names may contain spaces.
template <class ValueTypes>
class basic_component {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using node_type = basic_scene_node<ValueTypes>;
    using attribute_map = typename detail::named_values<value_type>::map;

    basic_component(const basic_component&) = delete;
    basic_component& operator=(const basic_component&) = delete;
    virtual ~basic_component() = default;

    const std::string& type_name() const noexcept { return type_name_; }
    /// The node that owns this component.
    node_type& node() noexcept { return *node_; }
    const node_type& node() const noexcept { return *node_; }

    /// Creates or overwrites. Changing an existing attribute's type bumps the structure version.
    void set_attribute(std::string name, value_type value) {
        if (attributes_.set(std::move(name), std::move(value))) node_->bump_structure();
    }
    const value_type* attribute(std::string_view name) const { return attributes_.find(name); }
    /// The attribute if it holds a T, else null.
    template <class T>
    const T* attribute_as(std::string_view name) const {
        return attributes_.template find_as<T>(name);
    }
    /// Bumps the structure version: bindings may point at the removed value.
    bool remove_attribute(std::string_view name) {
        if (!attributes_.erase(name)) return false;
        node_->bump_structure();
        return true;
    }
    const attribute_map& attributes() const noexcept { return attributes_.entries(); }

    /// True for components that hold a reflected struct (basic_reflected_component).
    virtual bool reflected() const noexcept { return false; }
    /// The struct member `name` for a track of type `type_index`; only reflected components
    /// have members.
    virtual result<reflected_member<ValueTypes>> reflect(std::string_view name, std::size_t /*type_index*/,
                                                         std::string_view what) {
        return status{errc::unresolved_binding, std::string(what) + " has no member '" + std::string(name) + "'"};
    }

protected:
    basic_component(node_type& node, std::string type_name) : node_(&node), type_name_(std::move(type_name)) {}

private:
    friend class basic_scene_node<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    value_type* find_attribute_mutable(std::string_view name) { return attributes_.find(name); }

    node_type* node_;
    std::string type_name_;
    detail::named_values<value_type> attributes_;
};

using component = basic_component<>;

}  // namespace anim
// ---- end anim/scene/component.hpp ----
// ---- begin anim/scene/reflected_component.hpp ----
// A component of the embedded scene that holds a user struct reflected with Boost.Hana.


#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

namespace anim {

/// A component that holds a user struct reflected with Boost.Hana (BOOST_HANA_DEFINE_STRUCT or
/// BOOST_HANA_ADAPT_STRUCT): tracks animate its members by name, `Node/@Light/Color`, with the
/// member's type checked against the track's at bind time (docs/scene_adapter.md).
template <class ValueTypes, reflected_struct S>
class basic_reflected_component : public basic_component<ValueTypes> {
    using base = basic_component<ValueTypes>;

public:
    using struct_type = S;

    S& data() noexcept { return data_; }
    const S& data() const noexcept { return data_; }

    bool reflected() const noexcept override { return true; }
    result<reflected_member<ValueTypes>> reflect(std::string_view name, std::size_t type_index,
                                                 std::string_view what) override {
        return reflect_member<ValueTypes>(data_, name, type_index, what);
    }

private:
    friend class basic_scene_node<ValueTypes>;
    basic_reflected_component(basic_scene_node<ValueTypes>& node, std::string type_name, S data)
        : base(node, std::move(type_name)), data_(std::move(data)) {}

    S data_;
};

template <reflected_struct S>
using reflected_component = basic_reflected_component<default_value_types, S>;

}  // namespace anim
// ---- end anim/scene/reflected_component.hpp ----
// ---- begin anim/scene/animated_model.hpp ----
// The "AnimatedModel" component of the embedded scene: a skeleton of scene nodes plus morph
// weights.

// ---- begin anim/scene/detail/skinning_plan.hpp ----
// The cached structure behind an animated model's skinning matrices: which nodes lie between
// the model's node and its bones, and in which order to multiply their local matrices
// (docs/scene_adapter.md, "Skinning").


#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace anim::detail {

/// Every node needed to bring the bones into the model node's space, each once, parents
/// first. Only the nodes between the model node, the bones and their lowest common ancestor
/// take part: what lies above that ancestor cancels out of inverse(world(model)) x
/// world(bone), so it is neither read nor multiplied.
template <class Node>
class skinning_plan {
public:
    bool built_for(std::uint64_t version) const noexcept { return built_ && version_ == version; }
    void invalidate() noexcept { built_ = false; }

    /// Precondition: every bone is a node of the model's scene (the tree has one root).
    void build(const Node& model, std::span<Node* const> bones, std::uint64_t version) {
        steps_.clear();
        bone_entry_.clear();
        std::vector<const Node*> up;  // the model node, its parent, ... the root
        std::unordered_map<const Node*, std::size_t> up_index;
        for (const Node* n = &model; n; n = n->parent()) {
            up_index.emplace(n, up.size());
            up.push_back(n);
        }
        // The lowest common ancestor: the highest node of the model's chain a bone reaches.
        std::size_t top = 0;
        {
            std::unordered_map<const Node*, bool> seen;  // a set (<unordered_set> is not worth its parse)
            for (const Node* bone : bones)
                for (const Node* n = bone; n; n = n->parent()) {
                    if (const auto it = up_index.find(n); it != up_index.end()) {
                        top = std::max(top, it->second);
                        break;
                    }
                    if (!seen.emplace(n, true).second) break;  // this path was walked already
                }
        }
        std::unordered_map<const Node*, std::uint32_t> entry;
        steps_.push_back({nullptr, 0, false});  // the model node: identity
        entry.emplace(up[0], 0u);
        // Going up: the parent's matrix in model space is the child's times inverse(child local).
        for (std::size_t j = 1; j <= top; ++j) {
            entry.emplace(up[j], static_cast<std::uint32_t>(j));
            steps_.push_back({&up[j - 1]->local_transform(), static_cast<std::uint32_t>(j - 1), true});
        }
        std::vector<const Node*> path;
        for (const Node* bone : bones) {
            path.clear();
            for (const Node* n = bone; !entry.contains(n); n = n->parent()) path.push_back(n);
            for (auto it = path.rbegin(); it != path.rend(); ++it) {
                entry.emplace(*it, static_cast<std::uint32_t>(steps_.size()));
                steps_.push_back({&(*it)->local_transform(), entry.at((*it)->parent()), false});
            }
            bone_entry_.push_back(entry.at(bone));
        }
        space_.assign(steps_.size(), glm::mat4(1.0f));
        version_ = version;
        built_ = true;
    }

    /// out[i] = (bone i in model space) x inverse_binds[i]. No allocation.
    /// Precondition: built; both spans have one element per bone.
    void evaluate(std::span<const glm::mat4> inverse_binds, std::span<glm::mat4> out) {
        for (std::size_t k = 1; k < steps_.size(); ++k) {
            const step& s = steps_[k];
            const glm::mat4 local = to_matrix(*s.local);
            space_[k] = space_[s.from] * (s.up ? glm::inverse(local) : local);
        }
        for (std::size_t i = 0; i < bone_entry_.size(); ++i) out[i] = space_[bone_entry_[i]] * inverse_binds[i];
    }

    /// How many nodes take part (the model node included): the per-frame work.
    std::size_t node_count() const noexcept { return steps_.size(); }

private:
    struct step {
        const transform* local;  // the node's own local transform, or (up) its child's on the model's chain
        std::uint32_t from;      // the entry this one is derived from
        bool up;
    };
    std::vector<step> steps_;  // entry 0 is the model node
    std::vector<std::uint32_t> bone_entry_;
    std::vector<glm::mat4> space_;  // per entry: the node's matrix in the model node's space
    std::uint64_t version_ = 0;
    bool built_ = false;
};

}  // namespace anim::detail
// ---- end anim/scene/detail/skinning_plan.hpp ----

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

/// The "AnimatedModel" component: a skeleton whose bones are scene nodes (usually
/// descendants of the model's node) plus morph weights. A bone's pose is its node's local
/// transform, so evaluating bone tracks writes the bone nodes.
template <class ValueTypes>
class basic_animated_model : public basic_component<ValueTypes> {
    using base = basic_component<ValueTypes>;

public:
    using node_type = basic_scene_node<ValueTypes>;
    static constexpr std::string_view component_type_name = "AnimatedModel";

    /// Appends a bone and returns its index. Precondition: `bone` belongs to the same scene.
    std::size_t add_bone(node_type& bone) {
        assert(&bone.scene() == &this->node().scene() && "bones must be nodes of the model's scene");
        bones_.push_back(&bone);
        bone_transforms_.push_back(bone.local_);
        bone.was_bone_ = true;
        if (bones_.size() == 1)
            bone_run_ = bone.local_;
        else if (bone_run_ && bone.local_ != bone_run_ + (bones_.size() - 1))
            bone_run_ = nullptr;
        if (!inverse_binds_.empty()) {
            // The pairing with inverse binds survives: the new bone starts with identity.
            inverse_binds_.emplace_back(1.0f);
            skinning_.emplace_back(1.0f);
        }
        skin_plan_.invalidate();
        this->node().bump_structure();
        return bones_.size() - 1;
    }
    /// Replaces the whole bone list and clears the inverse bind matrices (they belonged to the
    /// old list). Precondition: no null entries, all of the same scene.
    void set_bones(std::vector<node_type*> bones) {
        assert(std::none_of(bones.begin(), bones.end(), [](const node_type* b) { return b == nullptr; }));
        bones_ = std::move(bones);
        inverse_binds_.clear();
        skinning_.clear();
        for (node_type* b : bones_) b->was_bone_ = true;
        refresh_bone_transforms();
        this->node().bump_structure();
    }
    std::size_t bone_count() const noexcept { return bones_.size(); }
    /// Precondition: i < bone_count().
    node_type& bone_node(std::size_t i) noexcept { return *bones_[i]; }
    const node_type& bone_node(std::size_t i) const noexcept { return *bones_[i]; }
    /// Index of the first bone whose node has this name, or npos.
    std::size_t find_bone(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < bones_.size(); ++i)
            if (bones_[i]->name() == name) return i;
        return npos;
    }

    /// Resizing through this reference does not bump the structure version; prefer
    /// set_morph_count. Writes through the adapter are bounds-checked either way.
    std::vector<float>& morph_weights() noexcept { return morph_weights_; }
    const std::vector<float>& morph_weights() const noexcept { return morph_weights_; }
    std::size_t morph_count() const noexcept { return morph_weights_.size(); }
    /// New weights start at 0. A change of count bumps the structure version (morph
    /// bindings were range-checked against the old count).
    void set_morph_count(std::size_t n) {
        if (n == morph_weights_.size()) return;
        morph_weights_.resize(n, 0.0f);
        this->node().bump_structure();
    }

    // --- skinning (docs/scene_adapter.md, "Skinning") --------------------------------------

    /// One matrix per bone (bind-pose model space to bone space), or none to switch skinning
    /// off. Fails, changing nothing, on a count other than bone_count() or a non-finite
    /// matrix (the error names the bone). On success the skinning matrices are computed.
    status set_inverse_bind_matrices(std::vector<glm::mat4> matrices);
    const std::vector<glm::mat4>& inverse_bind_matrices() const noexcept { return inverse_binds_; }
    /// Per bone: inverse(world(model node)) x world(bone node) x inverse bind, as of the last
    /// update_skinning_matrices(); empty without inverse binds.
    const std::vector<glm::mat4>& skinning_matrices() const noexcept { return skinning_; }
    /// Recomputes the skinning matrices from the current node transforms. Without inverse
    /// binds it returns at once; otherwise it allocates only after a structure change.
    void update_skinning_matrices() {
        if (!inverse_binds_.empty()) compute_skinning();
    }

private:
    friend class basic_scene<ValueTypes>;
    friend class basic_scene_node<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    explicit basic_animated_model(node_type& node) : base(node, std::string(component_type_name)) {}

    /// Drops bones that are about to be destroyed; `dying` is sorted.
    bool forget_bones(const std::vector<const node_type*>& dying) {
        const auto before = bones_.size();
        const bool skinned = !inverse_binds_.empty();
        std::size_t kept = 0;
        for (std::size_t i = 0; i < before; ++i) {
            if (std::binary_search(dying.begin(), dying.end(), bones_[i])) continue;
            // A bone's inverse bind leaves with it, so the rest stay paired with their bones.
            if (skinned) {
                inverse_binds_[kept] = inverse_binds_[i];
                skinning_[kept] = skinning_[i];
            }
            bones_[kept++] = bones_[i];
        }
        if (kept == before) return false;
        bones_.resize(kept);
        if (skinned) {
            inverse_binds_.resize(kept);
            skinning_.resize(kept);
        }
        refresh_bone_transforms();
        return true;
    }

    /// Bone i's local transform, reached without touching its node object: the adapter's
    /// per-frame write (docs/scene_adapter.md, "Memory layout"). Precondition: i < bone_count().
    transform& bone_transform(std::size_t i) noexcept { return bone_run_ ? bone_run_[i] : *bone_transforms_[i]; }

    void refresh_bone_transforms();
    void compute_skinning();

    std::vector<node_type*> bones_;
    // bones_[i]->local_, kept in step with bones_: a node's slot never moves while it lives.
    std::vector<transform*> bone_transforms_;
    // &bone 0's transform when bone i's transform is at bone_run_ + i for every i (bones
    // created in a row, in bone order), else null: then a pose write reads no pointer array.
    transform* bone_run_ = nullptr;
    std::vector<float> morph_weights_;
    std::vector<glm::mat4> inverse_binds_;  // empty, or one per bone
    std::vector<glm::mat4> skinning_;       // as many as inverse_binds_
    detail::skinning_plan<node_type> skin_plan_;
};

template <class ValueTypes>
void basic_animated_model<ValueTypes>::refresh_bone_transforms() {
    bone_transforms_.resize(bones_.size());
    bone_run_ = bones_.empty() ? nullptr : bones_.front()->local_;
    for (std::size_t i = 0; i < bones_.size(); ++i) {
        bone_transforms_[i] = bones_[i]->local_;
        if (bone_run_ && bone_transforms_[i] != bone_run_ + i) bone_run_ = nullptr;
    }
    skin_plan_.invalidate();
}

template <class ValueTypes>
status basic_animated_model<ValueTypes>::set_inverse_bind_matrices(std::vector<glm::mat4> matrices) {
    const auto where = [&] { return "animated model of node '" + this->node().name() + "'"; };
    if (!matrices.empty() && matrices.size() != bones_.size())
        return {errc::invalid_argument, where() + ": " + std::to_string(matrices.size()) +
                                            " inverse bind matrices for " + std::to_string(bones_.size()) + " bones"};
    for (std::size_t i = 0; i < matrices.size(); ++i)
        for (glm::length_t c = 0; c < 4; ++c)
            if (!is_finite(matrices[i][c]))
                return {errc::non_finite, where() + ": the inverse bind matrix of bone " + std::to_string(i) + " ('" +
                                              bones_[i]->name() + "') is not finite (column " + std::to_string(c) +
                                              ")"};
    inverse_binds_ = std::move(matrices);
    skinning_.assign(inverse_binds_.size(), glm::mat4(1.0f));
    skin_plan_.invalidate();
    update_skinning_matrices();
    return {};
}

template <class ValueTypes>
void basic_animated_model<ValueTypes>::compute_skinning() {
    // The plan holds node addresses: rebuilt after any structure change (one comparison to
    // notice) besides the bone-list changes that invalidate it directly.
    const std::uint64_t version = this->node().scene().structure_version();
    if (!skin_plan_.built_for(version))
        skin_plan_.build(this->node(), std::span<node_type* const>(bones_.data(), bones_.size()), version);
    skin_plan_.evaluate(inverse_binds_, skinning_);
}

using animated_model = basic_animated_model<>;

}  // namespace anim
// ---- end anim/scene/animated_model.hpp ----
// ---- begin anim/scene/scene_node.hpp ----
// A named node of the embedded scene: hierarchy, local transform, variables, components.

// ---- begin anim/scene/detail/default_value.hpp ----
// The value a node variable starts with when a track creates it: the type's default, except
// identity for rotations.


#include <cstddef>
#include <type_traits>
#include <utility>
#include <variant>

namespace anim::detail {

template <class T>
T default_value() {
    // A zero quaternion is not a rotation; identity is the neutral default.
    if constexpr (std::is_same_v<T, glm::quat>)
        return identity_rotation();
    else
        return T{};
}

/// A value holding the default of the type at `index` (precondition: index < size).
template <class... Ts>
std::variant<Ts...> default_value_at(const type_list<Ts...>*, std::size_t index) {
    std::variant<Ts...> out;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((I == index ? (void)out.template emplace<I>(default_value<Ts>()) : (void)0), ...);
    }
    (std::index_sequence_for<Ts...>{});
    return out;
}

}  // namespace anim::detail
// ---- end anim/scene/detail/default_value.hpp ----
// ---- begin anim/scene/detail/pointee_range.hpp ----
// A range of references over an array of owning pointers (how nodes hand out children and
// components).

#include <compare>
#include <cstddef>
#include <iterator>
#include <type_traits>

namespace anim::detail {

/// A random-access range of T& over an array of owning pointers, so callers see nodes and
/// components rather than how they are stored. Hand-written instead of std::views::transform
/// because some compiler/library pairs (clang 14 with libstdc++ 12) reject that in headers.
template <class T, class Holder>
class pointee_range {
public:
    class iterator {
    public:
        using iterator_concept = std::random_access_iterator_tag;
        using iterator_category = std::random_access_iterator_tag;
        using value_type = std::remove_const_t<T>;
        using difference_type = std::ptrdiff_t;
        using pointer = T*;
        using reference = T&;

        iterator() = default;
        explicit iterator(const Holder* at) noexcept : at_(at) {}

        reference operator*() const noexcept { return **at_; }
        pointer operator->() const noexcept { return at_->get(); }
        reference operator[](difference_type n) const noexcept { return *at_[n]; }
        iterator& operator++() noexcept {
            ++at_;
            return *this;
        }
        iterator operator++(int) noexcept {
            iterator old = *this;
            ++at_;
            return old;
        }
        iterator& operator--() noexcept {
            --at_;
            return *this;
        }
        iterator operator--(int) noexcept {
            iterator old = *this;
            --at_;
            return old;
        }
        iterator& operator+=(difference_type n) noexcept {
            at_ += n;
            return *this;
        }
        iterator& operator-=(difference_type n) noexcept {
            at_ -= n;
            return *this;
        }
        friend iterator operator+(iterator i, difference_type n) noexcept { return i += n; }
        friend iterator operator+(difference_type n, iterator i) noexcept { return i += n; }
        friend iterator operator-(iterator i, difference_type n) noexcept { return i -= n; }
        friend difference_type operator-(iterator a, iterator b) noexcept { return a.at_ - b.at_; }
        friend bool operator==(iterator, iterator) = default;
        friend auto operator<=>(iterator, iterator) = default;

    private:
        const Holder* at_ = nullptr;
    };

    pointee_range(const Holder* first, std::size_t count) noexcept : first_(first), count_(count) {}
    iterator begin() const noexcept { return iterator(first_); }
    iterator end() const noexcept { return iterator(first_ + count_); }
    std::size_t size() const noexcept { return count_; }
    bool empty() const noexcept { return count_ == 0; }
    T& operator[](std::size_t i) const noexcept { return *first_[i]; }
    T& front() const noexcept { return *first_[0]; }
    T& back() const noexcept { return *first_[count_ - 1]; }

private:
    const Holder* first_;
    std::size_t count_;
};

}  // namespace anim::detail
// ---- end anim/scene/detail/pointee_range.hpp ----

#include <algorithm>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

/// A named node. Created only through basic_scene::root() and create_child(); its address
/// stays valid until it (or an ancestor) is removed.
template <class ValueTypes>
class basic_scene_node {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using scene_type = basic_scene<ValueTypes>;
    using component_type = basic_component<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;
    using variable_map = typename detail::named_values<value_type>::map;

    basic_scene_node(const basic_scene_node&) = delete;
    basic_scene_node& operator=(const basic_scene_node&) = delete;
    ~basic_scene_node();

    scene_type& scene() const noexcept { return *scene_; }

    // --- name and hierarchy --------------------------------------------------------------

    const std::string& name() const noexcept { return name_; }
    /// A real rename bumps the scene's name version, not its structure version: bindings
    /// hold nodes, not names, so nothing resolved goes stale (docs/controller.md, "Binding").
    void set_name(std::string name);

    basic_scene_node* parent() noexcept { return parent_; }
    const basic_scene_node* parent() const noexcept { return parent_; }

    using child_range = detail::pointee_range<basic_scene_node, std::unique_ptr<basic_scene_node>>;
    using const_child_range = detail::pointee_range<const basic_scene_node, std::unique_ptr<basic_scene_node>>;

    /// Children in creation order, as a random-access range of node references.
    child_range children() noexcept { return {children_.data(), children_.size()}; }
    const_child_range children() const noexcept { return {children_.data(), children_.size()}; }
    std::size_t child_count() const noexcept { return children_.size(); }
    /// Precondition: i < child_count().
    basic_scene_node& child(std::size_t i) noexcept { return *children_[i]; }
    const basic_scene_node& child(std::size_t i) const noexcept { return *children_[i]; }

    /// Appends a child. Names need not be unique (find_child returns the first).
    basic_scene_node& create_child(std::string name);

    /// Destroys a direct child and its subtree; bones of animated models elsewhere in the
    /// scene that lived in that subtree are dropped from their bone lists. Returns false
    /// (and does nothing) if `child` is not a direct child. Costs O(subtree), plus O(bones
    /// of the scene's models) when a node of the subtree is a bone; no recursion, so any
    /// depth of nesting is fine (docs/scene_adapter.md, "The embedded scene graph").
    bool remove_child(basic_scene_node& child);

    /// First direct child with this name, or null.
    const basic_scene_node* find_child(std::string_view name) const noexcept {
        for (const auto& c : children_)
            if (c->name_ == name) return c.get();
        return nullptr;
    }
    basic_scene_node* find_child(std::string_view name) noexcept {
        return const_cast<basic_scene_node*>(std::as_const(*this).find_child(name));
    }
    /// First descendant with this name, depth-first, pre-order, children in order (the
    /// search order the controller uses for transform tracks). Excludes this node. Iterative:
    /// the depth of the tree does not matter.
    const basic_scene_node* find_descendant(std::string_view name) const {
        const basic_scene_node* found = nullptr;
        for_each_descendant([&](const basic_scene_node& n) {
            if (n.name_ == name) found = &n;
            return found == nullptr;
        });
        return found;
    }
    basic_scene_node* find_descendant(std::string_view name) {
        return const_cast<basic_scene_node*>(std::as_const(*this).find_descendant(name));
    }
    /// Calls f(node) for every descendant, depth-first, pre-order, children in order, until
    /// f returns false. Iterative (an explicit stack), so a deep chain cannot overflow.
    template <class F>
    void for_each_descendant(F&& f) const {
        std::vector<const basic_scene_node*> stack;
        for (std::size_t i = children_.size(); i-- > 0;) stack.push_back(children_[i].get());
        while (!stack.empty()) {
            const basic_scene_node* n = stack.back();
            stack.pop_back();
            if (!f(*n)) return;
            for (std::size_t i = n->children_.size(); i-- > 0;) stack.push_back(n->children_[i].get());
        }
    }
    /// Whether this node is `other` or lies below it.
    bool is_in_subtree_of(const basic_scene_node& other) const noexcept {
        for (const basic_scene_node* n = this; n; n = n->parent_)
            if (n == &other) return true;
        return false;
    }

    // --- transform -----------------------------------------------------------------------

    // The transform lives in the scene's contiguous storage, not in the node
    // (docs/scene_adapter.md, "Memory layout"); references stay valid until the node dies.
    const glm::vec3& position() const noexcept { return local_->position; }
    void set_position(const glm::vec3& p) noexcept { local_->position = p; }
    const glm::quat& rotation() const noexcept { return local_->rotation; }
    void set_rotation(const glm::quat& q) noexcept { local_->rotation = q; }
    const glm::vec3& scale() const noexcept { return local_->scale; }
    void set_scale(const glm::vec3& s) noexcept { local_->scale = s; }
    const transform& local_transform() const noexcept { return *local_; }
    void set_local_transform(const transform& t) noexcept { *local_ = t; }

    /// T * R * S of this node.
    glm::mat4 local_matrix() const noexcept { return detail::to_matrix(*local_); }
    /// Product of the local matrices from the root down to this node.
    glm::mat4 world_matrix() const noexcept {
        glm::mat4 m = local_matrix();
        for (const basic_scene_node* p = parent_; p; p = p->parent_) m = p->local_matrix() * m;
        return m;
    }
    /// World position, rotation and scale composed component-wise; equals world_matrix()
    /// whenever no ancestor combines a non-uniform scale with a rotated child (shear).
    transform world_transform() const noexcept {
        transform t = *local_;
        for (const basic_scene_node* p = parent_; p; p = p->parent_) t = detail::compose(*p->local_, t);
        return t;
    }

    // --- variables -------------------------------------------------------------------------

    /// Creates or overwrites. Changing an existing variable's type bumps the structure version.
    void set_variable(std::string name, value_type value);
    const value_type* variable(std::string_view name) const { return variables_.find(name); }
    template <class T>
    const T* variable_as(std::string_view name) const {
        return variables_.template find_as<T>(name);
    }
    bool remove_variable(std::string_view name) {
        if (!variables_.erase(name)) return false;
        bump_structure();
        return true;
    }
    const variable_map& variables() const noexcept { return variables_.entries(); }

    // --- components ------------------------------------------------------------------------

    component_type& add_component(std::string type_name);
    /// A component holding `data`, a struct reflected with Boost.Hana; its members are
    /// animatable by name (`@TypeName/Member`).
    template <reflected_struct S>
    basic_reflected_component<ValueTypes, S>& add_reflected_component(std::string type_name, S data = {}) {
        auto c = std::unique_ptr<basic_reflected_component<ValueTypes, S>>(
            new basic_reflected_component<ValueTypes, S>(*this, std::move(type_name), std::move(data)));
        auto& ref = *c;
        components_.push_back(std::move(c));
        bump_structure();
        return ref;
    }
    /// A node has at most one animated model; a second call returns the existing one.
    animated_model_type& add_animated_model();
    /// Destroys a component of this node. Returns false if it is not one.
    bool remove_component(component_type& c) {
        const auto it = std::find_if(components_.begin(), components_.end(),
                                     [&](const std::unique_ptr<component_type>& p) { return p.get() == &c; });
        if (it == components_.end()) return false;
        if (it->get() == animated_model_) {
            scene_->forget_model(*animated_model_);
            animated_model_ = nullptr;
        }
        components_.erase(it);
        bump_structure();
        return true;
    }
    /// The index-th (0-based) component of that type name, in creation order, or null.
    const component_type* find_component(std::string_view type_name, std::size_t index = 0) const noexcept {
        for (const auto& c : components_)
            if (c->type_name() == type_name && index-- == 0) return c.get();
        return nullptr;
    }
    component_type* find_component(std::string_view type_name, std::size_t index = 0) noexcept {
        return const_cast<component_type*>(std::as_const(*this).find_component(type_name, index));
    }
    /// How many components of that type name the node has.
    std::size_t component_count(std::string_view type_name) const noexcept {
        return static_cast<std::size_t>(std::count_if(components_.begin(), components_.end(),
                                                      [&](const auto& c) { return c->type_name() == type_name; }));
    }
    std::size_t component_count() const noexcept { return components_.size(); }
    using component_range = detail::pointee_range<component_type, std::unique_ptr<component_type>>;
    using const_component_range = detail::pointee_range<const component_type, std::unique_ptr<component_type>>;

    /// Components in creation order, as a random-access range of component references.
    component_range components() noexcept { return {components_.data(), components_.size()}; }
    const_component_range components() const noexcept { return {components_.data(), components_.size()}; }
    animated_model_type* animated_model_component() noexcept { return animated_model_; }
    const animated_model_type* animated_model_component() const noexcept { return animated_model_; }

private:
    friend class basic_scene<ValueTypes>;
    friend class basic_component<ValueTypes>;
    friend class basic_animated_model<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    basic_scene_node(scene_type& scene, basic_scene_node* parent, std::string name);

    void bump_structure() noexcept { ++scene_->structure_version_; }

    void collect_subtree(std::vector<const basic_scene_node*>& out) const {
        out.push_back(this);
        for_each_descendant([&](const basic_scene_node& n) {
            out.push_back(&n);
            return true;
        });
    }

    value_type* find_variable_mutable(std::string_view name) { return variables_.find(name); }
    /// The variable, created with the default of type `type_index` if missing.
    value_type& ensure_variable(std::string_view name, std::size_t type_index) {
        return variables_.ensure(
            name, [&] { return detail::default_value_at(static_cast<const ValueTypes*>(nullptr), type_index); });
    }

    scene_type* scene_;
    basic_scene_node* parent_;
    std::string name_;
    transform* local_;  // a slot of scene_->transforms_, released by the destructor
    std::vector<std::unique_ptr<basic_scene_node>> children_;
    detail::named_values<value_type> variables_;
    std::vector<std::unique_ptr<component_type>> components_;
    animated_model_type* animated_model_ = nullptr;  // also owned by components_
    // Set when the node is made a bone of some model, never cleared: a removal whose subtree
    // holds no such node skips the scene's models (a stale true only costs that scan).
    bool was_bone_ = false;
};

// The calls that do work are defined out of the class body, so that separate compilation
// leaves them to the implementation unit (docs/build_modes.md).
template <class ValueTypes>
basic_scene_node<ValueTypes>::basic_scene_node(scene_type& scene, basic_scene_node* parent, std::string name)
    : scene_(&scene), parent_(parent), name_(std::move(name)), local_(scene.transforms_.acquire()) {}

template <class ValueTypes>
basic_scene_node<ValueTypes>::~basic_scene_node() {
    // Descendants are destroyed here one by one, each after its children were moved out, so
    // no destructor recurses: a chain of any depth cannot overflow the stack.
    std::vector<std::unique_ptr<basic_scene_node>> pending = std::move(children_);
    while (!pending.empty()) {
        std::unique_ptr<basic_scene_node> n = std::move(pending.back());
        pending.pop_back();
        for (auto& c : n->children_) pending.push_back(std::move(c));
        n->children_.clear();
    }
    // The scene's storage outlives the tree (scene.hpp declares it before the root). Nothing
    // the members' destructors run reads this node's transform.
    scene_->transforms_.release(local_);
}

template <class ValueTypes>
void basic_scene_node<ValueTypes>::set_name(std::string name) {
    if (name == name_) return;
    name_ = std::move(name);
    ++scene_->name_version_;
}

template <class ValueTypes>
auto basic_scene_node<ValueTypes>::create_child(std::string name) -> basic_scene_node& {
    children_.push_back(std::unique_ptr<basic_scene_node>(new basic_scene_node(*scene_, this, std::move(name))));
    scene_->register_node(*children_.back());
    bump_structure();
    return *children_.back();
}

template <class ValueTypes>
bool basic_scene_node<ValueTypes>::remove_child(basic_scene_node& child) {
    const auto it = std::find_if(children_.begin(), children_.end(),
                                 [&](const std::unique_ptr<basic_scene_node>& c) { return c.get() == &child; });
    if (it == children_.end()) return false;
    std::vector<const basic_scene_node*> dying;
    child.collect_subtree(dying);
    const bool had_bones =
        std::any_of(dying.begin(), dying.end(), [](const basic_scene_node* n) { return n->was_bone_; });
    std::sort(dying.begin(), dying.end());
    std::unique_ptr<basic_scene_node> doomed = std::move(*it);
    children_.erase(it);
    for (const basic_scene_node* n : dying) scene_->live_nodes_.erase(n);
    // Only the scene's models can list these nodes as bones; the rest of the tree is not walked.
    scene_->forget_dying(dying, had_bones);
    bump_structure();
    return true;
}

template <class ValueTypes>
void basic_scene_node<ValueTypes>::set_variable(std::string name, value_type value) {
    if (variables_.set(std::move(name), std::move(value))) bump_structure();
}

template <class ValueTypes>
auto basic_scene_node<ValueTypes>::add_component(std::string type_name) -> component_type& {
    components_.push_back(std::unique_ptr<component_type>(new component_type(*this, std::move(type_name))));
    bump_structure();
    return *components_.back();
}

template <class ValueTypes>
auto basic_scene_node<ValueTypes>::add_animated_model() -> animated_model_type& {
    if (animated_model_) return *animated_model_;
    auto model = std::unique_ptr<animated_model_type>(new animated_model_type(*this));
    scene_->models_.reserve(scene_->models_.size() + 1);  // so that nothing below can throw
    components_.push_back(std::move(model));
    animated_model_ = static_cast<animated_model_type*>(components_.back().get());
    scene_->models_.push_back(animated_model_);
    bump_structure();
    return *animated_model_;
}

using scene_node = basic_scene_node<>;

}  // namespace anim
// ---- end anim/scene/scene_node.hpp ----
// ---- begin anim/scene/scene.hpp ----
// The embedded scene: owns the node tree and counts structure changes.

// ---- begin anim/scene/detail/transform_storage.hpp ----
// Where an embedded scene keeps its nodes' local transforms: contiguous blocks owned by the
// scene, handed out in creation order (docs/scene_adapter.md, "Memory layout").


#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

namespace anim::detail {

/// Fixed-size blocks of transform slots. A slot never moves while it is in use, so a node
/// can hand out `const transform&` to its own slot. Fresh slots are taken in order from the
/// last block, so nodes created one after another (a character's joints) get adjacent
/// transforms and a frame that writes them streams through memory instead of visiting one
/// heap object per node. Released slots go on an intrusive free list (no allocation on
/// release) and are reused first.
class transform_storage {
public:
    /// 1,024 transforms of 40 bytes: 40 KiB blocks. Few enough bytes for a small scene to
    /// waste; enough slots that a skeleton's joints rarely straddle two blocks (a 68-node
    /// character does in about 1 case of 15), which would cost its bone writes a pointer array
    /// (animated_model.hpp).
    static constexpr std::size_t block_size = 1024;

    transform_storage() = default;
    transform_storage(const transform_storage&) = delete;
    transform_storage& operator=(const transform_storage&) = delete;

    /// A slot holding the identity transform.
    transform* acquire();
    /// Gives `t` (from acquire(), not released since) back for reuse.
    void release(transform* t) noexcept;

    /// Slots in use.
    std::size_t size() const noexcept { return in_use_; }
    /// Slots allocated (in use or free).
    std::size_t capacity() const noexcept { return blocks_.size() * block_size; }

private:
    // A free slot holds the link to the next free slot instead of a transform. transform is
    // trivially destructible, so switching the active member needs no destructor call.
    union slot {
        transform value;
        slot* next_free;
        slot() noexcept : next_free(nullptr) {}
    };
    static_assert(std::is_trivially_destructible_v<transform>);

    std::vector<std::unique_ptr<slot[]>> blocks_;
    std::size_t used_in_last_block_ = block_size;  // no block yet: the next acquire allocates
    slot* free_ = nullptr;
    std::size_t in_use_ = 0;
};

inline transform* transform_storage::acquire() {
    slot* s = free_;
    if (s) {
        free_ = s->next_free;
    } else {
        if (used_in_last_block_ == block_size) {
            blocks_.push_back(std::unique_ptr<slot[]>(new slot[block_size]));
            used_in_last_block_ = 0;
        }
        s = &blocks_.back()[used_in_last_block_++];
    }
    ++in_use_;
    return ::new (static_cast<void*>(&s->value)) transform{};
}

inline void transform_storage::release(transform* t) noexcept {
    // value is the union's first member, so the slot starts where the transform does.
    slot* s = reinterpret_cast<slot*>(t);
    s->next_free = free_;
    free_ = s;
    --in_use_;
}

}  // namespace anim::detail
// ---- end anim/scene/detail/transform_storage.hpp ----

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace anim {

/// Owns the node tree. Neither copyable nor movable: nodes point back to their scene.
template <class ValueTypes>
class basic_scene {
    static_assert(value_type_list<ValueTypes>, "ValueTypes must be an anim::type_list<...> without duplicates");

public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using node_type = basic_scene_node<ValueTypes>;
    using component_type = basic_component<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;

    explicit basic_scene(std::string root_name = {});
    ~basic_scene();
    basic_scene(const basic_scene&) = delete;
    basic_scene& operator=(const basic_scene&) = delete;

    node_type& root() noexcept { return *root_; }
    const node_type& root() const noexcept { return *root_; }

    /// Incremented on every add/remove of a node, add/remove of a component, change of a
    /// skeleton's bone list or morph count, removal of a variable or attribute and type
    /// change of one. Never by renames, transform, variable or attribute value writes.
    std::uint64_t structure_version() const noexcept { return structure_version_; }
    /// Incremented on every real rename of a node. A rename invalidates nothing resolved
    /// (bindings hold nodes), so it is counted apart (docs/controller.md, "Binding").
    std::uint64_t name_version() const noexcept { return name_version_; }

    /// A non-zero identifier of node `n` while it is a live node of this scene, never reused
    /// within the scene; 0 for a removed node, a node of another scene or null. `n` is only
    /// compared, never dereferenced, so a dangling pointer is fine to ask about.
    std::uint64_t node_id(const node_type* n) const {
        const auto it = live_nodes_.find(n);
        return it == live_nodes_.end() ? 0 : it->second;
    }

private:
    friend class basic_scene_node<ValueTypes>;

    void register_node(const node_type& n) { live_nodes_.emplace(&n, ++last_node_id_); }

    void forget_model(const animated_model_type& m) noexcept {
        const auto it = std::find(models_.begin(), models_.end(), &m);
        if (it != models_.end()) models_.erase(it);
    }
    /// `dying` (sorted) is about to be destroyed: its models leave the registry and, when
    /// some of its nodes were bones, the other models drop them from their bone lists.
    void forget_dying(const std::vector<const node_type*>& dying, bool had_bones) {
        std::erase_if(models_, [&](const animated_model_type* m) {
            return std::binary_search(dying.begin(), dying.end(), &m->node());
        });
        if (had_bones)
            for (animated_model_type* m : models_) m->forget_bones(dying);
    }

    std::uint64_t structure_version_ = 0;
    std::uint64_t name_version_ = 0;
    std::uint64_t last_node_id_ = 0;
    std::unordered_map<const node_type*, std::uint64_t> live_nodes_;
    // Every animated model of the scene, so that a removal need not walk the tree for them.
    std::vector<animated_model_type*> models_;
    // Every node's local transform, in creation order (docs/scene_adapter.md, "Memory layout").
    detail::transform_storage transforms_;
    // Declared last so that the tree dies while the scene's members still exist.
    std::unique_ptr<node_type> root_;
};

// Defined out of the class body, so that separate compilation leaves them to the
// implementation unit (docs/build_modes.md).
template <class ValueTypes>
basic_scene<ValueTypes>::basic_scene(std::string root_name)
    : root_(new node_type(*this, nullptr, std::move(root_name))) {
    register_node(*root_);
}

template <class ValueTypes>
basic_scene<ValueTypes>::~basic_scene() = default;

using scene = basic_scene<>;

// Here rather than in scene_node.hpp: instantiating a node needs the complete scene.
#ifdef ANIM_DEFAULT_INSTANTIATION
ANIM_DEFAULT_INSTANTIATION class basic_scene<default_value_types>;
ANIM_DEFAULT_INSTANTIATION class basic_scene_node<default_value_types>;
#endif

}  // namespace anim
// ---- end anim/scene/scene.hpp ----
// ---- begin anim/scene/embedded_scene.hpp ----
// The embedded default scene graph, for users who have none of their own (and for the
// library's tests and examples). A scene owns a tree of named nodes; each node has a local
// transform, named variables and components. Components are a type name plus named
// attributes; the animated model component adds a skeleton (bones are scene nodes) and morph
// weights. basic_embedded_adapter (embedded_adapter.hpp) connects it to the controller.
//
// Addresses are stable: nodes, their transforms, components, variables and attributes are
// never moved once created, so the adapter resolves a track once to a pointer and writes
// through it every frame. The transforms live in per-scene blocks in creation order rather
// than in the nodes (docs/scene_adapter.md, "Memory layout"). Anything that can invalidate
// such a pointer or change what a path resolves to bumps scene::structure_version(), which
// tells the controller to re-resolve.
//
// World transforms are computed on demand from the parent chain rather than cached, so
// writing the local transforms of different nodes from different threads is race-free (bone
// pose evaluation of different skeletons runs concurrently).
//
// Each class has its own header; this one gathers them.

// ---- end anim/scene/embedded_scene.hpp ----
// ---- begin anim/scene/embedded_attribute_handle.hpp ----
// What a variant track of the embedded scene writes to, resolved once from its attribute path
// by basic_embedded_adapter::resolve_attribute: one alternative per kind of target, each
// holding exactly what a write needs (docs/scene_adapter.md, "The embedded adapter").


#include <cstddef>
#include <variant>

namespace anim {

namespace embedded_target {

/// A node's own attribute: Position, Rotation, Scale or Name. A write of another name bumps
/// the structure version (bindings are by name).
template <class ValueTypes>
struct node_attribute_target {
    basic_scene_node<ValueTypes>* node = nullptr;
    node_attribute attribute = node_attribute::position;
    friend bool operator==(const node_attribute_target&, const node_attribute_target&) = default;
};

/// A node variable or a component attribute, written in place.
template <class ValueTypes>
struct stored_value {
    typename ValueTypes::variant* value = nullptr;
    friend bool operator==(const stored_value&, const stored_value&) = default;
};

/// Morph weight `index` of an animated model (float).
template <class ValueTypes>
struct morph_weight {
    basic_animated_model<ValueTypes>* model = nullptr;
    std::size_t index = 0;
    friend bool operator==(const morph_weight&, const morph_weight&) = default;
};

/// A member of a reflected component's struct.
template <class ValueTypes>
struct struct_member {
    reflected_member<ValueTypes> member{};
    friend bool operator==(const struct_member&, const struct_member&) = default;
};

}  // namespace embedded_target

/// Empty (std::monostate, the default) means unresolved: writes do nothing.
template <class ValueTypes>
using embedded_attribute_handle =
    std::variant<std::monostate, embedded_target::node_attribute_target<ValueTypes>,
                 embedded_target::stored_value<ValueTypes>, embedded_target::morph_weight<ValueTypes>,
                 embedded_target::struct_member<ValueTypes>>;

}  // namespace anim
// ---- end anim/scene/embedded_attribute_handle.hpp ----
// ---- begin anim/scene/embedded_adapter.hpp ----
// The scene adapter for the embedded scene graph (embedded_scene.hpp). It is also the
// reference for writing adapters of foreign scene graphs: see docs/scene_adapter.md.
//
// Variant targets are resolved once into an attribute_handle that points straight at the
// stored value (node, variable, component attribute or animated model + morph index), so
// writing a frame's value never looks up a string.


#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <string_view>
#include <variant>

namespace anim {

template <class ValueTypes>
class basic_embedded_adapter {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using scene_type = basic_scene<ValueTypes>;
    using node_type = basic_scene_node<ValueTypes>;
    using component_type = basic_component<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;

    using node_handle = node_type*;
    using skeleton_handle = animated_model_type*;
    using attribute_handle = embedded_attribute_handle<ValueTypes>;

    /// The adapter refers to `scene`, which must outlive it. Cheap to copy.
    explicit basic_embedded_adapter(scene_type& scene) noexcept : scene_(&scene) {}

    scene_type& scene() const noexcept { return *scene_; }
    node_handle root() const noexcept { return &scene_->root(); }

    // --- hierarchy (all node handles must be non-null) -----------------------------------

    std::string_view name(node_handle n) const noexcept { return n->name(); }
    node_handle parent(node_handle n) const noexcept { return n->parent(); }
    std::size_t child_count(node_handle n) const noexcept { return n->child_count(); }
    node_handle child(node_handle n, std::size_t i) const noexcept { return &n->child(i); }

    transform local_transform(node_handle n) const noexcept { return n->local_transform(); }
    void set_local_transform(node_handle n, const transform& t) const noexcept { n->set_local_transform(t); }

    // --- skeletons -------------------------------------------------------------------------

    /// The animated model component of node n, or null.
    skeleton_handle skeleton(node_handle n) const noexcept { return n->animated_model_component(); }
    std::size_t bone_count(skeleton_handle s) const noexcept { return s->bone_count(); }
    node_handle bone_node(skeleton_handle s, std::size_t i) const noexcept { return &s->bone_node(i); }
    /// A bone's pose is its node's local transform.
    transform bone_pose(skeleton_handle s, std::size_t i) const noexcept { return s->bone_transform(i); }
    /// Touches only bone i's transform, so different skeletons can be posed concurrently.
    /// Goes straight to the transform slot, not through the node (docs/scene_adapter.md,
    /// "Memory layout").
    void set_bone_pose(skeleton_handle s, std::size_t i, const transform& t) const noexcept {
        s->bone_transform(i) = t;
    }
    /// Optional adapter member (docs/scene_adapter.md, "Skinning"): called by the controller
    /// after it evaluated the bones; touches only this skeleton's matrices.
    void update_skinning(skeleton_handle s) const { s->update_skinning_matrices(); }

    // --- variant attributes ----------------------------------------------------------------

    /// Resolves `path` on node n (path.nodes is ignored: the caller has walked it). Node
    /// attributes: Position (vec3), Rotation (quat), Scale (vec3), Name (string) and
    /// Variables/NAME (created with the default of the track's type if missing). Component
    /// "AnimatedModel": Morphs/N (float). Any component: its attribute of that name.
    result<attribute_handle> resolve_attribute(node_handle n, const attribute_path& path, std::size_t type_index) {
        if (!n) return status{errc::unresolved_binding, "no target node"};
        if (type_index >= ValueTypes::size)
            return status{errc::type_mismatch,
                          "type index " + std::to_string(type_index) + " is not in the value type list"};
        if (path.component.empty()) return resolve_node_attribute(*n, path, type_index);

        component_type* c = n->find_component(path.component, path.component_index);
        if (!c) {
            const std::size_t have = n->component_count(path.component);
            return status{errc::unresolved_binding,
                          detail::join_text({"node '", n->name(), "' has no component ",
                                             describe(path.component, path.component_index), " (it has ",
                                             std::to_string(have), " of that type)"})};
        }
        const std::string where = detail::join_text(
            {"component ", describe(path.component, path.component_index), " of node '", n->name(), "'"});
        if (c == n->animated_model_component() && path.attribute == "Morphs")
            return resolve_morph(*n->animated_model_component(), path, type_index, where);

        if (!path.sub.empty()) return no_sub_attribute(path, where);
        if (c->reflected()) {
            auto member = c->reflect(path.attribute, type_index, where);
            if (!member) return member.error();
            return attribute_handle{embedded_target::struct_member<ValueTypes>{*member}};
        }
        value_type* v = c->find_attribute_mutable(path.attribute);
        if (!v)
            return status{errc::unresolved_binding,
                          detail::join_text({where, " has no attribute '", path.attribute, "'"})};
        if (v->index() != type_index)
            return mismatch(detail::join_text({"attribute '", path.attribute, "' of ", where}), v->index(), type_index);
        return attribute_handle{embedded_target::stored_value<ValueTypes>{v}};
    }

    /// Writes `value` (of the resolved type) through h. A value whose type no longer matches
    /// the target (the user changed an attribute's type since resolution) is dropped.
    void write_attribute(const attribute_handle& h, const value_type& value) const {
        if (const auto* n = std::get_if<embedded_target::node_attribute_target<ValueTypes>>(&h)) {
            write_node_attribute(*n, value);
        } else if (const auto* v = std::get_if<embedded_target::stored_value<ValueTypes>>(&h)) {
            if (v->value->index() == value.index()) *v->value = value;
        } else if (const auto* m = std::get_if<embedded_target::morph_weight<ValueTypes>>(&h)) {
            if constexpr (ValueTypes::template contains<float>) {
                // Bounds-checked because morph_weights() can be resized without a version bump.
                auto& weights = m->model->morph_weights();
                if (const auto* w = std::get_if<float>(&value); w && m->index < weights.size()) weights[m->index] = *w;
            }
        } else if (const auto* r = std::get_if<embedded_target::struct_member<ValueTypes>>(&h)) {
            r->member.assign(value);
        }
    }

    std::uint64_t structure_version() const noexcept { return scene_->structure_version(); }
    /// Optional adapter member (docs/scene_adapter.md): changes on renames, which
    /// structure_version() leaves out; the controller then retries only names that had not
    /// resolved.
    std::uint64_t name_version() const noexcept { return scene_->name_version(); }

    /// Optional adapter member (docs/scene_adapter.md): non-zero while n is a live node of
    /// this adapter's scene, never reused; the controller uses it to refuse a node of another
    /// scene and to notice that its own node was removed.
    std::uint64_t node_id(node_handle n) const { return scene_->node_id(n); }

private:
    result<attribute_handle> resolve_node_attribute(node_type& n, const attribute_path& path, std::size_t type_index) {
        const std::string where = detail::join_text({"node '", n.name(), "'"});
        if (path.attribute == "Variables") return resolve_variable(n, path, type_index, where);
        const auto attribute = anim::resolve_node_attribute(
            path, where, all_node_attributes, "node attributes: Position, Rotation, Scale, Name, Variables");
        if (!attribute) return attribute.error();
        if (auto s = check_node_attribute_type<ValueTypes>(*attribute, where, type_index); !s) return s;
        return attribute_handle{embedded_target::node_attribute_target<ValueTypes>{&n, *attribute}};
    }

    static void write_node_attribute(const embedded_target::node_attribute_target<ValueTypes>& target,
                                     const value_type& value) {
        switch (target.attribute) {
        case node_attribute::position:
            if constexpr (ValueTypes::template contains<glm::vec3>)
                if (const auto* p = std::get_if<glm::vec3>(&value)) target.node->set_position(*p);
            return;
        case node_attribute::rotation:
            if constexpr (ValueTypes::template contains<glm::quat>)
                if (const auto* q = std::get_if<glm::quat>(&value)) target.node->set_rotation(*q);
            return;
        case node_attribute::scale:
            if constexpr (ValueTypes::template contains<glm::vec3>)
                if (const auto* sc = std::get_if<glm::vec3>(&value)) target.node->set_scale(*sc);
            return;
        case node_attribute::name:
            if constexpr (ValueTypes::template contains<std::string>)
                if (const auto* text = std::get_if<std::string>(&value)) target.node->set_name(*text);
            return;
        }
    }

    result<attribute_handle> resolve_variable(node_type& n, const attribute_path& path, std::size_t type_index,
                                              const std::string& where) {
        if (path.sub.empty())
            return status{errc::unresolved_binding,
                          detail::join_text({"attribute 'Variables' of ", where, " needs a variable name"})};
        value_type& v = n.ensure_variable(path.sub, type_index);
        if (v.index() != type_index)
            return mismatch(detail::join_text({"variable '", path.sub, "' of ", where}), v.index(), type_index);
        return attribute_handle{embedded_target::stored_value<ValueTypes>{&v}};
    }

    result<attribute_handle> resolve_morph(animated_model_type& model, const attribute_path& path,
                                           std::size_t type_index, const std::string& where) {
        if (path.sub.empty())
            return status{errc::unresolved_binding,
                          detail::join_text({"attribute 'Morphs' of ", where, " needs a morph index"})};
        std::size_t index = 0;
        const char* first = path.sub.data();
        const char* last = first + path.sub.size();
        const auto [end, ec] = std::from_chars(first, last, index);
        if (ec != std::errc{} || end != last)
            return status{errc::unresolved_binding,
                          detail::join_text({"morph index '", path.sub, "' of ", where, " is not a decimal number"})};
        if (index >= model.morph_count())
            return status{errc::unresolved_binding,
                          detail::join_text({where, " has no morph ", std::to_string(index), " (it has ",
                                             std::to_string(model.morph_count()), ")"})};
        if (auto s = expect<float>(detail::join_text({"morph ", std::to_string(index), " of ", where}), type_index); !s)
            return s;
        return attribute_handle{embedded_target::morph_weight<ValueTypes>{&model, index}};
    }

    /// The target holds a T; the track must too.
    template <class T>
    static status expect(std::string_view what, std::size_t type_index) {
        if constexpr (!ValueTypes::template contains<T>) {
            return {errc::type_mismatch, detail::join_text({what, " has type ", value_type_name<T>(),
                                                            ", which is not in the value type list"})};
        } else {
            if (type_index == ValueTypes::template index_of<T>) return {};
            return mismatch(what, ValueTypes::template index_of<T>, type_index);
        }
    }

    static status mismatch(std::string_view what, std::size_t have, std::size_t want) {
        return {errc::type_mismatch,
                detail::join_text({what, " has type ", type_name(have), " but the track has type ", type_name(want)})};
    }

    static status no_sub_attribute(const attribute_path& path, const std::string& where) {
        return {errc::unresolved_binding, detail::join_text({"attribute '", path.attribute, "' of ", where,
                                                             " has no sub-attribute '", path.sub, "'"})};
    }

    static const char* type_name(std::size_t index) {
        return value_type_name_at(static_cast<const ValueTypes*>(nullptr), index);
    }

    static std::string describe(std::string_view component_name, std::size_t index) {
        // Built by appending: g++ 12 reports a false -Wrestrict on "'" + std::string(...) at -O2+.
        std::string text;
        text.append("'").append(component_name).append("' #").append(std::to_string(index));
        return text;
    }

    scene_type* scene_;
};

using embedded_adapter = basic_embedded_adapter<>;

static_assert(scene_adapter<embedded_adapter>, "the embedded adapter must satisfy anim::scene_adapter");

}  // namespace anim
// ---- end anim/scene/embedded_adapter.hpp ----

// ---- begin anim/controller/animation_ref.hpp ----
// Lets the medium-level API take an animation as a raw pointer, a reference or a shared_ptr.

#include <memory>

namespace anim {

template <class Animation>
class animation_ref {
public:
    animation_ref(const Animation* clip) noexcept : ptr_(clip) {}
    animation_ref(const Animation& clip) noexcept : ptr_(&clip) {}
    template <class A>
    requires std::is_convertible_v<A*, const Animation*> animation_ref(const std::shared_ptr<A>& clip)
    noexcept : ptr_(clip.get()) {}

    const Animation* get() const noexcept { return ptr_; }

private:
    const Animation* ptr_;
};

}  // namespace anim
// ---- end anim/controller/animation_ref.hpp ----
// ---- begin anim/controller/binding.hpp ----
// Track bindings of one controller: resolution (target_resolver.hpp, bind time only) and the
// per-frame pose accumulation (pose_accumulator.hpp), kept in step: re-resolved when the
// scene's structure or an instance's binding inputs change (docs/controller.md, "Binding"
// and "Applying to the scene").

// ---- begin anim/controller/controller_instance.hpp ----
// One playing instance inside a controller: its parameters plus the cached targets and key
// hints of its tracks, parallel to its animation's track lists (docs/controller.md, "Binding").

// ---- begin anim/controller/bone_lanes.hpp ----
// The bone pose kept four-wide while a controller's instances are blended: bone 4q + l is
// lane l of quad q, and a plan block (resource/transform_plan.hpp) whose lanes feed the
// bones 4q .. 4q + 3 in lane order is sampled and blended into quad q without a transpose;
// the quads are written out once per frame, four bones per transpose. Used only when every
// instance that drives bones qualifies, with the default blend policy on SSE2; the
// arithmetic is the per-lane arithmetic of the block path, so the pose is the same to the
// bit (docs/benchmarks.md, "Against ozz-animation 0.16 (2026-12-20)").

// ---- begin anim/controller/target_handle.hpp ----
// What one bound track writes: a plain node, a skeleton bone or an attribute, as an index into
// the controller's list of targets of that kind (docs/controller.md, "Binding").

#include <cstdint>

namespace anim::detail {

enum class target_kind : std::uint8_t { none, node, bone, variant };

/// `none` when the track did not resolve.
struct target_handle {
    target_kind kind = target_kind::none;
    std::uint32_t index = 0;
};

}  // namespace anim::detail
// ---- end anim/controller/target_handle.hpp ----

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace anim::detail {

/// Where plan block i of an instance lands in the four-wide pose: lane l feeds lane l of
/// quad `quad` when bit l of `lanes` is set (0: the block drives no bone).
struct block_lanes {
    std::uint32_t quad = 0;
    std::uint32_t lanes = 0;
};

/// The identity map (block k feeds quad k, every lane) for up to 64 blocks, shared by every
/// instance whose map is the identity, so that their own maps' lines are never read. A block
/// of fewer than four lanes may take all four: its lanes past `lanes` have weight 0 in every
/// channel (transform_plan.hpp), so the blend leaves them alone as when they are not in use.
inline constexpr std::size_t identity_lane_blocks = 64;
struct identity_lane_table {
    block_lanes blocks[identity_lane_blocks];
    constexpr identity_lane_table() noexcept : blocks{} {
        for (std::size_t k = 0; k < identity_lane_blocks; ++k) blocks[k] = {static_cast<std::uint32_t>(k), 0xFu};
    }
};
inline constexpr identity_lane_table identity_lanes{};

/// An instance's blocks mapped onto the quads, made once per binding or plan (bind time):
/// `made` is cleared wherever the instance's targets or plan are replaced (binding.hpp).
struct bone_lane_map {
    std::vector<block_lanes> blocks;
    bool made = false;
    /// True when every track that drives a bone is in a plan block and the block's bone lanes
    /// feed one quad in lane order.
    bool usable = false;
    /// True when usable and block i feeds quad i with all its lanes (a clip whose tracks are
    /// the skeleton's bones in order), for at most identity_lane_blocks blocks: the pass then
    /// reads identity_lanes instead of `blocks`, whose lines stay out of the cache
    /// (docs/benchmarks.md, "Crowd (2026-12-25, second pass)").
    bool identity = false;
    /// How many key hints from the first the four-wide pass may read (one past the last
    /// track that starts a run of shared key times): the hints worth prefetching.
    std::uint32_t hints_read = 0;

    void make(const transform_plan& plan, const target_handle* targets) {
        made = true;
        usable = false;
        identity = false;
        hints_read = 0;
        blocks.assign(plan.blocks.size(), block_lanes{});
        for (std::size_t i = 0; i < plan.tracks.size(); ++i)
            if (targets[i].kind == target_kind::bone && !plan.tracks[i].direct) return;
        for (std::size_t i = 0; i < plan.blocks.size(); ++i) {
            const soa_block& b = plan.blocks[i];
            block_lanes m;
            for (std::uint32_t l = 0; l < b.lanes; ++l) {
                const target_handle t = targets[b.first_track + l];
                if (t.kind != target_kind::bone) continue;
                if (t.index % 4 != l || (m.lanes != 0 && t.index / 4 != m.quad)) return;
                m.quad = t.index / 4;
                m.lanes |= 1u << l;
            }
            blocks[i] = m;
        }
        usable = true;
        identity = plan.blocks.size() <= identity_lane_blocks;
        std::uint32_t group = 0xFFFFFFFFu;
        for (std::size_t i = 0; i < plan.blocks.size(); ++i) {
            const soa_block& b = plan.blocks[i];
            if (blocks[i].quad != i || blocks[i].lanes != (1u << b.lanes) - 1) identity = false;
            // As the pass: a block that drives no bone searches nothing.
            if (blocks[i].lanes != 0 && b.times_group != group) {
                group = b.times_group;
                hints_read = b.first_track + 1;
            }
        }
    }
};

#if ANIM_FAST_SLERP_SSE
/// Four bones' accumulated transforms: row r holds float r of each lane's anim::transform
/// (as in a plan block's keys), `written` each lane's channel bits.
struct alignas(16) bone_quad {
    soa_row rows[10];
    alignas(16) std::int32_t written[4];  // no initialiser: a pass clears it (stack scratch)
};

/// The quads of a bone pass are scratch, not state: each pass clears their written bits
/// first and writes the bones from them before it returns, so they live on the stack for
/// skeletons of up to 4 * stack_bone_quads bones (the same addresses for every controller a
/// thread evaluates, warm in the cache) and a character keeps no four-wide pose of its own
/// between frames (docs/benchmarks.md, "Crowd (2026-12-20, second pass)").
inline constexpr std::size_t stack_bone_quads = 64;

/// Larger skeletons use one buffer per thread instead, which grows only when a larger
/// skeleton comes by.
inline std::vector<bone_quad>& bone_quad_scratch() {
    static thread_local std::vector<bone_quad> quads;
    return quads;
}

/// Samples block `b` at `seg` into ten rows: the block path's load, 4-wide lerp and
/// fast_slerp4, operation for operation.
ANIM_INLINE void sample_block_rows(const transform_plan& plan, const soa_block& b, const key_segment& seg,
                                   __m128 (&out)[10]) noexcept {
    const soa_row* k0 = plan.block_keys.data() + b.keys + std::size_t{10} * seg.first;
    for (int r = 0; r < 10; ++r) out[r] = _mm_load_ps(k0[r].lane);
    if (seg.first == seg.second) return;
    const soa_row* k1 = plan.block_keys.data() + b.keys + std::size_t{10} * seg.second;
    const __m128 f = _mm_set1_ps(seg.factor);
    for (int r : {0, 1, 2, 7, 8, 9})
        out[r] = _mm_add_ps(out[r], _mm_mul_ps(_mm_sub_ps(_mm_load_ps(k1[r].lane), out[r]), f));
    const quat4 a{{out[3], out[4], out[5], out[6]}};
    const quat4 n{{_mm_load_ps(k1[3].lane), _mm_load_ps(k1[4].lane), _mm_load_ps(k1[5].lane), _mm_load_ps(k1[6].lane)}};
    const quat4 q = fast_slerp4(a, n, f);
    for (int c = 0; c < 4; ++c) out[3 + c] = q.c[c];
}

/// One channel of blend_into_quad: rows First .. First + Rows - 1 (Rows 4: the rotation).
template <int Bit, int First, int Rows>
ANIM_INLINE void blend_quad_channel(bone_quad& q, const soa_row& weights, const __m128 (&sample)[10], __m128 w,
                                    __m128 in_use, __m128i was, __m128i& now) noexcept {
    const __m128i bit = _mm_set1_epi32(Bit);
    const __m128 written = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(was, bit), bit));
    const __m128 cw = _mm_mul_ps(w, _mm_load_ps(weights.lane));
    const __m128 on = _mm_and_ps(in_use, _mm_cmpgt_ps(cw, _mm_setzero_ps()));
    const int on_bits = _mm_movemask_ps(on);
    if (on_bits == 0) return;
    const __m128 take =
        _mm_or_ps(_mm_andnot_ps(written, _mm_castsi128_ps(_mm_set1_epi32(-1))), _mm_cmpge_ps(cw, _mm_set1_ps(1.0f)));
    const int take_bits = _mm_movemask_ps(_mm_and_ps(on, take));
    now = _mm_or_si128(now, _mm_and_si128(_mm_castps_si128(on), bit));
    soa_row* row = q.rows + First;
    if (take_bits == 0xF) {  // the first instance: every lane takes its sample
        for (int r = 0; r < Rows; ++r) _mm_store_ps(row[r].lane, sample[First + r]);
        return;
    }
    __m128 current[Rows], blended[Rows];
    for (int r = 0; r < Rows; ++r) current[r] = _mm_load_ps(row[r].lane);
    if (take_bits != on_bits) {  // some lane blends toward its sample
        if constexpr (Rows == 4) {
            const quat4 r = fast_slerp4(quat4{{current[0], current[1], current[2], current[3]}},
                                        quat4{{sample[3], sample[4], sample[5], sample[6]}}, cw);
            for (int c = 0; c < 4; ++c) blended[c] = r.c[c];
        } else {
            for (int r = 0; r < Rows; ++r)
                blended[r] = _mm_add_ps(current[r], _mm_mul_ps(_mm_sub_ps(sample[First + r], current[r]), cw));
        }
    } else {
        for (int r = 0; r < Rows; ++r) blended[r] = sample[First + r];
    }
    if (take_bits == 0 && on_bits == 0xF) {  // every lane blends (a later instance): no selects
        for (int r = 0; r < Rows; ++r) _mm_store_ps(row[r].lane, blended[r]);
        return;
    }
    for (int r = 0; r < Rows; ++r) {
        const __m128 chosen = _mm_or_ps(_mm_and_ps(take, sample[First + r]), _mm_andnot_ps(take, blended[r]));
        _mm_store_ps(row[r].lane, _mm_or_ps(_mm_and_ps(on, chosen), _mm_andnot_ps(on, current[r])));
    }
}

/// Blends a block's sample into its quad by default_blending's rule, per lane and channel:
/// nothing where the lane is not in `lanes` or its weight (`w` times the block's channel
/// weight) is not positive; the sample where the channel was not written yet or the weight
/// is 1 or more; otherwise the lerp (fast_slerp4 for rotations) toward the sample.
ANIM_INLINE void blend_into_quad(bone_quad& q, const soa_block& b, const __m128 (&sample)[10], __m128 w,
                                 unsigned lanes) noexcept {
    const __m128i lane_bits = _mm_setr_epi32(1, 2, 4, 8);
    const __m128 in_use =
        _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(static_cast<int>(lanes)), lane_bits), lane_bits));
    const __m128i was = _mm_load_si128(reinterpret_cast<const __m128i*>(q.written));
    __m128i now = was;
    blend_quad_channel<1, 0, 3>(q, b.weights[0], sample, w, in_use, was, now);  // position
    blend_quad_channel<2, 3, 4>(q, b.weights[1], sample, w, in_use, was, now);  // rotation
    blend_quad_channel<4, 7, 3>(q, b.weights[2], sample, w, in_use, was, now);  // scale
    _mm_store_si128(reinterpret_cast<__m128i*>(q.written), now);
}
#endif

}  // namespace anim::detail
// ---- end anim/controller/bone_lanes.hpp ----
// ---- begin anim/controller/compact_sampling.hpp ----
// What a controller instance keeps to play a clip's compact form (resource/compact/
// attach_compact.hpp): the sampling context and a transform per track, both sized when the
// instance is bound, so that sampling allocates nothing per frame (docs/compact_clips.md,
// "Playing compact clips").


#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <vector>

namespace anim::detail {

/// Per instance: the compact form it was bound for (null: it plays the float tracks), its
/// context, and the latest sample of every track with the time and mode it was taken at.
/// The decoding is called through `sampler` (the animation's compact_sampler), so a unit that
/// never attaches a form does not compile it (docs/compact_clips.md, "Cost"). The four-wide
/// bone pass samples into `lanes` instead, one per block of `lanes_plan`, with a context of
/// its own (docs/compact_clips.md, "Playing compact clips").
struct compact_playback {
    std::shared_ptr<const compact_animation> form;
    const compact_sampler* sampler = nullptr;
    compact_context context;
    std::vector<transform> pose;
    float sampled_time = std::numeric_limits<float>::quiet_NaN();  ///< NaN: no sample yet
    bool sampled_looped = false;
    std::shared_ptr<const transform_plan> lanes_plan;  ///< the plan `lanes` is sized for; null: none yet
    compact_context lanes_context;
    std::vector<compact_lane_block> lanes;
};

/// The compact form `inst` samples this frame, or null. Only the form it was bound for
/// counts: one attached or detached since is taken up by the next refresh (bind_compact),
/// so that this per-frame test is one pointer comparison.
template <class Instance>
const compact_animation* compact_of(const Instance& inst) noexcept {
    const compact_animation* form = inst.compact.form.get();
    return form != nullptr && form == inst.params.animation()->compact_form().get() ? form : nullptr;
}

/// Whether the instance's compact state no longer matches its animation's compact form.
template <class Instance>
bool compact_changed(const Instance& inst) noexcept {
    return inst.compact.form != inst.params.animation()->compact_form();
}

/// Bind time: sizes the context and the samples for the animation's compact form, or drops
/// them when it has none or no longer fits its tracks (changed after attach_compact: the
/// float tracks play).
template <class Instance>
void bind_compact(Instance& inst) {
    const auto& clip = *inst.params.animation();
    compact_playback& c = inst.compact;
    const auto& form = clip.compact_form();
    c.sampled_time = std::numeric_limits<float>::quiet_NaN();
    c.lanes_plan.reset();  // the four-wide pass sizes its lanes again
    if (!form || !clip.compact_sampler() || form->track_count() != clip.transform_tracks().size() ||
        form->length() != clip.length()) {
        c = compact_playback{};
        return;
    }
    if (c.form != form || c.context.clip != form.get()) c.context = form->make_context();
    c.pose.assign(form->track_count(), transform{});
    c.form = form;
    c.sampler = clip.compact_sampler();
}

/// The samples of every track of `form` at the instance's time into inst.compact.pose, once
/// per time and mode (the node and bone passes of one frame share them; a context gives the
/// same values whatever it sampled before, docs/compact_clips.md, "Sampling"). False if the
/// form refused (it cannot, once bound: the sizes were set for it).
template <class Instance>
bool sample_compact(Instance& inst, const compact_animation& form, float time, bool looped) {
    compact_playback& c = inst.compact;
    if (c.sampled_time == time && c.sampled_looped == looped) return true;
    c.sampled_time = std::numeric_limits<float>::quiet_NaN();
    if (!c.sampler->sample(form, c.context, std::span<transform>(c.pose), time, looped)) return false;
    c.sampled_time = time;
    c.sampled_looped = looped;
    return true;
}

/// One track of the compact form (root motion's samples at a step's ends); false if none.
inline bool sample_compact_track(const compact_playback& c, const compact_animation& form, std::size_t track,
                                 float time, bool looped, transform& out) {
    return c.sampler->sample_track(form, track, time, looped, out);
}

/// Bind time of the four-wide bone pass (or after its plan changed): one lane block per
/// block of `plan`, all lanes decoded afresh by the first sample (through the sampler, as
/// the decoding). False (nothing changed) if a block lies beyond the form's tracks.
inline bool prepare_compact_lanes(compact_playback& c, const compact_animation& form,
                                  const std::shared_ptr<const transform_plan>& plan) {
    if (c.lanes_plan == plan) return true;
    if (!c.sampler->make_lanes(form, *plan, c.lanes_context, c.lanes)) return false;
    c.lanes_plan = plan;
    return true;
}

#if ANIM_FAST_SLERP_SSE
/// Block `lanes` interpolated into ten rows, as sample_block_rows does a plan block: each lane
/// is what compact_animation::sample gives its track, to the bit (the same lerp, fast_slerp4
/// is fast_slerp per lane, a held rotation keeps key 0).
ANIM_INLINE void sample_compact_rows(const compact_lane_block& lanes, __m128 (&out)[10]) noexcept {
    const __m128 fp = _mm_load_ps(lanes.factor[0].lane), fs = _mm_load_ps(lanes.factor[2].lane);
    for (int r = 0; r < 3; ++r) {
        const __m128 a = _mm_load_ps(lanes.key[0][r].lane);
        out[r] = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(_mm_load_ps(lanes.key[1][r].lane), a), fp));
    }
    for (int r = 7; r < 10; ++r) {
        const __m128 a = _mm_load_ps(lanes.key[0][r].lane);
        out[r] = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(_mm_load_ps(lanes.key[1][r].lane), a), fs));
    }
    const quat4 a{{_mm_load_ps(lanes.key[0][3].lane), _mm_load_ps(lanes.key[0][4].lane),
                   _mm_load_ps(lanes.key[0][5].lane), _mm_load_ps(lanes.key[0][6].lane)}};
    const quat4 b{{_mm_load_ps(lanes.key[1][3].lane), _mm_load_ps(lanes.key[1][4].lane),
                   _mm_load_ps(lanes.key[1][5].lane), _mm_load_ps(lanes.key[1][6].lane)}};
    const quat4 q = fast_slerp4(a, b, _mm_load_ps(lanes.factor[1].lane));
    const __m128 hold = _mm_load_ps(reinterpret_cast<const float*>(lanes.hold));
    for (int c = 0; c < 4; ++c) out[3 + c] = _mm_or_ps(_mm_and_ps(hold, a.c[c]), _mm_andnot_ps(hold, q.c[c]));
}
#endif

}  // namespace anim::detail
// ---- end anim/controller/compact_sampling.hpp ----
// ---- begin anim/controller/fused_block.hpp ----
// The per-block decisions of a fused run of instances (pose_accumulator.hpp, blend_fused),
// taken once per layout rather than every frame (docs/controller.md, "Applying to the scene").

#include <cstddef>
#include <cstdint>

namespace anim::detail {

/// One block of a fused run: the slots of its four lanes, which lanes feed the pass's kind,
/// whether some member leaves its run of key times there (and so searches), and whether
/// every member samples position and rotation at lane weight 1 and no scale in the used
/// lanes; and whether it can be blended in one step with the blocks before it (joins:
/// plain, no search, none of its slots in the max_joined - 1 blocks before). Each instance holds room for the blocks of the runs it leads, sized when it is
/// bound, so that making them again never allocates.
struct fused_block {
    static constexpr std::uint32_t no_slot = 0xFFFFFFFFu;
    /// The most blocks blended in one step: eight with AVX (four eight-wide chains), four at a
    /// time without (docs/benchmarks.md, "Node scenario (2026-12-25, second pass)").
    static constexpr std::size_t max_joined = 8;
    std::uint32_t slot[4] = {no_slot, no_slot, no_slot, no_slot};
    unsigned active = 0;
    bool search = false;
    bool plain = false;
    bool joins = false;
};

}  // namespace anim::detail
// ---- end anim/controller/fused_block.hpp ----
// ---- begin anim/controller/root_motion_state.hpp ----
// The controller's side of root motion: per instance, the root track found at bind time and
// the delta of its last step (across loop wraps); per controller, the settings and the
// blended delta of the last update (docs/root_motion.md).


#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace anim::detail {

/// The bundle's root-motion policy; bundles written before it existed get the stock one.
template <class Policies>
struct root_motion_policy_of {
    using type = default_root_motion;
};
template <class Policies>
requires requires { typename Policies::root_motion; }
struct root_motion_policy_of<Policies> {
    using type = typename Policies::root_motion;
};
template <class Policies>
using root_motion_policy_t = typename root_motion_policy_of<Policies>::type;

/// One instance's root track and last delta. `generation` says for which settings the track
/// was looked up (0: never), `track_count` for which length of the animation's track list: a
/// track added later may be the root, so the lookup runs again then — never per frame.
struct root_motion_cache {
    const transform_track* track = nullptr;
    std::uint32_t track_index = 0;
    std::uint64_t generation = 0;
    std::size_t track_count = 0;
    root_motion_delta delta;
    bool translates = false;  ///< the delta's translation takes part in blending
    bool rotates = false;     ///< the delta's rotation takes part in blending
    /// The extracted sample at the end of the last step, which is where the next one starts
    /// unless the time, the track, the length or the loop flag changed in between: one sample
    /// per step instead of two, with a hint that makes forward playback O(1).
    transform_hint hint;
    bool has_sample = false;
    bool sampled_looped = false;
    float sampled_at = 0.0f, sampled_length = 0.0f;
    std::uint64_t sampled_revision = 0;
    root_motion_delta sampled;
    /// A sync member's scheduled step, kept until the group is aligned (docs/root_motion.md,
    /// "Sync groups").
    time_step pending;
};

/// A sync member's step as the pose plays it: the scheduled step `ts` ends where align() put
/// the instance (docs/root_motion.md, "Sync groups"). Align moves are taken as the shorter way
/// round a cyclic loop, so one that carries the time across the seam adds or removes a wrap.
/// Ping-pong and non-looped motion is sample(to) - sample(from) whatever the path, so only
/// `to` changes there.
template <class Params>
time_step aligned_step(const Params& p, time_step ts) noexcept {
    const double now = p.get_time_precise();
    const double shift = now - static_cast<double>(ts.to);
    ts.to = static_cast<float>(now);
    if (shift == 0.0) return ts;
    ts.moved = true;
    const double range = static_cast<double>(p.time_max()) - static_cast<double>(p.time_min());
    if (!p.looped || p.ping_pong || !(range > 0.0)) return ts;
    auto wraps = static_cast<long long>(ts.wrapped ? std::max<std::uint64_t>(ts.wraps, 1) : 0);
    if (shift > 0.5 * range)
        wraps += ts.forward ? -1 : 1;  // pulled back across the seam
    else if (shift < -0.5 * range)
        wraps += ts.forward ? 1 : -1;  // pushed on across the seam
    if (wraps < 0) {                   // a tiny step pulled back across the seam: it travelled backwards
        ts.forward = !ts.forward;
        wraps = 1;
    }
    ts.wraps = static_cast<std::uint64_t>(wraps);
    ts.wrapped = wraps > 0;
    return ts;
}

/// Counts wraps for scheduling policies that only say whether a step wrapped.
inline std::uint64_t wraps_of(const time_step& step) noexcept {
    return step.wrapped ? std::max<std::uint64_t>(step.wraps, 1) : 0;
}

/// `d` repeated `k` times, by squaring: O(log k) for the huge steps the scheduler allows.
inline root_motion_delta repeat(root_motion_delta d, std::uint64_t k) noexcept {
    root_motion_delta result;
    while (k != 0) {
        if (k & 1u) result = result.then(d);
        k >>= 1;
        if (k != 0) d = d.then(d);
    }
    return result;
}

/// The settings and the blended delta of one controller.
template <class Policies>
class root_motion_state {
public:
    using policy = root_motion_policy_t<Policies>;
    using blending = typename Policies::blending;
    static_assert(
        requires(const transform& t, transform& m, const root_motion_settings& s) {
            { policy::extract(t, s) } -> std::convertible_to<root_motion_delta>;
            policy::keep_in_place(m, s);
        },
        "anim: root motion policy needs 'static root_motion_delta extract(const transform&, const "
        "root_motion_settings&)' and 'static void keep_in_place(transform&, const root_motion_settings&)'");

    bool enabled() const noexcept { return enabled_; }
    const root_motion_settings& settings() const noexcept { return settings_; }
    const root_motion_delta& delta() const noexcept { return delta_; }

    /// `s` was validated by the controller (its up axis is normalised).
    void set(root_motion_settings s) {
        settings_ = std::move(s);
        hash_ = hash_name(settings_.bone);
        enabled_ = true;
        ++generation_;
        delta_ = {};
    }
    void clear() noexcept {
        enabled_ = false;
        ++generation_;
        delta_ = {};
    }

    /// Looks the root track up when the settings or the animation's track list changed.
    template <class Instance>
    void resolve(Instance& inst) const {
        auto& c = inst.root_motion;
        const auto& tracks = inst.params.animation()->transform_tracks();
        if (c.generation == generation_ && c.track_count == tracks.size()) return;
        c.generation = generation_;
        c.track_count = tracks.size();
        c.has_sample = false;
        c.track = inst.params.animation()->find_transform_track(hash_);
        c.track_index = 0;
        if (c.track == nullptr) return;
        std::uint32_t j = 0;
        for (const auto& t : tracks) {
            if (&t == c.track) break;
            ++j;
        }
        c.track_index = j;
    }

    /// The instance's motion over `step`: from the sample at the step's start to the one at its
    /// end, through the loop seam as often as the step crossed it (docs/root_motion.md, "Loops").
    template <class Instance>
    void step(Instance& inst, const time_step& ts) const {
        auto& c = inst.root_motion;
        resolve(inst);
        c.delta = {};
        c.translates = c.rotates = false;
        if (c.track == nullptr) return;
        const transform_track& track = *c.track;
        const channel keyed = track.keyed_channels();
        c.translates =
            has_channel(keyed, channel::position) && has_mode(settings_.mode, root_motion_mode::full_translation);
        c.rotates = has_channel(keyed, channel::rotation) &&
                    has_mode(settings_.mode, root_motion_mode::yaw | root_motion_mode::full_rotation);
        // An instance whose time stands still still blends, with no motion, as it still poses.
        if (!ts.moved || (!c.translates && !c.rotates)) return;
        const auto& p = inst.params;
        const float length = p.animation()->length();
        const bool looped = p.looped;
        // A clip with a compact form moves the root as its pose does (docs/compact_clips.md).
        const compact_animation* form = compact_of(inst);
        const auto sample = [&](float t, transform_hint& hint) {
            transform local;
            if (!(form && sample_compact_track(inst.compact, *form, c.track_index, t, looped, local)))
                track.sample(t, length, looped, hint, local, channel::position | channel::rotation);
            return policy::extract(local, settings_);
        };
        const auto at = [&](float t) {
            transform_hint hint;
            return sample(t, hint);
        };
        // Motion from frame a to frame b, in a's frame.
        const auto between = [](const root_motion_delta& a, const root_motion_delta& b) {
            const glm::quat back = glm::conjugate(a.rotation);
            return root_motion_delta{back * (b.translation - a.translation), glm::normalize(back * b.rotation)};
        };
        const std::uint64_t revision = track.revision();
        const bool reuse = c.has_sample && c.sampled_at == ts.from && c.sampled_revision == revision &&
                           c.sampled_length == length && c.sampled_looped == looped;
        const root_motion_delta from = reuse ? c.sampled : sample(ts.from, c.hint);
        const root_motion_delta to = sample(ts.to, c.hint);
        c.has_sample = true;
        c.sampled = to;
        c.sampled_at = ts.to;
        c.sampled_revision = revision;
        c.sampled_length = length;
        c.sampled_looped = looped;
        const std::uint64_t wraps = looped ? wraps_of(ts) : 0;
        if (wraps == 0) {
            c.delta = between(from, to);
            return;
        }
        // Forward: from -> max, (wraps - 1) whole cycles min -> max, min -> to; backward the
        // mirror. The seam itself is a jump of the clip, not motion.
        const root_motion_delta lo = at(p.time_min()), hi = at(p.time_max());
        const root_motion_delta& leave = ts.forward ? hi : lo;
        const root_motion_delta& enter = ts.forward ? lo : hi;
        c.delta = between(from, leave).then(repeat(between(enter, leave), wraps - 1)).then(between(enter, to));
    }

    /// Blends the instances' deltas in application order as the pose blends the root's
    /// channels: lerp instances move toward their delta by their weight (the first one sets
    /// it), additive ones add theirs on top of what is there (docs/root_motion.md, "Blending").
    template <class Instances, class Order>
    void blend(const Instances& instances, const Order& order) {
        delta_ = {};
        bool moved = false, turned = false;
        const glm::vec3 no_translation(0.0f);
        const glm::quat no_rotation(1.0f, 0.0f, 0.0f, 0.0f);
        for (const std::size_t i : order) {
            const auto& inst = instances[i];
            const auto& c = inst.root_motion;
            if (c.track == nullptr || c.generation != generation_) continue;
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f)) continue;
            const bool additive = inst.params.blend_mode == blend_mode::additive;
            const float wp = c.translates ? w * c.track->weight(channel::position) : 0.0f;
            const float wr = c.rotates ? w * c.track->weight(channel::rotation) : 0.0f;
            if (wp > 0.0f) {
                if (additive) {
                    if (moved)
                        blending::add(delta_.translation, c.delta.translation, no_translation, wp, position_tag{});
                } else if (!moved) {
                    delta_.translation = c.delta.translation;
                    moved = true;
                } else {
                    blending::lerp(delta_.translation, c.delta.translation, wp, false, position_tag{});
                }
            }
            if (wr > 0.0f) {
                if (additive) {
                    if (turned) blending::add(delta_.rotation, c.delta.rotation, no_rotation, wr, rotation_tag{});
                } else if (!turned) {
                    delta_.rotation = c.delta.rotation;
                    turned = true;
                } else {
                    blending::lerp(delta_.rotation, c.delta.rotation, wr, false, rotation_tag{});
                }
            }
        }
        // The final guard of the pose, for the same reason: huge keys may overflow.
        if (!is_finite(delta_.translation)) delta_.translation = no_translation;
        if (!is_finite(delta_.rotation) || !(glm::dot(delta_.rotation, delta_.rotation) > 1e-12f))
            delta_.rotation = no_rotation;
        else
            delta_.rotation = glm::normalize(delta_.rotation);
    }

    /// The target of the root track of the first instance in application order that writes
    /// the root this frame; none if no instance does.
    template <class Instances, class Order>
    target_handle root_target(Instances& instances, const Order& order) const {
        for (const std::size_t i : order) {
            if (i >= instances.size()) continue;
            auto& inst = instances[i];
            if (!inst.is_bound() || !(inst.params.weight > 0.0f)) continue;
            resolve(inst);
            const auto& c = inst.root_motion;
            if (c.track != nullptr && c.track_index < inst.transform_targets.size()) {
                const target_handle t = inst.transform_targets[c.track_index];
                if (t.kind == target_kind::node || t.kind == target_kind::bone) return t;
            }
        }
        return {};
    }

private:
    root_motion_settings settings_;
    name_hash hash_ = 0;
    bool enabled_ = false;
    std::uint64_t generation_ = 1;
    root_motion_delta delta_;
};

}  // namespace anim::detail
// ---- end anim/controller/root_motion_state.hpp ----

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace anim::detail {

template <class Parameters>
struct controller_instance {
    using value_type = typename Parameters::animation_type::value_type;

    explicit controller_instance(Parameters p) : params(std::move(p)) { refresh_sync_key(); }

    /// Hashes the sync group name; called wherever params are replaced, so that update()
    /// never hashes it (docs/sync.md).
    void refresh_sync_key() noexcept {
        sync_member = !params.sync_group.empty();
        sync_key = sync_member ? hash_name(params.sync_group) : 0;
    }

    Parameters params;
    bool remove = false;
    bool bound = false;  ///< false until resolved, and again after a start bone, blend mode or mask change
    std::vector<transform_hint> transform_hints;
    std::vector<frame_hint> variant_hints;
    std::vector<target_handle> transform_targets;  ///< a node or bone target, or none
    std::vector<target_handle> variant_targets;
    /// The animation's sampling plan as of binding; when a track changed since, the tracks
    /// that changed are sampled by themselves and `plan_stale` asks the next refresh for a
    /// new plan (docs/controller.md, "Binding").
    std::shared_ptr<const transform_plan> plan;
    bool plan_stale = false;
    /// The program's latest track revision when every track was last found current against
    /// `plan`; while it is still the latest, no track anywhere changed and the per-frame loop
    /// skips the checks (0: not checked since the plan was fetched).
    std::uint64_t plan_checked = 0;
    /// The plan's blocks mapped onto the four-wide bone pose (bone_lanes.hpp); remade after
    /// every new binding or plan.
    bone_lane_map bone_lanes;
    /// Room for the blocks of a fused run this instance leads, nodes [0] and bones [1]
    /// (fused_block.hpp): reserved for the plan's blocks at bind time.
    std::vector<fused_block> fused_blocks[2];
    /// Set by the four-wide bone pass for the instances it blends this frame (decided once per
    /// frame, so its blending loop repeats none of the tests; pose_accumulator.hpp).
    bool quad_pass = false;
    /// How many transform tracks target nodes and bones: a pass over one kind skips the
    /// instances with none (set with the targets at bind time).
    std::uint32_t node_tracks = 0, bone_tracks = 0;
    /// Per transform track, the product of the instance's and its layer's mask weights,
    /// followed by 4 zeros (a 4-wide block may load past the last track); empty when no mask
    /// applies or every weight is 1, so an unmasked instance pays nothing (docs/masks.md).
    std::vector<float> mask_weights;
    /// The root track and this step's motion, used only with root motion on (docs/root_motion.md).
    root_motion_cache root_motion;
    /// The clip's compact form, when it has one, with its context and samples (sized at
    /// bind time; docs/compact_clips.md, "Playing compact clips").
    compact_playback compact;
    /// Sync group membership (controller/sync_groups.hpp): the hash of params.sync_group and
    /// the group's slot in the current update.
    bool sync_member = false;
    name_hash sync_key = 0;
    std::uint32_t sync_slot = 0;

    /// Asks for the lines of this instance's own heap blocks that a frame reads: the block map
    /// of the four-wide bone pass and the key hints its blocks search from (core/prefetch.hpp);
    /// once that pass's map is made, only what it reads: no identity map (bone_lanes.hpp), the
    /// hints up to the last one searched from. A hint only: nothing is read or changed.
    void prefetch_frame_state() const noexcept {
        if (bone_lanes.usable && compact.form == nullptr) {
            if (!bone_lanes.identity) prefetch_elements(bone_lanes.blocks);
            if (bone_lanes.hints_read != 0 && bone_lanes.hints_read <= transform_hints.size())
                prefetch_lines(transform_hints.data(), bone_lanes.hints_read * sizeof(transform_hint));
            return;
        }
        prefetch_elements(bone_lanes.blocks);
        prefetch_elements(transform_hints);
    }

    /// Whether the cached targets match the animation's track lists. An instance added by a
    /// callback during apply, or whose animation gained tracks, is not yet bound: it is
    /// skipped until the next refresh binds it.
    bool is_bound() const noexcept {
        const auto& clip = *params.animation();
        return bound && transform_targets.size() == clip.transform_tracks().size() &&
               variant_targets.size() == clip.variant_tracks().size() &&
               transform_hints.size() == transform_targets.size() && variant_hints.size() == variant_targets.size();
    }
};

}  // namespace anim::detail
// ---- end anim/controller/controller_instance.hpp ----
// ---- begin anim/controller/pose_accumulator.hpp ----
// Pose accumulation, the per-frame side of bindings: every bound instance's samples blended
// into contiguous per-node, per-bone and per-attribute slots in application order, then one
// write per target through the adapter (docs/controller.md, "Applying to the scene"). Which
// slot a track feeds was decided by target_resolver.hpp at bind time.

// ---- begin anim/controller/target_resolver.hpp ----
// Binding resolution: which node, bone or attribute each track name means, decided when an
// instance is bound (names, paths and searches happen here only, never per frame;
// docs/controller.md, "Binding"). The per-frame side is pose_accumulator.hpp.

// ---- begin anim/controller/detail/handle_map.hpp ----
// A map keyed by an adapter's handle type, for bind-time indices (docs/controller.md,
// "Binding"): hashed when std::hash knows the handle (pointers, integers), otherwise a
// linear list, since the adapter concept only asks handles to be regular.

#include <cstddef>
#include <concepts>
#include <functional>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace anim::detail {

template <class Handle>
concept hashable_handle = requires(const Handle& h) {
    { std::hash<Handle>{}(h) } -> std::convertible_to<std::size_t>;
};

template <class Handle, class Value>
class handle_map {
public:
    /// The value stored for h, or null.
    const Value* find(const Handle& h) const {
        if constexpr (hashable_handle<Handle>) {
            const auto it = map_.find(h);
            return it == map_.end() ? nullptr : &it->second;
        } else {
            for (const auto& [key, value] : map_)
                if (key == h) return &value;
            return nullptr;
        }
    }
    /// Stores v for h unless h is there already (the first entry wins).
    void emplace(const Handle& h, Value v) {
        if constexpr (hashable_handle<Handle>) {
            map_.emplace(h, std::move(v));
        } else {
            if (!find(h)) map_.emplace_back(h, std::move(v));
        }
    }
    bool empty() const noexcept { return map_.empty(); }
    void clear() noexcept { map_.clear(); }

private:
    std::conditional_t<hashable_handle<Handle>, std::unordered_map<Handle, Value>,
                       std::vector<std::pair<Handle, Value>>>
        map_;
};

}  // namespace anim::detail
// ---- end anim/controller/detail/handle_map.hpp ----

#include <concepts>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace anim::detail {

template <class Adapter>
class target_resolver {
public:
    using node_handle = typename Adapter::node_handle;
    using skeleton_handle = typename Adapter::skeleton_handle;
    using attribute_handle = typename Adapter::attribute_handle;

    /// With node_id (docs/scene_adapter.md) a binding can tell that the node it holds is still
    /// the same live node, and keeps it through renames and re-resolutions.
    static constexpr bool has_node_ids = requires(const Adapter& a, node_handle n) {
        { a.node_id(n) } -> std::convertible_to<std::uint64_t>;
    };
    static constexpr bool has_name_versions = requires(const Adapter& a) {
        { a.name_version() } -> std::convertible_to<std::uint64_t>;
    };

    /// The node a binding resolved to, with its node_id (0 without node_id).
    struct held_node {
        node_handle node{};
        std::uint64_t id = 0;
    };

    /// A resolved attribute: the track name and type it was resolved for, the handle and the
    /// node the path led to.
    struct variant_binding {
        std::string key;
        std::size_t type_index;
        attribute_handle handle;
        held_node target;
    };

    /// Forgets every target (the scene's structure changed); begin() starts over.
    void reset() noexcept {
        nodes_.clear();
        node_ids_.clear();
        bones_.clear();
        bones_in_order_ = true;
        bone_nodes_.clear();
        variants_.clear();
        unresolved_ = false;
        initialised_ = false;
        end_bind();
    }
    /// Records the skeleton and the versions the targets are resolved against; the first
    /// call also records the name of the controller's node (see bind_transform).
    void begin(const Adapter& a, node_handle root) {
        if (initialised_) return;
        skeleton_ = a.skeleton(root);
        version_ = a.structure_version();
        if constexpr (has_name_versions) names_ = a.name_version();
        if (!root_name_known_) {
            root_name_ = std::string(std::string_view(a.name(root)));
            root_name_known_ = true;
        }
        initialised_ = true;
    }
    /// Whether the targets were resolved against the scene's current structure.
    bool current(const Adapter& a) const { return initialised_ && a.structure_version() == version_; }
    /// Whether names changed since the last resolution while some name had not resolved (it
    /// may now). Resolved bindings hold their nodes, so a rename alone never needs them again.
    bool retry_names(const Adapter& a) {
        if constexpr (has_name_versions) {
            if (!initialised_ || a.name_version() == names_) return false;
            names_ = a.name_version();
            return unresolved_;
        } else {
            (void)a;
            return false;
        }
    }
    /// Frees the indices built while binding; they are only valid within one refresh.
    void end_bind() noexcept {
        search_indices_.clear();
        bone_names_.clear();
        bone_of_node_.clear();
        bone_index_built_ = false;
        node_slots_.clear();
        bone_slots_.clear();
        variant_slots_.clear();
    }

    const std::vector<node_handle>& nodes() const noexcept { return nodes_; }
    const std::vector<std::size_t>& bones() const noexcept { return bones_; }
    /// Whether bones()[i] == i for every slot i (the tracks drive the skeleton's bones from the
    /// first, in order): the per-frame writes then skip the index list and its cache lines.
    bool bones_in_order() const noexcept { return bones_in_order_; }
    const std::vector<variant_binding>& variants() const noexcept { return variants_; }
    skeleton_handle skeleton() const noexcept { return skeleton_; }

    const std::vector<status>& errors() const noexcept { return errors_; }
    /// Reports a problem once per key (a track or start bone name).
    void report(std::string key, status s) {
        unresolved_ = true;
        if (!reported_.emplace(std::move(key), true).second) return;
        errors_.push_back(std::move(s));
    }
    /// Reports a problem every time (callers keep their own once-only flag).
    void add_error(status s) { errors_.push_back(std::move(s)); }

    /// The node target `t` resolved to, to carry it over a re-resolution.
    held_node held_of(target_handle t) const {
        switch (t.kind) {
        case target_kind::node: return {nodes_[t.index], has_node_ids ? node_ids_[t.index] : 0};
        case target_kind::bone: return bone_nodes_[t.index];
        case target_kind::variant: return variants_[t.index].target;
        case target_kind::none: break;
        }
        return {};
    }
    /// Whether `h` is still the live node it was when resolved (never without node_id).
    bool alive(const Adapter& a, const held_node& h) const {
        if constexpr (has_node_ids)
            return h.id != 0 && h.node != node_handle{} && static_cast<std::uint64_t>(a.node_id(h.node)) == h.id;
        else {
            (void)a;
            (void)h;
            return false;
        }
    }

    /// The start bone's node: a bone of the skeleton, else the controller's node or a node
    /// below it; a null handle if none has that name.
    node_handle find_start(const Adapter& a, node_handle root, const std::string& name) {
        if (const std::size_t bone = find_bone(a, name); bone != npos) return a.bone_node(skeleton_, bone);
        if (is_root_name(a, root, name)) return root;
        return search(a, root).first_named(name);
    }

    /// Empty name: the controller's node. A track named like the start bone: the start bone.
    /// Without a start bone, a track named like the controller's node (now, or when it was
    /// first bound): that node (imported clips name their root track after the file's root,
    /// docs/scene_adapter.md). Otherwise a skeleton bone of that name (inside the start
    /// bone's sub-tree, if any) wins; else the first descendant of that name, depth-first
    /// pre-order. Each name costs O(1) after one pass over the sub-tree per refresh.
    target_handle bind_transform(const Adapter& a, node_handle root, node_handle search_root,
                                 const std::string& start_bone, const std::string& name) {
        if (name.empty()) return node_target_for(a, root);
        if (!start_bone.empty() && name == start_bone) return node_target_for(a, search_root);
        if (start_bone.empty() && is_root_name(a, root, name)) return node_target_for(a, root);
        if (const std::size_t bone = find_bone(a, name); bone != npos) {
            if (start_bone.empty() || search(a, search_root).contains(a.bone_node(skeleton_, bone)))
                return bone_target_for(a, bone);
        }
        if (const node_handle n = search(a, search_root).first_named(name); n != node_handle{})
            return node_target_for(a, n);
        report(detail::join_text({"transform track '", name, "'"}),
               {errc::unresolved_binding,
                detail::join_text({"transform track '", name, "': no node or bone of that name under '",
                                   std::string_view(a.name(search_root)), "'"})});
        return {};
    }

    /// The node `n` as a target: its bone if it is a bone of the skeleton, else a plain node.
    target_handle node_target_for(const Adapter& a, node_handle n) {
        if (const std::size_t bone = bone_of_node(a, n); bone != npos) return bone_target_for(a, bone);
        if (node_slots_.empty())
            for (std::size_t i = 0; i < nodes_.size(); ++i)
                node_slots_.emplace(nodes_[i], static_cast<std::uint32_t>(i));
        if (const std::uint32_t* slot = node_slots_.find(n)) return {target_kind::node, *slot};
        nodes_.push_back(n);
        if constexpr (has_node_ids) node_ids_.push_back(static_cast<std::uint64_t>(a.node_id(n)));
        node_slots_.emplace(n, static_cast<std::uint32_t>(nodes_.size() - 1));
        return {target_kind::node, static_cast<std::uint32_t>(nodes_.size() - 1)};
    }

    /// Resolves a variant track; `held` (if still alive) is the node its path led to before,
    /// which the path then need not find by name again.
    target_handle bind_variant(Adapter& a, node_handle root, const std::string& name, std::size_t type_index,
                               const held_node& held = {}) {
        if (variant_slots_.empty())
            for (std::size_t i = 0; i < variants_.size(); ++i)
                variant_slots_.emplace(std::pair{variants_[i].key, variants_[i].type_index},
                                       static_cast<std::uint32_t>(i));
        if (const auto it = variant_slots_.find(std::pair{name, type_index}); it != variant_slots_.end())
            return {target_kind::variant, it->second};
        const std::string who = detail::join_text({"variant track '", name, "'"});
        auto path = parse_attribute_path(name);
        if (!path) {
            report(who, path.error());
            return {};
        }
        node_handle n = root;
        if (alive(a, held)) {
            n = held.node;
        } else {
            for (std::string_view part : path->nodes) {
                n = find_child(a, n, part);
                if (n == node_handle{}) {
                    report(who, {errc::unresolved_binding, detail::join_text({who, ": node '", part, "' not found"})});
                    return {};
                }
            }
        }
        auto handle = a.resolve_attribute(n, *path, type_index);
        if (!handle) {
            report(who, {handle.error().code(), detail::join_text({who, ": ", handle.error().message()})});
            return {};
        }
        variants_.push_back({name, type_index, *handle, hold(a, n)});
        const auto slot = static_cast<std::uint32_t>(variants_.size() - 1);
        variant_slots_.emplace(std::pair{name, type_index}, slot);
        return {target_kind::variant, slot};
    }

    /// Multiplies `weights[j]` by the weight `mask` gives the node of `targets[j]` (bind time
    /// only). Entry names are found as the start bone is; an entry whose name is not found is
    /// reported once and ignored. Entries apply in order, each overriding the earlier ones on
    /// the nodes it covers (docs/masks.md, "Rules").
    void apply_mask(const Adapter& a, node_handle root, const bone_mask& mask, std::span<const target_handle> targets,
                    std::span<float> weights, const std::string& owner) {
        std::vector<node_handle> target_nodes(targets.size());
        for (std::size_t j = 0; j < targets.size(); ++j)
            if (targets[j].kind != target_kind::none) target_nodes[j] = held_of(targets[j]).node;
        std::vector<float> masked(targets.size(), mask.default_weight());
        for (const bone_mask::entry& e : mask.entries()) {
            const node_handle n = find_start(a, root, e.bone);
            if (n == node_handle{}) {
                report(
                    detail::join_text({owner, ": mask bone '", e.bone, "'"}),
                    {errc::unresolved_binding, detail::join_text({owner, ": mask bone '", e.bone,
                                                                  "' not found; that entry of the mask is ignored"})});
                continue;
            }
            if (!e.subtree) {
                for (std::size_t j = 0; j < targets.size(); ++j)
                    if (target_nodes[j] == n) masked[j] = e.weight;
                continue;
            }
            const search_index& below = search(a, n);  // no other search() while it is used
            for (std::size_t j = 0; j < targets.size(); ++j)
                if (target_nodes[j] != node_handle{} && below.contains(target_nodes[j])) masked[j] = e.weight;
        }
        for (std::size_t j = 0; j < targets.size(); ++j) weights[j] *= masked[j];
    }

private:
    /// The first node of each name below one search root (depth-first, pre-order, children
    /// in order: the first one met wins) and the set of those nodes, built in one iterative
    /// pass, so binding n tracks costs O(sub-tree + n), whatever the depth.
    struct search_index {
        node_handle root{};
        std::unordered_map<std::string, node_handle> first;
        handle_map<node_handle, bool> members;

        node_handle first_named(const std::string& name) const {
            const auto it = first.find(name);
            return it == first.end() ? node_handle{} : it->second;
        }
        bool contains(node_handle n) const { return n == root || members.find(n) != nullptr; }
    };

    const search_index& search(const Adapter& a, node_handle root) {
        for (const search_index& s : search_indices_)
            if (s.root == root) return s;
        search_index& s = search_indices_.emplace_back();
        s.root = root;
        std::vector<node_handle> stack;
        const auto push_children = [&](node_handle n) {
            for (std::size_t i = a.child_count(n); i-- > 0;) stack.push_back(a.child(n, i));
        };
        push_children(root);
        while (!stack.empty()) {
            const node_handle n = stack.back();
            stack.pop_back();
            s.first.emplace(std::string(std::string_view(a.name(n))), n);
            s.members.emplace(n, true);
            push_children(n);
        }
        return s;
    }

    static node_handle find_child(const Adapter& a, node_handle parent, std::string_view name) {
        const std::size_t count = a.child_count(parent);
        for (std::size_t i = 0; i < count; ++i)
            if (const node_handle child = a.child(parent, i); std::string_view(a.name(child)) == name) return child;
        return {};
    }

    bool is_root_name(const Adapter& a, node_handle root, const std::string& name) const {
        return std::string_view(a.name(root)) == name || (root_name_known_ && name == root_name_);
    }

    held_node hold(const Adapter& a, node_handle n) const {
        if constexpr (has_node_ids)
            return {n, static_cast<std::uint64_t>(a.node_id(n))};
        else {
            (void)a;
            return {n, 0};
        }
    }

    void build_bone_index(const Adapter& a) {
        if (bone_index_built_) return;
        bone_index_built_ = true;
        if (skeleton_ == skeleton_handle{}) return;
        const std::size_t count = a.bone_count(skeleton_);
        for (std::size_t i = 0; i < count; ++i) {
            const node_handle n = a.bone_node(skeleton_, i);
            bone_names_.emplace(std::string(std::string_view(a.name(n))), i);  // the first bone wins
            bone_of_node_.emplace(n, i);
        }
    }

    std::size_t find_bone(const Adapter& a, const std::string& name) {
        build_bone_index(a);
        const auto it = bone_names_.find(name);
        return it == bone_names_.end() ? npos : it->second;
    }

    std::size_t bone_of_node(const Adapter& a, node_handle n) {
        build_bone_index(a);
        const std::size_t* bone = bone_of_node_.find(n);
        return bone ? *bone : npos;
    }

    target_handle bone_target_for(const Adapter& a, std::size_t bone) {
        if (bone_slots_.empty()) {
            bone_slots_.assign(a.bone_count(skeleton_), npos32);
            for (std::size_t i = 0; i < bones_.size(); ++i) bone_slots_[bones_[i]] = static_cast<std::uint32_t>(i);
        }
        if (bone_slots_[bone] != npos32) return {target_kind::bone, bone_slots_[bone]};
        bones_in_order_ = bones_in_order_ && bone == bones_.size();
        bones_.push_back(bone);
        bone_nodes_.push_back(hold(a, a.bone_node(skeleton_, bone)));
        bone_slots_[bone] = static_cast<std::uint32_t>(bones_.size() - 1);
        return {target_kind::bone, bone_slots_[bone]};
    }

    static constexpr std::uint32_t npos32 = ~std::uint32_t{0};

    std::vector<node_handle> nodes_;
    std::vector<std::uint64_t> node_ids_;  ///< parallel to nodes_ when the adapter has node_id
    std::vector<std::size_t> bones_;
    bool bones_in_order_ = true;         ///< bones_[i] == i for every i
    std::vector<held_node> bone_nodes_;  ///< parallel to bones_
    std::vector<variant_binding> variants_;
    skeleton_handle skeleton_{};
    std::uint64_t version_ = 0;
    std::uint64_t names_ = 0;
    bool initialised_ = false;
    bool unresolved_ = false;  ///< some name did not resolve since the last reset
    bool root_name_known_ = false;
    std::string root_name_;
    std::unordered_map<std::string, bool> reported_;  ///< a set (<unordered_set> is not worth its parse)
    std::vector<status> errors_;

    // Bind-time indices (end_bind frees them): built on first use within one refresh.
    std::vector<search_index> search_indices_;
    std::unordered_map<std::string, std::size_t> bone_names_;
    handle_map<node_handle, std::size_t> bone_of_node_;
    bool bone_index_built_ = false;
    handle_map<node_handle, std::uint32_t> node_slots_;
    std::vector<std::uint32_t> bone_slots_;
    std::map<std::pair<std::string, std::size_t>, std::uint32_t> variant_slots_;
};

}  // namespace anim::detail
// ---- end anim/controller/target_resolver.hpp ----

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace anim::detail {

template <class Adapter>
class pose_accumulator {
public:
    using resolver_type = target_resolver<Adapter>;
    using value_type = typename Adapter::value_types::variant;

    /// Gives every resolved target a slot (bind time only; existing slots keep their state).
    void match(const resolver_type& r) {
        node_pose_.resize(r.nodes().size());
        bone_pose_.resize(r.bones().size());
        variant_values_.resize(r.variants().size());
#if ANIM_FAST_SLERP_SSE
        fused_pairs_[0].clear();  // targets may have changed
        fused_pairs_[1].clear();
        forget_fused_layouts();
#endif
    }
    void clear() noexcept {
        node_pose_.clear();
        bone_pose_.clear();
        variant_values_.clear();
#if ANIM_FAST_SLERP_SSE
        fused_pairs_[0].clear();
        fused_pairs_[1].clear();
        forget_fused_layouts();
#endif
    }

    /// The one blending loop of nodes and bones: every bound instance's transform tracks
    /// whose target is of `kind`, in application order (`order`: positions in `instances`).
    template <class Blending, class Instances, class Order>
    void blend_transforms(target_kind kind, Instances& instances, const Order& order) {
        auto& slots = kind == target_kind::bone ? bone_pose_ : node_pose_;
        for (auto& t : slots) {
            t.written = channel::none;
            t.checked = false;
        }
        for (std::size_t at = 0; at < order.size(); ++at) {
            auto& inst = instances[order[at]];
#if ANIM_FAST_SLERP_SSE
            if constexpr (std::is_same_v<Blending, default_blending>) {
                // Consecutive instances whose blocks feed the same slots: one pass over the
                // blocks for all of them (docs/controller.md, "Applying to the scene").
                const std::size_t run = fused_run(kind, instances, order, at);
                if (run > 1) {
                    // A run that ends the order is the last writer of its slots this pass.
                    blend_fused(slots, kind, instances, order, at, run,
                                fused_layout_of(kind, instances, order, at, run), at + run == order.size());
                    at += run - 1;
                    continue;
                }
            }
#endif
            if ((kind == target_kind::bone ? inst.bone_tracks : inst.node_tracks) == 0) continue;  // cheapest first
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !inst.is_bound()) continue;
            const auto& clip = *inst.params.animation();
            const sample_pass pass{inst.params.get_time(), clip.length(), inst.params.looped,
                                   inst.params.blend_mode == blend_mode::additive, w};
            const target_handle* target = inst.transform_targets.data();
            if (const compact_animation* form = compact_of(inst)) {
                // The compact form's samples, blended as the float ones (docs/compact_clips.md,
                // "Playing compact clips"); a mask weight of 0 leaves the target as it was.
                if (!sample_compact(inst, *form, pass.time, pass.looped)) continue;
                const transform* sample = inst.compact.pose.data();
                const float* mask = inst.mask_weights.empty() ? nullptr : inst.mask_weights.data();
                for (const auto& track : clip.transform_tracks()) {
                    const float m = mask ? *mask++ : 1.0f;
                    if (target->kind == kind && m > 0.0f)
                        blend_sample<Blending>(slots[target->index], track, track.keyed_channels(), *sample,
                                               mask ? masked(pass, m) : pass);
                    ++target;
                    ++sample;
                }
                continue;
            }
            transform_hint* hint = inst.transform_hints.data();
            // The plan's blocks step over several tracks at once: it must match the tracks
            // as well as the targets in number.
            if (!pass.additive && inst.plan && inst.plan->tracks.size() == inst.transform_targets.size() &&
                inst.plan->tracks.size() == clip.transform_tracks().size()) {
                const auto& tracks = clip.transform_tracks();
                const transform_plan& plan = *inst.plan;
                // One load instead of a revision check per track: while no track in the
                // program changed since every track was found current, none of these did.
                const std::uint64_t latest = track_revision::latest();
                if (inst.plan_checked != latest && plan.current(tracks)) inst.plan_checked = latest;
                if (inst.plan_checked == latest) {
                    // Masked or not, one loop: the mask is a run-time test per block and per
                    // track, not a second instantiation (docs/masks.md, "Cost").
                    const float* mask = inst.mask_weights.empty() ? nullptr : inst.mask_weights.data();
                    blend_planned<Blending>(slots, kind, plan, target, hint, pass, mask);
                    continue;
                }
                // A track of this animation changed since the plan was made: only this frame,
                // every track samples itself below (the same bits as through the plan) and
                // the next refresh fetches a new plan. No plan-checking copy of the loops is
                // compiled (docs/resource.md, "Revisions and the sampling plan").
                inst.plan_stale = true;
            }
            segment_memo memo;
            if (!inst.mask_weights.empty()) {
                // Weight 0 skips the track, so its targets keep their value to the bit.
                const float* mask = inst.mask_weights.data();
                for (const auto& track : clip.transform_tracks()) {
                    if (target->kind == kind && *mask > 0.0f)
                        blend_transform<Blending>(slots[target->index], track, *hint, masked(pass, *mask), memo);
                    ++target;
                    ++hint;
                    ++mask;
                }
                continue;
            }
            for (const auto& track : clip.transform_tracks()) {
                if (target->kind == kind) blend_transform<Blending>(slots[target->index], track, *hint, pass, memo);
                ++target;
                ++hint;
            }
        }
    }

#if ANIM_FAST_SLERP_SSE
    /// The bone pass of blend_transforms with the pose kept four-wide (bone_lanes.hpp): taken
    /// when every instance that drives bones is unmasked, not additive, on a plan found
    /// current, and its blocks feed the bones in lane order; otherwise false, nothing done.
    template <class Instances, class Order>
    bool blend_bone_quads(bone_quad* quad, std::size_t quad_count, Instances& instances, const Order& order) {
        const std::uint64_t latest = track_revision::latest();
        bool any = false;
        // Which instances blend is decided here, once per instance and frame; the blending
        // loop below reads only the flag (docs/benchmarks.md, "Crowd (2026-12-20, second pass)").
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            inst.quad_pass = false;
            if (inst.bone_tracks == 0) continue;  // before is_bound, the costlier test
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !inst.is_bound()) continue;
            const compact_animation* form = compact_of(inst);
            const auto& tracks = inst.params.animation()->transform_tracks();
            if (inst.params.blend_mode == blend_mode::additive || !inst.mask_weights.empty() || !inst.plan ||
                inst.plan->tracks.size() != inst.transform_targets.size() || inst.plan->tracks.size() != tracks.size())
                return false;
            if (inst.plan_checked != latest && inst.plan->current(tracks)) inst.plan_checked = latest;
            if (inst.plan_checked != latest) return false;
            if (!inst.bone_lanes.made) inst.bone_lanes.make(*inst.plan, inst.transform_targets.data());
            if (!inst.bone_lanes.usable) return false;
            // A compact form is decoded into lanes of the same blocks (compact_sampling.hpp).
            if (form && !prepare_compact_lanes(inst.compact, *form, inst.plan)) return false;
            inst.quad_pass = true;
            any = true;
        }
        if (!any) return false;
        for (std::size_t q = 0; q < quad_count; ++q)
            _mm_store_si128(reinterpret_cast<__m128i*>(quad[q].written), _mm_setzero_si128());
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            if (!inst.quad_pass) continue;
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            const auto& clip = *inst.params.animation();
            const transform_plan& plan = *inst.plan;
            const float time = inst.params.get_time(), length = clip.length();
            const bool looped = inst.params.looped;
            const __m128 weight = _mm_set1_ps(w);
            transform_hint* hint = inst.transform_hints.data();
            const block_lanes* map = inst.bone_lanes.blocks.data();
            if (const compact_animation* form = compact_of(inst)) {
                compact_playback& c = inst.compact;
                if (!c.sampler->sample_lanes(*form, c.lanes_context, plan.blocks.data(), c.lanes.data(), c.lanes.size(),
                                             time, looped))
                    continue;  // as the track-by-track pass skips a refused sample
                for (std::size_t k = 0; k < plan.blocks.size(); ++k) {
                    if (map[k].lanes == 0) continue;
                    __m128 sample[10];
                    sample_compact_rows(c.lanes[k], sample);
                    blend_into_quad(quad[map[k].quad], plan.blocks[k], sample, weight, map[k].lanes);
                }
                continue;
            }
            std::uint32_t group = 0xFFFFFFFFu;
            key_segment seg;
            // An identity map is read from the shared table: the instance's stays out of the
            // cache (bone_lanes.hpp).
            if (inst.bone_lanes.identity) map = identity_lanes.blocks;
            for (std::size_t k = 0; k < plan.blocks.size(); ++k) {
                if (map[k].lanes == 0) continue;
                const soa_block& b = plan.blocks[k];
                if (b.times_group != group) {
                    // As in blend_block: the block's first track searches and keeps its hint.
                    seg = find_segment(std::span<const float>(plan.block_times.data() + b.times, b.key_count), time,
                                       length, looped, hint[b.first_track].position);
                    group = b.times_group;
                }
                __m128 sample[10];
                sample_block_rows(plan, b, seg, sample);
                blend_into_quad(quad[map[k].quad], b, sample, weight, map[k].lanes);
            }
        }
        return true;
    }

    /// write_bones after a four-wide bone pass: one transpose per quad, with write_poses'
    /// usual case (all channels written and finite, the rotation's squared length in the safe
    /// range) checked and renormalised for four bones at once; such a bone goes straight to
    /// the adapter, without a copy in its slot. The other written bones take their slot and
    /// write_slot's checks, as in write_poses; bones are written in index order either way.
    void write_bone_quads(Adapter& a, resolver_type& r, const bone_quad* quads) {
        const auto skeleton = r.skeleton();
        // Read once: the pose writes cannot change them, but the compiler cannot tell.
        const auto* const index = r.bones().data();
        // Slots in bone order (a clip of the whole skeleton): the list is not read, so its
        // lines stay out of the cache.
        const bool in_order = r.bones_in_order();
        const auto bone_of = [index, in_order](std::size_t i) { return in_order ? i : index[i]; };
        const auto name = [&](std::size_t i) { return "bone " + std::to_string(bone_of(i)); };
        const auto read = [&](std::size_t i) { return transform(a.bone_pose(skeleton, bone_of(i))); };
        const auto write = [&a, skeleton, bone_of](std::size_t i, const transform& v) {
            a.set_bone_pose(skeleton, bone_of(i), v);
        };
        const std::size_t bones = bone_pose_.size();
        for (std::size_t q = 0; 4 * q < bones; ++q) {
            const bone_quad& quad = quads[q];
            transform4 v = {{row_of(quad, 0), row_of(quad, 1), row_of(quad, 2)},
                            {{row_of(quad, 3), row_of(quad, 4), row_of(quad, 5), row_of(quad, 6)}},
                            {row_of(quad, 7), row_of(quad, 8), row_of(quad, 9)}};
            const int ok = normalise_checked(v, quad);
            transform out[4];
            float* const f[4] = {reinterpret_cast<float*>(&out[0]), reinterpret_cast<float*>(&out[1]),
                                 reinterpret_cast<float*>(&out[2]), reinterpret_cast<float*>(&out[3])};
            scatter(v, f);
            const std::size_t lanes = std::min<std::size_t>(4, bones - 4 * q);
            for (std::size_t l = 0; l < lanes; ++l) {
                const std::size_t bone = 4 * q + l;
                if ((ok >> l) & 1) {
                    write(bone, out[l]);
                } else if (quad.written[l] != 0) {
                    pose_slot& t = bone_pose_[bone];
                    t.value = out[l];
                    t.written = static_cast<channel>(quad.written[l]);
                    t.checked = false;
                    write_slot(t, bone, r, name, read, write);
                }
            }
        }
    }

    ANIM_INLINE static __m128 row_of(const bone_quad& q, int r) noexcept { return _mm_load_ps(q.rows[r].lane); }

    /// sanitise's usual case on four lanes: the lanes with every channel written, all ten
    /// floats finite (x - x == 0) and the rotation's squared length in (1e-6, 1e6) get their
    /// rotation scaled by 1 / sqrt of it, computed in normalise's order (x x + w w) + (z z +
    /// y y), so each lane is what normalise gives to the bit. Returns those lanes' bits; the
    /// others are left as they are for write_poses to check one by one.
    /// (`Lanes` is transform4, declared further down.)
    template <class Lanes>
    ANIM_INLINE static int normalise_checked(Lanes& v, const bone_quad& q) noexcept {
        const __m128i all = _mm_set1_epi32(static_cast<int>(channel::all));
        __m128 ok = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(q.written)), all));
        const __m128 zero = _mm_setzero_ps();
        const auto finite = [zero](__m128 x) { return _mm_cmpeq_ps(_mm_sub_ps(x, x), zero); };
        ok = _mm_and_ps(ok, _mm_and_ps(_mm_and_ps(finite(v.position.x), finite(v.position.y)), finite(v.position.z)));
        ok = _mm_and_ps(ok, _mm_and_ps(_mm_and_ps(finite(v.scale.x), finite(v.scale.y)), finite(v.scale.z)));
        const quat4& r = v.rotation;
        ok = _mm_and_ps(
            ok, _mm_and_ps(_mm_and_ps(finite(r.c[0]), finite(r.c[1])), _mm_and_ps(finite(r.c[2]), finite(r.c[3]))));
        return renormalise_lanes(v.rotation, ok);
    }

    /// The rotations of the lanes in `ok` whose squared length, summed in sanitise's order
    /// (c0 c0 + c3 c3) + (c2 c2 + c1 c1), lies in (1e-6, 1e6), scaled by 1 / sqrt of it;
    /// returns those lanes' bits (the others are left as they are).
    ANIM_INLINE static int renormalise_lanes(quat4& r, __m128 ok) noexcept {
        const __m128 length2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(r.c[0], r.c[0]), _mm_mul_ps(r.c[3], r.c[3])),
                                          _mm_add_ps(_mm_mul_ps(r.c[2], r.c[2]), _mm_mul_ps(r.c[1], r.c[1])));
        ok = _mm_and_ps(
            ok, _mm_and_ps(_mm_cmpgt_ps(length2, _mm_set1_ps(1e-6f)), _mm_cmplt_ps(length2, _mm_set1_ps(1e6f))));
        const int bits = _mm_movemask_ps(ok);
        if (bits == 0) return 0;
        const __m128 scale = _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(length2));
        for (int c = 0; c < 4; ++c) r.c[c] = select(ok, _mm_mul_ps(r.c[c], scale), r.c[c]);
        return bits;
    }
#endif

    /// Every bound instance's variant tracks, in application order.
    template <class Blending, class Instances, class Order>
    void blend_variants(Instances& instances, const Order& order) {
        for (auto& t : variant_values_) t.written = false;
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            if (inst.params.animation()->variant_tracks().empty()) continue;  // before the costlier tests
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !inst.is_bound()) continue;
            std::size_t j = 0;
            for (const auto& track : inst.params.animation()->variant_tracks()) {
                const target_handle target = inst.variant_targets[j];
                if (target.kind == target_kind::variant)
                    blend_variant<Blending>(variant_values_[target.index], track, inst.variant_hints[j], inst.params,
                                            w);
                ++j;
            }
        }
    }

    void write_nodes(Adapter& a, resolver_type& r) {
        write_poses(
            node_pose_, r, [&](std::size_t i) { return "node '" + std::string(a.name(r.nodes()[i])) + "'"; },
            [&](std::size_t i) { return transform(a.local_transform(r.nodes()[i])); },
            [&](std::size_t i, const transform& v) { a.set_local_transform(r.nodes()[i], v); });
    }
    void write_bones(Adapter& a, resolver_type& r) {
        const auto skeleton = r.skeleton();
        write_poses(
            bone_pose_, r, [&](std::size_t i) { return "bone " + std::to_string(r.bones()[i]); },
            [&](std::size_t i) { return transform(a.bone_pose(skeleton, r.bones()[i])); },
            [&](std::size_t i, const transform& v) { a.set_bone_pose(skeleton, r.bones()[i], v); });
    }

    /// The bone step: blend_transforms for bones, then write_bones; with the default blend
    /// policy on SSE2, the four-wide pass when every instance qualifies (blend_bone_quads).
    template <class Blending, class Instances, class Order>
    void apply_bones(Adapter& a, resolver_type& r, Instances& instances, const Order& order) {
#if ANIM_FAST_SLERP_SSE
        if constexpr (std::is_same_v<Blending, default_blending>) {
            const std::size_t quad_count = (bone_pose_.size() + 3) / 4;
            if (quad_count <= stack_bone_quads) {
                bone_quad quads[stack_bone_quads];  // not initialised: blend_bone_quads clears what it uses
                if (blend_bone_quads(quads, quad_count, instances, order)) return write_bone_quads(a, r, quads);
            } else {
                std::vector<bone_quad>& quads = bone_quad_scratch();
                if (quads.size() < quad_count) quads.resize(quad_count);
                if (blend_bone_quads(quads.data(), quad_count, instances, order))
                    return write_bone_quads(a, r, quads.data());
            }
        }
#endif
        blend_transforms<Blending>(target_kind::bone, instances, order);
        write_bones(a, r);
    }
    void write_variants(Adapter& a, resolver_type& r) {
        for (std::size_t i = 0; i < variant_values_.size(); ++i) {
            auto& t = variant_values_[i];
            if (!t.written) continue;
            if (sanitise(t))
                a.write_attribute(r.variants()[i].handle, t.value);
            else if (!t.reported)
                report_non_finite(r, t.reported, "variant track '" + r.variants()[i].key + "'");
        }
    }

private:
    /// One target's pose being accumulated this pass: the blended value and which channels
    /// some track wrote (only those reach the scene).
    struct pose_slot {
        transform value;
        channel written = channel::none;
        bool reported = false;  ///< a non-finite result was reported already
        /// Every channel written, finite and the rotation renormalised already (the four-wide
        /// bone pass checks four at once): write_poses need not check again.
        bool checked = false;
    };
    using variant_slot = detail::variant_slot<value_type>;

    /// Writes every slot some track wrote, once. The current transform is read back only
    /// when a channel is missing (an adapter may pay a matrix decomposition for it).
    template <class Name, class Read, class Write>
    ANIM_INLINE static void write_poses(std::vector<pose_slot>& slots, resolver_type& r, const Name& name,
                                        const Read& read, const Write& write) {
        for (std::size_t i = 0; i < slots.size(); ++i) {
            auto& t = slots[i];
            if (t.written == channel::none) continue;
            write_slot(t, i, r, name, read, write);
        }
    }
    /// One written slot of write_poses: the final guard, then the write.
    template <class Name, class Read, class Write>
    ANIM_INLINE static void write_slot(pose_slot& t, std::size_t i, resolver_type& r, const Name& name,
                                       const Read& read, const Write& write) {
        if (!t.checked && !sanitise(t.value, t.written) && !t.reported) report_non_finite(r, t.reported, name(i));
        if (t.written == channel::all) {
            write(i, t.value);
        } else if (t.written == (channel::position | channel::rotation)) {
            // Tracks without scale keys, the usual partial case: only the scale is read back.
            t.value.scale = read(i).scale;
            write(i, t.value);
        } else if (t.written != channel::none) {
            // The slot's unwritten channels are never read: they take the current ones.
            keep_unwritten(t.value, read(i), t.written);
            write(i, t.value);
        }
    }

    // --- the final guard: only finite values and unit quaternions reach the scene ------------
    // Huge but finite keys and weights can still overflow while blending (lerp of 3e38 toward
    // -3e38); such a result is not written, and reported once per target
    // (docs/controller.md, "Applying to the scene").

    /// Scales q to unit length; false if it has none (zero or not finite).
    static bool normalise(glm::quat& q) noexcept {
#if ANIM_FAST_SLERP_SSE
        // glm::dot's sum, (w w + x x) + (y y + z z), on SSE2 (float addition commutes, so the
        // result is the same to the bit), then the same scaling.
        const __m128 v = _mm_loadu_ps(reinterpret_cast<const float*>(&q));
        const __m128 squares = _mm_mul_ps(v, v);
        const __m128 pairs = _mm_add_ps(squares, _mm_shuffle_ps(squares, squares, _MM_SHUFFLE(2, 1, 0, 3)));
        const float length2 = _mm_cvtss_f32(_mm_add_ss(pairs, _mm_movehl_ps(pairs, pairs)));
        if (length2 > 1e-6f && length2 < 1e6f) {  // the usual case: no overflow or underflow possible
            _mm_storeu_ps(reinterpret_cast<float*>(&q), _mm_mul_ps(v, _mm_set1_ps(1.0f / std::sqrt(length2))));
            return true;
        }
#else
        const float length2 = glm::dot(q, q);
        if (length2 > 1e-6f && length2 < 1e6f) {  // the usual case: no overflow or underflow possible
            q = q * (1.0f / std::sqrt(length2));
            return true;
        }
#endif
        if (!is_finite(q)) return false;
        const float big = std::max(std::max(std::abs(q.w), std::abs(q.x)), std::max(std::abs(q.y), std::abs(q.z)));
        if (!(big > 0.0f)) return false;
        q = q / big;  // so that the squared length cannot overflow or underflow
        q = q / std::sqrt(glm::dot(q, q));
        return is_finite(q);
    }

    /// is_finite without a branch per component: x - x is 0 for every finite x and NaN for
    /// infinities and NaN, and NaN spreads through the sum.
    static bool finite(const glm::vec3& v) noexcept { return (v.x - v.x) + (v.y - v.y) + (v.z - v.z) == 0.0f; }

    /// Drops the written channels whose value is not finite; false if any was dropped.
    /// Forced inline, as write_poses: it runs once per written target and frame, and g++
    /// stopped inlining both into apply() when blend_transforms shrank (node scenario +5.9 %
    /// instructions).
    ANIM_INLINE static bool sanitise(transform& value, channel& written) noexcept {
#if ANIM_FAST_SLERP_SSE
        // The usual cases, all three channels or position and rotation written and finite, in
        // one test of the floats (x - x is 0 only for finite x); then only the rotation may fail.
        static_assert(sizeof(transform) == 10 * sizeof(float));
        float* f = reinterpret_cast<float*>(&value);
        if (written == (channel::position | channel::rotation)) {  // tracks without scale keys
            const __m128 a = _mm_loadu_ps(f), b = _mm_loadu_ps(f + 3), zero = _mm_setzero_ps();
            if (_mm_movemask_ps(
                    _mm_and_ps(_mm_cmpeq_ps(_mm_sub_ps(a, a), zero), _mm_cmpeq_ps(_mm_sub_ps(b, b), zero))) == 0xF) {
                // normalise's usual case, here so that it needs no call (b holds the rotation).
                const __m128 squares = _mm_mul_ps(b, b);
                const __m128 pairs = _mm_add_ps(squares, _mm_shuffle_ps(squares, squares, _MM_SHUFFLE(2, 1, 0, 3)));
                const float length2 = _mm_cvtss_f32(_mm_add_ss(pairs, _mm_movehl_ps(pairs, pairs)));
                if (length2 > 1e-6f && length2 < 1e6f) {
                    _mm_storeu_ps(f + 3, _mm_mul_ps(b, _mm_set1_ps(1.0f / std::sqrt(length2))));
                    return true;
                }
                if (normalise(value.rotation)) return true;
                written = channel::position;
                return false;
            }
        }
        if (written == channel::all) {
            const __m128 a = _mm_loadu_ps(f), b = _mm_loadu_ps(f + 4), c = _mm_loadu_ps(f + 6);
            const __m128 zero = _mm_setzero_ps();
            const __m128 finite_lanes =
                _mm_and_ps(_mm_and_ps(_mm_cmpeq_ps(_mm_sub_ps(a, a), zero), _mm_cmpeq_ps(_mm_sub_ps(b, b), zero)),
                           _mm_cmpeq_ps(_mm_sub_ps(c, c), zero));
            if (_mm_movemask_ps(finite_lanes) == 0xF) {
                if (normalise(value.rotation)) return true;
                written = channel::position | channel::scale;
                return false;
            }
        }
#endif
        bool ok = true;
        const auto drop = [&](channel c) {
            written = static_cast<channel>(static_cast<std::uint8_t>(written) & ~static_cast<std::uint8_t>(c));
            ok = false;
        };
        if (has_channel(written, channel::position) && !finite(value.position)) drop(channel::position);
        if (has_channel(written, channel::rotation) && !normalise(value.rotation)) drop(channel::rotation);
        if (has_channel(written, channel::scale) && !finite(value.scale)) drop(channel::scale);
        return ok;
    }

    /// Whether a blended variant value may be written; quaternions are renormalised. The
    /// finite check is the one of the slot's type, set by the track that wrote it.
    static bool sanitise(variant_slot& t) noexcept {
        if constexpr (Adapter::value_types::template contains<glm::quat>)
            if (auto* q = std::get_if<glm::quat>(&t.value)) return normalise(*q);
        return t.finite(t.value);
    }

    static void report_non_finite(resolver_type& r, bool& reported, std::string what) {
        reported = true;
        r.add_error({errc::non_finite, what + ": the blended value is not finite; it is not written "
                                              "(reported once)"});
    }

    static void keep_unwritten(transform& value, const transform& current, channel written) noexcept {
        if (!has_channel(written, channel::position)) value.position = current.position;
        if (!has_channel(written, channel::rotation)) value.rotation = current.rotation;
        if (!has_channel(written, channel::scale)) value.scale = current.scale;
    }

    /// What every track of one instance is sampled with in one pass.
    struct sample_pass {
        float time, length;
        bool looped, additive;
        float weight;  ///< the instance weight, in (0, 1]
    };
    /// `pass` for one track whose mask weight is `m` (in (0, 1]; 1 leaves the weight exact).
    ANIM_INLINE static sample_pass masked(const sample_pass& pass, float m) noexcept {
        sample_pass out = pass;
        out.weight = pass.weight * m;
        return out;
    }

    template <class Blending>
    ANIM_INLINE static void blend_transform(pose_slot& acc, const transform_track& track, transform_hint& hint,
                                            const sample_pass& pass, segment_memo& memo) {
        const channel mask = track.keyed_channels();  // an unkeyed channel must not blend
        if (mask == channel::none) return;            // contributes nothing, not even as a first writer
        transform sample;
        track.sample(pass.time, pass.length, pass.looped, hint, sample, mask, memo);
        blend_sample<Blending>(acc, track, mask, sample, pass);
    }

    /// The blending half of blend_transform, shared with the samples of a compact form:
    /// `sample` holds the track's channels `mask` at the pass's time.
    template <class Blending>
    ANIM_INLINE static void blend_sample(pose_slot& acc, const transform_track& track, channel mask,
                                         const transform& sample, const sample_pass& pass) {
        if (mask == channel::none) return;
        const float w = pass.weight;
        // Only channels this track has and whose weight is positive take part.
        const float wp = has_channel(mask, channel::position) ? w * track.weight(channel::position) : 0.0f;
        const float wr = has_channel(mask, channel::rotation) ? w * track.weight(channel::rotation) : 0.0f;
        const float ws = has_channel(mask, channel::scale) ? w * track.weight(channel::scale) : 0.0f;
        channel& written = acc.written;
        if (pass.additive) {
            // Additive needs something written before; the reference is the first key, read
            // now (keys added later count).
            if (wp > 0.0f && has_channel(written, channel::position))
                Blending::add(acc.value.position, sample.position, track.positions().front(), wp, position_tag{});
            if (wr > 0.0f && has_channel(written, channel::rotation))
                Blending::add(acc.value.rotation, sample.rotation, track.rotations().front(), wr, rotation_tag{});
            if (ws > 0.0f && has_channel(written, channel::scale))
                Blending::add(acc.value.scale, sample.scale, track.scales().front(), ws, scale_tag{});
            return;
        }
        const auto lerp = [&written](channel c, auto& value, const auto& sampled, float cw, auto tag) {
            accumulate<Blending>(written, c, value, sampled, cw, tag);
        };
        if (wp > 0.0f) lerp(channel::position, acc.value.position, sample.position, wp, position_tag{});
        if (wr > 0.0f) lerp(channel::rotation, acc.value.rotation, sample.rotation, wr, rotation_tag{});
        if (ws > 0.0f) lerp(channel::scale, acc.value.scale, sample.scale, ws, scale_tag{});
    }

    /// blend_transforms for one non-additive instance through its animation's sampling plan:
    /// direct tracks are sampled here, one key search per run of tracks with equal times, four
    /// tracks at once where the plan has blocks (blend_block); other tracks sample themselves
    /// as in blend_transform. The plan must have been found current (blend_transforms checks
    /// it once per instance), so the tracks are reached through the plan's own pointers
    /// rather than the deque.
    /// `mask` holds one weight per track (docs/masks.md), or is null for an unmasked instance.
    template <class Blending>
    static void blend_planned(std::vector<pose_slot>& slots, target_kind kind, const transform_plan& plan,
                              const target_handle* target, transform_hint* hint, const sample_pass& pass,
                              const float* mask) {
        // Unmasked: weight 1 for every track, read from four ones that do not advance. The
        // weight times 1 is the weight to the bit, so one loop serves both and no second copy
        // is compiled (docs/masks.md, "Cost").
        static constexpr float unmasked[4] = {1.0f, 1.0f, 1.0f, 1.0f};
        const std::size_t mask_step = mask ? 1 : 0;
        if (!mask) mask = unmasked;
        const planned_track* p = plan.tracks.data();
        const planned_track* const end = p + plan.tracks.size();
        planned_cursor cursor;
        while (p != end) {
#if ANIM_FAST_SLERP_SSE
            if (p->block != planned_track::no_block) {
                const soa_block& b = plan.blocks[p->block];
                blend_block<Blending>(slots, kind, plan, b, p, target, hint, pass, cursor, mask);
                p += b.lanes;
                target += b.lanes;
                hint += b.lanes;
                mask += mask_step * b.lanes;
                continue;
            }
#endif
            if (*mask > 0.0f)  // weight 0: the target keeps its value to the bit
                blend_planned_one<Blending>(slots, kind, *p, *target, *hint, masked(pass, *mask), cursor);
            mask += mask_step;
            ++target;
            ++hint;
            ++p;
        }
    }

    /// What blend_planned carries from track to track: the run whose segment `seg` holds
    /// (none yet), the memo of tracks that sample themselves, and a slot that takes the lanes
    /// of a block whose target is of the other kind.
    struct planned_cursor {
        std::uint32_t group = 0xFFFFFFFFu;
        key_segment seg;
        segment_memo memo;
        pose_slot unused;
    };

    /// One track of blend_planned, on its own.
    template <class Blending>
    ANIM_INLINE static void blend_planned_one(std::vector<pose_slot>& slots, target_kind kind, const planned_track& p,
                                              const target_handle& target, transform_hint& hint,
                                              const sample_pass& pass, planned_cursor& cursor) {
        if (target.kind != kind) return;
        pose_slot& acc = slots[target.index];
        if (!p.direct) {
            blend_transform<Blending>(acc, *p.track, hint, pass, cursor.memo);
            return;
        }
        if (p.times_group != cursor.group) {
            // Only the track that searches keeps its hint current: the others are only
            // searched with theirs once they leave the run, and a stale hint costs one
            // search, never a wrong key.
            cursor.seg = find_segment(std::span<const float>(p.times, p.key_count), pass.time, pass.length, pass.looped,
                                      hint.position);
            cursor.group = p.times_group;
        }
        blend_direct<Blending>(acc, p, cursor.seg, pass.weight);
    }

#if ANIM_FAST_SLERP_SSE
    /// Three coordinates of four vectors, one vector per lane.
    struct vec3x4 {
        __m128 x, y, z;
    };
    /// Four transforms, one per lane (a block's samples, or four slots' values).
    struct transform4 {
        vec3x4 position;
        quat4 rotation;
        vec3x4 scale;
    };

    ANIM_INLINE static transform4 load_key(const soa_row* k) noexcept {
        const auto row = [k](int r) { return _mm_load_ps(k[r].lane); };
        return {{row(0), row(1), row(2)}, {{row(3), row(4), row(5), row(6)}}, {row(7), row(8), row(9)}};
    }
    /// a + (b - a) f per coordinate, as glm's vec3 arithmetic computes it.
    ANIM_INLINE static vec3x4 lerp4(const vec3x4& a, const vec3x4& b, __m128 f) noexcept {
        const auto one = [f](__m128 u, __m128 v) { return _mm_add_ps(u, _mm_mul_ps(_mm_sub_ps(v, u), f)); };
        return {one(a.x, b.x), one(a.y, b.y), one(a.z, b.z)};
    }
    /// Per lane: `yes` where `mask` is set, otherwise `no`.
    ANIM_INLINE static __m128 select(__m128 mask, __m128 yes, __m128 no) noexcept {
        return _mm_or_ps(_mm_and_ps(mask, yes), _mm_andnot_ps(mask, no));
    }
    ANIM_INLINE static vec3x4 select(__m128 mask, const vec3x4& yes, const vec3x4& no) noexcept {
        return {select(mask, yes.x, no.x), select(mask, yes.y, no.y), select(mask, yes.z, no.z)};
    }
    ANIM_INLINE static quat4 select(__m128 mask, const quat4& yes, const quat4& no) noexcept {
        return {{select(mask, yes.c[0], no.c[0]), select(mask, yes.c[1], no.c[1]), select(mask, yes.c[2], no.c[2]),
                 select(mask, yes.c[3], no.c[3])}};
    }

    /// The four slots' transforms as lanes: floats 0-3, 4-7 and 6-9 of each, transposed.
    ANIM_INLINE static transform4 gather(float* const (&f)[4]) noexcept {
        __m128 a0 = _mm_loadu_ps(f[0]), a1 = _mm_loadu_ps(f[1]), a2 = _mm_loadu_ps(f[2]), a3 = _mm_loadu_ps(f[3]);
        _MM_TRANSPOSE4_PS(a0, a1, a2, a3);
        __m128 b0 = _mm_loadu_ps(f[0] + 4), b1 = _mm_loadu_ps(f[1] + 4), b2 = _mm_loadu_ps(f[2] + 4),
               b3 = _mm_loadu_ps(f[3] + 4);
        _MM_TRANSPOSE4_PS(b0, b1, b2, b3);
        __m128 c0 = _mm_loadu_ps(f[0] + 6), c1 = _mm_loadu_ps(f[1] + 6), c2 = _mm_loadu_ps(f[2] + 6),
               c3 = _mm_loadu_ps(f[3] + 6);
        _MM_TRANSPOSE4_PS(c0, c1, c2, c3);
        return {{a0, a1, a2}, {{a3, b0, b1, b2}}, {b3, c2, c3}};
    }
    /// gather's inverse, in the same three overlapping pieces (floats 6 and 7 are written
    /// twice, with the same values).
    ANIM_INLINE static void scatter(const transform4& v, float* const (&f)[4]) noexcept {
        __m128 a0 = v.position.x, a1 = v.position.y, a2 = v.position.z, a3 = v.rotation.c[0];
        _MM_TRANSPOSE4_PS(a0, a1, a2, a3);
        __m128 b0 = v.rotation.c[1], b1 = v.rotation.c[2], b2 = v.rotation.c[3], b3 = v.scale.x;
        _MM_TRANSPOSE4_PS(b0, b1, b2, b3);
        __m128 c0 = v.rotation.c[3], c1 = v.scale.x, c2 = v.scale.y, c3 = v.scale.z;
        _MM_TRANSPOSE4_PS(c0, c1, c2, c3);
        _mm_storeu_ps(f[0], a0);
        _mm_storeu_ps(f[1], a1);
        _mm_storeu_ps(f[2], a2);
        _mm_storeu_ps(f[3], a3);
        _mm_storeu_ps(f[0] + 4, b0);
        _mm_storeu_ps(f[1] + 4, b1);
        _mm_storeu_ps(f[2] + 4, b2);
        _mm_storeu_ps(f[3] + 4, b3);
        _mm_storeu_ps(f[0] + 6, c0);
        _mm_storeu_ps(f[1] + 6, c1);
        _mm_storeu_ps(f[2] + 6, c2);
        _mm_storeu_ps(f[3] + 6, c3);
    }

    /// Lane l of a block: its slot when its target is of `kind`.
    /// A lane whose mask weight (`m`) is 0 is left out like one of the other kind.
    ANIM_INLINE static void block_lane(std::uint32_t l, target_kind kind, const target_handle& target,
                                       std::vector<pose_slot>& slots, pose_slot* (&lane_slot)[4], unsigned& active,
                                       float m = 1.0f) noexcept {
        if (target.kind != kind || !(m > 0.0f)) return;
        lane_slot[l] = &slots[target.index];
        active |= 1u << l;
    }

    /// The four tracks of a plan block (soa_block) sampled and blended at once, lane by lane
    /// the same arithmetic as blend_direct and default_blending, so the results are the same
    /// to the bit. Only the default policy blends in lanes: any other gets its own lerp
    /// calls, track by track, with the samples of the lanes. A block with (default policy)
    /// two lanes feeding one slot takes the per-track path instead.
    /// Lane l's weight is the instance weight times `mask[l]` (1 unmasked; docs/masks.md).
    template <class Blending>
    ANIM_INLINE static void blend_block(std::vector<pose_slot>& slots, target_kind kind, const transform_plan& plan,
                                        const soa_block& b, const planned_track* p, const target_handle* target,
                                        transform_hint* hint, const sample_pass& pass, planned_cursor& cursor,
                                        const float* mask) {
        constexpr bool lanes_blend = std::is_same_v<Blending, default_blending>;
        pose_slot* lane_slot[4] = {&cursor.unused, &cursor.unused, &cursor.unused, &cursor.unused};
        unsigned active = 0;
        // Written out, so that the four lanes compile to straight code.
        block_lane(0, kind, target[0], slots, lane_slot, active, mask[0]);
        for (std::uint32_t l = 1; l < 4; ++l)
            if (l < b.lanes) block_lane(l, kind, target[l], slots, lane_slot, active, mask[l]);
        if (active == 0) return;
        bool distinct = true;
        if constexpr (lanes_blend) {
            // Tracks usually come in the order of their targets: then three comparisons do.
            if (active != 0xFu ||
                !(lane_slot[0] < lane_slot[1] && lane_slot[1] < lane_slot[2] && lane_slot[2] < lane_slot[3]))
                for (int l = 0; l < 3; ++l)
                    for (int m = l + 1; m < 4; ++m)
                        distinct = distinct && (lane_slot[l] != lane_slot[m] || lane_slot[l] == &cursor.unused);
        }
        if (!distinct) {
            for (std::uint32_t l = 0; l < b.lanes; ++l) {
                if (mask[l] > 0.0f)
                    blend_planned_one<Blending>(slots, kind, p[l], target[l], hint[l], masked(pass, mask[l]), cursor);
            }
            return;
        }
        if (b.times_group != cursor.group) {
            cursor.seg = find_segment(std::span<const float>(plan.block_times.data() + b.times, b.key_count), pass.time,
                                      pass.length, pass.looped, hint->position);
            cursor.group = b.times_group;
        }
        const key_segment& seg = cursor.seg;

        const soa_row* keys = plan.block_keys.data() + b.keys;
        transform4 sample = load_key(keys + std::size_t{10} * seg.first);
        if (seg.first != seg.second) {
            const transform4 next = load_key(keys + std::size_t{10} * seg.second);
            const __m128 f = _mm_set1_ps(seg.factor);
            sample.position = lerp4(sample.position, next.position, f);
            sample.rotation = fast_slerp4(sample.rotation, next.rotation, f);
            sample.scale = lerp4(sample.scale, next.scale, f);
        }

        if constexpr (lanes_blend) {
            // The 4 padding zeros after a mask's last track keep this load in bounds.
            blend_lanes(lane_slot, active, b, sample, _mm_mul_ps(_mm_set1_ps(pass.weight), _mm_loadu_ps(mask)));
        } else {
            alignas(16) float rows[10][4];
            _mm_store_ps(rows[0], sample.position.x);
            _mm_store_ps(rows[1], sample.position.y);
            _mm_store_ps(rows[2], sample.position.z);
            for (int r = 0; r < 4; ++r) _mm_store_ps(rows[3 + r], sample.rotation.c[r]);
            _mm_store_ps(rows[7], sample.scale.x);
            _mm_store_ps(rows[8], sample.scale.y);
            _mm_store_ps(rows[9], sample.scale.z);
            for (std::uint32_t l = 0; l < b.lanes; ++l) {
                if (!(active & (1u << l))) continue;
                pose_slot& acc = *lane_slot[l];
                const float lw = pass.weight * mask[l];
                const float wp = lw * b.weights[0].lane[l];
                const float wr = lw * b.weights[1].lane[l];
                const float ws = lw * b.weights[2].lane[l];
                if (wp > 0.0f)
                    accumulate<Blending>(acc.written, channel::position, acc.value.position,
                                         glm::vec3(rows[0][l], rows[1][l], rows[2][l]), wp, position_tag{});
                if (wr > 0.0f) {
                    const float c[4] = {rows[3][l], rows[4][l], rows[5][l], rows[6][l]};
                    glm::quat q;
                    std::memcpy(&q, c, sizeof q);
                    accumulate<Blending>(acc.written, channel::rotation, acc.value.rotation, q, wr, rotation_tag{});
                }
                if (ws > 0.0f)
                    accumulate<Blending>(acc.written, channel::scale, acc.value.scale,
                                         glm::vec3(rows[7][l], rows[8][l], rows[9][l]), ws, scale_tag{});
            }
        }
    }

    // --- several instances over one layout of blocks -----------------------------------------
    // Instances that follow each other in the application order, whose plans cut the tracks
    // into the same blocks and whose tracks feed the same slots (the clips of one character),
    // are blended block by block: the four slots of a block are read once, every instance's
    // sample is blended into them in registers in application order, and they are written
    // once. Each slot sees the same operations in the same order as instance by instance, so
    // the results are the same to the bit (docs/controller.md, "Applying to the scene").

    /// At most this many instances are blended together (their state lives on the stack).
    static constexpr std::size_t max_fused = 8;

    /// Whether `inst` may join a fused run: bound, weighted, unmasked, not additive, with a
    /// plan found current (the check the plan path makes, with the same effect).
    template <class Instance>
    static bool fusable(target_kind kind, Instance& inst) noexcept {
        const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
        if (!(w > 0.0f) || !inst.plan || !inst.mask_weights.empty() || inst.params.blend_mode == blend_mode::additive ||
            compact_of(inst))
            return false;
        if ((kind == target_kind::bone ? inst.bone_tracks : inst.node_tracks) == 0 || !inst.is_bound()) return false;
        const auto& tracks = inst.params.animation()->transform_tracks();
        const transform_plan& plan = *inst.plan;
        if (plan.tracks.size() != inst.transform_targets.size() || plan.tracks.size() != tracks.size()) return false;
        const std::uint64_t latest = track_revision::latest();
        if (inst.plan_checked != latest && plan.current(tracks)) inst.plan_checked = latest;
        return inst.plan_checked == latest;
    }

    /// Whether two consecutive instances of the order share one layout: every track of the
    /// first in a block, the same lanes per block and the same targets, and the first's
    /// targets of `kind` rising strictly, so that no two of its tracks feed one slot
    /// (blending block by block would change their order). Cached per position with the
    /// plans it was found for; the plans are held, so their addresses cannot be reused.
    struct fused_pair {
        const target_handle* lead_targets = nullptr;
        const target_handle* next_targets = nullptr;
        std::shared_ptr<const transform_plan> lead_plan, next_plan;
        bool same = false;
    };

    template <class Instance>
    static bool same_layout(target_kind kind, const Instance& lead, const Instance& next) noexcept {
        const transform_plan& lp = *lead.plan;
        const transform_plan& np = *next.plan;
        if (np.blocks.size() != lp.blocks.size() || np.tracks.size() != lp.tracks.size()) return false;
        std::size_t covered = 0;
        for (std::size_t j = 0; j < lp.blocks.size(); ++j) {
            if (np.blocks[j].lanes != lp.blocks[j].lanes) return false;
            covered += lp.blocks[j].lanes;
        }
        if (covered != lp.tracks.size()) return false;
        const target_handle* a = lead.transform_targets.data();
        const target_handle* b = next.transform_targets.data();
        bool any = false;
        std::uint32_t last = 0;
        for (std::size_t t = 0; t < lp.tracks.size(); ++t) {
            if (a[t].kind != b[t].kind || a[t].index != b[t].index) return false;
            if (a[t].kind != kind) continue;
            if (any && a[t].index <= last) return false;
            last = a[t].index;
            any = true;
        }
        return true;
    }

    /// How many instances from order[at] on can be blended together (0 or 1: none).
    template <class Instances, class Order>
    std::size_t fused_run(target_kind kind, Instances& instances, const Order& order, std::size_t at) {
        if (at + 1 >= order.size()) return 0;
        auto& lead = instances[order[at]];
        if (!fusable(kind, lead)) return 0;
        auto& pairs = fused_pairs_[kind == target_kind::bone ? 1 : 0];
        if (pairs.size() < order.size()) pairs.resize(order.size());  // after a bind only
        std::size_t n = 1;
        while (n < max_fused && at + n < order.size()) {
            const auto& before = instances[order[at + n - 1]];
            auto& next = instances[order[at + n]];
            if (!fusable(kind, next)) break;
            fused_pair& pair = pairs[at + n];
            if (pair.lead_targets != before.transform_targets.data() ||
                pair.next_targets != next.transform_targets.data() || pair.lead_plan != before.plan ||
                pair.next_plan != next.plan) {
                pair.lead_targets = before.transform_targets.data();
                pair.next_targets = next.transform_targets.data();
                pair.lead_plan = before.plan;
                pair.next_plan = next.plan;
                pair.same = same_layout(kind, before, next);
                ++fused_generation_[kind == target_kind::bone ? 1 : 0];  // the runs' layouts are made again
            }
            if (!pair.same) break;
            ++n;
        }
        return n < 2 ? 0 : n;
    }

    /// One instance of a fused run: what blend_block reads from its plan and its pass, and
    /// its own key search (the cursor of blend_planned).
    struct fused_member {
        const soa_block* blocks;
        const soa_row* keys;
        const float* times;
        transform_hint* hint;
        float time, length;
        bool looped;
        __m128 weight;
        std::uint32_t group;
        key_segment seg;
        /// The rows of seg's two keys in a block at offset 0 and the factor between them,
        /// set with seg: a block's rows are these plus its `keys` (blend_fused's usual case).
        const soa_row* first_rows;
        const soa_row* second_rows;
        __m128 factor;
        bool hold;  ///< seg.first == seg.second: the first key's rows as they are
        void found(const key_segment& s) noexcept {
            seg = s;
            first_rows = keys + std::size_t{10} * s.first;
            second_rows = keys + std::size_t{10} * s.second;
            factor = _mm_set1_ps(s.factor);
            hold = s.first == s.second;
        }
    };

    /// What blend_fused decides per block of a run from the members' plans and the lead's
    /// targets alone, so once per layout rather than every frame (docs/controller.md,
    /// "Applying to the scene"): the lanes' slots, which lanes feed this pass's kind, whether
    /// some member leaves its run of key times there (and so searches), and whether every
    /// member samples position and rotation at lane weight 1 and no scale in the used lanes.
    /// Which run a position's lead holds the blocks of (fused_block.hpp).
    struct fused_layout {
        std::uint64_t generation = 0;  ///< fused_generation_ when made; 0: never
        std::size_t n = 0;
    };

    void forget_fused_layouts() noexcept {
        ++fused_generation_[0];  // the layouts keep their storage for the next binding
        ++fused_generation_[1];
    }

    /// The layout of the run of `n` instances from order[at], made again when some pair of
    /// the run was found again since (a binding, a new plan) or the run's length changed.
    template <class Instances, class Order>
    std::span<const fused_block> fused_layout_of(target_kind kind, Instances& instances, const Order& order,
                                                 std::size_t at, std::size_t n) {
        const std::size_t which = kind == target_kind::bone ? 1 : 0;
        auto& layouts = fused_layouts_[which];
        if (layouts.size() < order.size()) layouts.resize(order.size());  // after a bind only
        fused_layout& layout = layouts[at];
        auto& lead = instances[order[at]];
        std::vector<fused_block>& blocks = lead.fused_blocks[which];  // reserved when bound
        if (layout.generation == fused_generation_[which] && layout.n == n) return blocks;
        const target_handle* target = lead.transform_targets.data();
        const std::size_t block_count = lead.plan->blocks.size();
        blocks.assign(block_count, fused_block{});
        std::uint32_t group[max_fused];
        for (std::size_t k = 0; k < n; ++k) group[k] = 0xFFFFFFFFu;
        const __m128 one = _mm_set1_ps(1.0f);
        for (std::size_t j = 0; j < block_count; ++j) {
            fused_block& fb = blocks[j];
            const soa_block& b0 = lead.plan->blocks[j];
            for (std::uint32_t l = 0; l < b0.lanes; ++l) {
                const target_handle& t = target[b0.first_track + l];
                if (t.kind != kind) continue;
                fb.slot[l] = t.index;
                fb.active |= 1u << l;
            }
            if (fb.active == 0) continue;  // blend_fused skips the block, searching nothing
            const int used = static_cast<int>(fb.active);
            fb.plain = true;
            for (std::size_t k = 0; k < n; ++k) {
                const soa_block& b = instances[order[at + k]].plan->blocks[j];
                if (b.times_group != group[k]) {
                    fb.search = true;
                    group[k] = b.times_group;
                }
                const int plain = _mm_movemask_ps(_mm_and_ps(_mm_cmpeq_ps(_mm_load_ps(b.weights[0].lane), one),
                                                             _mm_cmpeq_ps(_mm_load_ps(b.weights[1].lane), one)));
                const int unscaled = _mm_movemask_ps(_mm_cmpeq_ps(_mm_load_ps(b.weights[2].lane), _mm_setzero_ps()));
                if ((plain & used) != used || unscaled != 0xF) fb.plain = false;
            }
            if (j > 0 && fb.plain && !fb.search) {
                // A step's blocks read their slots' written channels before any of them writes.
                fb.joins = true;
                for (std::size_t i = j - std::min(j, fused_block::max_joined - 1); i < j; ++i)
                    for (int l = 0; l < 4; ++l)
                        for (int e = 0; e < 4; ++e)
                            if (fb.slot[l] != fused_block::no_slot && fb.slot[l] == blocks[i].slot[e]) fb.joins = false;
            }
        }
        layout.generation = fused_generation_[which];
        layout.n = n;
        return blocks;
    }

    /// blend_planned for the `n` instances order[at] .. order[at + n - 1] of a fused run, whose
    /// per-block decisions are `layout`'s. `last`: no instance after the run writes its slots
    /// in this pass, so the usual blocks are checked and renormalised here, four at once
    /// (write_poses then skips them).
    template <class Instances, class Order>
    static void blend_fused(std::vector<pose_slot>& slots, target_kind kind, Instances& instances, const Order& order,
                            std::size_t at, std::size_t n, std::span<const fused_block> layout, bool last) {
        fused_member m[max_fused];
        for (std::size_t k = 0; k < n; ++k) {
            auto& inst = instances[order[at + k]];
            const transform_plan& plan = *inst.plan;
            m[k] = {plan.blocks.data(),
                    plan.block_keys.data(),
                    plan.block_times.data(),
                    inst.transform_hints.data(),
                    inst.params.get_time(),
                    inst.params.animation()->length(),
                    inst.params.looped,
                    _mm_set1_ps(std::clamp(inst.params.weight, 0.0f, 1.0f)),
                    0xFFFFFFFFu,
                    {},
                    nullptr,
                    nullptr,
                    _mm_setzero_ps(),
                    true};
        }
        (void)kind;  // the layout holds which lanes feed this pass's kind
        // blend_held's lerp case needs every instance after the first below weight 1.
        bool later_below_one = true;
        for (std::size_t k = 1; k < n; ++k) later_below_one = later_below_one && _mm_cvtss_f32(m[k].weight) < 1.0f;
        const std::size_t block_count = layout.size();
        pose_slot unused;
        for (std::size_t j = 0; j < block_count; ++j) {
            const fused_block& fb = layout[j];
            const unsigned active = fb.active;
            if (active == 0) continue;
            if (fb.search) {
                for (std::size_t k = 0; k < n; ++k) {
                    fused_member& mk = m[k];
                    const soa_block& b = mk.blocks[j];
                    if (b.times_group != mk.group) {
                        mk.found(find_segment(std::span<const float>(mk.times + b.times, b.key_count), mk.time,
                                              mk.length, mk.looped, mk.hint[b.first_track].position));
                        mk.group = b.times_group;
                    }
                }
            }
            fused_lanes lanes[max_plain];
            lanes[0] = lanes_of(slots, fb, unused);
            if (fb.plain && later_below_one && lanes[0].blank) {
                // The next blocks too while they are as usual and need no search: the blocks'
                // rotation chains, independent of each other, are interleaved so that one's
                // steps fill the others' waits (docs/benchmarks.md, "Node scenario
                // (2026-12-25, second pass)").
                std::size_t p = 1;
                while (p < max_plain && j + p < block_count && layout[j + p].joins) {
                    lanes[p] = lanes_of(slots, layout[j + p], unused);
                    if (!lanes[p].blank) break;
                    ++p;
                }
#if ANIM_FAST_SLERP_AVX
                if (p > 1 && use_avx) {
                    blend_plain_avx(m, n, j, lanes, p, last);
                    j += p - 1;
                    continue;
                }
#endif
                // Four at a time on SSE2's sixteen registers (measured best).
                for (std::size_t q = 0; q < p; q += 4) {
                    switch (std::min<std::size_t>(p - q, 4)) {
                    case 1: blend_plain<1>(m, n, j + q, lanes + q, last); break;
                    case 2: blend_plain<2>(m, n, j + q, lanes + q, last); break;
                    case 3: blend_plain<3>(m, n, j + q, lanes + q, last); break;
                    default: blend_plain<4>(m, n, j + q, lanes + q, last); break;
                    }
                }
                j += p - 1;
                continue;
            }
            pose_slot* const(&lane_slot)[4] = lanes[0].slot;
            float* f[4];
            for (int l = 0; l < 4; ++l) f[l] = reinterpret_cast<float*>(&lane_slot[l]->value);
            const __m128 in_use = lanes[0].in_use;
            const __m128i was = lanes[0].was;
            __m128i now = was;
            transform4 value;  // set by the first blend_held
            bool loaded = false;
            for (std::size_t k = 0; k < n; ++k) {
                fused_member& mk = m[k];
                const soa_block& b = mk.blocks[j];
                const soa_row* keys = mk.keys + b.keys;
                transform4 sample = load_key(keys + std::size_t{10} * mk.seg.first);
                if (mk.seg.first != mk.seg.second) {
                    const transform4 next = load_key(keys + std::size_t{10} * mk.seg.second);
                    const __m128 factor = _mm_set1_ps(mk.seg.factor);
                    sample.position = lerp4(sample.position, next.position, factor);
                    sample.rotation = fast_slerp4(sample.rotation, next.rotation, factor);
                    // A block that samples no scale holds the identity in both keys' scale rows,
                    // which the lerp would give back unchanged.
                    if (_mm_movemask_ps(_mm_cmpgt_ps(_mm_load_ps(b.weights[2].lane), _mm_setzero_ps())) != 0)
                        sample.scale = lerp4(sample.scale, next.scale, factor);
                }
                blend_held(value, loaded, now, f, in_use, static_cast<int>(active), b, sample, mk.weight);
            }
            scatter(value, f);
            if (_mm_movemask_epi8(_mm_cmpeq_epi32(now, was)) != 0xFFFF) {
                alignas(16) std::int32_t written[4];
                _mm_store_si128(reinterpret_cast<__m128i*>(written), now);
                for (int l = 0; l < 4; ++l) lane_slot[l]->written = static_cast<channel>(written[l]);
            }
        }
    }

    /// The most usual blocks blended in one step.
    static constexpr std::size_t max_plain = fused_block::max_joined;
    /// A block's four slots in a pass (`unused` for the lanes not in use), those lanes as a
    /// mask, the slots' written channels, and whether none is written yet in the used lanes.
    struct fused_lanes {
        pose_slot* slot[4];
        __m128 in_use;
        __m128i was;
        bool blank;
    };
    ANIM_INLINE static fused_lanes lanes_of(std::vector<pose_slot>& slots, const fused_block& fb,
                                            pose_slot& unused) noexcept {
        fused_lanes r;
        for (int l = 0; l < 4; ++l) r.slot[l] = fb.slot[l] == fused_block::no_slot ? &unused : &slots[fb.slot[l]];
        const __m128i lane_bits = _mm_setr_epi32(1, 2, 4, 8);
        const int used = static_cast<int>(fb.active);
        r.in_use = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(used), lane_bits), lane_bits));
        r.was = _mm_setr_epi32(static_cast<int>(r.slot[0]->written), static_cast<int>(r.slot[1]->written),
                               static_cast<int>(r.slot[2]->written), static_cast<int>(r.slot[3]->written));
        r.blank = (_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(r.was, _mm_setzero_si128()))) & used) == used;
        return r;
    }

    /// blend_held's two usual cases for every member on P consecutive blocks from j whose
    /// layouts are plain and whose used slots are blank (lanes[p] those of block j + p): the
    /// first member takes its sample, the others lerp toward theirs. One channel at a time,
    /// so that fewer values are live at once; the blocks step by step, so that their chains
    /// overlap.
    template <std::size_t P>
    ANIM_INLINE static void blend_plain(const fused_member* m, std::size_t n, std::size_t j, const fused_lanes* lanes,
                                        bool last) noexcept {
        vec3x4 position[P];
        for (std::size_t p = 0; p < P; ++p) position[p] = sample_position(m[0], m[0].blocks[j + p]);
        for (std::size_t k = 1; k < n; ++k)
            for (std::size_t p = 0; p < P; ++p)
                position[p] = lerp4(position[p], sample_position(m[k], m[k].blocks[j + p]), m[k].weight);
        quat4 rotation[P];
        for (std::size_t p = 0; p < P; ++p) rotation[p] = sample_rotation(m[0], m[0].blocks[j + p]);
        for (std::size_t k = 1; k < n; ++k)
            for (std::size_t p = 0; p < P; ++p)
                rotation[p] = fast_slerp4(rotation[p], sample_rotation(m[k], m[k].blocks[j + p]), m[k].weight);
        for (std::size_t p = 0; p < P; ++p)
            write_plain(m[0], m[0].blocks[j + p], lanes[p], position[p], rotation[p], last);
    }

    /// blend_plain's result for one block into its slots.
    ANIM_INLINE static void write_plain(const fused_member& m0, const soa_block& b, const fused_lanes& lanes,
                                        vec3x4 position, quat4 rotation, bool last) noexcept {
        pose_slot* const(&lane_slot)[4] = lanes.slot;
        // The first sample's scale rows: the identity, as the lerp of two of them gives.
        const soa_row* first = m0.first_rows + b.keys;
        // Nothing was written in the used lanes: now position and rotation are (the other
        // lanes write to `unused`).
        for (int l = 0; l < 4; ++l) lane_slot[l]->written = channel::position | channel::rotation;
        // The last writer: write_poses' finite check and renormalisation, four at once.
        if (last) {
            const int ok = normalise_written(position, rotation, lanes.in_use);
            for (int l = 0; l < 4; ++l) lane_slot[l]->checked = (ok >> l) & 1;
        }
        const transform4 value{
            position, rotation, {_mm_load_ps(first[7].lane), _mm_load_ps(first[8].lane), _mm_load_ps(first[9].lane)}};
        float* f[4];
        for (int l = 0; l < 4; ++l) f[l] = reinterpret_cast<float*>(&lane_slot[l]->value);
        scatter(value, f);
    }

#if ANIM_FAST_SLERP_AVX
    /// Three coordinates of eight vectors, one per lane: two blocks' vec3x4 side by side.
    struct vec3x8 {
        avx::f8 x, y, z;
    };
    ANIM_AVX static avx::f8 rows8(const soa_row* a, const soa_row* b, int r) noexcept {
        return avx::join(_mm_load_ps(a[r].lane), _mm_load_ps(b[r].lane));
    }
    /// lerp4 on eight lanes.
    ANIM_AVX static vec3x8 lerp8(const vec3x8& a, const vec3x8& b, avx::f8 f) noexcept {
        return {avx::add(a.x, avx::mul(avx::sub(b.x, a.x), f)), avx::add(a.y, avx::mul(avx::sub(b.y, a.y), f)),
                avx::add(a.z, avx::mul(avx::sub(b.z, a.z), f))};
    }
    /// sample_position of blocks b0 and b1, side by side.
    ANIM_AVX static vec3x8 sample_position8(const fused_member& mk, const soa_block& b0, const soa_block& b1) noexcept {
        const soa_row* a0 = mk.first_rows + b0.keys;
        const soa_row* a1 = mk.first_rows + b1.keys;
        const vec3x8 at{rows8(a0, a1, 0), rows8(a0, a1, 1), rows8(a0, a1, 2)};
        if (mk.hold) return at;
        const soa_row* c0 = mk.second_rows + b0.keys;
        const soa_row* c1 = mk.second_rows + b1.keys;
        return lerp8(at, {rows8(c0, c1, 0), rows8(c0, c1, 1), rows8(c0, c1, 2)}, avx::join(mk.factor, mk.factor));
    }
    /// sample_rotation of blocks b0 and b1, side by side.
    ANIM_AVX static quat8 sample_rotation8(const fused_member& mk, const soa_block& b0, const soa_block& b1) noexcept {
        const soa_row* a0 = mk.first_rows + b0.keys;
        const soa_row* a1 = mk.first_rows + b1.keys;
        const quat8 at{{rows8(a0, a1, 3), rows8(a0, a1, 4), rows8(a0, a1, 5), rows8(a0, a1, 6)}};
        if (mk.hold) return at;
        const soa_row* c0 = mk.second_rows + b0.keys;
        const soa_row* c1 = mk.second_rows + b1.keys;
        return fast_slerp8(at, {{rows8(c0, c1, 3), rows8(c0, c1, 4), rows8(c0, c1, 5), rows8(c0, c1, 6)}},
                           avx::join(mk.factor, mk.factor));
    }
    /// blend_plain on 2 G blocks from j, two per eight-wide step: the same operations on each
    /// lane, so the same results.
    template <std::size_t G>
    ANIM_AVX static void blend_plain8(const fused_member* m, std::size_t n, std::size_t j, const fused_lanes* lanes,
                                      bool last) noexcept {
        vec3x8 position[G];
        for (std::size_t g = 0; g < G; ++g)
            position[g] = sample_position8(m[0], m[0].blocks[j + 2 * g], m[0].blocks[j + 2 * g + 1]);
        for (std::size_t k = 1; k < n; ++k)
            for (std::size_t g = 0; g < G; ++g)
                position[g] =
                    lerp8(position[g], sample_position8(m[k], m[k].blocks[j + 2 * g], m[k].blocks[j + 2 * g + 1]),
                          avx::join(m[k].weight, m[k].weight));
        quat8 rotation[G];
        for (std::size_t g = 0; g < G; ++g)
            rotation[g] = sample_rotation8(m[0], m[0].blocks[j + 2 * g], m[0].blocks[j + 2 * g + 1]);
        for (std::size_t k = 1; k < n; ++k)
            for (std::size_t g = 0; g < G; ++g)
                rotation[g] =
                    fast_slerp8(rotation[g], sample_rotation8(m[k], m[k].blocks[j + 2 * g], m[k].blocks[j + 2 * g + 1]),
                                avx::join(m[k].weight, m[k].weight));
        for (std::size_t g = 0; g < G; ++g)
            for (std::size_t h = 0; h < 2; ++h) {
                const vec3x8& p = position[g];
                const quat8& r = rotation[g];
                write_plain(m[0], m[0].blocks[j + 2 * g + h], lanes[2 * g + h],
                            {avx::half(p.x, h), avx::half(p.y, h), avx::half(p.z, h)},
                            {{avx::half(r.c[0], h), avx::half(r.c[1], h), avx::half(r.c[2], h), avx::half(r.c[3], h)}},
                            last);
            }
    }
    /// blend_plain of `count` (2 to max_plain) blocks, compiled for AVX.
    ANIM_AVX_ENTRY static void blend_plain_avx(const fused_member* m, std::size_t n, std::size_t j,
                                               const fused_lanes* lanes, std::size_t count, bool last) noexcept {
        switch (count / 2) {
        case 1: blend_plain8<1>(m, n, j, lanes, last); break;
        case 2: blend_plain8<2>(m, n, j, lanes, last); break;
        case 3: blend_plain8<3>(m, n, j, lanes, last); break;
        default: blend_plain8<4>(m, n, j, lanes, last); break;
        }
        if (count % 2 != 0) blend_plain<1>(m, n, j + count - 1, lanes + count - 1, last);
    }
#endif

    /// sanitise's usual case for slots whose written channels are position and rotation, on
    /// the lanes of `in_use`: where the seven floats are finite and the rotation's squared
    /// length lies in (1e-6, 1e6), the rotation is scaled by 1 / sqrt of it, the length
    /// summed in sanitise's order (c0 c0 + c3 c3) + (c2 c2 + c1 c1), so each lane is what
    /// sanitise gives to the bit. Returns those lanes' bits; write_poses checks the others
    /// one by one, reporting what fails. The length's range already holds only for a finite
    /// rotation (an infinite or NaN component makes it infinite or NaN), and the position is
    /// finite where x + y + z is (s - s == 0); a sum that overflows only sends its lane to the
    /// check one by one.
    ANIM_INLINE static int normalise_written(const vec3x4& p, quat4& r, __m128 in_use) noexcept {
        const __m128 sum = _mm_add_ps(_mm_add_ps(p.x, p.y), p.z);
        return renormalise_lanes(r, _mm_and_ps(in_use, _mm_cmpeq_ps(_mm_sub_ps(sum, sum), _mm_setzero_ps())));
    }
    /// The position rows of a member's sample of block b at its segment, as blend_fused
    /// computes them with the other rows.
    ANIM_INLINE static vec3x4 sample_position(const fused_member& mk, const soa_block& b) noexcept {
        const soa_row* a = mk.first_rows + b.keys;
        const vec3x4 at{_mm_load_ps(a[0].lane), _mm_load_ps(a[1].lane), _mm_load_ps(a[2].lane)};
        if (mk.hold) return at;
        const soa_row* c = mk.second_rows + b.keys;
        return lerp4(at, {_mm_load_ps(c[0].lane), _mm_load_ps(c[1].lane), _mm_load_ps(c[2].lane)}, mk.factor);
    }
    ANIM_INLINE static quat4 sample_rotation(const fused_member& mk, const soa_block& b) noexcept {
        const soa_row* a = mk.first_rows + b.keys;
        const quat4 at{
            {_mm_load_ps(a[3].lane), _mm_load_ps(a[4].lane), _mm_load_ps(a[5].lane), _mm_load_ps(a[6].lane)}};
        if (mk.hold) return at;
        const soa_row* c = mk.second_rows + b.keys;
        return fast_slerp4(
            at, {{_mm_load_ps(c[3].lane), _mm_load_ps(c[4].lane), _mm_load_ps(c[5].lane), _mm_load_ps(c[6].lane)}},
            mk.factor);
    }

    /// The lane decisions of one channel (see blend_lanes).
    struct lane_choice {
        __m128 cw, on, take;
        int sample_only, lerp_only, unread;
    };
    ANIM_INLINE static lane_choice choose(channel c, const soa_row& weights, __m128 w, __m128 in_use, __m128i was,
                                          __m128i& now) noexcept {
        const __m128i bit = _mm_set1_epi32(static_cast<int>(c));
        const __m128 written = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(was, bit), bit));
        lane_choice d;
        d.cw = _mm_mul_ps(w, _mm_load_ps(weights.lane));
        d.on = _mm_and_ps(in_use, _mm_cmpgt_ps(d.cw, _mm_setzero_ps()));
        d.take = _mm_or_ps(_mm_andnot_ps(written, _mm_castsi128_ps(_mm_set1_epi32(-1))),
                           _mm_cmpge_ps(d.cw, _mm_set1_ps(1.0f)));
        d.sample_only = _mm_movemask_ps(_mm_and_ps(d.on, d.take));
        d.lerp_only = _mm_movemask_ps(_mm_andnot_ps(d.take, d.on));
        // A channel no track wrote is never read (write_poses merges only written ones).
        d.unread = d.sample_only | _mm_movemask_ps(_mm_andnot_ps(_mm_or_ps(d.on, written), in_use));
        now = _mm_or_si128(now, _mm_and_si128(_mm_castps_si128(d.on), bit));
        return d;
    }

    /// One channel of four lanes by its lane_choice: the sample where every used lane takes
    /// it, the lerp where every used lane lerps (a later instance, the usual case),
    /// otherwise a choice per lane.
    template <class T, class Lerp>
    ANIM_INLINE static void blend_channel(const lane_choice& d, int used, T& current, const T& sampled,
                                          const Lerp& lerp) noexcept {
        if (d.sample_only == used) {
            current = sampled;
        } else if (d.lerp_only == used) {
            current = lerp();
        } else if ((d.sample_only | d.lerp_only) != 0) {
            const T blended = d.lerp_only != 0 ? lerp() : sampled;
            current = select(d.on, select(d.take, sampled, blended), current);
        }
    }

    /// blend_lanes on four slots held in registers: `value` stands for the slots' values
    /// once `loaded` (read from `f` when first needed), `now` for their written channels.
    /// The same decisions and arithmetic as blend_lanes, so the same results.
    ANIM_INLINE static void blend_held(transform4& value, bool& loaded, __m128i& now, float* const (&f)[4],
                                       __m128 in_use, int used, const soa_block& b, const transform4& sample,
                                       __m128 w) noexcept {
        // The usual cases, for blocks of tracks that sample position and rotation at lane
        // weight 1 and no scale: what the choices below come to, found in fewer steps.
        const __m128 one = _mm_set1_ps(1.0f);
        const int plain = _mm_movemask_ps(_mm_and_ps(_mm_cmpeq_ps(_mm_load_ps(b.weights[0].lane), one),
                                                     _mm_cmpeq_ps(_mm_load_ps(b.weights[1].lane), one)));
        const int unscaled = _mm_movemask_ps(_mm_cmpeq_ps(_mm_load_ps(b.weights[2].lane), _mm_setzero_ps()));
        if ((plain & used) == used && unscaled == 0xF) {
            const __m128i pr = _mm_set1_epi32(static_cast<int>(channel::position | channel::rotation));
            if (!loaded) {
                // Nothing written yet in the used lanes: the sample is taken as it is, and
                // position and rotation become written there.
                const int blank = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(now, _mm_setzero_si128())));
                if ((blank & used) == used) {
                    value = sample;
                    loaded = true;
                    now = _mm_or_si128(now, _mm_and_si128(_mm_castps_si128(in_use), pr));
                    return;
                }
            } else if (_mm_cvtss_f32(w) < 1.0f) {
                // Position and rotation written in every used lane and an instance weight
                // below 1: both lerp by the instance weight; the written channels stay.
                const int written = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(now, pr), pr)));
                if ((written & used) == used) {
                    value.position = lerp4(value.position, sample.position, w);
                    value.rotation = fast_slerp4(value.rotation, sample.rotation, w);
                    return;
                }
            }
        }
        const __m128i was = now;
        const lane_choice dp = choose(channel::position, b.weights[0], w, in_use, was, now);
        const lane_choice dr = choose(channel::rotation, b.weights[1], w, in_use, was, now);
        const lane_choice ds = choose(channel::scale, b.weights[2], w, in_use, was, now);
        if ((dp.unread & dr.unread & ds.unread) == used) {  // blend_lanes writes the sample as it is
            value = sample;
            loaded = true;
            return;
        }
        if (!loaded) {
            value = gather(f);
            loaded = true;
        }
        blend_channel(dp, used, value.position, sample.position,
                      [&] { return lerp4(value.position, sample.position, dp.cw); });
        blend_channel(dr, used, value.rotation, sample.rotation,
                      [&] { return fast_slerp4(value.rotation, sample.rotation, dr.cw); });
        blend_channel(ds, used, value.scale, sample.scale, [&] { return lerp4(value.scale, sample.scale, ds.cw); });
    }

    /// accumulate with default_blending for the four lanes of a block: per lane and channel,
    /// nothing when its weight is not positive, the sample when the slot's channel was not
    /// written yet or the weight is 1 or more, otherwise the lerp (fast_slerp for rotations)
    /// from the slot's value toward the sample by the lane's weight `w` (the instance weight,
    /// times the lane's mask weight when masked). Lanes not in `active` write
    /// only to the unused slot.
    ANIM_INLINE static void blend_lanes(pose_slot* const (&lane_slot)[4], unsigned active, const soa_block& b,
                                        const transform4& sample, __m128 w) {
        const __m128i lane_bits = _mm_setr_epi32(1, 2, 4, 8);
        const __m128 in_use = _mm_castsi128_ps(
            _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(static_cast<int>(active)), lane_bits), lane_bits));
        const __m128i was =
            _mm_setr_epi32(static_cast<int>(lane_slot[0]->written), static_cast<int>(lane_slot[1]->written),
                           static_cast<int>(lane_slot[2]->written), static_cast<int>(lane_slot[3]->written));
        __m128i now = was;
        const lane_choice dp = choose(channel::position, b.weights[0], w, in_use, was, now);
        const lane_choice dr = choose(channel::rotation, b.weights[1], w, in_use, was, now);
        const lane_choice ds = choose(channel::scale, b.weights[2], w, in_use, was, now);
        float* f[4];
        for (int l = 0; l < 4; ++l) f[l] = reinterpret_cast<float*>(&lane_slot[l]->value);
        const int used = static_cast<int>(active);
        if ((dp.unread & dr.unread & ds.unread) == used) {
            scatter(sample, f);  // first writers only: the slots need not be read
        } else {
            transform4 value = gather(f);
            blend_channel(dp, used, value.position, sample.position,
                          [&] { return lerp4(value.position, sample.position, dp.cw); });
            blend_channel(dr, used, value.rotation, sample.rotation,
                          [&] { return fast_slerp4(value.rotation, sample.rotation, dr.cw); });
            blend_channel(ds, used, value.scale, sample.scale, [&] { return lerp4(value.scale, sample.scale, ds.cw); });
            scatter(value, f);
        }
        if (_mm_movemask_epi8(_mm_cmpeq_epi32(now, was)) != 0xFFFF) {  // some lane wrote a channel first
            alignas(16) std::int32_t written[4];
            _mm_store_si128(reinterpret_cast<__m128i*>(written), now);
            for (int l = 0; l < 4; ++l) lane_slot[l]->written = static_cast<channel>(written[l]);
        }
    }
#endif

    /// One channel of one track into its slot: the first writer sets the value at full
    /// weight, later ones blend toward their sample by their weight.
    template <class Blending, class T, class Tag>
    ANIM_INLINE static void accumulate(channel& written, channel c, T& value, const T& sampled, float w, Tag tag) {
        if (!has_channel(written, c)) {
            value = sampled;
            written = written | c;
        } else {
            Blending::lerp(value, sampled, w, false, tag);
        }
    }

    /// One direct track of the plan at `seg`, blended as blend_transform does.
    template <class Blending>
    ANIM_INLINE static void blend_direct(pose_slot& acc, const planned_track& p, const key_segment& seg, float w) {
        const bool hold = seg.first == seg.second;
        const float f = seg.factor;
        channel& written = acc.written;
        const auto lerp = [&written](channel c, auto& value, const auto& sampled, float cw, auto tag) {
            accumulate<Blending>(written, c, value, sampled, cw, tag);
        };
        if (p.positions) {
            const float cw = w * p.position_weight;
            if (cw > 0.0f) {
                const glm::vec3& a = p.positions[seg.first];
                lerp(channel::position, acc.value.position, hold ? a : a + (p.positions[seg.second] - a) * f, cw,
                     position_tag{});
            }
        }
        if (p.rotations) {
            const float cw = w * p.rotation_weight;
            if (cw > 0.0f) {
                const glm::quat& a = p.rotations[seg.first];
                lerp(channel::rotation, acc.value.rotation, hold ? a : fast_slerp(a, p.rotations[seg.second], f), cw,
                     rotation_tag{});
            }
        }
        if (p.scales) {
            const float cw = w * p.scale_weight;
            if (cw > 0.0f) {
                const glm::vec3& a = p.scales[seg.first];
                lerp(channel::scale, acc.value.scale, hold ? a : a + (p.scales[seg.second] - a) * f, cw, scale_tag{});
            }
        }
    }

    /// One variant track into its slot. The additive reference is the track's first key,
    /// read now rather than cached at bind time: keys added later (even to a track that was
    /// empty) count. The built-in blending policies go through the track's per-type
    /// operations (one indirect call, compiled only for the types of the tracks a program
    /// creates); another policy is dispatched here over every value type.
    template <class Blending, class Track, class Params>
    static void blend_variant(variant_slot& t, const Track& track, frame_hint& hint, const Params& p, float w) {
        const float cw = w * track.weight();
        if (!(cw > 0.0f) || track.empty()) return;
        const bool additive = p.blend_mode == blend_mode::additive;
        if constexpr (builtin_blending_index<Blending> >= 0) {
            track.blend_into(builtin_blending_index<Blending>, p.get_time(), p.animation()->length(), p.looped, hint, t,
                             cw, additive);
        } else {
            track.sample(p.get_time(), p.animation()->length(), p.looped, hint, t.scratch);
            const bool step = track.effective_mode() == interpolation::step;
            std::visit(
                [&]<class T>(const T& sampled) {
                    const T* reference = nullptr;
                    if constexpr (!std::is_same_v<T, bool>) reference = track.template values<T>().data();
                    blend_variant_value<Blending>(t, sampled, reference, cw, additive, step);
                },
                t.scratch);
        }
    }

    std::vector<pose_slot> node_pose_;
    std::vector<pose_slot> bone_pose_;
    std::vector<variant_slot> variant_values_;
#if ANIM_FAST_SLERP_SSE
    /// What fused_run found for order[p - 1] and order[p] at position p, nodes [0] and bones
    /// [1]; emptied whenever an instance is bound, since that is when targets change.
    std::vector<fused_pair> fused_pairs_[2];
    /// What blend_fused found for the run that starts at position p, nodes [0] and bones [1];
    /// valid while no pair of fused_pairs_ was found again since (the generation) and the run
    /// has as many instances.
    std::vector<fused_layout> fused_layouts_[2];
    std::uint64_t fused_generation_[2] = {1, 1};
#endif
};

}  // namespace anim::detail
// ---- end anim/controller/pose_accumulator.hpp ----

#include <algorithm>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace anim::detail {

template <class Adapter>
class binding_table {
public:
    using node_handle = typename Adapter::node_handle;
    using held_node = typename target_resolver<Adapter>::held_node;

    const std::vector<status>& errors() const noexcept { return resolver_.errors(); }

    /// Brings the bindings up to date: everything is re-resolved when the scene's structure
    /// changed (or names changed while some name had not resolved); otherwise only instances
    /// that are new, changed their start bone or blend mode, or whose animation's track lists
    /// no longer match the cached ones. A re-resolved track keeps the node it held while that
    /// node lives (docs/controller.md, "Binding").
    template <class Instances>
    void refresh(Adapter& a, node_handle root, Instances& instances) {
        if (!resolver_.current(a) || resolver_.retry_names(a)) {
            // What each track held, in instance order (transform tracks, then variant tracks).
            std::vector<held_node> held;
            for (auto& inst : instances) {
                if (!inst.bound) continue;
                for (const target_handle& t : inst.transform_targets) held.push_back(resolver_.held_of(t));
                for (const target_handle& t : inst.variant_targets) held.push_back(resolver_.held_of(t));
            }
            resolver_.reset();
            pose_.clear();
            // Also with no instance: the skeleton is then known for skinning updates.
            resolver_.begin(a, root);
            std::size_t at = 0;
            for (auto& inst : instances) {
                if (!inst.bound) {
                    bind(a, root, inst);
                    continue;
                }
                const std::size_t transforms = inst.transform_targets.size(), variants = inst.variant_targets.size();
                bind(a, root, inst, std::span<const held_node>(held.data() + at, transforms),
                     std::span<const held_node>(held.data() + at + transforms, variants));
                at += transforms + variants;
            }
            resolver_.end_bind();
            return;
        }
        bool bound_any = false;
        for (auto& inst : instances) {
            if (!inst.is_bound()) {
                bind(a, root, inst);
                bound_any = true;
                continue;
            }
            if (inst.plan_stale) {
                take_plan(inst);
                reserve_fused_blocks(inst);
            }
            if (compact_changed(inst)) bind_compact(inst);  // attached or detached since the bind
        }
        // Every refresh ends with the bind-time indices freed: with nothing bound they are still.
        if (bound_any) resolver_.end_bind();
    }

    /// Resolves every track of one instance. Unresolvable tracks are reported once. Track j
    /// whose held node (`held_transforms[j]`, `held_variants[j]`) is still alive keeps it.
    template <class Instance>
    void bind(Adapter& a, node_handle root, Instance& inst, std::span<const held_node> held_transforms = {},
              std::span<const held_node> held_variants = {}) {
        resolver_.begin(a, root);
        const auto& params = inst.params;
        const auto& clip = *params.animation();
        const std::size_t transform_count = clip.transform_tracks().size();
        const std::size_t variant_count = clip.variant_tracks().size();
        inst.transform_hints.assign(transform_count, transform_hint{});
        inst.variant_hints.assign(variant_count, frame_hint{});
        inst.transform_targets.assign(transform_count, target_handle{});
        inst.variant_targets.assign(variant_count, target_handle{});
        inst.bound = true;
        take_plan(inst);
        bind_compact(inst);

        // Start bone: a bone of the skeleton, else a node below the controller's node; looked
        // up only when some track has no live held node.
        node_handle search_root = root;
        enum class start {
            unknown,
            found,
            missing
        } start_state = params.start_bone.empty() ? start::found : start::unknown;

        std::size_t j = 0;
        for (const auto& track : clip.transform_tracks()) {
            if (j < held_transforms.size() && resolver_.alive(a, held_transforms[j])) {
                inst.transform_targets[j] = resolver_.node_target_for(a, held_transforms[j].node);
            } else {
                if (start_state == start::unknown) {
                    search_root = resolver_.find_start(a, root, params.start_bone);
                    start_state = search_root == node_handle{} ? start::missing : start::found;
                    if (start_state == start::missing)
                        resolver_.report("start bone '" + params.start_bone + "'",
                                         {errc::unresolved_binding,
                                          "animation '" + clip.name() + "': start bone '" + params.start_bone +
                                              "' not found; its transform tracks are skipped"});
                }
                if (start_state == start::found)
                    inst.transform_targets[j] =
                        resolver_.bind_transform(a, root, search_root, params.start_bone, track.name());
            }
            ++j;
        }
        inst.node_tracks = inst.bone_tracks = 0;
        for (const target_handle& t : inst.transform_targets) {
            if (t.kind == target_kind::node) ++inst.node_tracks;
            if (t.kind == target_kind::bone) ++inst.bone_tracks;
        }
        j = 0;
        for (const auto& track : clip.variant_tracks()) {
            const held_node held = j < held_variants.size() ? held_variants[j] : held_node{};
            inst.variant_targets[j] = resolver_.bind_variant(a, root, track.name(), track.type_index(), held);
            ++j;
        }
        resolve_masks(a, root, inst);
        reserve_fused_blocks(inst);
        pose_.match(resolver_);
    }

    /// The animation's current sampling plan, not yet found current and without its bone
    /// lanes (made at the next bone pass): what bind() and a refresh after a track changed
    /// both start from.
    template <class Instance>
    static void take_plan(Instance& inst) {
        inst.plan = inst.params.animation()->sampling_plan();
        inst.plan_stale = false;
        inst.plan_checked = 0;
        inst.bone_lanes.made = false;
    }

    /// Room for the blocks of the fused runs `inst` may lead (controller_instance.hpp), so
    /// that no frame allocates for them.
    template <class Instance>
    static void reserve_fused_blocks(Instance& inst) {
        const std::size_t blocks = inst.plan ? inst.plan->blocks.size() : 0;
        if (inst.node_tracks > 0) inst.fused_blocks[0].reserve(blocks);
        if (inst.bone_tracks > 0) inst.fused_blocks[1].reserve(blocks);
    }

    /// Blends every instance's plain-node and variant tracks, in the application order
    /// `order` (positions in `instances`), and writes the results.
    template <class Policies, class Instances, class Order>
    void apply_nodes(Adapter& a, Instances& instances, const Order& order) {
        using blending = typename Policies::blending;
        pose_.template blend_transforms<blending>(target_kind::node, instances, order);
        pose_.template blend_variants<blending>(instances, order);
        pose_.write_nodes(a, resolver_);
        pose_.write_variants(a, resolver_);
    }

    /// Whether the bindings were resolved against the scene's current structure.
    bool current(const Adapter& a) const { return resolver_.current(a); }

    /// Prefetches the lines a frame reads from the instances' and the resolver's heap blocks
    /// (core/prefetch.hpp), so that their misses overlap.
    template <class Instances>
    void prefetch(const Instances& instances) const noexcept {
        prefetch_own();
        for (const auto& inst : instances) inst.prefetch_frame_state();
    }
    /// The part of prefetch() that reads only this table, not the instances.
    void prefetch_own() const noexcept {
        if (!resolver_.bones_in_order()) prefetch_elements(resolver_.bones());  // else not read
    }

    /// The skeleton on the controller's node if the bindings were resolved against the
    /// scene's current structure (so the handle is live), else a null handle.
    typename Adapter::skeleton_handle current_skeleton(const Adapter& a) const {
        return resolver_.current(a) ? resolver_.skeleton() : typename Adapter::skeleton_handle{};
    }

    /// Blends every instance's bone tracks into the skeleton pose.
    template <class Policies, class Instances, class Order>
    void apply_bones(Adapter& a, Instances& instances, const Order& order) {
        // Deferred evaluation may run after the scene changed or before new instances were
        // bound; stale bone indices must not reach the adapter, so wait for the next refresh.
        if (resolver_.bones().empty() || !resolver_.current(a)) return;
        pose_.template apply_bones<typename Policies::blending>(a, resolver_, instances, order);
    }

    // --- layer masks (docs/masks.md, "Layer masks") -------------------------------------------
    /// The mask of `layer`, or null.
    const bone_mask* layer_mask(unsigned layer) const noexcept {
        for (const auto& [l, m] : layer_masks_)
            if (l == layer) return m.get();
        return nullptr;
    }
    bool has_layer_masks() const noexcept { return !layer_masks_.empty(); }
    /// Every layer with a mask, with its mask, in the order they were set.
    const std::vector<std::pair<unsigned, std::shared_ptr<const bone_mask>>>& layer_masks() const noexcept {
        return layer_masks_;
    }
    /// Sets (or, with null, removes) the mask of `layer`; the caller rebinds that layer.
    void set_layer_mask(unsigned layer, std::shared_ptr<const bone_mask> mask) {
        const auto it =
            std::find_if(layer_masks_.begin(), layer_masks_.end(), [layer](const auto& e) { return e.first == layer; });
        if (!mask) {
            if (it != layer_masks_.end()) layer_masks_.erase(it);
        } else if (it != layer_masks_.end()) {
            it->second = std::move(mask);
        } else {
            layer_masks_.emplace_back(layer, std::move(mask));
        }
    }

    /// Passes the local transform of one resolved node or bone target through `f` and writes
    /// it back: root motion's keep-in-place after the pose was written (docs/root_motion.md).
    /// Nothing for other targets, or while the bindings are stale.
    template <class F>
    void modify_transform(Adapter& a, target_handle t, F&& f) {
        if (!resolver_.current(a)) return;
        if (t.kind == target_kind::node && t.index < resolver_.nodes().size()) {
            const auto n = resolver_.nodes()[t.index];
            transform v = a.local_transform(n);
            f(v);
            a.set_local_transform(n, v);
        } else if (t.kind == target_kind::bone && t.index < resolver_.bones().size()) {
            const auto s = resolver_.skeleton();
            const auto bone = resolver_.bones()[t.index];
            transform v = a.bone_pose(s, bone);
            f(v);
            a.set_bone_pose(s, bone, v);
        }
    }

private:
    /// The per-track weights of the instance's and its layer's masks, resolved once here;
    /// left empty when no mask applies or all weights are 1, so that the blend loops take
    /// their unmasked path (docs/masks.md, "Cost").
    template <class Instance>
    void resolve_masks(Adapter& a, node_handle root, Instance& inst) {
        inst.mask_weights.clear();
        const bone_mask* own = inst.params.mask.get();
        const bone_mask* layer = layer_mask(inst.params.layer);
        if (!own && !layer) return;
        const std::size_t count = inst.transform_targets.size();
        std::vector<float> weights(count + 4, 1.0f);
        const std::string owner = "animation '" + inst.params.animation()->name() + "'";
        if (own)
            resolver_.apply_mask(a, root, *own, inst.transform_targets, std::span<float>(weights.data(), count), owner);
        if (layer)
            resolver_.apply_mask(a, root, *layer, inst.transform_targets, std::span<float>(weights.data(), count),
                                 std::string("layer ").append(std::to_string(inst.params.layer)).append(" mask"));
        if (std::all_of(weights.begin(), weights.begin() + static_cast<std::ptrdiff_t>(count),
                        [](float w) { return w == 1.0f; }))
            return;
        std::fill(weights.begin() + static_cast<std::ptrdiff_t>(count), weights.end(), 0.0f);
        inst.mask_weights = std::move(weights);
    }

    target_resolver<Adapter> resolver_;
    std::vector<std::pair<unsigned, std::shared_ptr<const bone_mask>>> layer_masks_;
    pose_accumulator<Adapter> pose_;
};

}  // namespace anim::detail
// ---- end anim/controller/binding.hpp ----
// ---- begin anim/controller/instance_index_pool.hpp ----
// Instance indices per animation: the smallest non-negative integer no other playing
// instance of the same animation uses, in O(log n) (docs/controller.md, "Instance list and
// indices"). Scanning the instance list for each candidate made adding n instances O(n^3).
// Free indices are kept as runs [first, last), so a replicated index far above the others
// costs one run, not one entry per index below it.

#include <algorithm>
#include <cstddef>
#include <functional>
#include <unordered_map>
#include <vector>

namespace anim {

template <class Key>
class instance_index_pool {
public:
    /// Takes the smallest free index of `key`.
    std::size_t acquire(const Key* key) {
        auto& e = entries_[key];
        ++e.live;
        std::size_t index = 0;
        if (e.free.empty()) {
            index = e.next++;
        } else {
            // The runs are disjoint, so the smallest one stays the smallest when it shrinks
            // from the front: no re-heaping unless it empties.
            run& smallest = e.free.front();
            index = smallest.first++;
            if (smallest.first == smallest.last) {
                std::pop_heap(e.free.begin(), e.free.end(), later);
                e.free.pop_back();
            }
        }
        e.keep_release_room();
        return index;
    }

    /// Gives `index` of `key` back. The key is forgotten when its last index goes, so a
    /// new animation at a reused address starts from 0. Never allocates (it runs in update()).
    void release(const Key* key, std::size_t index) {
        const auto it = entries_.find(key);
        if (it == entries_.end()) return;
        auto& e = it->second;
        if (--e.live == 0) {
            entries_.erase(it);
            return;
        }
        e.free.push_back({index, index + 1});
        std::push_heap(e.free.begin(), e.free.end(), later);
    }

    /// Rebuilds from the (key, index) pairs of every playing instance, for code that sets
    /// instance indices itself (restoring or replacing the whole list). Costs O(n log n) in
    /// the number of instances, whatever the indices.
    template <class Range, class KeyOf, class IndexOf>
    void rebuild(const Range& instances, KeyOf key_of, IndexOf index_of) {
        entries_.clear();
        std::unordered_map<const Key*, std::vector<std::size_t>> used;
        for (const auto& inst : instances) used[key_of(inst)].push_back(index_of(inst));
        for (auto& [key, indices] : used) {
            std::sort(indices.begin(), indices.end());
            indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
            auto& e = entries_[key];
            e.live = indices.size();
            e.next = indices.back() + 1;
            std::size_t expected = 0;
            for (const std::size_t i : indices) {
                if (expected < i) e.free.push_back({expected, i});
                expected = i + 1;
            }
            // Ascending starts already form a min-heap under `later`.
            e.keep_release_room();
        }
    }

    void clear() noexcept { entries_.clear(); }

private:
    struct run {
        std::size_t first = 0;  ///< smallest free index of the run
        std::size_t last = 0;   ///< one past its largest
    };
    /// Heap order for a min-heap of runs by their first index.
    static bool later(const run& a, const run& b) noexcept { return a.first > b.first; }

    struct entry {
        std::size_t next = 0;   ///< every index >= next is free
        std::size_t live = 0;   ///< indices in use
        std::vector<run> free;  ///< min-heap of the free runs below next, disjoint

        /// Every release adds at most one run, and at most `live` releases can come, so with
        /// this capacity release() never allocates. Free runs come from gaps between indices
        /// in use and from released indices, which acquire() handed out as the smallest free
        /// ones, so there are at most about twice as many as instances: memory O(instances).
        void keep_release_room() {
            const std::size_t needed = free.size() + live;
            if (free.capacity() < needed) free.reserve(std::max(needed, 2 * free.capacity()));
        }
    };
    std::unordered_map<const Key*, entry> entries_;
};

}  // namespace anim
// ---- end anim/controller/instance_index_pool.hpp ----
// ---- begin anim/controller/instance_step.hpp ----
// One instance's step of update(dt): time, weight ramp, auto fade-out and the removal
// decision (docs/controller_api.md, "One update"). Shared by update() and by
// replace_animations, which advances incoming entries exactly as update() would.


namespace anim::detail {

struct instance_step_result {
    time_step step;
    bool remove = false;  ///< completed with remove-on-completion, or reached zero weight
};

template <class Policies, class Parameters>
instance_step_result step_instance(Parameters& p, float dt, float zero_weight) {
    using scheduling = typename Policies::scheduling;
    using fading = typename Policies::fading;
    instance_step_result r;
    r.step = scheduling::advance(p, dt);
    fading::update_weight(p, dt);
    if (r.step.completed) fading::begin_auto_fade_out(p, r.step.overtime);
    const bool completed_removal = r.step.completed && p.remove_on_completion && p.auto_fade_out_time == 0.0f;
    const bool zero_weight_removal = p.remove_on_zero_weight && p.weight < zero_weight && p.target_weight < zero_weight;
    r.remove = completed_removal || zero_weight_removal;
    return r;
}

}  // namespace anim::detail
// ---- end anim/controller/instance_step.hpp ----
// ---- begin anim/controller/replace_animations.hpp ----
// The merge behind basic_animation_controller::replace_animations: an external list of
// parameters (a server's state, a recorded frame, a snapshot) becomes the controller's
// instance list, smoothly when a fade time is given. The rules are in docs/controller.md,
// "Replication: replace_animations". These functions work on the instance list only; the
// controller validates first, so a rejected call changes nothing.


#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace anim::detail {

/// Which layers a replacement affects: all of them, or the ones listed.
class affected_layers {
public:
    affected_layers() = default;  // all layers
    explicit affected_layers(std::span<const unsigned> layers) : layers_(layers), all_(false) {}

    bool contains(unsigned layer) const noexcept {
        return all_ || std::find(layers_.begin(), layers_.end(), layer) != layers_.end();
    }

private:
    std::span<const unsigned> layers_;
    bool all_ = true;
};

/// Identity of an instance across controllers: the animation played and its instance index.
template <class Animation>
struct instance_key {
    const Animation* animation = nullptr;
    std::size_t instance_index = 0;
    std::size_t position = 0;  ///< where it came from (list entry or instance list position)

    friend bool operator<(const instance_key& a, const instance_key& b) noexcept {
        if (a.animation != b.animation) return std::less<const Animation*>{}(a.animation, b.animation);
        if (a.instance_index != b.instance_index) return a.instance_index < b.instance_index;
        return a.position < b.position;
    }
    bool same_instance(const instance_key& other) const noexcept {
        return animation == other.animation && instance_index == other.instance_index;
    }
};

/// Largest instance index an external list (replace_animations, snapshots) may carry. Indices
/// the controller assigns itself never exceed the number of simultaneous instances.
inline constexpr std::size_t max_replicated_instance_index = (std::size_t{1} << 20) - 1;

/// Checks the arguments of replace_animations; the message names the call and the entry.
template <class Parameters>
status validate_replacement(std::span<const Parameters> list, float elapsed, float fade,
                            const affected_layers& layers) {
    using key = instance_key<typename Parameters::animation_type>;
    const std::string who = "replace_animations: ";
    if (!std::isfinite(elapsed)) return {errc::non_finite, who + "elapsed time is not finite"};
    if (elapsed < 0.0f)
        return {errc::invalid_argument, who + "elapsed time " + std::to_string(elapsed) + " is negative"};
    if (!std::isfinite(fade)) return {errc::non_finite, who + "fade time is not finite"};
    if (fade < 0.0f) return {errc::invalid_argument, who + "fade time " + std::to_string(fade) + " is negative"};
    std::vector<key> keys;
    keys.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
        const Parameters& p = list[i];
        if (auto s = p.validate(); !s) return {s.code(), who + "entry " + std::to_string(i) + ": " + s.message()};
        if (!layers.contains(p.layer))
            return {errc::invalid_argument, who + "entry " + std::to_string(i) + ": layer " + std::to_string(p.layer) +
                                                " is not among the layers the replacement affects"};
        // The controller keeps the free indices below the largest one in use, so an external
        // index must stay bounded (docs/controller.md, "Replication").
        if (p.instance_index > max_replicated_instance_index)
            return {errc::out_of_range, who + "entry " + std::to_string(i) + ": instance index " +
                                            std::to_string(p.instance_index) + " exceeds the limit " +
                                            std::to_string(max_replicated_instance_index)};
        keys.push_back({p.animation().get(), p.instance_index, i});
    }
    // Sorted by (animation, instance index, entry): duplicates are neighbours. The reported
    // entry is the earliest one that repeats an earlier entry.
    std::sort(keys.begin(), keys.end());
    std::size_t repeat = list.size();
    for (std::size_t k = 1; k < keys.size(); ++k)
        if (keys[k].same_instance(keys[k - 1])) repeat = std::min(repeat, keys[k].position);
    if (repeat != list.size()) {
        // The run's first key holds the earliest entry with this identity.
        const auto it = std::lower_bound(keys.begin(), keys.end(),
                                         key{list[repeat].animation().get(), list[repeat].instance_index, 0});
        const std::size_t first = it->position;
        return {errc::invalid_argument, who + "entry " + std::to_string(repeat) + " repeats animation '" +
                                            list[repeat].animation()->name() + "' instance index " +
                                            std::to_string(list[repeat].instance_index) + " of entry " +
                                            std::to_string(first)};
    }
    return {};
}

/// Advances one entry by `elapsed` as update(elapsed) advances an instance: time, weight ramp
/// and auto fade-out. Returns false when that step would remove it. Fires no triggers: the
/// sender reported its own. elapsed == 0 leaves the entry exactly as it is.
template <class Policies, class Parameters>
bool advance_entry(Parameters& p, float elapsed, float zero_weight) {
    if (elapsed == 0.0f) return true;
    return !step_instance<Policies>(p, elapsed, zero_weight).remove;
}

/// Builds the merged instance list in `out` from the validated `list` and the running
/// `instances` (whose matched and kept elements are moved from). `remove_delayed` is the
/// controller's fade-out rule. Returns the positions in `out` of new entries whose identity an
/// untouched instance (outside the affected layers) already uses: they need a free index.
template <class Policies, class Instance, class Parameters, class RemoveDelayed>
std::vector<std::size_t> merge_replacement(std::vector<Instance>& instances, std::vector<Instance>& out,
                                           std::span<const Parameters> list, float elapsed, float fade,
                                           const affected_layers& layers, float zero_weight,
                                           RemoveDelayed remove_delayed) {
    using key = instance_key<typename Parameters::animation_type>;
    constexpr std::size_t none = static_cast<std::size_t>(-1);

    std::vector<Parameters> entries(list.begin(), list.end());
    std::vector<bool> survives(entries.size());
    for (std::size_t i = 0; i < entries.size(); ++i)
        survives[i] = advance_entry<Policies>(entries[i], elapsed, zero_weight);

    std::vector<key> running;
    running.reserve(instances.size());
    for (std::size_t i = 0; i < instances.size(); ++i)
        running.push_back({instances[i].params.animation().get(), instances[i].params.instance_index, i});
    std::sort(running.begin(), running.end());

    // For each entry: the running instance it continues, or none.
    std::vector<std::size_t> match(entries.size(), none);
    std::vector<bool> matched(instances.size(), false);
    std::vector<bool> collides(entries.size(), false);
    for (std::size_t i = 0; i < entries.size(); ++i) {
        if (!survives[i]) continue;
        const key wanted{entries[i].animation().get(), entries[i].instance_index, 0};
        const auto it = std::lower_bound(running.begin(), running.end(), wanted);
        if (it == running.end() || !it->same_instance(wanted)) continue;
        if (layers.contains(instances[it->position].params.layer)) {
            match[i] = it->position;
            matched[it->position] = true;
        } else {
            collides[i] = true;
        }
    }

    out.clear();
    out.reserve(instances.size() + entries.size());
    // Unmatched running instances first, in their order: untouched outside the affected
    // layers, faded out inside them (removed at once without a fade).
    for (std::size_t i = 0; i < instances.size(); ++i) {
        if (matched[i]) continue;
        if (layers.contains(instances[i].params.layer)) {
            if (fade == 0.0f) continue;
            remove_delayed(instances[i].params, fade);
        }
        out.push_back(std::move(instances[i]));
    }
    std::vector<std::size_t> needs_index;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        if (!survives[i]) continue;
        Parameters& p = entries[i];
        if (match[i] != none) {
            Instance& old = instances[match[i]];
            if (fade > 0.0f) {
                // Continue from the weight on screen; a new target is reached no sooner than
                // `fade`. An unchanged target keeps the running ramp: the caught-up entry's
                // delay has already run down by `elapsed`, so taking it would make the weight
                // jump (docs/controller.md, "Replication", step 3).
                p.weight = old.params.weight;
                p.target_weight_delay = p.target_weight != old.params.target_weight
                                            ? std::max(p.target_weight_delay, fade)
                                            : old.params.target_weight_delay;
            }
            // A mask, or a layer (its layer mask) changes what the tracks weigh (docs/masks.md).
            const bool rebind = p.start_bone != old.params.start_bone || p.blend_mode != old.params.blend_mode ||
                                p.mask != old.params.mask || p.layer != old.params.layer;
            old.params = std::move(p);
            old.refresh_sync_key();
            if (rebind) old.bound = false;
            out.push_back(std::move(old));
        } else {
            if (fade > 0.0f) {
                p.weight = 0.0f;
                p.target_weight_delay = fade;
            }
            if (collides[i]) needs_index.push_back(out.size());
            out.emplace_back(std::move(p));
        }
    }
    return needs_index;
}

}  // namespace anim::detail
// ---- end anim/controller/replace_animations.hpp ----
// ---- begin anim/controller/sync_groups.hpp ----
// Sync groups: the instances that share a sync group name follow one leader's normalised
// phase, or its position between sync markers, and the group plays at the weight-blended rate
// of its members (docs/sync.md, "Rules"). The controller asks begin() once per update, steps
// each member through step() and finally calls align(). Group names are hashed when
// parameters enter the controller (controller_instance::refresh_sync_key), never per frame.


#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace anim::detail {

class sync_groups {
public:
    /// A leader chosen by the user, remembered by identity (animation and instance index), so
    /// that it survives removals before it in the list.
    struct pin {
        name_hash group = 0;
        const void* animation = nullptr;
        std::size_t instance_index = 0;
    };

    void set_pin(name_hash group, const void* animation, std::size_t instance_index) {
        clear_pin(group);
        pins_.push_back({group, animation, instance_index});
    }
    void clear_pin(name_hash group) noexcept {
        std::erase_if(pins_, [group](const pin& p) { return p.group == group; });
    }
    std::span<const pin> pins() const noexcept { return pins_; }
    void clear_pins() noexcept { pins_.clear(); }

    /// Called before the instances are stepped. Finds each group's leader (the pinned one,
    /// else the highest weight, ties to the first in application order `order`), its rate
    /// and moves newcomers onto the leader (docs/sync.md, "Entering and leaving"). Returns
    /// false, having done nothing else, when no instance is in a group: sync costs one test
    /// per instance when unused.
    template <class Instances, class Order>
    bool begin(Instances& instances, const Order& order) {
        bool any = false;
        for (const auto& inst : instances) any = any || inst.sync_member;
        if (!any) return false;
        groups_.clear();
        if (groups_.capacity() < instances.size()) groups_.reserve(instances.size());  // grows with the list only
        for (const std::size_t i : order) {
            auto& inst = instances[i];
            if (!inst.sync_member) continue;
            inst.sync_slot = slot_of(inst.sync_key);
            group_state& g = groups_[inst.sync_slot];
            const auto& p = inst.params;
            const float w = std::clamp(p.weight, 0.0f, 1.0f);
            if (is_pinned(g.key, p.animation().get(), p.instance_index)) {
                g.leader = i;
                g.pinned = true;
            } else if (!g.pinned && (g.leader == npos || w > g.leader_weight)) {
                g.leader = i;
                g.leader_weight = w;
            }
            const double range = static_cast<double>(p.time_max()) - static_cast<double>(p.time_min());
            if (p.speed != 0.0f && range > 1e-6) {
                g.weighted_duration += static_cast<double>(w) * range / std::abs(static_cast<double>(p.speed));
                g.weight_sum += static_cast<double>(w);
            }
        }
        drop_stale_pins();
        for (group_state& g : groups_) {
            const auto& lp = instances[g.leader].params;
            const double range = static_cast<double>(lp.time_max()) - static_cast<double>(lp.time_min());
            // Group cycle duration D = sum(w_i D_i) / sum(w_i); all weights 0: the leader's own.
            double duration = 0.0;
            if (g.weight_sum > 0.0)
                duration = g.weighted_duration / g.weight_sum;
            else if (lp.speed != 0.0f && range > 1e-6)
                duration = range / std::abs(static_cast<double>(lp.speed));
            g.phase_rate = duration > 0.0 ? (lp.speed > 0.0f ? 1.0 : -1.0) / duration : 0.0;
        }
        align(instances);
        return true;
    }

    /// Steps one instance through `step_fn(params)`; a member advances by the group's phase
    /// rate times its own time range, so that the whole group keeps one phase (the scheduling
    /// policy still decides wraps, bounces, completion and triggers).
    template <class Instance, class StepFn>
    auto step(Instance& inst, StepFn&& step_fn) {
        if (!inst.sync_member) return step_fn(inst.params);
        auto& p = inst.params;
        const group_state& g = groups_[inst.sync_slot];
        const float own_speed = p.speed;
        const bool own_up = own_speed > 0.0f;
        const double range = static_cast<double>(p.time_max()) - static_cast<double>(p.time_min());
        p.speed = static_cast<float>(g.phase_rate * range);
        // The ping-pong direction flag is relative to the sign of speed: keep the direction
        // of travel while the sign is borrowed from the leader.
        const bool group_up = p.speed > 0.0f;
        if (group_up != own_up && p.speed != 0.0f) p.ping_pong_reversed = !p.ping_pong_reversed;
        auto result = step_fn(p);
        if (group_up != own_up && p.speed != 0.0f) p.ping_pong_reversed = !p.ping_pong_reversed;
        p.speed = own_speed;
        return result;
    }

    /// Puts every follower at its leader's position: between the same pair of sync markers
    /// when both have it, else at the same normalised phase.
    template <class Instances>
    void align(Instances& instances) const {
        for (std::size_t i = 0; i < instances.size(); ++i) {
            auto& inst = instances[i];
            if (!inst.sync_member) continue;
            const std::size_t leader = groups_[inst.sync_slot].leader;
            if (leader != i) follow(instances[leader].params, inst.params);
        }
    }

private:
    struct group_state {
        name_hash key = 0;
        std::size_t leader = npos;
        float leader_weight = 0.0f;
        bool pinned = false;
        double weighted_duration = 0.0, weight_sum = 0.0;
        double phase_rate = 0.0;  ///< signed phase per second
    };

    std::uint32_t slot_of(name_hash key) {
        for (std::size_t k = 0; k < groups_.size(); ++k)
            if (groups_[k].key == key) return static_cast<std::uint32_t>(k);
        groups_.push_back(group_state{key});  // capacity reserved in begin()
        return static_cast<std::uint32_t>(groups_.size() - 1);
    }

    bool is_pinned(name_hash key, const void* animation, std::size_t instance_index) const noexcept {
        for (const pin& p : pins_)
            if (p.group == key && p.animation == animation && p.instance_index == instance_index) return true;
        return false;
    }

    /// A pin whose instance left the group or was removed is forgotten (docs/sync.md): the
    /// group falls back to the highest weight, and a later instance that happens to get the
    /// same identity does not inherit the pin.
    void drop_stale_pins() noexcept {
        std::erase_if(pins_, [this](const pin& p) {
            for (const group_state& g : groups_)
                if (g.key == p.group) return !g.pinned;
            return true;
        });
    }

    /// Whether the markers of a time range are read cyclically (looped, not ping-pong).
    template <class Params>
    static bool cyclic(const Params& p) noexcept {
        return p.looped && !p.ping_pong;
    }

    template <class Params>
    static void follow(const Params& leader, Params& follower) {
        const double lmin = static_cast<double>(leader.time_min()),
                     lrange = static_cast<double>(leader.time_max()) - lmin;
        const double fmin = static_cast<double>(follower.time_min()),
                     frange = static_cast<double>(follower.time_max()) - fmin;
        if (lrange <= 1e-6) return;  // the leader has no phase
        // A follower that does not loop stays at the end it reached, rather than following a
        // looping leader back to the start (docs/sync.md, "Rules").
        const bool forward = leader.speed >= 0.0f;
        if (!follower.looped &&
            follower.get_time_precise() == static_cast<double>(forward ? follower.time_max() : follower.time_min()))
            return;
        double target = 0.0;
        if (!by_markers(leader, follower, target))
            target = fmin + std::clamp((leader.get_time_precise() - lmin) / lrange, 0.0, 1.0) * frange;
        follower.set_time_precise(target);
        if (leader.ping_pong && follower.ping_pong) {
            // Same direction of travel as the leader, relative to the follower's own speed sign.
            const bool leader_up = (leader.speed > 0.0f) != leader.ping_pong_reversed;
            follower.ping_pong_reversed = leader_up != (follower.speed > 0.0f);
        }
    }

    /// The leader's position as (previous marker, fraction to the next); the follower goes to
    /// the first of its marker pairs with the same two names at the same fraction. False when
    /// either has no such pair (then phase is used).
    template <class Params>
    static bool by_markers(const Params& leader, const Params& follower, double& target) {
        if constexpr (!requires { leader.animation()->sync_markers(); }) {
            return false;
        } else {
            const auto lm = leader.animation()->sync_markers();
            const auto fm = follower.animation()->sync_markers();
            if (lm.empty() || fm.empty()) return false;
            const double t = leader.get_time_precise();
            const double lrange = static_cast<double>(leader.time_max()) - static_cast<double>(leader.time_min());
            auto after = static_cast<std::size_t>(
                std::upper_bound(lm.begin(), lm.end(), t,
                                 [](double x, const sync_marker& m) { return x < static_cast<double>(m.time); }) -
                lm.begin());
            std::size_t a = 0, b = 0;
            double ta = 0.0, tb = 0.0;
            if (after == 0 || after == lm.size()) {
                if (!cyclic(leader)) return false;  // before the first or after the last marker
                a = lm.size() - 1;
                b = 0;
                ta = static_cast<double>(lm[a].time);
                tb = static_cast<double>(lm[b].time) + lrange;
                if (after == 0) ta -= lrange, tb -= lrange;
            } else {
                a = after - 1;
                b = after;
                ta = static_cast<double>(lm[a].time);
                tb = static_cast<double>(lm[b].time);
            }
            if (tb - ta <= 0.0) return false;
            const double fraction = (t - ta) / (tb - ta);
            const double frange = static_cast<double>(follower.time_max()) - static_cast<double>(follower.time_min());
            for (std::size_t j = 0; j < fm.size(); ++j) {
                if (fm[j].hash != lm[a].hash) continue;
                double fa = static_cast<double>(fm[j].time), fb = 0.0;
                if (j + 1 < fm.size()) {
                    if (fm[j + 1].hash != lm[b].hash) continue;
                    fb = static_cast<double>(fm[j + 1].time);
                } else {
                    if (!cyclic(follower) || fm[0].hash != lm[b].hash) continue;
                    fb = static_cast<double>(fm[0].time) + frange;
                }
                if (fb - fa <= 0.0) continue;
                double at = fa + fraction * (fb - fa);
                if (at > static_cast<double>(follower.time_max())) at -= frange;  // wrapped past the seam
                target = at;
                return true;
            }
            return false;
        }
    }

    std::vector<group_state> groups_;  ///< rebuilt each update within reserved capacity
    std::vector<pin> pins_;
};

}  // namespace anim::detail
// ---- end anim/controller/sync_groups.hpp ----
// ---- begin anim/controller/basic_animation_controller.hpp ----
// The animation controller: schedules, fades, layers and blends animation instances on the
// sub-tree of one scene node (docs/controller.md, docs/controller_api.md). It is a template over a scene adapter (how to talk
// to the scene graph) and a policy bundle (scheduling, fading, blending, bone evaluation).
//
// Errors never throw: calls that can fail return a status, npos or false, remember the
// status in last_error() and pass it to the error callback if one is set. Exceptions thrown
// by callbacks pass through and leave the controller consistent (docs/controller.md,
// "Callbacks").

// ---- begin anim/controller/detail/call_errors.hpp ----
// The errors the controller's calls return for bad arguments, each naming the call. Plain
// inline functions rather than members of the controller template, so they are compiled once
// per program instead of once per controller type (docs/benchmarks.md, "Compile time").


#include <cmath>
#include <cstddef>
#include <string>

namespace anim::detail {

/// `s` with "where: " in front of its message.
inline status prefixed(const char* where, const status& s) {
    return {s.code(), std::string(where) + ": " + s.message()};
}

inline status out_of_range(const char* where, std::size_t index) {
    return {errc::out_of_range, std::string(where) + ": index " + std::to_string(index) + " is out of range"};
}

/// A non_finite error "where: what is not finite" unless `value` is finite.
inline status check_finite(const char* where, const char* what, float value) {
    if (std::isfinite(value)) return {};
    return {errc::non_finite, std::string(where) + ": " + what + " is not finite"};
}

/// Fade times must be finite and >= 0.
inline status check_fade(const char* where, float fade) {
    if (!std::isfinite(fade)) return {errc::non_finite, std::string(where) + ": fade time is not finite"};
    if (fade < 0.0f)
        return {errc::invalid_argument, std::string(where) + ": fade time " + std::to_string(fade) + " is negative"};
    return {};
}

}  // namespace anim::detail
// ---- end anim/controller/detail/call_errors.hpp ----

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim {

template <class Adapter, class Policies = default_policies>
class basic_animation_controller {
    static_assert(scene_adapter<Adapter>, "Adapter does not satisfy anim::scene_adapter (see scene_adapter.hpp)");

public:
    using adapter_type = Adapter;
    using policies = Policies;
    using node_handle = typename Adapter::node_handle;
    using value_types = typename Adapter::value_types;
    using value_type = typename value_types::variant;
    using animation_type = basic_animation<value_types>;
    using animation_ptr = std::shared_ptr<const animation_type>;
    using parameters = basic_animation_parameters<animation_type>;
    static_assert(detail::check_policies<Policies, parameters, value_types>());
    using trigger_type = typename animation_type::trigger_type;
    using ref = animation_ref<animation_type>;

    /// A trigger crossed during update(); reported after all instances were updated.
    struct trigger_event {
        animation_ptr animation;         ///< keeps the payload alive even if the instance is gone
        std::size_t instance_index = 0;  ///< the instance's instance_index (not its list position)
        /// Points into animation->triggers(); valid during the callback unless the callback
        /// adds triggers to that animation.
        const trigger_type* trigger = nullptr;
    };
    using trigger_callback = std::function<void(basic_animation_controller&, const trigger_event&)>;
    using error_callback = std::function<void(const status&)>;

    static constexpr std::size_t npos = anim::npos;
    /// How many update() calls callbacks may make during one outermost update(); later ones
    /// fail (docs/controller.md, "Callbacks"). Bounds a callback that updates on every trigger.
    static constexpr std::size_t max_nested_updates = 16;

    /// Animates `node` and its descendants through `adapter`. A null node, or one the
    /// adapter says is not in its scene, leaves the controller detached: node_status() and
    /// last_error() say why, and update(), apply() and add_animation() fail.
    basic_animation_controller(Adapter adapter, node_handle node);

    /// Convenience for adapters built from a scene object: `controller(scene, node)`.
    template <class Scene, class Node>
    requires(std::constructible_from<Adapter, Scene&>&& std::convertible_to<Node*, node_handle>)
        basic_animation_controller(Scene& scene_graph, Node& node)
        : basic_animation_controller(adapter_maker::of(scene_graph), node_handle(&node)) {}
    /// Same, with the node given as a handle: `controller(scene, &node)`.
    template <class Scene>
    requires(std::constructible_from<Adapter, Scene&> && !std::same_as<std::remove_cv_t<Scene>, Adapter>)
        basic_animation_controller(Scene& scene_graph, node_handle node)
        : basic_animation_controller(adapter_maker::of(scene_graph), node) {}

    /// Not copyable: two controllers driving the same nodes would fight over them. Movable,
    /// so controllers can live in containers; the moved-from controller is detached (its
    /// calls fail as for a null node). Never move a controller while one of its calls or
    /// callbacks runs (docs/controller.md, "Ownership and moving").
    basic_animation_controller(const basic_animation_controller&) = delete;
    basic_animation_controller& operator=(const basic_animation_controller&) = delete;
    basic_animation_controller(basic_animation_controller&& other) noexcept;
    basic_animation_controller& operator=(basic_animation_controller&& other) noexcept;
    ~basic_animation_controller();

    Adapter& adapter() noexcept { return adapter_; }
    node_handle node() const noexcept { return node_; }

    /// Callbacks may replace or clear themselves while they run: the running one is kept
    /// alive until it returns, the new one is used from the next event.
    void set_trigger_callback(trigger_callback callback);
    void set_error_callback(error_callback callback);
    /// The status of the most recent failed call (ok if none failed yet).
    const status& last_error() const noexcept { return last_error_; }
    /// Reports `s` as the controller's own calls report their errors: stores it in
    /// last_error() and passes it to the error callback. Returns `s`; an ok status is only
    /// returned. For functions outside the class that act on a controller (load_snapshot).
    status report(status s);
    /// Ok while the controller's node is usable: not null, in the adapter's scene and not
    /// removed from it (checked when the scene's structure changes, if the adapter offers
    /// node_id; see docs/scene_adapter.md). Once not ok, it stays so.
    const status& node_status() const noexcept { return node_status_; }
    /// Track bindings that could not be resolved, each reported once (track name and reason).
    const std::vector<status>& binding_errors() const noexcept { return bindings_.errors(); }

    // --- low-level API -----------------------------------------------------------------

    std::size_t get_num_animations() const noexcept { return instances_.size(); }

    /// The parameters at list position `index`, or "none" (has_value() false, null
    /// animation) when out of range.
    parameters_lookup<parameters> get_animation_parameters(std::size_t index) const;
    /// The parameters at list position `index` without a copy, or null when out of range;
    /// valid until the instance list changes. For per-frame readers (docs/controller_api.md).
    const parameters* peek_animation_parameters(std::size_t index) const noexcept {
        return index < instances_.size() ? &instances_[index].params : nullptr;
    }

    /// Appends an instance; the controller assigns its instance index. Returns its position,
    /// or npos if the parameters are invalid.
    std::size_t add_animation(parameters p);

    /// Replaces the parameters of instance `index`; animation and instance index must stay.
    status update_animation(std::size_t index, const parameters& p);

    /// Removes instance `index` at once.
    status remove_animation(std::size_t index);

    // --- medium-level API --------------------------------------------------------------

    /// Highest list position playing `animation`, or npos.
    std::size_t find_last_animation(ref clip) const noexcept;
    /// Highest list position playing `animation` in `layer`, or npos.
    std::size_t find_last_animation(ref clip, unsigned layer) const noexcept;
    parameters_lookup<parameters> get_last_animation_parameters(ref clip) const {
        return get_animation_parameters(find_last_animation(clip));
    }
    bool is_playing(ref clip) const noexcept { return find_last_animation(clip) != npos; }

    /// Appends a new instance; with fade > 0 it starts at weight 0 and reaches its target
    /// weight in `fade` seconds.
    std::size_t play_new(parameters p, float fade = 0.0f);

    std::size_t play_new_exclusive(parameters p, float fade = 0.0f);

    /// Reuses the last instance of p's animation in p's layer (taking p's speed, its
    /// remove-on-zero-weight flag and fading to its target weight), or plays a new one.
    std::size_t play_existing(const parameters& p, float fade = 0.0f);

    std::size_t play_existing_exclusive(const parameters& p, float fade = 0.0f);

    /// Fades the last instance of `animation` to `weight` over `time` seconds.
    bool fade(ref clip, float weight, float time);

    /// Fades out and removes the last instance of `animation`.
    bool stop(ref clip, float fade = 0.0f);
    /// Fades out and removes every instance in `layer`; returns how many.
    std::size_t stop_layer(unsigned layer, float fade = 0.0f);
    /// Like stop_layer but keeps the instance at list position `except`, which must exist
    /// (out of range is an error and stops nothing).
    std::size_t stop_layer_except(unsigned layer, std::size_t except, float fade = 0.0f);
    std::size_t stop_all(float fade = 0.0f);

    bool update_animation_time(ref clip, float time);
    /// fade == 0 sets weight and target at once; otherwise fades to `weight` over `fade` s.
    bool update_animation_weight(ref clip, float weight, float fade = 0.0f);
    bool update_animation_speed(ref clip, float speed);

    // --- sync groups (docs/sync.md) ----------------------------------------------------------

    /// Pins the leader of sync group `group` to the instance at list position `index`, which
    /// must be in that group. The pin lasts while that instance stays in the group.
    status set_sync_leader(std::string_view group, std::size_t index);
    /// Back to the default leader (highest weight, ties to the first in application order).
    status clear_sync_leader(std::string_view group);
    /// List position of the instance that leads `group` now, or npos if no instance is in it.
    std::size_t get_sync_leader(std::string_view group) const;
    /// Calls f(std::string_view group, std::size_t list position) for every leader pinned with
    /// set_sync_leader that still plays in its group (what a snapshot stores).
    template <class F>
    void for_each_sync_leader(F&& f) const {
        for (const auto& pin : sync_.pins())
            for (std::size_t i = 0; i < instances_.size(); ++i) {
                const auto& p = instances_[i].params;
                if (p.animation().get() == pin.animation && p.instance_index == pin.instance_index) {
                    if (!p.sync_group.empty() && hash_name(p.sync_group) == pin.group)
                        f(std::string_view(p.sync_group), i);
                    break;
                }
            }
    }
    /// Back to the default leader in every group.
    void clear_sync_leaders() noexcept { sync_.clear_pins(); }

    // --- update ----------------------------------------------------------------------------

    /// Advances every instance by dt seconds (docs/controller_api.md, "One update"), applies them to the scene and then
    /// reports crossed triggers. dt must be finite and >= 0; otherwise nothing changes.
    status update(float dt);

    /// Applies the current state to the scene without advancing time. Fails (writing
    /// nothing) when the controller's node is gone.
    status apply();

    /// Evaluates bone tracks into the skeleton's pose. Touches only this controller's
    /// instances and skeleton, so different controllers may run it concurrently (it calls
    /// no callback; problems it finds are reported by the next apply()).
    void evaluate_bones();

    /// Cache hints for loops over many controllers (update_and_evaluate_bones from 128 of
    /// them on): prefetch_state() asks for the lines of this controller's per-frame state
    /// (its instances, their order, the bone index list) a character ahead of its update();
    /// prefetch_instances(), once those lines are in, for the blocks the instances point to
    /// (block maps, key hints). With thousands of characters the misses then overlap instead of
    /// stalling one after another (docs/benchmarks.md, "Crowd (2026-12-25)"). Both read only
    /// this controller's members and change nothing.
    void prefetch_state() const noexcept {
        detail::prefetch_elements(instances_);
        detail::prefetch_elements(order_);
        bindings_.prefetch_own();
    }
    void prefetch_instances() const noexcept { bindings_.prefetch(instances_); }

    // --- replication and snapshots ---------------------------------------------------------
    // Rules in docs/controller.md, "Replication: replace_animations" and "Snapshots".

    /// Merges an external list of parameters (a server's state, a recorded frame) into the
    /// running instances of every layer. Each entry first advances by `elapsed` as in
    /// update(elapsed); entries continue the running instance with the same animation and
    /// instance index, keeping its weight and fading to the new target over at least `fade`;
    /// running instances without an entry fade out over `fade`; new entries fade in from 0.
    /// With elapsed == 0 and fade == 0 the instance list becomes exactly `list`. Afterwards
    /// the list holds the unmatched old instances (old order), then the entries (list order).
    /// Invalid input is rejected with nothing changed.
    status replace_animations(std::span<const parameters> list, float elapsed, float fade);
    /// Same, but only instances in `layers` are matched, faded out or replaced; the others
    /// stay as they are. Every entry must lie in one of `layers`.
    status replace_animations(std::span<const parameters> list, float elapsed, float fade,
                              std::span<const unsigned> layers);
    status replace_animations(std::span<const parameters> list, float elapsed, float fade,
                              std::initializer_list<unsigned> layers);

    /// Every instance's parameters in list order: what a snapshot stores and what
    /// replace_animations(list, 0, 0) restores.
    std::vector<parameters> get_all_animation_parameters() const;

    // --- layer masks (docs/masks.md, "Layer masks") ----------------------------------------

    /// Multiplies the transform tracks of every instance in `layer` by `mask` (replacing the
    /// layer's previous mask). An invalid mask is rejected, nothing changed.
    status set_layer_mask(unsigned layer, bone_mask_ref mask) {
        if (!mask)
            return fail({errc::invalid_argument, "set_layer_mask: layer " + std::to_string(layer) +
                                                     ": the mask is null (clear_layer_mask removes one)"});
        if (auto s = mask->validate(); !s)
            return fail(
                detail::prefixed("set_layer_mask", {s.code(), "layer " + std::to_string(layer) + ": " + s.message()}));
        bindings_.set_layer_mask(layer, mask.shared());
        rebind_layer(layer);
        return {};
    }
    /// Removes the mask of `layer` (nothing if it has none).
    void clear_layer_mask(unsigned layer) {
        if (!bindings_.layer_mask(layer)) return;
        bindings_.set_layer_mask(layer, nullptr);
        rebind_layer(layer);
    }
    /// The mask of `layer`, or null.
    const bone_mask* layer_mask(unsigned layer) const noexcept { return bindings_.layer_mask(layer); }
    /// Calls f(unsigned layer, const bone_mask&) for every layer that has a mask, in the order
    /// the masks were set (what a snapshot stores: docs/controller.md, "Controller state").
    template <class F>
    void for_each_layer_mask(F&& f) const {
        for (const auto& [layer, mask] : bindings_.layer_masks()) f(layer, *mask);
    }
    /// Removes every layer mask.
    void clear_layer_masks() {
        while (!bindings_.layer_masks().empty()) clear_layer_mask(bindings_.layer_masks().back().first);
    }
    // --- root motion (docs/root_motion.md) ---------------------------------------------------

    /// Extracts the motion of `settings.bone` in every update() from now on. The bone must be
    /// the controller's node (""), a node below it or a bone of its skeleton; the mode must
    /// extract something and the up axis must be finite and non-zero. On error nothing changes.
    status set_root_motion(root_motion_settings settings);
    /// Turns root motion off; the root moves in the pose again.
    void clear_root_motion() noexcept { root_motion_.clear(); }
    bool has_root_motion() const noexcept { return root_motion_.enabled(); }
    /// The settings in use (up axis normalised); meaningful while has_root_motion().
    const root_motion_settings& get_root_motion_settings() const noexcept { return root_motion_.settings(); }
    /// The blended motion of the last update(): identity when root motion is off, dt was 0 or
    /// no instance moves the root.
    const root_motion_delta& root_motion() const noexcept { return root_motion_.delta(); }

private:
    status replace_in_layers(std::span<const parameters> list, float elapsed, float fade,
                             const detail::affected_layers& layers) {
        if (!node_status_) return fail(detached("replace_animations"));
        if (auto s = detail::validate_replacement(list, elapsed, fade, layers); !s) return fail(std::move(s));
        std::vector<instance_type> merged;
        const std::vector<std::size_t> needs_index =
            detail::merge_replacement<Policies>(instances_, merged, list, elapsed, fade, layers, zero_weight,
                                                [](parameters& p, float time) { remove_delayed(p, time); });
        instances_.swap(merged);
        // An entry whose identity an instance outside the affected layers holds gets the
        // smallest free instance index instead (indices stay unique per animation): the pool
        // is rebuilt from everything else, then those entries acquire theirs.
        std::vector<bool> unsettled(instances_.size(), false);
        for (std::size_t position : needs_index) unsettled[position] = true;
        std::vector<const instance_type*> settled;
        settled.reserve(instances_.size());
        for (std::size_t i = 0; i < instances_.size(); ++i)
            if (!unsettled[i]) settled.push_back(&instances_[i]);
        instance_indices_.rebuild(
            settled, [](const instance_type* inst) { return inst->params.animation().get(); },
            [](const instance_type* inst) { return inst->params.instance_index; });
        for (std::size_t position : needs_index) {
            auto& p = instances_[position].params;
            p.instance_index = instance_indices_.acquire(p.animation().get());
        }
        order_.reserve(instances_.size());
        order_dirty_ = true;
        reserve_trigger_events();
        return {};
    }
    // --- end of replication and snapshots ----------------------------------------------------

private:
    /// Builds the adapter from a scene object in place (no copy or move of the adapter). The
    /// scene constructors above delegate through it to one constructor that is not a template,
    /// so that separate compilation leaves constructing the members to the implementation unit
    /// (docs/build_modes.md).
    struct adapter_maker {
        Adapter (*make)(void* scene_graph);
        void* scene_graph;

        template <class Scene>
        static adapter_maker of(Scene& scene_graph) noexcept {
            return {[](void* s) -> Adapter { return Adapter(*static_cast<Scene*>(s)); },
                    const_cast<void*>(static_cast<const void*>(std::addressof(scene_graph)))};
        }
    };
    basic_animation_controller(adapter_maker maker, node_handle node);

    using instance_type = detail::controller_instance<parameters>;
    using bindings_type = detail::binding_table<Adapter>;
    static constexpr float zero_weight = 1e-4f;

    /// add_animation, with errors naming `where` (the public call the user made).
    std::size_t add_as(const char* where, parameters p) {
        if (!node_status_) return failed(detached(where), npos);
        if (auto s = p.validate(); !s) return failed(detail::prefixed(where, s), npos);
        p.instance_index = instance_indices_.acquire(p.animation().get());
        instances_.emplace_back(std::move(p));  // bound lazily, on the next update or apply
        order_.reserve(instances_.size());      // so that rebuilding the order never allocates
        order_dirty_ = true;
        reserve_trigger_events();
        return instances_.size() - 1;
    }

    std::size_t play_new_as(const char* where, parameters p, float fade) {
        if (auto s = detail::check_fade(where, fade); !s) return failed(std::move(s), npos);
        if (fade > 0.0f) {
            p.weight = 0.0f;
            p.target_weight_delay = fade;
        }
        return add_as(where, std::move(p));
    }

    std::size_t play_existing_as(const char* where, const parameters& p, float fade) {
        if (auto s = detail::check_fade(where, fade); !s) return failed(std::move(s), npos);
        if (auto s = p.validate(); !s) return failed(detail::prefixed(where, s), npos);
        const std::size_t index = find_last_animation(p.animation().get(), p.layer);
        if (index == npos) return play_new_as(where, p, fade);
        auto& existing = instances_[index].params;
        existing.speed = p.speed;
        existing.remove_on_zero_weight = p.remove_on_zero_weight;
        if (existing.target_weight != p.target_weight) {
            existing.target_weight = p.target_weight;
            existing.target_weight_delay = fade;
        }
        return index;
    }

    /// Runs a function when the scope ends, also by an exception.
    template <class F>
    struct scope_exit {
        F f;
        ~scope_exit() { f(); }
    };
    template <class F>
    scope_exit(F) -> scope_exit<F>;

    /// The callback gets its own copy of the status (not last_error_, which it may change
    /// by calling us); errors raised while the error callback runs are recorded but not
    /// passed to it again, so a failing call inside it cannot recurse without end.
    void report_error(status s) {
        last_error_ = s;
        if (!on_error_ || in_error_callback_) return;
        const std::shared_ptr<const error_callback> callback = on_error_;  // survives replacement
        in_error_callback_ = true;
        const scope_exit leave{[this] { in_error_callback_ = false; }};
        (*callback)(s);
    }
    status fail(status s) {
        report_error(s);
        return s;
    }
    /// Reports `s` and returns `value`, the call's failure value (false, 0 or npos).
    template <class T>
    T failed(status s, T value) {
        report_error(std::move(s));
        return value;
    }
    void attach();
    /// What a move leaves behind: no instances and a node status that makes every call fail.
    void detach_moved_from() noexcept {
        instances_.clear();
        order_.clear();
        order_dirty_ = true;
        on_trigger_.reset();
        on_error_.reset();
        node_status_ = {errc::invalid_state, "animation controller: it was moved from"};
    }

    /// Whether the controller's node is still usable; asked again only when the scene's
    /// structure changed, so it costs one comparison per frame.
    status check_node(const char* where) {
        if constexpr (requires {
                          { adapter_.node_id(node_) } -> std::convertible_to<std::uint64_t>;
                      }) {
            if (node_status_ && adapter_.structure_version() != checked_version_) {
                checked_version_ = adapter_.structure_version();
                if (adapter_.node_id(node_) != node_id_)
                    node_status_ = {errc::invalid_state, "animation controller: its node was removed from the scene"};
            }
        }
        if (node_status_) return {};
        return fail(detached(where));
    }
    status detached(const char* where) const { return detail::prefixed(where, node_status_); }

    /// Passes binding errors not yet reported to the error callback. A member counter, so a
    /// callback that re-enters apply() does not report an error twice.
    void forward_binding_errors() {
        while (forwarded_errors_ < bindings_.errors().size()) report_error(bindings_.errors()[forwarded_errors_++]);
    }

    parameters* last_params(ref clip) {
        const std::size_t index = find_last_animation(clip);
        return index == npos ? nullptr : &instances_[index].params;
    }

    void rebind_layer(unsigned layer) noexcept {
        for (auto& inst : instances_)
            if (inst.params.layer == layer) inst.bound = false;
    }

    void release_instance_index(const instance_type& inst) {
        instance_indices_.release(inst.params.animation().get(), inst.params.instance_index);
    }

    /// For code that rewrites instances_ wholesale (replacing or restoring the list) rather
    /// than through add_animation/remove_animation: instance indices must already be unique
    /// per animation; this re-derives the free indices and the application order.
    void instances_rewritten() {
        instance_indices_.rebuild(
            instances_, [](const instance_type& inst) { return inst.params.animation().get(); },
            [](const instance_type& inst) { return inst.params.instance_index; });
        order_.reserve(instances_.size());
        order_dirty_ = true;
        reserve_trigger_events();
    }

    /// Application order (docs/controller.md, "Instance list and indices"): positions in
    /// instances_, stable-sorted by layer. Rebuilt only when membership or a layer changed,
    /// in place (capacity reserved by add_animation), so it never allocates per frame.
    void update_order() {
        if (!order_dirty_ && order_.size() == instances_.size()) return;
        order_.resize(instances_.size());
        for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
        Policies::scheduling::order(order_, [this](std::size_t i) { return instances_[i].params.layer; });
        order_dirty_ = false;
    }

    /// "Remove delayed": fade to zero and go; an instance already fading to zero keeps the
    /// shorter of its remaining delay and `fade`.
    static void remove_delayed(parameters& p, float fade) {
        p.remove_on_zero_weight = true;
        if (p.target_weight == 0.0f) {
            p.target_weight_delay = std::min(p.target_weight_delay, fade);
        } else {
            p.target_weight = 0.0f;
            p.target_weight_delay = fade;
        }
    }

    template <class Pred>
    std::size_t stop_if(const char* where, float fade, Pred pred) {
        if (auto s = detail::check_fade(where, fade); !s) return failed(std::move(s), std::size_t{0});
        std::size_t count = 0;
        for (std::size_t i = 0; i < instances_.size(); ++i) {
            if (!pred(i)) continue;
            remove_delayed(instances_[i].params, fade);
            ++count;
        }
        return count;
    }

    /// A step reports each trigger of each instance at most once, so this capacity keeps
    /// update() free of allocations.
    void reserve_trigger_events() {
        std::size_t total = 0;
        for (const auto& inst : instances_) total += inst.params.animation()->triggers().size();
        pending_triggers_.reserve(total);
        if (!firing_) firing_triggers_.reserve(total);  // never while it is being iterated
    }

    /// Pending events name their trigger by time and rank among the triggers of that time,
    /// not by pointer: a callback may add triggers to the animation (reallocating the list)
    /// before the event fires. Triggers of equal time keep their order on insertion, so the
    /// rank still finds the same trigger; a trigger that is no longer there is skipped.
    struct pending_trigger {
        animation_ptr animation;
        std::size_t instance_index = 0;
        float time = 0.0f;
        std::size_t rank = 0;
    };

    static std::size_t first_at_or_after(std::span<const trigger_type> triggers, float time) {
        return static_cast<std::size_t>(std::lower_bound(triggers.begin(), triggers.end(), time,
                                                         [](const trigger_type& tr, float t) { return tr.time < t; }) -
                                        triggers.begin());
    }

    void collect_triggers(const parameters& p, const time_step& step) {
        const auto& clip = p.animation();
        const auto triggers = clip->triggers();
        if (triggers.empty()) return;
        const auto push = [&](const trigger_type& tr) {
            const auto at = static_cast<std::size_t>(&tr - triggers.data());
            pending_triggers_.push_back({clip, p.instance_index, tr.time, at - first_at_or_after(triggers, tr.time)});
        };
        if (step.bounces == 1 && !step.full_cycle)  // ping-pong (docs/sync.md, "Ping-pong")
            detail::for_each_crossed_bounce(triggers, step.from, step.bounce_at, step.to, step.forward, push);
        else
            detail::for_each_crossed(triggers, step.from, step.to, step.forward, step.wrapped, step.full_cycle,
                                     p.time_min(), p.time_max(), push);
    }

    void fire(const pending_trigger& pending) {
        const std::shared_ptr<const trigger_callback> callback = on_trigger_;  // survives replacement
        if (!callback) return;
        const auto triggers = pending.animation->triggers();
        const std::size_t at = first_at_or_after(triggers, pending.time) + pending.rank;
        if (at >= triggers.size() || triggers[at].time != pending.time) return;
        const trigger_event event{pending.animation, pending.instance_index, &triggers[at]};
        (*callback)(*this, event);
    }

    Adapter adapter_;
    node_handle node_;
    std::vector<instance_type> instances_;  ///< insertion order; update() never reorders it
    std::vector<std::size_t> order_;        ///< application order, see update_order()
    bool order_dirty_ = true;
    instance_index_pool<animation_type> instance_indices_;
    bindings_type bindings_;
    std::vector<pending_trigger> pending_triggers_, firing_triggers_;
    detail::sync_groups sync_;
    std::size_t forwarded_errors_ = 0;
    bool firing_ = false;
    bool in_error_callback_ = false;
    std::size_t update_depth_ = 0;    ///< update() calls on the stack
    std::size_t nested_updates_ = 0;  ///< update() calls from callbacks in the outermost one
    std::shared_ptr<const trigger_callback> on_trigger_;
    std::shared_ptr<const error_callback> on_error_;
    status last_error_;
    status node_status_;
    std::uint64_t node_id_ = 0;
    std::uint64_t checked_version_ = 0;
    detail::root_motion_state<Policies> root_motion_;

    /// Whether a node named `name` is `n` or below it (set_root_motion only, not per frame).
    bool has_named_node(node_handle n, std::string_view name) const {
        if (n == node_handle{}) return false;
        if (std::string_view(adapter_.name(n)) == name) return true;
        const std::size_t count = adapter_.child_count(n);
        for (std::size_t i = 0; i < count; ++i)
            if (has_named_node(adapter_.child(n, i), name)) return true;
        return false;
    }

    /// Keep-in-place: after the pose of `kind` targets was written, the root's extracted
    /// components are taken out again (docs/root_motion.md, "Keeping the root in place").
    void keep_root_in_place(detail::target_kind kind) {
        if (!root_motion_.enabled() || !root_motion_.settings().keep_root_in_place) return;
        const detail::target_handle t = root_motion_.root_target(instances_, order_);
        if (t.kind != kind) return;
        bindings_.modify_transform(adapter_, t, [this](transform& local) {
            detail::root_motion_policy_t<Policies>::keep_in_place(local, root_motion_.settings());
        });
    }
};

// The calls that do work are defined out of the class body, not inline: with the controller
// declared `extern template` (separate compilation, docs/build_modes.md) compilers then leave
// their instantiation to the one implementation unit, whereas GCC still instantiates members
// defined inside the class body in every unit that calls them.

template <class Adapter, class Policies>
basic_animation_controller<Adapter, Policies>::basic_animation_controller(Adapter adapter, node_handle node)
    : adapter_(std::move(adapter)), node_(node) {
    attach();
}

template <class Adapter, class Policies>
basic_animation_controller<Adapter, Policies>::basic_animation_controller(adapter_maker maker, node_handle node)
    : adapter_(maker.make(maker.scene_graph)), node_(node) {
    attach();
}

template <class Adapter, class Policies>
basic_animation_controller<Adapter, Policies>::basic_animation_controller(basic_animation_controller&& other) noexcept
    : adapter_(std::move(other.adapter_)),
      node_(other.node_),
      instances_(std::move(other.instances_)),
      order_(std::move(other.order_)),
      order_dirty_(other.order_dirty_),
      instance_indices_(std::move(other.instance_indices_)),
      bindings_(std::move(other.bindings_)),
      pending_triggers_(std::move(other.pending_triggers_)),
      firing_triggers_(std::move(other.firing_triggers_)),
      sync_(std::move(other.sync_)),
      forwarded_errors_(other.forwarded_errors_),
      on_trigger_(std::move(other.on_trigger_)),
      on_error_(std::move(other.on_error_)),
      last_error_(std::move(other.last_error_)),
      node_status_(std::move(other.node_status_)),
      node_id_(other.node_id_),
      checked_version_(other.checked_version_),
      root_motion_(std::move(other.root_motion_)) {
    other.detach_moved_from();
}

template <class Adapter, class Policies>
auto basic_animation_controller<Adapter, Policies>::operator=(basic_animation_controller&& other) noexcept
    -> basic_animation_controller& {
    if (this == &other) return *this;
    adapter_ = std::move(other.adapter_);
    node_ = other.node_;
    instances_ = std::move(other.instances_);
    order_ = std::move(other.order_);
    order_dirty_ = other.order_dirty_;
    instance_indices_ = std::move(other.instance_indices_);
    bindings_ = std::move(other.bindings_);
    pending_triggers_ = std::move(other.pending_triggers_);
    firing_triggers_ = std::move(other.firing_triggers_);
    sync_ = std::move(other.sync_);
    forwarded_errors_ = other.forwarded_errors_;
    on_trigger_ = std::move(other.on_trigger_);
    on_error_ = std::move(other.on_error_);
    last_error_ = std::move(other.last_error_);
    node_status_ = std::move(other.node_status_);
    node_id_ = other.node_id_;
    checked_version_ = other.checked_version_;
    root_motion_ = std::move(other.root_motion_);
    other.detach_moved_from();
    return *this;
}

template <class Adapter, class Policies>
basic_animation_controller<Adapter, Policies>::~basic_animation_controller() = default;

template <class Adapter, class Policies>
void basic_animation_controller<Adapter, Policies>::set_trigger_callback(trigger_callback callback) {
    on_trigger_ = callback ? std::make_shared<const trigger_callback>(std::move(callback)) : nullptr;
}

template <class Adapter, class Policies>
void basic_animation_controller<Adapter, Policies>::set_error_callback(error_callback callback) {
    on_error_ = callback ? std::make_shared<const error_callback>(std::move(callback)) : nullptr;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::report(status s) {
    if (s.ok()) return s;
    return fail(std::move(s));
}

template <class Adapter, class Policies>
auto basic_animation_controller<Adapter, Policies>::get_animation_parameters(std::size_t index) const
    -> parameters_lookup<parameters> {
    if (index >= instances_.size()) return {};
    return parameters_lookup<parameters>(instances_[index].params);
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::add_animation(parameters p) {
    return add_as("add_animation", std::move(p));
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::update_animation(std::size_t index, const parameters& p) {
    if (index >= instances_.size()) return fail(detail::out_of_range("update_animation", index));
    auto& inst = instances_[index];
    if (p.animation() != inst.params.animation())
        return fail({errc::invalid_argument, "update_animation: instance " + std::to_string(index) +
                                                 " plays another animation; the animation cannot change"});
    if (p.instance_index != inst.params.instance_index)
        return fail({errc::invalid_argument, "update_animation: instance index of instance " + std::to_string(index) +
                                                 " is " + std::to_string(inst.params.instance_index) +
                                                 " and cannot change to " + std::to_string(p.instance_index)});
    if (auto s = p.validate(); !s) return fail(detail::prefixed("update_animation", s));
    // A mask, or a layer whose mask differs, changes what the tracks weigh (docs/masks.md).
    const bool rebind = p.start_bone != inst.params.start_bone || p.blend_mode != inst.params.blend_mode ||
                        p.mask != inst.params.mask || (p.layer != inst.params.layer && bindings_.has_layer_masks());
    if (p.layer != inst.params.layer) order_dirty_ = true;
    inst.params = p;
    inst.refresh_sync_key();
    if (rebind) inst.bound = false;
    return {};
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::remove_animation(std::size_t index) {
    if (index >= instances_.size()) return fail(detail::out_of_range("remove_animation", index));
    release_instance_index(instances_[index]);
    instances_.erase(instances_.begin() + static_cast<std::ptrdiff_t>(index));
    order_dirty_ = true;
    return {};
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::find_last_animation(ref clip) const noexcept {
    for (std::size_t i = instances_.size(); i-- > 0;)
        if (instances_[i].params.animation().get() == clip.get()) return i;
    return npos;
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::find_last_animation(ref clip,
                                                                               unsigned layer) const noexcept {
    for (std::size_t i = instances_.size(); i-- > 0;)
        if (instances_[i].params.animation().get() == clip.get() && instances_[i].params.layer == layer) return i;
    return npos;
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::play_new(parameters p, float fade) {
    return play_new_as("play_new", std::move(p), fade);
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::play_new_exclusive(parameters p, float fade) {
    const unsigned layer = p.layer;
    const std::size_t index = play_new_as("play_new_exclusive", std::move(p), fade);
    if (index != npos) stop_layer_except(layer, index, fade);
    return index;
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::play_existing(const parameters& p, float fade) {
    return play_existing_as("play_existing", p, fade);
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::play_existing_exclusive(const parameters& p, float fade) {
    const std::size_t index = play_existing_as("play_existing_exclusive", p, fade);
    if (index != npos) stop_layer_except(p.layer, index, fade);
    return index;
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::fade(ref clip, float weight, float time) {
    if (auto s = detail::check_finite("fade", "weight", weight); !s) return failed(std::move(s), false);
    if (auto s = detail::check_fade("fade", time); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (!p) return false;
    p->target_weight = weight;
    p->target_weight_delay = time;
    return true;
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::stop(ref clip, float fade) {
    if (auto s = detail::check_fade("stop", fade); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (p) remove_delayed(*p, fade);
    return p != nullptr;
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::stop_layer(unsigned layer, float fade) {
    return stop_if("stop_layer", fade, [&](std::size_t i) { return instances_[i].params.layer == layer; });
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::stop_layer_except(unsigned layer, std::size_t except,
                                                                             float fade) {
    if (except >= instances_.size()) return failed(detail::out_of_range("stop_layer_except", except), std::size_t{0});
    return stop_if("stop_layer_except", fade,
                   [&](std::size_t i) { return i != except && instances_[i].params.layer == layer; });
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::stop_all(float fade) {
    return stop_if("stop_all", fade, [](std::size_t) { return true; });
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::update_animation_time(ref clip, float time) {
    if (auto s = detail::check_finite("update_animation_time", "time", time); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (p) p->set_time(time);
    return p != nullptr;
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::update_animation_weight(ref clip, float weight, float fade) {
    if (auto s = detail::check_finite("update_animation_weight", "weight", weight); !s)
        return failed(std::move(s), false);
    if (auto s = detail::check_fade("update_animation_weight", fade); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (!p) return false;
    if (fade > 0.0f) {
        p->target_weight = weight;
        p->target_weight_delay = fade;
    } else {
        p->weight = p->target_weight = weight;
        p->target_weight_delay = 0.0f;
    }
    return true;
}

template <class Adapter, class Policies>
bool basic_animation_controller<Adapter, Policies>::update_animation_speed(ref clip, float speed) {
    if (auto s = detail::check_finite("update_animation_speed", "speed", speed); !s) return failed(std::move(s), false);
    auto* p = last_params(clip);
    if (p) p->speed = speed;
    return p != nullptr;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::set_sync_leader(std::string_view group, std::size_t index) {
    if (index >= instances_.size()) return fail(detail::out_of_range("set_sync_leader", index));
    const auto& p = instances_[index].params;
    if (group.empty() || p.sync_group != group)
        return fail({errc::invalid_argument, std::string("set_sync_leader: instance ")
                                                 .append(std::to_string(index))
                                                 .append(" is in sync group '")
                                                 .append(p.sync_group)
                                                 .append("', not '")
                                                 .append(group)
                                                 .append("'")});
    sync_.set_pin(hash_name(group), p.animation().get(), p.instance_index);
    return {};
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::clear_sync_leader(std::string_view group) {
    sync_.clear_pin(hash_name(group));
    return {};
}

template <class Adapter, class Policies>
std::size_t basic_animation_controller<Adapter, Policies>::get_sync_leader(std::string_view group) const {
    // The rule of sync_groups::begin, asked outside update(): pinned, else highest weight,
    // ties to the first in application order.
    const name_hash key = hash_name(group);
    std::vector<std::size_t> order(instances_.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    Policies::scheduling::order(order, [this](std::size_t i) { return instances_[i].params.layer; });
    std::size_t best = npos;
    float best_weight = 0.0f;
    for (const std::size_t i : order) {
        const auto& inst = instances_[i];
        if (!inst.sync_member || inst.sync_key != key) continue;
        for (const auto& pin : sync_.pins())
            if (pin.group == key && pin.animation == inst.params.animation().get() &&
                pin.instance_index == inst.params.instance_index)
                return i;
        const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
        if (best == npos || w > best_weight) best = i, best_weight = w;
    }
    return best;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::update(float dt) {
    if (!std::isfinite(dt) || dt < 0.0f)
        return fail({errc::invalid_argument, "update: dt " + std::to_string(dt) + " must be finite and >= 0"});
    if (update_depth_ == 0) {
        nested_updates_ = 0;
    } else if (nested_updates_ >= max_nested_updates) {
        return fail({errc::invalid_state, "update: called from callbacks more than " +
                                              std::to_string(max_nested_updates) +
                                              " times during one update; ignored"});
    } else {
        ++nested_updates_;
    }
    if (auto s = check_node("update"); !s) return s;
    ++update_depth_;
    const scope_exit leave{[this] { --update_depth_; }};
    if (!firing_) pending_triggers_.clear();
    const bool extract_motion = root_motion_.enabled();
    update_order();
    const bool synced = sync_.begin(instances_, order_);  // sync groups (docs/sync.md)
    for (auto& inst : instances_) {
        const auto result =
            sync_.step(inst, [&](parameters& p) { return detail::step_instance<Policies>(p, dt, zero_weight); });
        if (result.step.moved) collect_triggers(inst.params, result.step);
        // A sync member's motion waits for align: it follows the time the pose plays
        // (docs/root_motion.md, "Sync groups").
        if (extract_motion && synced && inst.sync_member)
            inst.root_motion.pending = result.step;
        else if (extract_motion)
            root_motion_.step(inst, result.step);
        inst.remove = result.remove;
    }
    if (synced) {
        sync_.align(instances_);
        if (extract_motion)
            for (auto& inst : instances_)
                if (inst.sync_member)
                    root_motion_.step(inst, detail::aligned_step(inst.params, inst.root_motion.pending));
    }
    const auto removed = std::erase_if(instances_, [this](const instance_type& inst) {
        if (inst.remove) release_instance_index(inst);
        return inst.remove;
    });
    if (removed > 0) order_dirty_ = true;
    // Blended like the pose that this update applies: surviving instances, application order.
    if (extract_motion) {
        update_order();
        root_motion_.blend(instances_, order_);
    }

    const status applied = apply();

    // Callbacks may change the controller, even update it: they run from a second buffer,
    // and events of a nested update() are fired by this outer loop once it finishes.
    if (!firing_) {
        firing_ = true;
        // Also when a callback throws: the batch is dropped and later triggers fire.
        const scope_exit done{[this] {
            firing_ = false;
            firing_triggers_.clear();
            pending_triggers_.clear();
        }};
        while (!pending_triggers_.empty()) {
            firing_triggers_.swap(pending_triggers_);
            for (std::size_t k = 0; k < firing_triggers_.size(); ++k) fire(firing_triggers_[k]);
            firing_triggers_.clear();
        }
    }
    if (!firing_) reserve_trigger_events();
    return applied;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::apply() {
    if (auto s = check_node("apply"); !s) return s;
    bindings_.refresh(adapter_, node_, instances_);
    const std::size_t forwarded = forwarded_errors_;
    forward_binding_errors();
    // The error callback may have changed the list or the scene, even removed our node:
    // check again and bring the bindings up to date. Without a new error no callback ran,
    // and then only an adapter whose binding changed the scene's structure needs it.
    if (forwarded_errors_ != forwarded || !bindings_.current(adapter_)) {
        if (auto s = check_node("apply"); !s) return s;
        bindings_.refresh(adapter_, node_, instances_);
    }
    update_order();  // after the callbacks, which may have changed the list
    bindings_.template apply_nodes<Policies>(adapter_, instances_, order_);
    keep_root_in_place(detail::target_kind::node);
    forward_binding_errors();
    if constexpr (!Policies::defer_bone_evaluation) evaluate_bones();
    return {};
}

template <class Adapter, class Policies>
void basic_animation_controller<Adapter, Policies>::evaluate_bones() {
    if (!node_status_) return;
    update_order();
    bindings_.template apply_bones<Policies>(adapter_, instances_, order_);
    keep_root_in_place(detail::target_kind::bone);
    // An output of the pose step (docs/scene_adapter.md, "Skinning"), for adapters that offer it.
    if constexpr (requires(typename Adapter::skeleton_handle s) { adapter_.update_skinning(s); }) {
        if (const auto s = bindings_.current_skeleton(adapter_); s != typename Adapter::skeleton_handle{})
            adapter_.update_skinning(s);
    }
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::replace_animations(std::span<const parameters> list,
                                                                         float elapsed, float fade) {
    return replace_in_layers(list, elapsed, fade, detail::affected_layers{});
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::replace_animations(std::span<const parameters> list,
                                                                         float elapsed, float fade,
                                                                         std::span<const unsigned> layers) {
    return replace_in_layers(list, elapsed, fade, detail::affected_layers{layers});
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::replace_animations(std::span<const parameters> list,
                                                                         float elapsed, float fade,
                                                                         std::initializer_list<unsigned> layers) {
    return replace_animations(list, elapsed, fade, std::span<const unsigned>(layers.begin(), layers.size()));
}

template <class Adapter, class Policies>
auto basic_animation_controller<Adapter, Policies>::get_all_animation_parameters() const -> std::vector<parameters> {
    std::vector<parameters> all;
    all.reserve(instances_.size());
    for (const auto& inst : instances_) all.push_back(inst.params);
    return all;
}

template <class Adapter, class Policies>
status basic_animation_controller<Adapter, Policies>::set_root_motion(root_motion_settings settings) {
    // The bone is looked up below the node, so a removed node must be noticed first.
    if (auto s = check_node("set_root_motion"); !s) return s;
    const glm::vec3 up = settings.up;
    const float length = std::sqrt(up.x * up.x + up.y * up.y + up.z * up.z);
    if (!is_finite(up) || !std::isfinite(length) || !(length > 1e-6f))
        return fail({errc::invalid_argument, "set_root_motion: the up axis (" + std::to_string(up.x) + ", " +
                                                 std::to_string(up.y) + ", " + std::to_string(up.z) +
                                                 ") must be finite and non-zero; root motion unchanged"});
    const auto bits = static_cast<unsigned>(settings.mode);
    constexpr auto known = static_cast<unsigned>(root_motion_mode::full_translation | root_motion_mode::yaw |
                                                 root_motion_mode::full_rotation);
    if (bits == 0 || (bits & ~known) != 0)
        return fail({errc::invalid_argument, "set_root_motion: mode " + std::to_string(bits) +
                                                 " extracts nothing or has unknown bits (use clear_root_motion() "
                                                 "to turn root motion off); root motion unchanged"});
    if (!settings.bone.empty() && !has_named_node(node_, settings.bone)) {
        bool is_bone = false;
        const auto skeleton = adapter_.skeleton(node_);
        if (skeleton != typename Adapter::skeleton_handle{}) {
            const std::size_t count = adapter_.bone_count(skeleton);
            for (std::size_t i = 0; i < count && !is_bone; ++i) {
                const node_handle b = adapter_.bone_node(skeleton, i);
                is_bone = b != node_handle{} && std::string_view(adapter_.name(b)) == settings.bone;
            }
        }
        if (!is_bone)
            return fail({errc::invalid_argument, "set_root_motion: bone '" + settings.bone +
                                                     "' is neither below the controller's node '" +
                                                     std::string(adapter_.name(node_)) +
                                                     "' nor a bone of its skeleton; root motion unchanged"});
    }
    // Within 1e-6 of unit length it is kept as it is: normalising is not idempotent in float,
    // and settings read back from a controller (a snapshot) must set the same bits again.
    if (std::fabs(length - 1.0f) > 1e-6f) settings.up = up / length;
    root_motion_.set(std::move(settings));
    return {};
}

template <class Adapter, class Policies>
void basic_animation_controller<Adapter, Policies>::attach() {
    if (node_ == node_handle{}) {
        node_status_ = {errc::invalid_argument, "animation controller: the node is null"};
    } else if constexpr (requires {
                             { adapter_.node_id(node_) } -> std::convertible_to<std::uint64_t>;
                         }) {
        node_id_ = adapter_.node_id(node_);
        checked_version_ = adapter_.structure_version();
        if (node_id_ == 0)
            node_status_ = {errc::invalid_argument,
                            "animation controller: the node is not a node of the adapter's scene"};
    }
    last_error_ = node_status_;
}

}  // namespace anim

/// Separate compilation of a controller over your own adapter or policy bundle
/// (docs/build_modes.md): `ANIM_EXTERN_CONTROLLER(my_adapter, my_policies);` in a header the
/// users of that controller include, `ANIM_INSTANTIATE_CONTROLLER(my_adapter, my_policies);` in
/// exactly one unit. The arguments are the controller's template arguments; use them at
/// namespace scope.
#define ANIM_EXTERN_CONTROLLER(...) extern template class ::anim::basic_animation_controller<__VA_ARGS__>
#define ANIM_INSTANTIATE_CONTROLLER(...) template class ::anim::basic_animation_controller<__VA_ARGS__>
// ---- end anim/controller/basic_animation_controller.hpp ----
// ---- begin anim/controller/animation_controller.hpp ----
// The controller on the library's embedded scene graph: what most users start with.
//   anim::scene scene; auto& actor = scene.root().create_child("Actor");
//   anim::animation_controller controller(scene, actor);


namespace anim {

template <class ValueTypes = default_value_types, class Policies = default_policies>
using basic_embedded_controller = basic_animation_controller<basic_embedded_adapter<ValueTypes>, Policies>;

using animation_controller = basic_embedded_controller<>;

#ifdef ANIM_DEFAULT_INSTANTIATION
ANIM_DEFAULT_INSTANTIATION class basic_animation_controller<basic_embedded_adapter<default_value_types>,
                                                            default_policies>;
#endif

}  // namespace anim
// ---- end anim/controller/animation_controller.hpp ----

// Blend spaces: users of the controller's public calls (docs/blend_spaces.md).
// ---- begin anim/blend/blend_weights.hpp ----
// The weight maths of blend spaces (docs/blend_spaces.md, "How the weights are computed"):
// linear interpolation between the two neighbours on a line, gradient band interpolation on a
// plane. Pure functions over positions, with no controller: testable alone, and usable to
// blend anything else by weights.


#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>

namespace anim {

/// Checks positions for blend_weights_1d: at least 2, finite, no two equal (a duplicate would
/// leave the weight between them undefined). Any order. `who` starts the messages.
inline status check_blend_positions_1d(std::span<const float> positions, const std::string& who) {
    if (positions.size() < 2)
        return {errc::invalid_argument,
                who + ": a 1D blend space needs at least 2 samples, it has " + std::to_string(positions.size())};
    for (std::size_t i = 0; i < positions.size(); ++i) {
        if (!std::isfinite(positions[i]))
            return {errc::non_finite, who + ": the position of sample " + std::to_string(i) + " is not finite"};
        for (std::size_t j = 0; j < i; ++j)
            if (positions[j] == positions[i])
                return {errc::invalid_argument, who + ": samples " + std::to_string(j) + " and " + std::to_string(i) +
                                                    " have the same position " + std::to_string(positions[i])};
    }
    return {};
}

/// Weights of the samples at `positions` (checked by check_blend_positions_1d, any order) for
/// the parameter `x`, written to `out` (one per position): `x` is clamped into
/// [min, max]; the nearest sample at or below it gets 1 - f, the nearest above it gets f, with f
/// the fraction of the way between them; every other sample gets 0. A NaN `x` counts as the
/// minimum (the blend spaces reject it before calling). Allocation-free, O(n).
inline void blend_weights_1d(std::span<const float> positions, float x, std::span<float> out) noexcept {
    std::fill(out.begin(), out.end(), 0.0f);
    if (positions.empty() || out.size() < positions.size()) return;
    std::size_t lowest = 0, highest = 0;
    for (std::size_t i = 1; i < positions.size(); ++i) {
        if (positions[i] < positions[lowest]) lowest = i;
        if (positions[i] > positions[highest]) highest = i;
    }
    if (!(x > positions[lowest])) {  // below the range, or NaN
        out[lowest] = 1.0f;
        return;
    }
    if (x >= positions[highest]) {
        out[highest] = 1.0f;
        return;
    }
    // The neighbours: the greatest position <= x and the smallest position > x (both exist now).
    std::size_t below = lowest, above = highest;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        if (positions[i] <= x && positions[i] > positions[below]) below = i;
        if (positions[i] > x && positions[i] < positions[above]) above = i;
    }
    // In double: positions near +-3e38 would overflow the difference in float (and give NaN).
    const double lo = static_cast<double>(positions[below]);
    const double f = (static_cast<double>(x) - lo) / (static_cast<double>(positions[above]) - lo);
    out[below] = static_cast<float>(1.0 - f);
    out[above] = static_cast<float>(f);
}

/// Checks positions for gradient_band_weights: at least 3 (two samples make a line: use a 1D
/// blend space), finite, no two equal. Points on one line are allowed: gradient bands need
/// no triangle (docs/blend_spaces.md, "Rules").
inline status check_blend_positions_2d(std::span<const glm::vec2> positions, const std::string& who) {
    if (positions.size() < 3)
        return {errc::invalid_argument,
                who + ": a 2D blend space needs at least 3 samples, it has " + std::to_string(positions.size())};
    for (std::size_t i = 0; i < positions.size(); ++i) {
        if (!std::isfinite(positions[i].x) || !std::isfinite(positions[i].y))
            return {errc::non_finite, who + ": the position of sample " + std::to_string(i) + " is not finite"};
        for (std::size_t j = 0; j < i; ++j)
            if (positions[j] == positions[i])
                return {errc::invalid_argument, who + ": samples " + std::to_string(j) + " and " + std::to_string(i) +
                                                    " have the same position (" + std::to_string(positions[i].x) +
                                                    ", " + std::to_string(positions[i].y) + ")"};
    }
    return {};
}

/// Gradient band interpolation on the plane (Cartesian form; docs/blend_spaces.md, "How the
/// weights are computed"). For sample i and every other sample j,
///   h_ij = 1 - dot(p - p_i, p_j - p_i) / |p_j - p_i|^2,
/// the sample's influence is min over j of clamp(h_ij, 0, 1), and the weights are the
/// influences divided by their sum. The sample nearest to `p` always has influence >= 1/2,
/// so the sum is never 0. Positions checked by check_blend_positions_2d; `out` gets one weight
/// per position. Allocation-free, O(n^2).
inline void gradient_band_weights(std::span<const glm::vec2> positions, glm::vec2 p, std::span<float> out) noexcept {
    std::fill(out.begin(), out.end(), 0.0f);
    if (positions.empty() || out.size() < positions.size()) return;
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;  // the blend spaces reject it before calling
    // In double: differences and squares of finite floats stay finite there (no NaN from
    // inf / inf for samples near +-3e38).
    double sum = 0.0;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        const double xi = static_cast<double>(positions[i].x), yi = static_cast<double>(positions[i].y);
        const double to_x = static_cast<double>(p.x) - xi, to_y = static_cast<double>(p.y) - yi;
        double influence = 1.0;
        for (std::size_t j = 0; j < positions.size() && influence > 0.0; ++j) {
            if (j == i) continue;
            const double edge_x = static_cast<double>(positions[j].x) - xi;
            const double edge_y = static_cast<double>(positions[j].y) - yi;
            const double h = 1.0 - (to_x * edge_x + to_y * edge_y) / (edge_x * edge_x + edge_y * edge_y);
            influence = std::min(influence, std::clamp(h, 0.0, 1.0));
        }
        out[i] = static_cast<float>(influence);
        sum += influence;
    }
    if (!(sum > 0.0)) return;  // cannot happen for checked positions (see above)
    for (std::size_t i = 0; i < positions.size(); ++i) out[i] = static_cast<float>(static_cast<double>(out[i]) / sum);
}

/// The instance weights that make the controller's blend, which applies instances one after
/// another (the first writer sets a value, each later one lerps toward its own by its weight;
/// docs/controller.md, "Applying to the scene"), produce the weighted sum of `weights` (which
/// sum to 1) given in application order: out[k] = weights[k] / (weights[0] + ... + weights[k]),
/// 0 while that sum is 0 (docs/blend_spaces.md, "Instance weights"). The first non-zero one is 1,
/// so the set as a whole overrides what lower layers wrote.
inline void sequential_lerp_weights(std::span<const float> weights, std::span<float> out) noexcept {
    float sum = 0.0f;
    for (std::size_t k = 0; k < weights.size() && k < out.size(); ++k) {
        sum += weights[k];
        out[k] = sum > 0.0f ? weights[k] / sum : 0.0f;
    }
}

}  // namespace anim
// ---- end anim/blend/blend_weights.hpp ----
// ---- begin anim/blend/blend_space_1d.hpp ----
// A 1D blend space: clips placed on a line (speed, say), blended by one parameter
// (docs/blend_spaces.md). An ordinary user of the controller's public calls: it plays one
// instance per clip and sets their weights.

// ---- begin anim/blend/detail/basic_blend_space.hpp ----
// What the 1D and 2D blend spaces share (docs/blend_spaces.md): samples, parameter, weights and
// the clips' instances. A Geometry says what a position is and how it turns into weights:
//   using position_type;                              float or glm::vec2
//   static status check(span<const position_type>, const std::string& who);
//   static void weights(span<const position_type>, position_type, span<float> out) noexcept;
//   static bool finite(position_type) noexcept;

// ---- begin anim/blend/detail/blended_clips.hpp ----
// The clips of a blend space as instances of one controller, driven by weights through the
// controller's public calls only: play_new to start, update_animation_weight each frame,
// stop to end (docs/blend_spaces.md, "Rules"). The 1D and 2D blend spaces share it; they
// differ only in how the weights are computed (detail/basic_blend_space.hpp).


#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace anim::detail {

template <class Controller>
class blended_clips {
public:
    using animation_ptr = typename Controller::animation_ptr;
    using parameters = typename Controller::parameters;

    /// `kind` and `name` start every message: "blend_space_1d 'locomotion': start: ...".
    blended_clips(const char* kind, std::string name) : kind_(kind), name_(std::move(name)) {}

    const std::string& name() const noexcept { return name_; }
    bool started() const noexcept { return started_; }
    std::size_t size() const noexcept { return clips_.size(); }
    const animation_ptr& clip(std::size_t i) const noexcept { return clips_[i]; }

    /// "<kind> '<name>': <call>", the start of every message.
    std::string who(const char* call) const {
        return std::string(kind_).append(" '").append(name_).append("': ").append(call);
    }
    /// "<kind> '<name>': <call>: <text>", built only when there is an error to report.
    status error(errc code, const char* call, const std::string& text) const {
        return {code, who(call).append(": ").append(text)};
    }

    /// Takes the clips; every later per-frame buffer is reserved here (docs/blend_spaces.md,
    /// "Cost"). A null clip, or a clip given twice, is an error and changes nothing: the
    /// blend space addresses its instances by clip (update_animation_weight), so one clip
    /// can hold only one place.
    status set_clips(std::span<const animation_ptr> clips, const char* call) {
        if (started_) return error(errc::invalid_state, call, "cannot change the samples while started (stop first)");
        for (std::size_t i = 0; i < clips.size(); ++i) {
            if (!clips[i])
                return error(errc::invalid_argument, call, "the clip of sample " + std::to_string(i) + " is null");
            for (std::size_t j = 0; j < i; ++j)
                if (clips[j] == clips[i])
                    return error(errc::invalid_argument, call,
                                 "samples " + std::to_string(j) + " and " + std::to_string(i) +
                                     " play the same clip '" + clips[i]->name() +
                                     "' (each clip can hold one place only)");
        }
        clips_.assign(clips.begin(), clips.end());
        lengths_.resize(clips_.size());
        for (std::size_t i = 0; i < clips_.size(); ++i) lengths_[i] = clips_[i]->length();
        speeds_.assign(clips_.size(), 1.0f);
        instance_indices_.assign(clips_.size(), 0);
        delays_.assign(clips_.size(), 0.0f);
        instance_weights_.assign(clips_.size(), 0.0f);
        return {};
    }

    /// Adds one looped instance per clip in `layer` with play_new, fading in to `weights` (the
    /// blend weights, summing to 1) over `fade` seconds. On failure the instances already
    /// added are removed again.
    status start(Controller& c, unsigned layer, float fade, std::span<const float> weights, const char* call) {
        if (started_) return c.report(error(errc::invalid_state, call, "already started (stop first)"));
        if (clips_.empty()) return c.report(error(errc::invalid_state, call, "has no samples (set_samples first)"));
        if (auto s = check_fade(fade, call); !s) return c.report(std::move(s));
        sequential_lerp_weights(weights, instance_weights_);
        compute_speeds(weights);
        std::size_t added = 0;
        for (; added < clips_.size(); ++added) {
            auto p = parameters(clips_[added])
                         .set_looped()
                         .set_layer(layer)
                         .set_keep_on_zero_weight()
                         .set_weight(instance_weights_[added])
                         .set_speed(speeds_[added])
                         .set_sync_group(name_);
            const std::size_t index = c.play_new(std::move(p), fade);
            if (index == Controller::npos) break;  // the controller reported why
            instance_indices_[added] = c.get_animation_parameters(index).instance_index;
        }
        if (added < clips_.size()) {
            const status why = c.last_error();
            // play_new appends, so ours are the last `added` instances.
            for (std::size_t k = 0; k < added; ++k) c.remove_animation(c.get_num_animations() - 1).ignore();
            return c.report(error(why.code(), call, "clip '" + clips_[added]->name() + "': " + why.message()));
        }
        started_ = true;
        leader_set_ = false;
        return lead_sync_group(c, weights, call);
    }

    /// Sets every instance's weight for the blend weights `weights`: at once with `fade == 0`, else over `fade` seconds; a fade
    /// still running (the fade-in of start) keeps its end and moves to the new weight. Checks
    /// all instances first, so an error changes nothing. Allocation-free.
    status set_weights(Controller& c, std::span<const float> weights, float fade, const char* call) {
        if (!started_) return c.report(error(errc::invalid_state, call, "not started (start first)"));
        if (auto s = check_fade(fade, call); !s) return c.report(std::move(s));
        sequential_lerp_weights(weights, instance_weights_);
        compute_speeds(weights);
        for (float w : instance_weights_)  // the maths keeps them finite; checked so a slip cannot half-apply
            if (!std::isfinite(w)) return c.report(error(errc::non_finite, call, "a computed weight is not finite"));
        for (std::size_t k = 0; k < clips_.size(); ++k) {
            const std::size_t index = c.find_last_animation(clips_[k]);
            if (index == Controller::npos)
                return c.report(error(errc::invalid_state, call,
                                      "clip '" + clips_[k]->name() + "' no longer plays (stopped or removed)"));
            const auto& p = read_parameters(c, index);
            if (p.instance_index != instance_indices_[k])
                return c.report(error(errc::invalid_state, call,
                                      "another instance of clip '" + clips_[k]->name() +
                                          "' was added after the blend space started; the blend space drives "
                                          "the last instance of each of its clips"));
            delays_[k] = std::max(fade, p.target_weight_delay);
        }
        for (std::size_t k = 0; k < clips_.size(); ++k)
            if (!c.update_animation_weight(clips_[k], instance_weights_[k], delays_[k]) ||
                !c.update_animation_speed(clips_[k], speeds_[k]))
                return c.last_error();  // not reached: checked above
        return lead_sync_group(c, weights, call);
    }

    /// The user's playback rate r, a factor on every clip's speed from the next start or
    /// set_weights (docs/blend_spaces.md, "Keeping the clips in step"). Finite, else an error
    /// that changes nothing; 0 holds the clips, a negative rate plays them backwards.
    status set_playback_rate(float rate, const char* call) {
        if (!std::isfinite(rate)) return error(errc::non_finite, call, "playback rate is not finite");
        rate_ = rate;
        return {};
    }
    float playback_rate() const noexcept { return rate_; }
    /// The speed last given to clip k's instance.
    float speed(std::size_t k) const noexcept { return speeds_[k]; }

    /// Stops (fades out and removes) the instances that are still the blend space's own.
    status stop(Controller& c, float fade, const char* call) {
        if (!started_) return c.report(error(errc::invalid_state, call, "not started"));
        if (auto s = check_fade(fade, call); !s) return c.report(std::move(s));
        for (std::size_t k = 0; k < clips_.size(); ++k) {
            const std::size_t index = c.find_last_animation(clips_[k]);
            if (index != Controller::npos && read_parameters(c, index).instance_index == instance_indices_[k])
                c.stop(clips_[k], fade);
        }
        started_ = false;
        return {};
    }

private:
    /// Reads without a copy where the controller offers it (a copy costs a reference-count
    /// round trip on the clip and a string copy per clip per frame; docs/benchmarks.md,
    /// "Blend spaces").
    static decltype(auto) read_parameters(const Controller& c, std::size_t index) {
        if constexpr (requires { c.peek_animation_parameters(index); })
            return *c.peek_animation_parameters(index);
        else
            return c.get_animation_parameters(index);
    }

    status check_fade(float fade, const char* call) const {
        if (!std::isfinite(fade)) return error(errc::non_finite, call, "fade time is not finite");
        if (fade < 0.0f)
            return error(errc::invalid_argument, call, "fade time " + std::to_string(fade) + " is negative");
        return {};
    }

    // --- keeping the clips in step (docs/blend_spaces.md, "Keeping the clips in step") -----------
    // s_k = r * L_k / D* with D* = sum(b_k L_k): every clip's cycle then lasts D* / r, so the sync
    // group's weight-blended duration is D* / r whatever the instance weights (which are
    // sequential-lerp weights, not the blend weights b_k).
    void compute_speeds(std::span<const float> weights) noexcept {
        double blended = 0.0;
        for (std::size_t k = 0; k < clips_.size(); ++k)
            blended += static_cast<double>(weights[k]) * static_cast<double>(lengths_[k]);
        for (std::size_t k = 0; k < clips_.size(); ++k)
            speeds_[k] =
                blended > 0.0 && lengths_[k] > 0.0f
                    ? static_cast<float>(static_cast<double>(rate_) * static_cast<double>(lengths_[k]) / blended)
                    : rate_;
    }
    // The clips share one sync group named after the blend space, led by the heaviest clip
    // (pinned with set_sync_leader, by list position); the pin moves only when the heaviest
    // clip changes, so the steady state does not touch the pin list.
    status lead_sync_group(Controller& c, std::span<const float> weights, const char* call) {
        const auto heaviest =
            static_cast<std::size_t>(std::max_element(weights.begin(), weights.end()) - weights.begin());
        if (heaviest == leader_ && leader_set_) return {};
        const std::size_t index = c.find_last_animation(clips_[heaviest]);
        if (index == Controller::npos)
            return c.report(error(errc::invalid_state, call,
                                  "clip '" + clips_[heaviest]->name() + "' no longer plays (stopped or removed)"));
        if (auto s = c.set_sync_leader(name_, index); !s) return c.report(error(s.code(), call, s.message()));
        leader_ = heaviest;
        leader_set_ = true;
        return {};
    }
    std::size_t leader_ = 0;
    bool leader_set_ = false;
    float rate_ = 1.0f;
    std::vector<float> lengths_;  ///< L_k, each clip's length, from set_clips
    std::vector<float> speeds_;   ///< s_k, scratch of start and set_weights, reserved by set_clips
    // --- end of keeping the clips in step -------------------------------------------------------

    const char* kind_;
    std::string name_;
    std::vector<animation_ptr> clips_;
    std::vector<std::size_t> instance_indices_;  ///< of each clip's instance, from start
    std::vector<float> delays_;                  ///< scratch of set_weights, reserved by set_clips
    std::vector<float> instance_weights_;        ///< scratch of start and set_weights, likewise
    bool started_ = false;
};

}  // namespace anim::detail
// ---- end anim/blend/detail/blended_clips.hpp ----

#include <cstddef>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace anim::detail {

template <class Controller, class Geometry>
class basic_blend_space {
public:
    using controller_type = Controller;
    using animation_ptr = typename Controller::animation_ptr;
    using position_type = typename Geometry::position_type;

    /// A clip and its place.
    struct sample {
        animation_ptr clip;
        position_type position{};
    };

    /// Replaces the samples (any order): each clip non-null and used once, the positions as the
    /// geometry requires (docs/blend_spaces.md, "Rules"); otherwise an error that changes
    /// nothing. Not while started.
    status set_samples(std::span<const sample> samples) {
        std::vector<animation_ptr> clips;
        std::vector<position_type> positions;
        clips.reserve(samples.size());
        positions.reserve(samples.size());
        for (const auto& s : samples) {
            clips.push_back(s.clip);
            positions.push_back(s.position);
        }
        if (clips_.started())
            return clips_.error(errc::invalid_state, "set_samples",
                                "cannot change the samples while started (stop first)");
        if (auto s = Geometry::check(positions, clips_.who("set_samples")); !s) return s;
        if (auto s = clips_.set_clips(clips, "set_samples"); !s) return s;
        positions_ = std::move(positions);
        weights_.assign(positions_.size(), 0.0f);
        next_.assign(positions_.size(), 0.0f);  // set_parameter's scratch: no allocation per frame
        return {};
    }
    status set_samples(std::initializer_list<sample> samples) {
        return set_samples(std::span<const sample>(samples.begin(), samples.size()));
    }

    /// Plays every clip (looped, in `layer`) weighted for `parameter`, fading in over `fade`.
    status start(Controller& c, position_type parameter, unsigned layer = 0, float fade = 0.0f) {
        if (!Geometry::finite(parameter))
            return c.report(clips_.error(errc::non_finite, "start", "parameter is not finite"));
        if (clips_.started())
            return c.report(clips_.error(errc::invalid_state, "start", "already started (stop first)"));
        Geometry::weights(positions_, parameter, next_);
        if (auto s = clips_.start(c, layer, fade, next_, "start"); !s) return s;
        commit(parameter);
        return {};
    }

    /// Each frame: the weights for `parameter`, at once or over `fade` seconds. A non-finite
    /// parameter is an error and changes nothing.
    status set_parameter(Controller& c, position_type parameter, float fade = 0.0f) {
        if (!Geometry::finite(parameter))
            return c.report(clips_.error(errc::non_finite, "set_parameter", "parameter is not finite"));
        Geometry::weights(positions_, parameter, next_);
        if (auto s = clips_.set_weights(c, next_, fade, "set_parameter"); !s) return s;
        commit(parameter);
        return {};
    }

    /// A factor r on every clip's speed, applied from the next start or set_parameter: the
    /// clips' common cycle lasts D* / r (docs/blend_spaces.md, "Keeping the clips in step").
    /// Not finite: an error that changes nothing.
    status set_playback_rate(float rate) { return clips_.set_playback_rate(rate, "set_playback_rate"); }
    float playback_rate() const noexcept { return clips_.playback_rate(); }
    /// The speed last given to sample i's instance: r * L_i / D*, D* = sum of weight * length.
    float speed(std::size_t i) const noexcept { return clips_.speed(i); }

    /// Fades out and removes the clips' instances over `fade` seconds.
    status stop(Controller& c, float fade = 0.0f) { return clips_.stop(c, fade, "stop"); }

    const std::string& name() const noexcept { return clips_.name(); }
    bool started() const noexcept { return clips_.started(); }
    std::size_t size() const noexcept { return positions_.size(); }
    const animation_ptr& clip(std::size_t i) const noexcept { return clips_.clip(i); }
    position_type position(std::size_t i) const noexcept { return positions_[i]; }
    /// The parameter of the last successful start or set_parameter.
    position_type parameter() const noexcept { return parameter_; }
    /// The weights last given to the clips, in sample order; they sum to 1.
    std::span<const float> weights() const noexcept { return weights_; }

protected:
    basic_blend_space(const char* kind, std::string name) : clips_(kind, std::move(name)) {}

private:
    void commit(position_type parameter) {
        parameter_ = parameter;
        weights_.swap(next_);
    }

    blended_clips<Controller> clips_;
    std::vector<position_type> positions_;
    std::vector<float> weights_;
    std::vector<float> next_;
    position_type parameter_{};
};

}  // namespace anim::detail
// ---- end anim/blend/detail/basic_blend_space.hpp ----

#include <cmath>
#include <span>
#include <string>

namespace anim {

namespace detail {
/// Positions on a line: at least 2, finite, all different; the parameter is clamped into
/// their range (docs/blend_spaces.md, "How the weights are computed").
struct line_geometry {
    using position_type = float;
    static status check(std::span<const float> positions, const std::string& who) {
        return check_blend_positions_1d(positions, who);
    }
    static void weights(std::span<const float> positions, float x, std::span<float> out) noexcept {
        blend_weights_1d(positions, x, out);
    }
    static bool finite(float x) noexcept { return std::isfinite(x); }
};
}  // namespace detail

template <class Controller>
class blend_space_1d : public detail::basic_blend_space<Controller, detail::line_geometry> {
public:
    /// `name` appears in error messages and names the sync group of the clips.
    explicit blend_space_1d(std::string name = "blend_space_1d")
        : detail::basic_blend_space<Controller, detail::line_geometry>("blend_space_1d", std::move(name)) {}
};

}  // namespace anim
// ---- end anim/blend/blend_space_1d.hpp ----
// ---- begin anim/blend/blend_space_2d.hpp ----
// A 2D blend space: clips placed on a plane (sideways and forward speed, say), blended by a
// 2D parameter with gradient band interpolation (docs/blend_spaces.md). An ordinary user of
// the controller's public calls: it plays one instance per clip and sets their weights.


#include <glm/vec2.hpp>

#include <cmath>
#include <span>
#include <string>

namespace anim {

namespace detail {
/// Positions on a plane: at least 3, finite, no two equal; any parameter on the plane
/// (docs/blend_spaces.md, "Outside the samples").
struct plane_geometry {
    using position_type = glm::vec2;
    static status check(std::span<const glm::vec2> positions, const std::string& who) {
        return check_blend_positions_2d(positions, who);
    }
    static void weights(std::span<const glm::vec2> positions, glm::vec2 p, std::span<float> out) noexcept {
        gradient_band_weights(positions, p, out);
    }
    static bool finite(glm::vec2 v) noexcept { return std::isfinite(v.x) && std::isfinite(v.y); }
};
}  // namespace detail

template <class Controller>
class blend_space_2d : public detail::basic_blend_space<Controller, detail::plane_geometry> {
public:
    /// `name` appears in error messages and names the sync group of the clips.
    explicit blend_space_2d(std::string name = "blend_space_2d")
        : detail::basic_blend_space<Controller, detail::plane_geometry>("blend_space_2d", std::move(name)) {}
};

}  // namespace anim
// ---- end anim/blend/blend_space_2d.hpp ----

// ---- begin anim/io/snapshot.hpp ----
// Snapshots of a controller's whole state: every instance with every parameter field, in a
// compact binary form and a readable text form, both restoring bit for bit. Animations are
// stored by name and found again through a resolver the caller supplies. Layouts, versioning
// and error rules: docs/controller.md, "Snapshots".
//
//   auto bytes = anim::save_snapshot(controller, anim::snapshot_format::binary);
//   anim::status s = anim::load_snapshot(other, *bytes, [&](const std::string& name) { return library.find(name); });


#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace anim {

enum class snapshot_format : std::uint8_t {
    binary,  ///< little-endian fixed-width fields, floats as IEEE-754 bits
    text,    ///< one instance per line, key=value, shortest round-trip decimal numbers
};

/// The format version written (docs/controller.md, "Versioning"). Readers also read versions
/// 1 (its text form has no end line), 2 (without bone masks and synchronised playback) and 3
/// (without the controller's own state).
inline constexpr std::uint16_t snapshot_version = 4;
/// The first version whose records carry a bone mask (docs/masks.md, "Snapshots") and the
/// synchronised-playback fields (docs/sync.md).
inline constexpr std::uint16_t snapshot_mask_version = 3;
/// The first version that can carry the controller's own state (snapshot_controller_state).
inline constexpr std::uint16_t snapshot_controller_state_version = 4;
/// The oldest version the readers read.
inline constexpr std::uint16_t snapshot_oldest_version = 1;
/// First bytes of a binary snapshot.
inline constexpr std::string_view snapshot_binary_magic{"ANIMSNAP", 8};
/// First word of a text snapshot.
inline constexpr std::string_view snapshot_text_magic{"anim-snapshot"};
/// The line that ends a text snapshot from version 2 on: a cut file misses it.
inline constexpr std::string_view snapshot_text_end{"end"};

/// What a snapshot keeps of the controller besides its instances (version 4 on;
/// docs/controller.md, "Controller state"): the layer masks, the root-motion settings and the
/// pinned sync leaders. save_snapshot stores it and load_snapshot restores it; the writers
/// and readers of instance lists alone leave it out.
struct snapshot_controller_state {
    struct layer_mask_entry {
        unsigned layer = 0;
        bone_mask mask;
        friend bool operator==(const layer_mask_entry&, const layer_mask_entry&) = default;
    };
    struct sync_leader_entry {
        std::string group;
        std::size_t instance = 0;  ///< the leader's position in the instance list
        friend bool operator==(const sync_leader_entry&, const sync_leader_entry&) = default;
    };
    std::vector<layer_mask_entry> layer_masks;  ///< ascending layers, each once
    bool has_root_motion = false;
    root_motion_settings root_motion;             ///< meaningful when has_root_motion
    std::vector<sync_leader_entry> sync_leaders;  ///< ascending group names, each once

    friend bool operator==(const snapshot_controller_state& a, const snapshot_controller_state& b) {
        const bool same_root_motion =
            a.has_root_motion == b.has_root_motion &&
            (!a.has_root_motion ||
             (a.root_motion.bone == b.root_motion.bone && a.root_motion.mode == b.root_motion.mode &&
              a.root_motion.keep_root_in_place == b.root_motion.keep_root_in_place &&
              a.root_motion.up == b.root_motion.up));
        return same_root_motion && a.layer_masks == b.layer_masks && a.sync_leaders == b.sync_leaders;
    }
};

namespace detail {

/// Fields of one record after decoding, before the animation is resolved.
struct snapshot_record {
    std::string animation;
    std::uint64_t instance_index = 0;
    std::uint64_t layer = 0;
    std::uint8_t blend = 0;
    bool looped = false, remove_on_completion = true, remove_on_zero_weight = true;
    std::string start_bone;
    double time = 0.0;
    float time_min = 0.0f, time_max = 0.0f, speed = 1.0f, weight = 1.0f, target_weight = 1.0f,
          target_weight_delay = 0.0f, auto_fade_out_time = 0.0f;
    // --- version 3: the instance's bone mask (docs/masks.md, "Snapshots") ------------------
    bool has_mask = false;
    bone_mask mask;
    // --- end of version 3 ------------------------------------------------------------------
    // --- version 3: synchronised playback (docs/sync.md) -------------------------------------
    bool ping_pong = false, ping_pong_reversed = false;
    std::string sync_group;
    // --- end of version 3 ----------------------------------------------------------------
};

template <class Parameters>
snapshot_record to_record(const Parameters& p) {
    snapshot_record r;
    r.animation = p.animation()->name();
    r.instance_index = p.instance_index;
    r.layer = p.layer;
    r.blend = static_cast<std::uint8_t>(p.blend_mode);
    r.looped = p.looped;
    r.remove_on_completion = p.remove_on_completion;
    r.remove_on_zero_weight = p.remove_on_zero_weight;
    r.start_bone = p.start_bone;
    r.time = p.get_time_precise();
    r.time_min = p.time_min();
    r.time_max = p.time_max();
    r.speed = p.speed;
    r.weight = p.weight;
    r.target_weight = p.target_weight;
    r.target_weight_delay = p.target_weight_delay;
    r.auto_fade_out_time = p.auto_fade_out_time;
    // version 3
    r.has_mask = static_cast<bool>(p.mask);
    if (r.has_mask) r.mask = *p.mask;
    r.ping_pong = p.ping_pong;  // version 3
    r.ping_pong_reversed = p.ping_pong_reversed;
    r.sync_group = p.sync_group;
    return r;
}

/// The value checks both readers apply; the message says which field and why.
ANIM_COMPILED_INLINE status check_record(const snapshot_record& r);

/// The checks both readers and both writers apply to the controller state, against the
/// instance list it comes with: `groups[i]` is instance i's sync group.
template <class GroupOf>
status check_controller_state(const snapshot_controller_state& st, std::size_t instance_count, GroupOf group_of) {
    for (std::size_t i = 0; i < st.layer_masks.size(); ++i) {
        const auto& e = st.layer_masks[i];
        const std::string who = "layer mask of layer " + std::to_string(e.layer) + ": ";
        if (i > 0 && st.layer_masks[i - 1].layer >= e.layer)
            return {errc::invalid_argument, who + "layers must ascend, each once"};
        if (auto s = e.mask.validate(); !s) return {s.code(), who + s.message()};
    }
    if (st.has_root_motion) {
        const auto bits = static_cast<unsigned>(st.root_motion.mode);
        constexpr auto known = static_cast<unsigned>(root_motion_mode::full_translation | root_motion_mode::yaw |
                                                     root_motion_mode::full_rotation);
        if (bits == 0 || (bits & ~known) != 0)
            return {errc::invalid_argument,
                    "root motion: mode " + std::to_string(bits) + " extracts nothing or has unknown bits"};
        const glm::vec3 up = st.root_motion.up;
        if (!std::isfinite(up.x) || !std::isfinite(up.y) || !std::isfinite(up.z))
            return {errc::non_finite, "root motion: the up axis is not finite"};
        if (up == glm::vec3(0.0f)) return {errc::invalid_argument, "root motion: the up axis is zero"};
        // As a controller holds it (set_root_motion normalises): what is restored is what is stored.
        const float length = std::sqrt(up.x * up.x + up.y * up.y + up.z * up.z);
        if (!(std::fabs(length - 1.0f) <= 1e-6f))
            return {errc::invalid_argument,
                    "root motion: the up axis has length " + std::to_string(length) + ", not 1 (within 1e-6)"};
    }
    for (std::size_t i = 0; i < st.sync_leaders.size(); ++i) {
        const auto& e = st.sync_leaders[i];
        const std::string who = "sync leader of group '" + e.group + "': ";
        if (e.group.empty()) return {errc::invalid_argument, "sync leader: the group name is empty"};
        if (i > 0 && !(st.sync_leaders[i - 1].group < e.group))
            return {errc::invalid_argument, who + "groups must ascend by name, each once"};
        if (e.instance >= instance_count)
            return {errc::out_of_range, who + "instance " + std::to_string(e.instance) + " is not in the list of " +
                                            std::to_string(instance_count) + " instances"};
        if (group_of(e.instance) != e.group)
            return {errc::invalid_argument, who + "instance " + std::to_string(e.instance) + " is in sync group '" +
                                                std::string(group_of(e.instance)) + "'"};
    }
    return {};
}

template <class Resolver>
using resolved_animation_t =
    typename std::remove_cvref_t<std::invoke_result_t<Resolver&, const std::string&>>::element_type;

/// Turns checked records into parameters: resolves every name and rejects repeated
/// (animation, instance index) pairs. `where(i)` names record i's position in the input.
template <class Animation, class Resolver, class Where>
result<std::vector<basic_animation_parameters<Animation>>> build_parameters(const std::vector<snapshot_record>& records,
                                                                            Resolver& resolve, Where where) {
    using parameters = basic_animation_parameters<Animation>;
    std::vector<parameters> out;
    out.reserve(records.size());
    for (std::size_t i = 0; i < records.size(); ++i) {
        const snapshot_record& r = records[i];
        std::shared_ptr<const Animation> animation = resolve(r.animation);
        if (!animation) return status{errc::invalid_argument, where(i) + "unknown animation '" + r.animation + "'"};
        parameters p(std::move(animation));
        p.instance_index = static_cast<std::size_t>(r.instance_index);
        p.layer = static_cast<unsigned>(r.layer);
        p.blend_mode = static_cast<anim::blend_mode>(r.blend);
        p.looped = r.looped;
        p.remove_on_completion = r.remove_on_completion;
        p.remove_on_zero_weight = r.remove_on_zero_weight;
        p.start_bone = r.start_bone;
        p.set_time_range(r.time_min, r.time_max);
        p.set_time_precise(r.time);
        p.speed = r.speed;
        p.weight = r.weight;
        p.target_weight = r.target_weight;
        p.target_weight_delay = r.target_weight_delay;
        p.auto_fade_out_time = r.auto_fade_out_time;
        if (r.has_mask) p.set_mask(r.mask);  // version 3; validate() checks its weights
        p.ping_pong = r.ping_pong;           // version 3
        p.ping_pong_reversed = r.ping_pong_reversed;
        p.sync_group = r.sync_group;
        if (auto s = p.validate(); !s) return status{s.code(), where(i) + s.message()};
        out.push_back(std::move(p));
    }
    std::vector<instance_key<Animation>> keys;
    keys.reserve(out.size());
    for (std::size_t i = 0; i < out.size(); ++i) keys.push_back({out[i].animation().get(), out[i].instance_index, i});
    std::sort(keys.begin(), keys.end());
    std::size_t repeat = out.size();
    for (std::size_t k = 1; k < keys.size(); ++k)
        if (keys[k].same_instance(keys[k - 1])) repeat = std::min(repeat, keys[k].position);
    if (repeat != out.size())
        return status{errc::invalid_argument, where(repeat) + "animation '" + records[repeat].animation +
                                                  "' instance_index " + std::to_string(out[repeat].instance_index) +
                                                  " appears twice"};
    return out;
}

/// What a reader would reject, refused before anything is written: invalid fields, and two
/// different animations under one name (a snapshot names animations, so the reader would
/// resolve both to one and find its instance twice, or restore another state).
template <class Parameters>
status check_writable(std::span<const Parameters> instances, const char* who) {
    const auto prefix = [who](std::size_t i) { return std::string(who) + ": instance " + std::to_string(i) + ": "; };
    for (std::size_t i = 0; i < instances.size(); ++i) {
        if (auto s = instances[i].validate(); !s) return {s.code(), prefix(i) + s.message()};
        if (auto s = check_record(to_record(instances[i])); !s) return {s.code(), prefix(i) + s.message()};
    }
    // Sorted by name, then position: a name's instances are neighbours, the first one first.
    std::vector<std::size_t> by_name(instances.size());
    for (std::size_t i = 0; i < by_name.size(); ++i) by_name[i] = i;
    const auto name = [&](std::size_t i) -> const std::string& { return instances[i].animation()->name(); };
    std::sort(by_name.begin(), by_name.end(), [&](std::size_t a, std::size_t b) {
        const int c = name(a).compare(name(b));
        return c != 0 ? c < 0 : a < b;
    });
    std::size_t clash = instances.size(), first = 0;
    for (std::size_t k = 1, run = 0; k < by_name.size(); ++k) {
        if (name(by_name[k]) != name(by_name[run])) {
            run = k;
            continue;
        }
        if (instances[by_name[k]].animation() != instances[by_name[run]].animation() && by_name[k] < clash) {
            clash = by_name[k];
            first = by_name[run];
        }
    }
    if (clash != instances.size())
        return {errc::invalid_argument, prefix(clash) + "animation '" + name(clash) +
                                            "' is not the animation of that name at instance " + std::to_string(first) +
                                            "; a snapshot stores animations by name, so different animations "
                                            "need different names"};
    return {};
}

ANIM_COMPILED_INLINE status unknown_snapshot_format();

inline bool known_version(std::uint64_t version) noexcept {
    return version >= snapshot_oldest_version && version <= snapshot_version;
}
ANIM_COMPILED_INLINE std::string unsupported_version(std::uint64_t version);

// --- binary -------------------------------------------------------------------------------

/// Bytes of one record without its two strings.
inline constexpr std::size_t binary_record_fixed_size = 4 + 8 + 4 + 1 + 1 + 4 + 8 + 7 * 4;
inline constexpr std::size_t binary_header_size = 8 + 2 + 4;

class binary_writer {
public:
    void bytes(std::string_view s) { out_.append(s); }
    void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
    void u16(std::uint16_t v) { little_endian(v, 2); }
    void u32(std::uint32_t v) { little_endian(v, 4); }
    void u64(std::uint64_t v) { little_endian(v, 8); }
    void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
    void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
    void str(std::string_view s) {
        u32(static_cast<std::uint32_t>(s.size()));
        bytes(s);
    }
    std::string take() { return std::move(out_); }

private:
    void little_endian(std::uint64_t v, int count) {
        for (int i = 0; i < count; ++i) out_.push_back(static_cast<char>(static_cast<std::uint8_t>(v >> (8 * i))));
    }
    std::string out_;
};

/// Bounds-checked little-endian reads; the first failure sticks and keeps its byte offset.
class binary_reader {
public:
    explicit binary_reader(std::string_view data) : data_(data) {}

    std::size_t offset() const noexcept { return at_; }
    std::size_t remaining() const noexcept { return data_.size() - at_; }
    bool ok() const noexcept { return error_.ok(); }
    const status& error() const noexcept { return error_; }

    void fail(std::size_t offset, errc code, const std::string& what) {
        if (error_.ok()) error_ = {code, "binary snapshot: byte " + std::to_string(offset) + ": " + what};
    }
    bool need(std::size_t n, const char* what) {
        if (!ok()) return false;
        if (remaining() >= n) return true;
        fail(at_, errc::parse_error,
             std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
                 std::to_string(remaining()) + " left");
        return false;
    }
    std::uint64_t uint(int count, const char* what) {
        if (!need(static_cast<std::size_t>(count), what)) return 0;
        std::uint64_t v = 0;
        for (int i = 0; i < count; ++i)
            v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(data_[at_ + static_cast<std::size_t>(i)]))
                 << (8 * i);
        at_ += static_cast<std::size_t>(count);
        return v;
    }
    /// A u8 that must be 0 or 1; a non-empty `who` starts the message ("instance 3").
    bool flag(const char* what, const std::string& who = {}) {
        const std::size_t at = at_;
        const std::uint64_t v = uint(1, what);
        if (ok() && v > 1)
            fail(at, errc::invalid_argument,
                 (who.empty() ? std::string() : who + ": ") + what + " " + std::to_string(v) + " is not 0 or 1");
        return v == 1;
    }
    float f32(const char* what) { return std::bit_cast<float>(static_cast<std::uint32_t>(uint(4, what))); }
    double f64(const char* what) { return std::bit_cast<double>(uint(8, what)); }
    std::string str(const char* what) {
        const std::size_t at = at_;
        const std::uint64_t size = uint(4, what);
        if (!ok()) return {};
        if (size > remaining()) {
            fail(at, errc::parse_error,
                 std::string("truncated: ") + what + " of " + std::to_string(size) + " bytes, " +
                     std::to_string(remaining()) + " left");
            return {};
        }
        std::string s(data_.substr(at_, static_cast<std::size_t>(size)));
        at_ += static_cast<std::size_t>(size);
        return s;
    }

private:
    std::string_view data_;
    std::size_t at_ = 0;
    status error_;
};

/// A bone mask: f32 default weight, u32 entry count, per entry str bone, f32 weight, u8
/// subtree (docs/controller.md, "Binary form").
ANIM_COMPILED_INLINE status write_binary_mask(binary_writer& w, const bone_mask& mask, const char* who);
/// Reads what write_binary_mask wrote; `who` starts the messages ("instance 3").
ANIM_COMPILED_INLINE void read_binary_mask(binary_reader& in, bone_mask& out, const std::string& who);

// --- version 4: the controller state block (docs/controller.md, "Controller state") --------
// u8 flag (0: none stored, 1: stored); then u32 layer mask count and per mask u32 layer and the
// mask; u8 root motion flag and for 1: str bone, u8 mode, u8 keep_root_in_place, f32 up x y z;
// u32 sync leader count and per leader str group, u32 instance position.
ANIM_COMPILED_INLINE status write_binary_state(binary_writer& w, const snapshot_controller_state* st, const char* who);
/// Reads the block; `stored` says whether the writer stored a state.
ANIM_COMPILED_INLINE void read_binary_state(binary_reader& in, snapshot_controller_state& st, bool& stored);
// --- end of version 4 ------------------------------------------------------------------------

// --- text ---------------------------------------------------------------------------------

ANIM_COMPILED_INLINE void append_quoted(std::string& out, std::string_view s);

/// Shortest decimal that reads back to the same bits (std::to_chars: locale-independent).
template <class Float>
void append_number(std::string& out, Float v) {
    char buffer[64];
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    out.append(buffer, r.ptr);
}

/// A mask value: the default weight, then `;S"bone"=w` / `;B"bone"=w` per entry.
ANIM_COMPILED_INLINE void append_mask(std::string& out, const bone_mask& mask);

// --- version 4: the controller state lines (docs/controller.md, "Controller state") --------
inline constexpr std::pair<root_motion_mode, const char*> root_motion_mode_names[] = {
    {root_motion_mode::ground_translation, "ground_translation"},
    {root_motion_mode::vertical_translation, "vertical_translation"},
    {root_motion_mode::yaw, "yaw"},
    {root_motion_mode::full_rotation, "full_rotation"}};

/// `controller layer_masks=M root_motion=B sync_leaders=S`, then the M + (B ? 1 : 0) + S lines.
ANIM_COMPILED_INLINE void append_text_state(std::string& out, const snapshot_controller_state& st);
// --- end of version 4 ------------------------------------------------------------------------

inline constexpr const char* text_keys[] = {"animation", "instance_index", "layer", "blend_mode", "start_bone",
                                            "looped", "remove_on_completion", "remove_on_zero_weight", "time",
                                            "time_min", "time_max", "speed", "weight", "target_weight",
                                            "target_weight_delay", "auto_fade_out_time",
                                            // version 3 on (docs/masks.md, docs/sync.md)
                                            "mask", "ping_pong", "ping_pong_reversed", "sync_group"};
/// Keys of versions 1 and 2: the first sixteen.
inline constexpr std::size_t text_key_count_v2 = 16;
inline constexpr std::size_t text_key_count = sizeof text_keys / sizeof text_keys[0];

/// Reads one line of the text form; errors name the line and column (both from 1).
class text_line_reader {
public:
    text_line_reader(std::string_view line, std::size_t line_number) : line_(line), number_(line_number) {}

    bool ok() const noexcept { return error_.ok(); }
    const status& error() const noexcept { return error_; }
    bool at_end() const noexcept { return at_ == line_.size(); }
    std::size_t column() const noexcept { return at_ + 1; }

    void fail(std::size_t column, errc code, const std::string& what) {
        if (error_.ok())
            error_ = {code, "text snapshot: line " + std::to_string(number_) + ", column " + std::to_string(column) +
                                ": " + what};
    }
    void fail(errc code, const std::string& what) { fail(column(), code, what); }

    /// Skips at least one blank unless the line ends here.
    bool separator() {
        if (at_end()) return true;
        if (line_[at_] != ' ' && line_[at_] != '\t') return fail(errc::parse_error, "expected a space"), false;
        while (!at_end() && (line_[at_] == ' ' || line_[at_] == '\t')) ++at_;
        return true;
    }
    std::string_view word() {
        const std::size_t from = at_;
        while (!at_end() && line_[at_] != ' ' && line_[at_] != '\t' && line_[at_] != '=') ++at_;
        return line_.substr(from, at_ - from);
    }
    bool expect(char c) {
        if (!at_end() && line_[at_] == c) return ++at_, true;
        fail(errc::parse_error, std::string("expected '") + c + "'");
        return false;
    }
    bool quoted(std::string& out) {
        if (!expect('"')) return false;
        out.clear();
        while (!at_end()) {
            const char c = line_[at_++];
            if (c == '"') return true;
            if (c != '\\') {
                out.push_back(c);
                continue;
            }
            if (at_end()) break;
            const char e = line_[at_++];
            if (e == '"' || e == '\\')
                out.push_back(e);
            else if (e == 'n')
                out.push_back('\n');
            else if (e == 't')
                out.push_back('\t');
            else if (e == 'x') {
                unsigned value = 0;
                for (int k = 0; k < 2; ++k) {
                    const int digit = at_end() ? -1 : hex_digit(line_[at_]);
                    if (digit < 0) return fail(errc::parse_error, "\\x needs two hex digits"), false;
                    value = value * 16 + static_cast<unsigned>(digit);
                    ++at_;
                }
                out.push_back(static_cast<char>(value));
            } else {
                return fail(at_ - 1, errc::parse_error, std::string("unknown escape '\\") + e + "'"), false;
            }
        }
        fail(errc::parse_error, "unterminated string");
        return false;
    }
    bool unsigned_number(std::uint64_t& out) {
        const std::string_view w = value_word();
        const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
        if (w.empty() || r.ec != std::errc{} || r.ptr != w.data() + w.size())
            return fail(column() - w.size(), errc::parse_error,
                        "expected an unsigned integer, found '" + std::string(w) + "'"),
                   false;
        return true;
    }
    template <class Float>
    bool number(Float& out) {
        const std::string_view w = value_word();
        const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
        if (!w.empty() && r.ec == std::errc::result_out_of_range && r.ptr == w.data() + w.size())
            return fail(column() - w.size(), errc::out_of_range, "'" + std::string(w) + "' is out of range"), false;
        if (w.empty() || r.ec != std::errc{} || r.ptr != w.data() + w.size())
            return fail(column() - w.size(), errc::parse_error, "expected a number, found '" + std::string(w) + "'"),
                   false;
        return true;
    }
    bool boolean(bool& out) {
        const std::string_view w = value_word();
        if (w == "true") return out = true, true;
        if (w == "false") return out = false, true;
        return fail(column() - w.size(), errc::parse_error, "expected true or false, found '" + std::string(w) + "'"),
               false;
    }
    bool blend(std::uint8_t& out) {
        const std::string_view w = value_word();
        if (w == "lerp") return out = 0, true;
        if (w == "additive") return out = 1, true;
        return fail(column() - w.size(), errc::invalid_argument,
                    "blend_mode must be lerp or additive, found '" + std::string(w) + "'"),
               false;
    }

    // --- version 3: the mask value, `none` or D;S"bone"=W;B"bone"=W... (docs/masks.md) ----
    bool mask(bool& has, bone_mask& out) {
        if (!at_end() && line_[at_] == 'n') {
            const std::string_view w = value_word();
            if (w != "none") return fail(column() - w.size(), errc::parse_error, "expected none or a mask"), false;
            return has = false, true;
        }
        has = true;
        float default_weight = 0.0f;
        if (!mask_number(default_weight)) return false;
        out = bone_mask(default_weight);
        while (!at_end() && line_[at_] == ';') {
            ++at_;
            const char kind = at_end() ? '\0' : line_[at_];
            if (kind != 'S' && kind != 'B')
                return fail(errc::parse_error, "expected S (subtree) or B (bone) in a mask entry"), false;
            ++at_;
            std::string bone;
            float weight = 0.0f;
            if (!quoted(bone) || !expect('=') || !mask_number(weight)) return false;
            if (kind == 'S')
                out.set_subtree(std::move(bone), weight);
            else
                out.set(std::move(bone), weight);
        }
        return true;
    }

    // --- version 4: the root motion mode (names joined by '|') and the up axis (x,y,z) -------
    bool mode(root_motion_mode& out) {
        const std::size_t from = at_;
        const std::string_view w = value_word();
        unsigned bits = 0;
        for (std::size_t start = 0; start <= w.size();) {
            const std::size_t bar = std::min(w.find('|', start), w.size());
            const std::string_view name = w.substr(start, bar - start);
            unsigned bit = 0;
            for (const auto& [m, known] : root_motion_mode_names)
                if (name == known) bit = static_cast<unsigned>(m);
            if (name == "full_translation") bit = static_cast<unsigned>(root_motion_mode::full_translation);
            if (bit == 0)
                return fail(from + start + 1, errc::invalid_argument,
                            "unknown root motion mode '" + std::string(name) + "'"),
                       false;
            bits |= bit;
            start = bar + 1;
        }
        out = static_cast<root_motion_mode>(bits);
        return true;
    }
    bool vec3(glm::vec3& out) {
        for (int c = 0; c < 3; ++c) {
            const std::size_t from = at_;
            while (!at_end() && line_[at_] != ' ' && line_[at_] != '\t' && line_[at_] != ',') ++at_;
            const std::string_view w = line_.substr(from, at_ - from);
            const auto r = std::from_chars(w.data(), w.data() + w.size(), out[c]);
            if (w.empty() || r.ec != std::errc{} || r.ptr != w.data() + w.size())
                return fail(from + 1, errc::parse_error, "expected a number, found '" + std::string(w) + "'"), false;
            if (c < 2 && !expect(',')) return false;
        }
        return true;
    }
    // --- end of version 4 --------------------------------------------------------------------

private:
    /// A number of a mask: up to the next ';' or blank.
    bool mask_number(float& out) {
        const std::size_t from = at_;
        while (!at_end() && line_[at_] != ' ' && line_[at_] != '\t' && line_[at_] != ';') ++at_;
        const std::string_view w = line_.substr(from, at_ - from);
        const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
        if (w.empty() || r.ec != std::errc{} || r.ptr != w.data() + w.size())
            return fail(from + 1, errc::parse_error, "expected a mask weight, found '" + std::string(w) + "'"), false;
        return true;
    }
    // --- end of version 3 ------------------------------------------------------------------

    static int hex_digit(char c) noexcept {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    }
    std::string_view value_word() {
        const std::size_t from = at_;
        while (!at_end() && line_[at_] != ' ' && line_[at_] != '\t') ++at_;
        return line_.substr(from, at_ - from);
    }

    std::string_view line_;
    std::size_t number_;
    std::size_t at_ = 0;
    status error_;
};

ANIM_COMPILED_INLINE bool parse_text_record(text_line_reader& in, snapshot_record& r, std::uint64_t version);

// --- version 4: the controller state lines -------------------------------------------------
/// `word key=value ...`: the line's first word must be `word`; every key of `names` once, in
/// any order; `value(k)` reads key k's value.
template <std::size_t N, class Value>
bool parse_text_line(text_line_reader& in, std::string_view word, const char* const (&names)[N], Value value) {
    if (in.word() != word) return in.fail(1, errc::parse_error, "expected a '" + std::string(word) + "' line"), false;
    if (!in.separator()) return false;
    bool seen[N] = {};
    while (in.ok() && !in.at_end()) {
        const std::size_t key_column = in.column();
        const std::string_view key = in.word();
        std::size_t k = 0;
        while (k < N && key != names[k]) ++k;
        if (k == N) return in.fail(key_column, errc::parse_error, "unknown key '" + std::string(key) + "'"), false;
        if (seen[k]) return in.fail(key_column, errc::parse_error, "key '" + std::string(key) + "' given twice"), false;
        seen[k] = true;
        if (!in.expect('=') || !value(k) || !in.separator()) return false;
    }
    for (std::size_t k = 0; k < N; ++k)
        if (!seen[k]) return in.fail(errc::parse_error, std::string("missing key '") + names[k] + "'"), false;
    return in.ok();
}

/// Reads the state lines after the instances: `next_line(line)` gives the next line and
/// `line_number()` its number. The first line was read already and starts with "controller".
template <class NextLine, class LineNumber>
status parse_text_state(std::string_view line, NextLine next_line, LineNumber line_number,
                        snapshot_controller_state& st) {
    std::uint64_t masks = 0, leaders = 0;
    bool root = false;
    {
        text_line_reader in(line, line_number());
        static constexpr const char* names[] = {"layer_masks", "root_motion", "sync_leaders"};
        if (!parse_text_line(in, "controller", names, [&](std::size_t k) {
                return k == 0 ? in.unsigned_number(masks) : k == 1 ? in.boolean(root) : in.unsigned_number(leaders);
            }))
            return in.error();
    }
    const auto missing = [&](const char* what) {
        return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number() + 1) +
                                             ": truncated: the " + what + " line is missing"};
    };
    for (std::uint64_t i = 0; i < masks; ++i) {
        if (!next_line(line)) return missing("layer_mask");
        text_line_reader in(line, line_number());
        static constexpr const char* names[] = {"layer", "mask"};
        std::uint64_t layer = 0;
        bool has = false;
        snapshot_controller_state::layer_mask_entry e;
        if (!parse_text_line(in, "layer_mask", names,
                             [&](std::size_t k) { return k == 0 ? in.unsigned_number(layer) : in.mask(has, e.mask); }))
            return in.error();
        if (!has || layer > std::numeric_limits<unsigned>::max())
            return status{errc::invalid_argument,
                          "text snapshot: line " + std::to_string(line_number()) +
                              ": a layer mask needs a layer that fits an unsigned int and a mask"};
        e.layer = static_cast<unsigned>(layer);
        st.layer_masks.push_back(std::move(e));
    }
    st.has_root_motion = root;
    if (root) {
        if (!next_line(line)) return missing("root_motion");
        text_line_reader in(line, line_number());
        static constexpr const char* names[] = {"bone", "mode", "keep_root_in_place", "up"};
        if (!parse_text_line(in, "root_motion", names, [&](std::size_t k) {
                switch (k) {
                case 0: return in.quoted(st.root_motion.bone);
                case 1: return in.mode(st.root_motion.mode);
                case 2: return in.boolean(st.root_motion.keep_root_in_place);
                default: return in.vec3(st.root_motion.up);
                }
            }))
            return in.error();
    }
    for (std::uint64_t i = 0; i < leaders; ++i) {
        if (!next_line(line)) return missing("sync_leader");
        text_line_reader in(line, line_number());
        static constexpr const char* names[] = {"group", "instance"};
        snapshot_controller_state::sync_leader_entry e;
        std::uint64_t instance = 0;
        if (!parse_text_line(in, "sync_leader", names,
                             [&](std::size_t k) { return k == 0 ? in.quoted(e.group) : in.unsigned_number(instance); }))
            return in.error();
        e.instance =
            static_cast<std::size_t>(std::min<std::uint64_t>(instance, std::numeric_limits<std::size_t>::max()));
        st.sync_leaders.push_back(std::move(e));
    }
    return {};
}
// --- end of version 4 ------------------------------------------------------------------------

}  // namespace detail

// --- writing ------------------------------------------------------------------------------

namespace detail {
template <class Parameters>
status check_writable_state(std::span<const Parameters> instances, const snapshot_controller_state* state,
                            const char* who) {
    if (!state) return {};
    const auto s = check_controller_state(*state, instances.size(),
                                          [&](std::size_t i) -> std::string_view { return instances[i].sync_group; });
    return s ? s : status{s.code(), std::string(who) + ": controller state: " + s.message()};
}

template <class Parameters>
result<std::string> write_binary(std::span<const Parameters> instances, const snapshot_controller_state* state) {
    if (auto s = detail::check_writable(instances, "write_snapshot_binary"); !s) return s;
    if (auto s = check_writable_state(instances, state, "write_snapshot_binary"); !s) return s;
    if (instances.size() > std::numeric_limits<std::uint32_t>::max())
        return status{errc::out_of_range, "write_snapshot_binary: too many instances"};
    detail::binary_writer w;
    w.bytes(snapshot_binary_magic);
    w.u16(snapshot_version);
    w.u32(static_cast<std::uint32_t>(instances.size()));
    for (const Parameters& p : instances) {
        const detail::snapshot_record r = detail::to_record(p);
        if (r.animation.size() > std::numeric_limits<std::uint32_t>::max() ||
            r.start_bone.size() > std::numeric_limits<std::uint32_t>::max() ||
            r.sync_group.size() > std::numeric_limits<std::uint32_t>::max())
            return status{errc::out_of_range, "write_snapshot_binary: a name is longer than 4 GiB"};
        w.str(r.animation);
        w.u64(r.instance_index);
        w.u32(static_cast<std::uint32_t>(r.layer));
        w.u8(static_cast<std::uint8_t>((r.looped ? 1u : 0u) | (r.remove_on_completion ? 2u : 0u) |
                                       (r.remove_on_zero_weight ? 4u : 0u) | (r.ping_pong ? 8u : 0u) |
                                       (r.ping_pong_reversed ? 16u : 0u)));
        w.u8(r.blend);
        w.str(r.start_bone);
        w.str(r.sync_group);  // version 3
        w.f64(r.time);
        for (float v :
             {r.time_min, r.time_max, r.speed, r.weight, r.target_weight, r.target_weight_delay, r.auto_fade_out_time})
            w.f32(v);
        // --- version 3: u8 has mask, then the mask (docs/masks.md, "Snapshots") -------------
        w.u8(r.has_mask ? 1 : 0);
        if (r.has_mask)
            if (auto s = detail::write_binary_mask(w, r.mask, "write_snapshot_binary"); !s) return s;
    }
    if (auto s = detail::write_binary_state(w, state, "write_snapshot_binary"); !s) return s;  // version 4
    return w.take();
}
}  // namespace detail

/// The binary form of `instances` (for example controller.get_all_animation_parameters()),
/// without the controller's own state.
/// Fails, naming the instance, on parameters a reader would reject (null animation,
/// non-finite fields, time outside its range).
template <class Parameters>
result<std::string> write_snapshot_binary(std::span<const Parameters> instances) {
    return detail::write_binary(instances, nullptr);
}
template <class Parameters>
result<std::string> write_snapshot_binary(const std::vector<Parameters>& instances) {
    return write_snapshot_binary(std::span<const Parameters>(instances));
}
/// The same with the controller's own state (what save_snapshot writes); the state is checked
/// against the instances (a sync leader's position and group) first.
template <class Parameters>
result<std::string> write_snapshot_binary(const std::vector<Parameters>& instances,
                                          const snapshot_controller_state& state) {
    return detail::write_binary(std::span<const Parameters>(instances), &state);
}

namespace detail {
template <class Parameters>
result<std::string> write_text(std::span<const Parameters> instances, const snapshot_controller_state* state) {
    if (auto s = detail::check_writable(instances, "write_snapshot_text"); !s) return s;
    if (auto s = check_writable_state(instances, state, "write_snapshot_text"); !s) return s;
    std::string out(snapshot_text_magic);
    out += " " + std::to_string(snapshot_version) + " instances=" + std::to_string(instances.size()) + "\n";
    for (const Parameters& p : instances) {
        const detail::snapshot_record r = detail::to_record(p);
        const auto key = [&](const char* name) {
            out.append(out.back() == '\n' ? "" : " ").append(name).push_back('=');
        };
        key("animation"), detail::append_quoted(out, r.animation);
        key("instance_index"), out += std::to_string(r.instance_index);
        key("layer"), out += std::to_string(r.layer);
        key("blend_mode"), out += to_string(static_cast<blend_mode>(r.blend));
        key("start_bone"), detail::append_quoted(out, r.start_bone);
        key("looped"), out += r.looped ? "true" : "false";
        key("remove_on_completion"), out += r.remove_on_completion ? "true" : "false";
        key("remove_on_zero_weight"), out += r.remove_on_zero_weight ? "true" : "false";
        key("time"), detail::append_number(out, r.time);
        key("time_min"), detail::append_number(out, r.time_min);
        key("time_max"), detail::append_number(out, r.time_max);
        key("speed"), detail::append_number(out, r.speed);
        key("weight"), detail::append_number(out, r.weight);
        key("target_weight"), detail::append_number(out, r.target_weight);
        key("target_weight_delay"), detail::append_number(out, r.target_weight_delay);
        key("auto_fade_out_time"), detail::append_number(out, r.auto_fade_out_time);
        // version 3: none, or the default weight then ;S"bone"=weight (subtree) / ;B"bone"=weight
        key("mask");
        if (!r.has_mask)
            out += "none";
        else
            detail::append_mask(out, r.mask);
        key("ping_pong"), out += r.ping_pong ? "true" : "false";  // version 3
        key("ping_pong_reversed"), out += r.ping_pong_reversed ? "true" : "false";
        key("sync_group"), detail::append_quoted(out, r.sync_group);
        out.push_back('\n');
    }
    if (state) detail::append_text_state(out, *state);  // version 4
    out.append(snapshot_text_end).push_back('\n');
    return out;
}
}  // namespace detail

/// The text form of `instances`: a header line, one line per instance, then the line `end`;
/// without the controller's own state.
template <class Parameters>
result<std::string> write_snapshot_text(std::span<const Parameters> instances) {
    return detail::write_text(instances, nullptr);
}
template <class Parameters>
result<std::string> write_snapshot_text(const std::vector<Parameters>& instances) {
    return write_snapshot_text(std::span<const Parameters>(instances));
}
/// The same with the controller's own state (what save_snapshot writes): its lines come
/// between the last instance and `end`.
template <class Parameters>
result<std::string> write_snapshot_text(const std::vector<Parameters>& instances,
                                        const snapshot_controller_state& state) {
    return detail::write_text(std::span<const Parameters>(instances), &state);
}

// --- reading ------------------------------------------------------------------------------
// `resolve` is called as resolve(const std::string& name) and returns a shared_ptr to the
// animation of that name, or null when there is none (the snapshot is then rejected).

namespace detail {
template <class Animation, class Resolver>
result<std::vector<basic_animation_parameters<Animation>>> read_binary(std::string_view data, Resolver& resolve,
                                                                       snapshot_controller_state* state, bool* stored) {
    using animation_type = Animation;
    detail::binary_reader in(data);
    if (in.need(snapshot_binary_magic.size(), "magic") &&
        data.substr(0, snapshot_binary_magic.size()) != snapshot_binary_magic)
        in.fail(0, errc::parse_error, "bad magic: not an anim binary snapshot");
    if (!in.ok()) return in.error();
    in.uint(static_cast<int>(snapshot_binary_magic.size()), "magic");
    const std::uint64_t version = in.uint(2, "version");
    // Versions 1 and 2 share the binary layout; version 3 adds two flag bits, the sync group
    // and the mask block to each record.
    if (in.ok() && !detail::known_version(version)) in.fail(8, errc::parse_error, detail::unsupported_version(version));
    const std::uint64_t count = in.uint(4, "instance count");
    if (in.ok() && count > in.remaining() / detail::binary_record_fixed_size)
        in.fail(10, errc::parse_error,
                "instance count " + std::to_string(count) + " needs at least " +
                    std::to_string(count * detail::binary_record_fixed_size) + " bytes, " +
                    std::to_string(in.remaining()) + " left");
    if (!in.ok()) return in.error();

    std::vector<detail::snapshot_record> records(static_cast<std::size_t>(count));
    std::vector<std::size_t> offsets(records.size());
    for (std::size_t i = 0; i < records.size() && in.ok(); ++i) {
        detail::snapshot_record& r = records[i];
        offsets[i] = in.offset();
        r.animation = in.str("animation name");
        r.instance_index = in.uint(8, "instance_index");
        r.layer = in.uint(4, "layer");
        const std::size_t flags_at = in.offset();
        const std::uint64_t flags = in.uint(1, "flags");
        const std::uint64_t known_flags = version >= 3 ? 31u : 7u;
        if (in.ok() && (flags & ~known_flags) != 0)
            in.fail(flags_at, errc::invalid_argument,
                    "instance " + std::to_string(i) + ": unknown flag bits " + std::to_string(flags));
        r.looped = (flags & 1u) != 0;
        r.remove_on_completion = (flags & 2u) != 0;
        r.remove_on_zero_weight = (flags & 4u) != 0;
        r.ping_pong = (flags & 8u) != 0;
        r.ping_pong_reversed = (flags & 16u) != 0;
        r.blend = static_cast<std::uint8_t>(in.uint(1, "blend mode"));
        r.start_bone = in.str("start bone");
        if (version >= 3) r.sync_group = in.str("sync group");
        r.time = in.f64("time");
        for (float* v : {&r.time_min, &r.time_max, &r.speed, &r.weight, &r.target_weight, &r.target_weight_delay,
                         &r.auto_fade_out_time})
            *v = in.f32("float field");
        // --- version 3: the mask block --------------------------------------------------------
        if (version >= snapshot_mask_version) {
            const std::string who = "instance " + std::to_string(i);
            r.has_mask = in.flag("mask flag", who);
            if (in.ok() && r.has_mask) detail::read_binary_mask(in, r.mask, who);
        }
        // --- end of version 3 ---------------------------------------------------------------
        if (!in.ok()) break;
        if (auto s = detail::check_record(r); !s)
            in.fail(offsets[i], s.code(), "instance " + std::to_string(i) + ": " + s.message());
    }
    // --- version 4: the controller state block ---------------------------------------------
    snapshot_controller_state st;
    bool has_state = false;
    const std::size_t state_at = in.offset();
    if (in.ok() && version >= snapshot_controller_state_version) {
        read_binary_state(in, st, has_state);
        if (in.ok() && has_state)
            if (auto s = check_controller_state(
                    st, records.size(), [&](std::size_t i) -> std::string_view { return records[i].sync_group; });
                !s)
                in.fail(state_at, s.code(), "controller state: " + s.message());
    }
    // --- end of version 4 ---------------------------------------------------------------------
    if (in.ok() && in.remaining() != 0)
        in.fail(in.offset(), errc::parse_error,
                std::to_string(in.remaining()) + " bytes of trailing garbage after the " +
                    (has_state ? "controller state" : "last instance"));
    if (!in.ok()) return in.error();
    auto built = detail::build_parameters<animation_type>(records, resolve, [&](std::size_t i) {
        return "binary snapshot: byte " + std::to_string(offsets[i]) + ": instance " + std::to_string(i) + ": ";
    });
    if (built && state) *state = std::move(st);
    if (built && stored) *stored = has_state;
    return built;
}
}  // namespace detail

/// The instances of a binary snapshot; a controller state it carries is checked and skipped.
template <class Resolver, class Animation = detail::resolved_animation_t<Resolver>>
result<std::vector<basic_animation_parameters<std::remove_const_t<Animation>>>> read_snapshot_binary(
    std::string_view data, Resolver&& resolve) {
    return detail::read_binary<std::remove_const_t<Animation>>(data, resolve, nullptr, nullptr);
}
/// The instances and, in `state`, the controller state; `stored` (when given) says whether the
/// snapshot carries one (save_snapshot's do, from version 4 on). `state` is left alone on error.
template <class Resolver, class Animation = detail::resolved_animation_t<Resolver>>
result<std::vector<basic_animation_parameters<std::remove_const_t<Animation>>>> read_snapshot_binary(
    std::string_view data, Resolver&& resolve, snapshot_controller_state& state, bool* stored = nullptr) {
    return detail::read_binary<std::remove_const_t<Animation>>(data, resolve, &state, stored);
}

namespace detail {
template <class Animation, class Resolver>
result<std::vector<basic_animation_parameters<Animation>>> read_text(std::string_view data, Resolver& resolve,
                                                                     snapshot_controller_state* state, bool* stored) {
    using animation_type = Animation;
    std::vector<detail::snapshot_record> records;
    std::vector<std::size_t> lines;
    std::size_t at = 0, line_number = 0;
    bool has_end_line = true;
    std::uint64_t text_version = snapshot_version;
    // Next line without its '\n'; the last line may lack one.
    const auto next_line = [&](std::string_view& line) {
        if (at >= data.size()) return false;
        const std::size_t end = std::min(data.find('\n', at), data.size());
        line = data.substr(at, end - at);
        at = end + 1;
        ++line_number;
        return true;
    };
    std::string_view line;
    if (!next_line(line)) return status{errc::parse_error, "text snapshot: line 1: empty input"};
    {
        detail::text_line_reader in(line, line_number);
        const std::string_view magic = in.word();
        if (magic != snapshot_text_magic)
            return status{errc::parse_error, "text snapshot: line 1, column 1: bad magic: not an anim text snapshot"};
        std::uint64_t version = 0, count = 0;
        in.separator();
        const std::size_t version_column = in.column();
        if (in.ok() && in.unsigned_number(version) && !detail::known_version(version))
            in.fail(version_column, errc::parse_error, detail::unsupported_version(version));
        if (in.ok() && in.separator()) {
            const std::size_t column = in.column();
            if (in.word() != "instances") in.fail(column, errc::parse_error, "expected instances=N");
        }
        std::size_t count_column = 0;
        if (in.ok() && in.expect('=') && (count_column = in.column(), in.unsigned_number(count)) && !in.at_end())
            in.fail(errc::parse_error, "unexpected text after the instance count");
        // Every instance line holds at least the sixteen "key=" words (over 64 bytes).
        if (in.ok() && count > (data.size() - std::min(at, data.size())) / 64 + 1)
            in.fail(count_column, errc::parse_error,
                    "instance count " + std::to_string(count) + " exceeds what the input can hold");
        if (!in.ok()) return in.error();
        records.resize(static_cast<std::size_t>(count));
        lines.resize(records.size());
        has_end_line = version >= 2;
        text_version = version;
    }
    for (std::size_t i = 0; i < records.size(); ++i) {
        if (!next_line(line))
            return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number + 1) +
                                                 ": truncated: instance " + std::to_string(i) + " of " +
                                                 std::to_string(records.size()) + " is missing"};
        lines[i] = line_number;
        if (has_end_line && line == snapshot_text_end)
            return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number) +
                                                 ": the snapshot ends after " + std::to_string(i) + " of " +
                                                 std::to_string(records.size()) + " instances"};
        detail::text_line_reader in(line, line_number);
        if (!detail::parse_text_record(in, records[i], text_version)) return in.error();
        if (auto s = detail::check_record(records[i]); !s)
            return status{s.code(), "text snapshot: line " + std::to_string(line_number) + ": instance " +
                                        std::to_string(i) + ": " + s.message()};
    }
    // The end line tells a complete snapshot from one cut inside its last instance, whose
    // prefix may still read as a valid line (a number cut to "0.").
    snapshot_controller_state st;
    bool has_state = false;
    if (has_end_line) {
        if (!next_line(line))
            return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number + 1) +
                                                 ": truncated: the line '" + std::string(snapshot_text_end) +
                                                 "' after the last instance is missing"};
        // --- version 4: the controller state lines, before the end line ----------------------
        if (text_version >= snapshot_controller_state_version && line.substr(0, 11) == "controller ") {
            has_state = true;
            const std::size_t first = line_number;
            if (auto s = parse_text_state(
                    line, next_line, [&] { return line_number; }, st);
                !s)
                return s;
            if (auto s = check_controller_state(
                    st, records.size(), [&](std::size_t i) -> std::string_view { return records[i].sync_group; });
                !s)
                return status{s.code(),
                              "text snapshot: line " + std::to_string(first) + ": controller state: " + s.message()};
            if (!next_line(line))
                return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number + 1) +
                                                     ": truncated: the line '" + std::string(snapshot_text_end) +
                                                     "' after the controller state is missing"};
        }
        // --- end of version 4 ----------------------------------------------------------------
        if (line != snapshot_text_end)
            return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number) +
                                                 ", column 1: expected '" + std::string(snapshot_text_end) +
                                                 "' after the last instance"};
    }
    if (at < data.size())
        return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number + 1) +
                                             ": trailing garbage after the " +
                                             (has_end_line ? "end line" : "last instance")};
    auto built = detail::build_parameters<animation_type>(records, resolve, [&](std::size_t i) {
        return "text snapshot: line " + std::to_string(lines[i]) + ": instance " + std::to_string(i) + ": ";
    });
    if (built && state) *state = std::move(st);
    if (built && stored) *stored = has_state;
    return built;
}
}  // namespace detail

/// The instances of a text snapshot; a controller state it carries is checked and skipped.
template <class Resolver, class Animation = detail::resolved_animation_t<Resolver>>
result<std::vector<basic_animation_parameters<std::remove_const_t<Animation>>>> read_snapshot_text(
    std::string_view data, Resolver&& resolve) {
    return detail::read_text<std::remove_const_t<Animation>>(data, resolve, nullptr, nullptr);
}
/// The instances and, in `state`, the controller state (see read_snapshot_binary).
template <class Resolver, class Animation = detail::resolved_animation_t<Resolver>>
result<std::vector<basic_animation_parameters<std::remove_const_t<Animation>>>> read_snapshot_text(
    std::string_view data, Resolver&& resolve, snapshot_controller_state& state, bool* stored = nullptr) {
    return detail::read_text<std::remove_const_t<Animation>>(data, resolve, &state, stored);
}

/// Either form, told apart by its first bytes.
template <class Resolver>
auto read_snapshot(std::string_view data, Resolver&& resolve) -> decltype(read_snapshot_binary(data, resolve)) {
    if (data.substr(0, snapshot_binary_magic.size()) == snapshot_binary_magic)
        return read_snapshot_binary(data, resolve);
    if (data.substr(0, snapshot_text_magic.size()) == snapshot_text_magic) return read_snapshot_text(data, resolve);
    return detail::unknown_snapshot_format();
}
/// Either form, with the controller state (see read_snapshot_binary).
template <class Resolver>
auto read_snapshot(std::string_view data, Resolver&& resolve, snapshot_controller_state& state, bool* stored = nullptr)
    -> decltype(read_snapshot_binary(data, resolve)) {
    if (data.substr(0, snapshot_binary_magic.size()) == snapshot_binary_magic)
        return read_snapshot_binary(data, resolve, state, stored);
    if (data.substr(0, snapshot_text_magic.size()) == snapshot_text_magic)
        return read_snapshot_text(data, resolve, state, stored);
    return detail::unknown_snapshot_format();
}

// --- controllers --------------------------------------------------------------------------

/// The controller's own state as a snapshot stores it (docs/controller.md, "Controller state").
template <class Controller>
snapshot_controller_state controller_state_of(const Controller& controller) {
    snapshot_controller_state st;
    controller.for_each_layer_mask([&](unsigned layer, const bone_mask& mask) {
        st.layer_masks.push_back({layer, mask});
    });
    std::sort(st.layer_masks.begin(), st.layer_masks.end(),
              [](const auto& a, const auto& b) { return a.layer < b.layer; });
    st.has_root_motion = controller.has_root_motion();
    if (st.has_root_motion) st.root_motion = controller.get_root_motion_settings();
    controller.for_each_sync_leader([&](std::string_view group, std::size_t position) {
        st.sync_leaders.push_back({std::string(group), position});
    });
    std::sort(st.sync_leaders.begin(), st.sync_leaders.end(),
              [](const auto& a, const auto& b) { return a.group < b.group; });
    return st;
}

/// The whole state of `controller` in `format`: its instances and its own state (layer
/// masks, root-motion settings, pinned sync leaders).
template <class Controller>
result<std::string> save_snapshot(const Controller& controller, snapshot_format format = snapshot_format::binary) {
    const auto all = controller.get_all_animation_parameters();
    const snapshot_controller_state st = controller_state_of(controller);
    return format == snapshot_format::binary ? write_snapshot_binary(all, st) : write_snapshot_text(all, st);
}

/// Replaces the whole state of `controller` with the snapshot in `data` (either form): the
/// instance list becomes exactly the stored one and, when the snapshot carries the
/// controller's own state (save_snapshot's from version 4 on), the layer masks, root motion
/// and sync leaders become the stored ones. On any error nothing changes; the error is
/// reported through the controller (last_error() and its error callback) and returned.
template <class Controller, class Resolver>
status load_snapshot(Controller& controller, std::string_view data, Resolver&& resolve) {
    snapshot_controller_state st;
    bool stored = false;
    auto decoded = read_snapshot(data, resolve, st, &stored);
    // Reported like the controller's own errors: last_error() and the error callback.
    if (!decoded) return controller.report(decoded.error());
    const std::vector<typename Controller::parameters>& list = *decoded;
    if (!stored) return controller.replace_animations(list, 0.0f, 0.0f);

    // Root motion first: it is the one part that can still fail (its bone must exist under
    // this controller's node), and it can be put back exactly if the list is refused.
    const bool had_root_motion = controller.has_root_motion();
    const root_motion_settings old_root_motion = controller.get_root_motion_settings();
    if (st.has_root_motion) {
        if (auto s = controller.set_root_motion(st.root_motion); !s) return s;  // reported by the call
    } else {
        controller.clear_root_motion();
    }
    if (auto s = controller.replace_animations(list, 0.0f, 0.0f); !s) {
        if (had_root_motion)
            controller.set_root_motion(old_root_motion).ignore();
        else
            controller.clear_root_motion();
        return s;
    }
    // Checked against the list by the reader: these cannot fail now.
    controller.clear_layer_masks();
    for (const auto& e : st.layer_masks) controller.set_layer_mask(e.layer, e.mask).ignore();
    controller.clear_sync_leaders();
    for (const auto& e : st.sync_leaders) controller.set_sync_leader(e.group, e.instance).ignore();
    return {};
}

}  // namespace anim

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::detail {

ANIM_COMPILED_INLINE status check_record(const snapshot_record& r) {
    if (r.layer > std::numeric_limits<unsigned>::max())
        return {errc::out_of_range, "layer " + std::to_string(r.layer) + " does not fit an unsigned int"};
    if (r.instance_index > detail::max_replicated_instance_index)
        return {errc::out_of_range, "instance_index " + std::to_string(r.instance_index) + " exceeds the limit " +
                                        std::to_string(detail::max_replicated_instance_index)};
    if (r.blend > static_cast<std::uint8_t>(blend_mode::additive))
        return {errc::invalid_argument, "blend mode " + std::to_string(r.blend) + " is not 0 (lerp) or 1 (additive)"};
    if (!std::isfinite(r.time)) return {errc::non_finite, "time is not finite"};
    const std::pair<float, const char*> floats[] = {{r.time_min, "time_min"},
                                                    {r.time_max, "time_max"},
                                                    {r.speed, "speed"},
                                                    {r.weight, "weight"},
                                                    {r.target_weight, "target_weight"},
                                                    {r.target_weight_delay, "target_weight_delay"},
                                                    {r.auto_fade_out_time, "auto_fade_out_time"}};
    for (const auto& [value, field] : floats)
        if (!std::isfinite(value)) return {errc::non_finite, std::string(field) + " is not finite"};
    if (r.time_min > r.time_max) return {errc::invalid_argument, "time_min is greater than time_max"};
    if (r.time < static_cast<double>(r.time_min) || r.time > static_cast<double>(r.time_max))
        return {errc::invalid_argument, "time lies outside [time_min, time_max]"};
    if (r.target_weight_delay < 0.0f) return {errc::invalid_argument, "target_weight_delay is negative"};
    if (r.auto_fade_out_time < 0.0f) return {errc::invalid_argument, "auto_fade_out_time is negative"};
    return {};
}

ANIM_COMPILED_INLINE status unknown_snapshot_format() {
    return {errc::parse_error,
            "snapshot: byte 0: unknown format: a snapshot starts with \"ANIMSNAP\" (binary) "
            "or \"anim-snapshot\" (text)"};
}

ANIM_COMPILED_INLINE std::string unsupported_version(std::uint64_t version) {
    return "version " + std::to_string(version) + " is not supported (this reader reads versions " +
           std::to_string(snapshot_oldest_version) + " to " + std::to_string(snapshot_version) + ")";
}

ANIM_COMPILED_INLINE status write_binary_mask(binary_writer& w, const bone_mask& mask, const char* who) {
    const auto& entries = mask.entries();
    if (entries.size() > std::numeric_limits<std::uint32_t>::max())
        return {errc::out_of_range, std::string(who) + ": a mask has too many entries"};
    w.f32(mask.default_weight());
    w.u32(static_cast<std::uint32_t>(entries.size()));
    for (const bone_mask::entry& e : entries) {
        if (e.bone.size() > std::numeric_limits<std::uint32_t>::max())
            return {errc::out_of_range, std::string(who) + ": a name is longer than 4 GiB"};
        w.str(e.bone);
        w.f32(e.weight);
        w.u8(e.subtree ? 1 : 0);
    }
    return {};
}

ANIM_COMPILED_INLINE void read_binary_mask(binary_reader& in, bone_mask& out, const std::string& who) {
    out = bone_mask(in.f32("mask default weight"));
    const std::size_t count_at = in.offset();
    const std::uint64_t entries = in.uint(4, "mask entry count");
    // Each entry needs at least 4 + 4 + 1 bytes.
    if (in.ok() && entries > in.remaining() / 9)
        in.fail(count_at, errc::parse_error,
                who + ": mask entry count " + std::to_string(entries) + " exceeds what the input can hold");
    for (std::uint64_t e = 0; e < entries && in.ok(); ++e) {
        std::string bone = in.str("mask bone name");
        const float weight = in.f32("mask weight");
        if (in.flag("mask subtree flag", who))
            out.set_subtree(std::move(bone), weight);
        else
            out.set(std::move(bone), weight);
    }
}

ANIM_COMPILED_INLINE status write_binary_state(binary_writer& w, const snapshot_controller_state* st, const char* who) {
    w.u8(st ? 1 : 0);
    if (!st) return {};
    w.u32(static_cast<std::uint32_t>(st->layer_masks.size()));
    for (const auto& e : st->layer_masks) {
        w.u32(e.layer);
        if (auto s = write_binary_mask(w, e.mask, who); !s) return s;
    }
    w.u8(st->has_root_motion ? 1 : 0);
    if (st->has_root_motion) {
        if (st->root_motion.bone.size() > std::numeric_limits<std::uint32_t>::max())
            return {errc::out_of_range, std::string(who) + ": a name is longer than 4 GiB"};
        w.str(st->root_motion.bone);
        w.u8(static_cast<std::uint8_t>(st->root_motion.mode));
        w.u8(st->root_motion.keep_root_in_place ? 1 : 0);
        for (float v : {st->root_motion.up.x, st->root_motion.up.y, st->root_motion.up.z}) w.f32(v);
    }
    w.u32(static_cast<std::uint32_t>(st->sync_leaders.size()));
    for (const auto& e : st->sync_leaders) {
        if (e.group.size() > std::numeric_limits<std::uint32_t>::max())
            return {errc::out_of_range, std::string(who) + ": a name is longer than 4 GiB"};
        w.str(e.group);
        w.u32(static_cast<std::uint32_t>(e.instance));
    }
    return {};
}

ANIM_COMPILED_INLINE void read_binary_state(binary_reader& in, snapshot_controller_state& st, bool& stored) {
    stored = in.flag("controller state flag");
    if (!in.ok() || !stored) return;
    const std::size_t masks_at = in.offset();
    const std::uint64_t masks = in.uint(4, "layer mask count");
    // Each needs at least 4 + 4 + 4 bytes.
    if (in.ok() && masks > in.remaining() / 12)
        in.fail(masks_at, errc::parse_error,
                "layer mask count " + std::to_string(masks) + " exceeds what the input can hold");
    for (std::uint64_t i = 0; i < masks && in.ok(); ++i) {
        snapshot_controller_state::layer_mask_entry e;
        e.layer = static_cast<unsigned>(in.uint(4, "layer"));
        read_binary_mask(in, e.mask, "layer mask of layer " + std::to_string(e.layer));
        st.layer_masks.push_back(std::move(e));
    }
    st.has_root_motion = in.flag("root motion flag");
    if (in.ok() && st.has_root_motion) {
        st.root_motion.bone = in.str("root motion bone");
        st.root_motion.mode = static_cast<root_motion_mode>(in.uint(1, "root motion mode"));
        st.root_motion.keep_root_in_place = in.flag("keep_root_in_place");
        for (float* v : {&st.root_motion.up.x, &st.root_motion.up.y, &st.root_motion.up.z}) *v = in.f32("up axis");
    }
    const std::size_t leaders_at = in.offset();
    const std::uint64_t leaders = in.uint(4, "sync leader count");
    // Each needs at least 4 + 4 bytes.
    if (in.ok() && leaders > in.remaining() / 8)
        in.fail(leaders_at, errc::parse_error,
                "sync leader count " + std::to_string(leaders) + " exceeds what the input can hold");
    for (std::uint64_t i = 0; i < leaders && in.ok(); ++i) {
        snapshot_controller_state::sync_leader_entry e;
        e.group = in.str("sync leader group");
        e.instance = static_cast<std::size_t>(in.uint(4, "sync leader instance"));
        st.sync_leaders.push_back(std::move(e));
    }
}

ANIM_COMPILED_INLINE void append_quoted(std::string& out, std::string_view s) {
    static constexpr char hex[] = "0123456789abcdef";
    out.push_back('"');
    for (char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
            out.push_back('\\');
            out.push_back(c);
        } else if (c == '\n') {
            out.append("\\n");
        } else if (c == '\t') {
            out.append("\\t");
        } else if (u < 0x20 || u == 0x7f) {
            out.append("\\x");
            out.push_back(hex[u >> 4]);
            out.push_back(hex[u & 0xf]);
        } else {
            out.push_back(c);
        }
    }
    out.push_back('"');
}

ANIM_COMPILED_INLINE void append_mask(std::string& out, const bone_mask& mask) {
    append_number(out, mask.default_weight());
    for (const bone_mask::entry& e : mask.entries()) {
        out += e.subtree ? ";S" : ";B";
        append_quoted(out, e.bone);
        out.push_back('=');
        append_number(out, e.weight);
    }
}

ANIM_COMPILED_INLINE void append_text_state(std::string& out, const snapshot_controller_state& st) {
    out.append("controller layer_masks=").append(std::to_string(st.layer_masks.size()));
    out.append(" root_motion=").append(st.has_root_motion ? "true" : "false");
    out.append(" sync_leaders=").append(std::to_string(st.sync_leaders.size())).push_back('\n');
    for (const auto& e : st.layer_masks) {
        out.append("layer_mask layer=").append(std::to_string(e.layer)).append(" mask=");
        append_mask(out, e.mask);
        out.push_back('\n');
    }
    if (st.has_root_motion) {
        out.append("root_motion bone=");
        append_quoted(out, st.root_motion.bone);
        out.append(" mode=");
        bool first = true;
        for (const auto& [bit, name] : root_motion_mode_names)
            if (has_mode(st.root_motion.mode, bit)) {
                if (!first) out.push_back('|');
                out.append(name);
                first = false;
            }
        if (first) out.append(std::to_string(static_cast<unsigned>(st.root_motion.mode)));  // refused by the check
        out.append(" keep_root_in_place=").append(st.root_motion.keep_root_in_place ? "true" : "false");
        out.append(" up=");
        append_number(out, st.root_motion.up.x);
        out.push_back(',');
        append_number(out, st.root_motion.up.y);
        out.push_back(',');
        append_number(out, st.root_motion.up.z);
        out.push_back('\n');
    }
    for (const auto& e : st.sync_leaders) {
        out.append("sync_leader group=");
        append_quoted(out, e.group);
        out.append(" instance=").append(std::to_string(e.instance)).push_back('\n');
    }
}

ANIM_COMPILED_INLINE bool parse_text_record(text_line_reader& in, snapshot_record& r, std::uint64_t version) {
    bool seen[text_key_count] = {};
    const std::size_t keys = version >= 3 ? text_key_count : text_key_count_v2;
    while (in.ok() && !in.at_end()) {
        const std::size_t key_column = in.column();
        const std::string_view key = in.word();
        std::size_t k = 0;
        while (k < keys && key != text_keys[k]) ++k;
        if (k == keys) return in.fail(key_column, errc::parse_error, "unknown key '" + std::string(key) + "'"), false;
        if (seen[k]) return in.fail(key_column, errc::parse_error, "key '" + std::string(key) + "' given twice"), false;
        seen[k] = true;
        if (!in.expect('=')) return false;
        bool good = false;
        switch (k) {
        case 0: good = in.quoted(r.animation); break;
        case 1: good = in.unsigned_number(r.instance_index); break;
        case 2: good = in.unsigned_number(r.layer); break;
        case 3: good = in.blend(r.blend); break;
        case 4: good = in.quoted(r.start_bone); break;
        case 5: good = in.boolean(r.looped); break;
        case 6: good = in.boolean(r.remove_on_completion); break;
        case 7: good = in.boolean(r.remove_on_zero_weight); break;
        case 8: good = in.number(r.time); break;
        case 9: good = in.number(r.time_min); break;
        case 10: good = in.number(r.time_max); break;
        case 11: good = in.number(r.speed); break;
        case 12: good = in.number(r.weight); break;
        case 13: good = in.number(r.target_weight); break;
        case 14: good = in.number(r.target_weight_delay); break;
        case 15: good = in.number(r.auto_fade_out_time); break;
        case 16: good = in.mask(r.has_mask, r.mask); break;  // version 3
        case 17: good = in.boolean(r.ping_pong); break;
        case 18: good = in.boolean(r.ping_pong_reversed); break;
        default: good = in.quoted(r.sync_group); break;
        }
        if (!good || !in.separator()) return false;
    }
    for (std::size_t k = 0; k < keys; ++k)
        if (!seen[k]) return in.fail(errc::parse_error, std::string("missing key '") + text_keys[k] + "'"), false;
    return in.ok();
}

}  // namespace anim::detail
#endif
// ---- end anim/io/snapshot.hpp ----
// The readers that need no third-party library (docs/io.md); templates, so they cost a unit
// nothing until called (docs/benchmarks.md, "Compile time").
// ---- begin anim/io/ani.hpp ----
// Urho3D / Rebel Fork (rbfx) binary animations (.ani): read and write. No dependency beyond
// the core. Versions, the optional anim extension block and every limit are in docs/io.md.

// ---- begin anim/io/detail/byte_reader.hpp ----
// Bounds-checked little-endian reading of a byte span: every read either succeeds or records
// one error that names the source, the byte offset and what was being read. Used by the
// binary readers in anim/io (see docs/io.md); no read ever goes past the end.


#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>

namespace anim::io::detail {

class byte_reader {
public:
    byte_reader(std::span<const std::byte> bytes, std::string_view source) : bytes_(bytes), source_(source) {}

    std::size_t offset() const noexcept { return offset_; }
    std::size_t remaining() const noexcept { return bytes_.size() - offset_; }
    bool failed() const noexcept { return failed_; }
    /// "<source>: offset <n>: <kind><context><what>", built only when asked for.
    status error() const {
        if (!failed_) return {};
        return {errc::parse_error, source_ + ": offset " + std::to_string(fail_offset_) + ": " + kind_ + description_};
    }

    /// Records the first error only: later reads after a failure return zeros and stay quiet.
    void fail(std::string what, std::string kind = {}) {
        if (failed_) return;
        failed_ = true;
        fail_offset_ = offset_;
        kind_ = std::move(kind);
        description_ = std::move(what);
    }
    /// Names the record a failed read belonged to (cheap reads in loops pass short names and
    /// add the record's name only when something went wrong).
    void add_context(std::string_view context) {
        if (failed_) description_.insert(0, std::string(context) + " ");
    }

    bool read_bytes(void* out, std::size_t n, std::string_view what) {
        if (failed()) return false;
        if (n > remaining()) {
            fail(std::string(what) + " needs " + std::to_string(n) + " bytes, " + std::to_string(remaining()) + " left",
                 "truncated: ");
            return false;
        }
        std::memcpy(out, bytes_.data() + offset_, n);
        offset_ += n;
        return true;
    }

    std::uint8_t u8(std::string_view what) {
        std::uint8_t v = 0;
        read_bytes(&v, 1, what);
        return v;
    }
    std::uint32_t u32(std::string_view what) {
        unsigned char b[4] = {};
        if (!read_bytes(b, 4, what)) return 0;
        return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
               static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
    }
    std::int32_t i32(std::string_view what) { return static_cast<std::int32_t>(u32(what)); }
    std::uint64_t u64(std::string_view what) {
        const std::uint64_t lo = u32(what);
        const std::uint64_t hi = u32(what);
        return lo | hi << 32;
    }
    float f32(std::string_view what) { return std::bit_cast<float>(u32(what)); }
    double f64(std::string_view what) { return std::bit_cast<double>(u64(what)); }

    /// A float that must be finite (NaN or infinity is an error naming `what`).
    float finite_f32(std::string_view what) {
        const float v = f32(what);
        if (!failed() && !is_finite(v)) fail(std::string(what) + " is not finite");
        return v;
    }

    /// A zero-terminated string; a missing terminator is an error.
    std::string cstring(std::string_view what) {
        if (failed()) return {};
        const auto* begin = reinterpret_cast<const char*>(bytes_.data() + offset_);
        const auto* end = static_cast<const char*>(std::memchr(begin, 0, remaining()));
        if (!end) {
            fail(std::string(what) + " has no terminating zero byte", "truncated: ");
            return {};
        }
        std::string s(begin, end);
        offset_ += s.size() + 1;
        return s;
    }

    /// A count of records of at least `min_record_bytes` each: a count that cannot fit in the
    /// remaining bytes is reported as a bad count before anything is allocated for it.
    std::uint32_t count(std::string_view what, std::size_t min_record_bytes) {
        const std::size_t at = offset_;
        const std::uint32_t n = u32(what);
        if (failed()) return 0;
        if (min_record_bytes > 0 && n > remaining() / min_record_bytes) {
            offset_ = at;
            fail(std::string(what) + " is " + std::to_string(n) + " but only " + std::to_string(remaining() - 4) +
                     " bytes follow (at least " + std::to_string(min_record_bytes) + " per record)",
                 "bad count: ");
            offset_ = at + 4;
            return 0;
        }
        return n;
    }

private:
    std::span<const std::byte> bytes_;
    std::string source_;
    std::size_t offset_ = 0;
    bool failed_ = false;
    std::size_t fail_offset_ = 0;
    std::string kind_, description_;
};

}  // namespace anim::io::detail
// ---- end anim/io/detail/byte_reader.hpp ----
// ---- begin anim/io/detail/byte_writer.hpp ----
// Little-endian writing into a growing byte vector; the counterpart of byte_reader.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace anim::io::detail {

class byte_writer {
public:
    std::vector<std::byte>& bytes() noexcept { return bytes_; }

    void u8(std::uint8_t v) { bytes_.push_back(static_cast<std::byte>(v)); }
    void u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void u64(std::uint64_t v) {
        u32(static_cast<std::uint32_t>(v));
        u32(static_cast<std::uint32_t>(v >> 32));
    }
    void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
    void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
    void raw(std::string_view s) {
        for (char c : s) u8(static_cast<std::uint8_t>(c));
    }
    /// Zero-terminated, as the readers expect.
    void cstring(std::string_view s) {
        raw(s);
        u8(0);
    }

private:
    std::vector<std::byte> bytes_;
};

}  // namespace anim::io::detail
// ---- end anim/io/detail/byte_writer.hpp ----
// ---- begin anim/io/detail/file_bytes.hpp ----
// Reads a whole file into memory for the readers that parse from a buffer (.ani, BVH, glTF),
// and writes a buffer out (save_ani); errors start with the path, as every reader's errors do
// (docs/io.md). Through <cstdio>, not <fstream>: the stream headers are about 3,100 lines that
// every unit including anim would parse for these two calls (docs/benchmarks.md, "Compile
// time (2026-12-20, second pass)").


#include <cstdio>
#include <string>

namespace anim::io::detail {

/// The file opened in binary `mode` ("rb" or "wb"), or null.
inline std::FILE* open_file(const std::string& path, const char* mode) noexcept {
#ifdef _MSC_VER
    std::FILE* file = nullptr;  // MSVC deprecates fopen (warning C4996)
    return fopen_s(&file, path.c_str(), mode) == 0 ? file : nullptr;
#else
    return std::fopen(path.c_str(), mode);
#endif
}

/// Closes the file when the function using it returns.
struct file_closer {
    std::FILE* file;
    explicit file_closer(std::FILE* f) noexcept : file(f) {}
    file_closer(const file_closer&) = delete;
    file_closer& operator=(const file_closer&) = delete;
    ~file_closer() {
        if (file) std::fclose(file);
    }
};

/// The file's bytes, read with one sized read.
ANIM_COMPILED_INLINE result<std::string> read_file_bytes(const std::string& path);

/// Writes `size` bytes to `path`, replacing the file.
ANIM_COMPILED_INLINE status write_file_bytes(const std::string& path, const void* data, std::size_t size);

}  // namespace anim::io::detail

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

ANIM_COMPILED_INLINE result<std::string> read_file_bytes(const std::string& path) {
    const file_closer file{open_file(path, "rb")};
    if (!file.file) return status{errc::invalid_argument, path + ": cannot open the file"};
    const long size = std::fseek(file.file, 0, SEEK_END) == 0 ? std::ftell(file.file) : -1L;
    if (size < 0 || std::fseek(file.file, 0, SEEK_SET) != 0)
        return status{errc::invalid_argument, path + ": cannot read the file's size"};
    std::string bytes(static_cast<std::size_t>(size), '\0');
    if (std::fread(bytes.data(), 1, bytes.size(), file.file) != bytes.size())
        return status{errc::invalid_argument, path + ": reading the file failed"};
    return bytes;
}

ANIM_COMPILED_INLINE status write_file_bytes(const std::string& path, const void* data, std::size_t size) {
    std::FILE* file = open_file(path, "wb");
    if (!file) return {errc::invalid_argument, path + ": cannot open the file for writing"};
    const bool written = std::fwrite(data, 1, size, file) == size;
    // A failed close can lose buffered bytes: it fails the write too.
    if (std::fclose(file) != 0 || !written) return {errc::invalid_argument, path + ": writing the file failed"};
    return {};
}

}  // namespace anim::io::detail
#endif
// ---- end anim/io/detail/file_bytes.hpp ----
// ---- begin anim/io/detail/urho_variant.hpp ----
// The value types of Urho3D / rbfx variant tracks and triggers in the binary .ani format: a
// one-byte type id followed by the value's data. Maps those ids onto anim's value types.


#include <cstdint>
#include <string>
#include <variant>

// Only the .ani reader and writer use these, and they are defined only where
// ANIM_COMPILED_DEFINITIONS is 1 (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

// Urho3D's VariantType numbering (the ids stored in the file).
enum class urho_type : std::uint8_t {
    none = 0,
    int32 = 1,
    boolean = 2,
    float32 = 3,
    vector2 = 4,
    vector3 = 5,
    vector4 = 6,
    quaternion = 7,
    colour = 8,
    string = 9,
    int_vector2 = 17,
    float64 = 22,
    int_vector3 = 25,
    int64 = 26,
};

inline const char* urho_type_name(std::uint8_t id) noexcept {
    switch (id) {
    case 0: return "None";
    case 1: return "Int";
    case 2: return "Bool";
    case 3: return "Float";
    case 4: return "Vector2";
    case 5: return "Vector3";
    case 6: return "Vector4";
    case 7: return "Quaternion";
    case 8: return "Color";
    case 9: return "String";
    case 10: return "Buffer";
    case 12: return "ResourceRef";
    case 13: return "ResourceRefList";
    case 14: return "VariantVector";
    case 15: return "VariantMap";
    case 16: return "IntRect";
    case 17: return "IntVector2";
    case 19: return "Matrix3";
    case 20: return "Matrix3x4";
    case 21: return "Matrix4";
    case 22: return "Double";
    case 23: return "StringVector";
    case 24: return "Rect";
    case 25: return "IntVector3";
    case 26: return "Int64";
    default: return "unknown";
    }
}

/// Index in anim::default_value_types of the type stored as `id`, or npos when anim has no
/// equivalent.
inline std::size_t value_index_of(std::uint8_t id) noexcept {
    using L = default_value_types;
    switch (static_cast<urho_type>(id)) {
    case urho_type::int32: return L::index_of<int>;
    case urho_type::boolean: return L::index_of<bool>;
    case urho_type::float32: return L::index_of<float>;
    case urho_type::vector2: return L::index_of<glm::vec2>;
    case urho_type::vector3: return L::index_of<glm::vec3>;
    case urho_type::vector4: return L::index_of<glm::vec4>;
    case urho_type::quaternion: return L::index_of<glm::quat>;
    case urho_type::colour: return L::index_of<colour>;
    case urho_type::string: return L::index_of<std::string>;
    case urho_type::int_vector2: return L::index_of<glm::ivec2>;
    case urho_type::float64: return L::index_of<double>;
    case urho_type::int_vector3: return L::index_of<glm::ivec3>;
    case urho_type::int64: return L::index_of<std::int64_t>;
    default: return npos;
    }
}

template <class T>
constexpr urho_type urho_type_of() noexcept {
    if constexpr (std::is_same_v<T, int>)
        return urho_type::int32;
    else if constexpr (std::is_same_v<T, bool>)
        return urho_type::boolean;
    else if constexpr (std::is_same_v<T, float>)
        return urho_type::float32;
    else if constexpr (std::is_same_v<T, glm::vec2>)
        return urho_type::vector2;
    else if constexpr (std::is_same_v<T, glm::vec3>)
        return urho_type::vector3;
    else if constexpr (std::is_same_v<T, glm::vec4>)
        return urho_type::vector4;
    else if constexpr (std::is_same_v<T, glm::quat>)
        return urho_type::quaternion;
    else if constexpr (std::is_same_v<T, colour>)
        return urho_type::colour;
    else if constexpr (std::is_same_v<T, std::string>)
        return urho_type::string;
    else if constexpr (std::is_same_v<T, glm::ivec2>)
        return urho_type::int_vector2;
    else if constexpr (std::is_same_v<T, double>)
        return urho_type::float64;
    else if constexpr (std::is_same_v<T, glm::ivec3>)
        return urho_type::int_vector3;
    else if constexpr (std::is_same_v<T, std::int64_t>)
        return urho_type::int64;
    else
        return urho_type::none;
}

inline glm::vec3 read_vec3(byte_reader& in, std::string_view what) {
    glm::vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = in.f32(what);
    return v;
}
/// Quaternions are stored w, x, y, z.
inline glm::quat read_quat(byte_reader& in, std::string_view what) {
    const float w = in.f32(what), x = in.f32(what), y = in.f32(what), z = in.f32(what);
    return {w, x, y, z};
}
inline void write_vec3(byte_writer& out, const glm::vec3& v) {
    for (int i = 0; i < 3; ++i) out.f32(v[i]);
}
inline void write_quat(byte_writer& out, const glm::quat& q) { out.f32(q.w), out.f32(q.x), out.f32(q.y), out.f32(q.z); }

/// Reads one value of the anim type at `type_index` (from value_index_of). `V` is
/// default_value_types::variant; a template parameter so that the variant's constructors are
/// instantiated only in units that read files (docs/benchmarks.md, "Compile time (2026-12-25)").
template <class V>
V read_value(byte_reader& in, std::size_t type_index, std::string_view what) {
    using L = default_value_types;
    switch (type_index) {
    case L::index_of<int>: return V(in.i32(what));
    case L::index_of<bool>: return V(in.u8(what) != 0);
    case L::index_of<float>: return V(in.f32(what));
    case L::index_of<glm::vec2>: {
        const float x = in.f32(what), y = in.f32(what);
        return V(glm::vec2(x, y));
    }
    case L::index_of<glm::vec3>: return V(read_vec3(in, what));
    case L::index_of<glm::vec4>: {
        glm::vec4 v;
        for (int i = 0; i < 4; ++i) v[i] = in.f32(what);
        return V(v);
    }
    case L::index_of<glm::quat>: return V(read_quat(in, what));
    case L::index_of<colour>: {
        colour c;
        c.r = in.f32(what), c.g = in.f32(what), c.b = in.f32(what), c.a = in.f32(what);
        return V(c);
    }
    case L::index_of<std::string>: return V(in.cstring(what));
    case L::index_of<glm::ivec2>: {
        const int x = in.i32(what), y = in.i32(what);
        return V(glm::ivec2(x, y));
    }
    case L::index_of<double>: return V(in.f64(what));
    case L::index_of<glm::ivec3>: {
        const int x = in.i32(what), y = in.i32(what), z = in.i32(what);
        return V(glm::ivec3(x, y, z));
    }
    case L::index_of<std::int64_t>: return V(static_cast<std::int64_t>(in.u64(what)));
    default: in.fail(std::string(what) + ": unsupported value type"); return V{};
    }
}

/// Smallest number of bytes a value of the type takes (strings: the terminator).
inline std::size_t min_value_bytes(std::size_t type_index) noexcept {
    using L = default_value_types;
    switch (type_index) {
    case L::index_of<bool>:
    case L::index_of<std::string>: return 1;
    case L::index_of<int>:
    case L::index_of<float>: return 4;
    case L::index_of<glm::vec2>:
    case L::index_of<glm::ivec2>:
    case L::index_of<double>:
    case L::index_of<std::int64_t>: return 8;
    case L::index_of<glm::vec3>:
    case L::index_of<glm::ivec3>: return 12;
    default: return 16;
    }
}

/// Writes a value; returns false for a type the format cannot hold (a user-extended list).
template <class Variant>
bool write_value(byte_writer& out, const Variant& value) {
    return std::visit(
        [&]<class T>(const T& v) {
            if constexpr (std::is_same_v<T, int>)
                out.i32(v);
            else if constexpr (std::is_same_v<T, bool>)
                out.u8(v ? 1 : 0);
            else if constexpr (std::is_same_v<T, float>)
                out.f32(v);
            else if constexpr (std::is_same_v<T, glm::vec2>)
                out.f32(v.x), out.f32(v.y);
            else if constexpr (std::is_same_v<T, glm::vec3>)
                write_vec3(out, v);
            else if constexpr (std::is_same_v<T, glm::vec4>)
                out.f32(v.x), out.f32(v.y), out.f32(v.z), out.f32(v.w);
            else if constexpr (std::is_same_v<T, glm::quat>)
                write_quat(out, v);
            else if constexpr (std::is_same_v<T, colour>)
                out.f32(v.r), out.f32(v.g), out.f32(v.b), out.f32(v.a);
            else if constexpr (std::is_same_v<T, std::string>)
                out.cstring(v);
            else if constexpr (std::is_same_v<T, glm::ivec2>)
                out.i32(v.x), out.i32(v.y);
            else if constexpr (std::is_same_v<T, double>)
                out.f64(v);
            else if constexpr (std::is_same_v<T, glm::ivec3>)
                out.i32(v.x), out.i32(v.y), out.i32(v.z);
            else if constexpr (std::is_same_v<T, std::int64_t>)
                out.u64(static_cast<std::uint64_t>(v));
            else
                return false;
            return true;
        },
        value);
}

template <class Variant>
std::uint8_t urho_type_of_value(const Variant& value) {
    return std::visit([]<class T>(const T&) { return static_cast<std::uint8_t>(urho_type_of<T>()); }, value);
}

}  // namespace anim::io::detail
#endif
// ---- end anim/io/detail/urho_variant.hpp ----

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace anim::io {

/// The layouts of the binary format. `urho3d` is the original "UANI" file; the others start
/// with "UAN2" and a version number.
enum class ani_version : std::uint32_t {
    urho3d = 1,               ///< transform tracks only
    rbfx_variant_tracks = 2,  ///< + variant tracks
    rbfx_track_weights = 3,   ///< + a weight per transform and per variant track (rbfx's current)
};

namespace detail {

/// Builds the animation in a local object; the caller only ever sees a complete one.
template <class ValueTypes = default_value_types>
result<std::shared_ptr<basic_animation<ValueTypes>>> parse_ani(std::span<const std::byte> bytes,
                                                               std::string_view source);

}  // namespace detail

/// Reads a .ani file image. `source_name` (usually the path) starts every error message.
template <class ValueTypes = default_value_types>
result<std::shared_ptr<basic_animation<ValueTypes>>> read_ani(std::span<const std::byte> bytes,
                                                              std::string_view source_name) {
    return detail::parse_ani<ValueTypes>(bytes, source_name);
}

/// Reads the whole file at `path`, then read_ani.
template <class ValueTypes = default_value_types>
result<std::shared_ptr<basic_animation<ValueTypes>>> load_ani(const std::string& path) {
    const auto bytes = detail::read_file_bytes(path);
    if (!bytes) return bytes.error();
    return read_ani<ValueTypes>(std::as_bytes(std::span<const char>(*bytes)), path);
}

/// Writes `a` in the given layout. Anything the layout cannot hold is an error naming the
/// track (nothing is dropped silently): variant tracks before rbfx_variant_tracks, weights
/// that need the extension block are written there (docs/io.md).
template <class ValueTypes>
result<std::vector<std::byte>> write_ani(const basic_animation<ValueTypes>& a,
                                         ani_version version = ani_version::rbfx_track_weights);

/// write_ani, then the bytes to `path`.
template <class ValueTypes>
status save_ani(const basic_animation<ValueTypes>& a, const std::string& path,
                ani_version version = ani_version::rbfx_track_weights) {
    auto bytes = write_ani(a, version);
    if (!bytes) return bytes.error();
    return detail::write_file_bytes(path, bytes->data(), bytes->size());
}

}  // namespace anim::io

// The reader and the writer, with their helpers: defined once per program in separate mode,
// instantiated there for the only value types the format has (docs/build_modes.md, "What is
// compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io {

namespace detail {

inline constexpr std::string_view ani_extension_id = "AEXT";
inline constexpr std::uint32_t ani_extension_version = 1;

inline interpolation interpolation_from_urho(std::uint8_t v) noexcept {
    switch (v) {
    case 0: return interpolation::step;
    case 2: return interpolation::tension_spline;
    case 3: return interpolation::cubic;
    default: return interpolation::linear;
    }
}
inline std::uint8_t interpolation_to_urho(interpolation m) noexcept {
    switch (m) {
    case interpolation::step: return 0;
    case interpolation::linear: return 1;
    case interpolation::linear_exact: return 1;  // the format has one linear mode
    case interpolation::tension_spline: return 2;
    case interpolation::cubic: return 3;
    }
    return 1;
}

inline std::size_t transform_key_bytes(std::uint8_t mask) noexcept {
    return 4 + ((mask & 1) ? 12u : 0u) + ((mask & 2) ? 16u : 0u) + ((mask & 4) ? 12u : 0u);
}

/// Builds the animation in a local object; the caller only ever sees a complete one.
template <class ValueTypes>
result<std::shared_ptr<basic_animation<ValueTypes>>> parse_ani(std::span<const std::byte> bytes,
                                                               std::string_view source) {
    // The format's value types are the default list's (docs/io.md, ".ani"); a template only
    // so that nothing is instantiated until used (docs/benchmarks.md, "Compile time").
    static_assert(std::is_same_v<ValueTypes, default_value_types>,
                  ".ani files are read and written with default_value_types");
    byte_reader in(bytes, source);
    char id[4] = {};
    in.read_bytes(id, 4, "file id");
    if (in.failed()) return in.error();
    const std::string_view file_id(id, 4);
    std::uint32_t version = 1;
    if (file_id == "UAN2") {
        version = in.u32("version");
        if (in.failed()) return in.error();
        if (version < 2 || version > 3) {
            in.fail("unknown version " + std::to_string(version) +
                    " (this reader knows UANI and UAN2 versions 2 and 3)");
            return in.error();
        }
    } else if (file_id != "UANI") {
        in.fail("not an animation file: the file id is not UANI or UAN2");
        return in.error();
    }

    auto anim_ptr = std::make_shared<basic_animation<ValueTypes>>(in.cstring("animation name"));
    basic_animation<ValueTypes>& a = *anim_ptr;
    const float length = in.finite_f32("animation length");
    if (in.failed()) return in.error();
    if (auto s = a.set_length(length); !s) {
        in.fail(s.message());
        return in.error();
    }

    const auto fail_at = [&](std::string where, const status& s) -> status {
        in.fail(where + ": " + s.message());
        return in.error();
    };

    // Smallest possible track: empty name, mask, (weight), zero key count.
    const std::uint32_t track_count = in.count("transform track count", version >= 3 ? 10 : 6);
    std::vector<transform_track*> tracks_by_index;
    tracks_by_index.reserve(track_count);
    for (std::uint32_t i = 0; i < track_count && !in.failed(); ++i) {
        const std::string where = "transform track #" + std::to_string(i);
        std::string name = in.cstring(where + " name");
        const std::uint8_t mask = in.u8(where + " channel mask");
        if (in.failed()) break;
        const std::string named = where + " '" + name + "'";
        if (mask & ~7u) {
            in.fail(named + ": channel mask " + std::to_string(mask) +
                    " has bits other than position (1), rotation (2), scale (4)");
            break;
        }
        float weight = 1.0f;
        if (version >= 3) weight = in.finite_f32(named + " weight");
        const std::uint32_t keys = in.count(named + " key count", transform_key_bytes(mask));
        if (in.failed()) break;
        if (a.find_transform_track(name)) {
            in.fail(named + ": a transform track of that name already exists");
            break;
        }
        transform_track& t = a.add_transform_track(name, static_cast<channel>(mask));
        tracks_by_index.push_back(&t);
        if (auto s = t.set_weight(channel::all, weight); !s) return fail_at(named, s);
        // Read whole, then stored through the bulk path: sorted once, so keys in any order
        // cost O(n log n) (docs/io.md). `keys` fits in the rest of the file (in.count).
        std::vector<float> times;
        std::vector<glm::vec3> positions, scales;
        std::vector<glm::quat> rotations;
        times.reserve(keys);
        if (mask & 1) positions.reserve(keys);
        if (mask & 2) rotations.reserve(keys);
        if (mask & 4) scales.reserve(keys);
        for (std::uint32_t k = 0; k < keys; ++k) {
            times.push_back(in.finite_f32("time"));
            if (mask & 1) positions.push_back(read_vec3(in, "position"));
            if (mask & 2) rotations.push_back(read_quat(in, "rotation"));
            if (mask & 4) scales.push_back(read_vec3(in, "scale"));
            if (in.failed()) {
                in.add_context(named + " key #" + std::to_string(k));
                break;
            }
        }
        if (in.failed()) break;
        if (mask & 1)
            if (auto s = t.set_position_keys(times, positions); !s) return fail_at(named, s);
        if (mask & 2)
            if (auto s = t.set_rotation_keys(times, rotations); !s) return fail_at(named, s);
        if (mask & 4)
            if (auto s = t.set_scale_keys(times, scales); !s) return fail_at(named, s);
    }
    if (in.failed()) return in.error();

    if (version >= 2) {
        // Smallest variant track: name, type, interpolation, tension, (weight), key count.
        const std::uint32_t variant_count = in.count("variant track count", version >= 3 ? 15 : 11);
        for (std::uint32_t i = 0; i < variant_count && !in.failed(); ++i) {
            const std::string where = "variant track #" + std::to_string(i);
            std::string name = in.cstring(where + " name");
            const std::string named = where + " '" + name + "'";
            const std::uint8_t type_id = in.u8(named + " value type");
            const std::uint8_t interp = in.u8(named + " interpolation");
            const float tension = in.finite_f32(named + " spline tension");
            float weight = 1.0f;
            if (version >= 3) weight = in.finite_f32(named + " weight");
            if (in.failed()) break;
            const std::size_t type_index = value_index_of(type_id);
            if (type_index == npos) {
                in.fail(named + ": value type " + std::to_string(type_id) + " (" + urho_type_name(type_id) +
                        ") has no anim equivalent");
                break;
            }
            if (interp > 3) {
                in.fail(named + ": unknown interpolation " + std::to_string(interp) + " (0..3 are defined)");
                break;
            }
            const interpolation mode = interpolation_from_urho(interp);
            const bool tangents = mode == interpolation::cubic;
            const std::size_t value_bytes = min_value_bytes(type_index);
            const std::uint32_t keys = in.count(named + " key count", 4 + value_bytes * (tangents ? 3 : 1));
            if (in.failed()) break;
            if (a.find_variant_track(name)) {
                in.fail(named + ": a variant track of that name already exists");
                break;
            }
            auto added = a.add_variant_track(name, type_index, mode);
            if (!added) return fail_at(named, added.error());
            auto& track = **added;
            if (auto s = track.set_tension(tension); !s) return fail_at(named, s);
            if (auto s = track.set_weight(weight); !s) return fail_at(named, s);
            std::vector<float> times(keys);
            std::vector<typename ValueTypes::variant> values(keys);
            for (std::uint32_t k = 0; k < keys; ++k) {
                times[k] = in.finite_f32("time");
                values[k] = read_value<typename ValueTypes::variant>(in, type_index, "value");
                if (in.failed()) {
                    in.add_context(named + " key #" + std::to_string(k));
                    break;
                }
            }
            if (in.failed()) break;
            std::vector<typename ValueTypes::variant> in_tangents, out_tangents;
            if (tangents) {
                // The tangents follow all keys, in and out per key.
                in_tangents.resize(keys);
                out_tangents.resize(keys);
                for (std::uint32_t k = 0; k < keys; ++k) {
                    in_tangents[k] = read_value<typename ValueTypes::variant>(in, type_index, "in-tangent");
                    out_tangents[k] = read_value<typename ValueTypes::variant>(in, type_index, "out-tangent");
                    if (in.failed()) {
                        in.add_context(named + " key #" + std::to_string(k));
                        break;
                    }
                }
                if (in.failed()) break;
            }
            // The bulk path sorts once: keys in any order cost O(n log n) (docs/io.md).
            if (auto s = track.set_keys(times, values, in_tangents, out_tangents); !s) return fail_at(named, s);
        }
        if (in.failed()) return in.error();
    }

    // anim's own extension (docs/io.md): per-channel weights and triggers. Engines that
    // read only the rbfx layout stop before it.
    if (in.remaining() == 0) return anim_ptr;
    char ext[4] = {};
    in.read_bytes(ext, 4, "extension id");
    if (std::string_view(ext, 4) != ani_extension_id) {
        in.fail("unexpected " + std::to_string(in.remaining() + 4) + " bytes after the last track");
        return in.error();
    }
    const std::uint32_t ext_version = in.u32("extension version");
    if (!in.failed() && ext_version != ani_extension_version) {
        in.fail("unknown extension version " + std::to_string(ext_version) + " (this reader knows 1)");
        return in.error();
    }
    const std::uint32_t weight_count = in.count("channel weight record count", 16);
    for (std::uint32_t i = 0; i < weight_count && !in.failed(); ++i) {
        const std::string where = "channel weight record #" + std::to_string(i);
        const std::uint32_t track_index = in.u32(where + " track index");
        const float wp = in.finite_f32(where + " position weight");
        const float wr = in.finite_f32(where + " rotation weight");
        const float ws = in.finite_f32(where + " scale weight");
        if (in.failed()) break;
        if (track_index >= tracks_by_index.size()) {
            in.fail(where + ": track index " + std::to_string(track_index) + " but the file has " +
                    std::to_string(tracks_by_index.size()) + " transform tracks");
            break;
        }
        transform_track& t = *tracks_by_index[track_index];
        for (auto [c, w] :
             {std::pair{channel::position, wp}, std::pair{channel::rotation, wr}, std::pair{channel::scale, ws}})
            if (auto s = t.set_weight(c, w); !s) return fail_at(where, s);
    }
    const std::uint32_t trigger_count = in.count("trigger count", 6);
    std::vector<typename basic_animation<ValueTypes>::trigger_type> triggers;
    triggers.reserve(trigger_count);  // fits in the rest of the file (in.count)
    for (std::uint32_t i = 0; i < trigger_count && !in.failed(); ++i) {
        const std::string where = "trigger #" + std::to_string(i);
        const float time = in.finite_f32(where + " time");
        const std::uint8_t type_id = in.u8(where + " value type");
        if (in.failed()) break;
        const std::size_t type_index = value_index_of(type_id);
        if (type_index == npos) {
            in.fail(where + ": value type " + std::to_string(type_id) + " (" + urho_type_name(type_id) +
                    ") has no anim equivalent");
            break;
        }
        auto payload = read_value<typename ValueTypes::variant>(in, type_index, where + " payload");
        if (in.failed()) break;
        triggers.push_back({time, std::move(payload)});
    }
    if (in.failed()) return in.error();
    // Sorted once however the file orders them (docs/io.md).
    if (auto s = a.add_triggers(std::move(triggers)); !s) return fail_at("triggers", s);
    if (in.remaining() != 0) {
        in.fail("unexpected " + std::to_string(in.remaining()) + " bytes after the extension block");
        return in.error();
    }
    return anim_ptr;
}

}  // namespace detail

template <class ValueTypes>
result<std::vector<std::byte>> write_ani(const basic_animation<ValueTypes>& a, ani_version version) {
    // The format's value types are the default list's (docs/io.md, ".ani"); a template only
    // so that nothing is instantiated until used (docs/benchmarks.md, "Compile time").
    static_assert(std::is_same_v<ValueTypes, default_value_types>,
                  ".ani files are read and written with default_value_types");
    const auto v = static_cast<std::uint32_t>(version);
    if (v < 1 || v > 3) return status{errc::invalid_argument, "write_ani: unknown version " + std::to_string(v)};
    const std::string who = "write_ani('" + a.name() + "')";
    detail::byte_writer out;
    if (version == ani_version::urho3d) {
        out.raw("UANI");
    } else {
        out.raw("UAN2");
        out.u32(v);
    }
    out.cstring(a.name());
    out.f32(a.length());

    struct weight_record {
        std::uint32_t index;
        float p, r, s;
    };
    std::vector<weight_record> weight_records;
    out.u32(static_cast<std::uint32_t>(a.transform_tracks().size()));
    std::uint32_t index = 0;
    for (const transform_track& t : a.transform_tracks()) {
        const std::string where = who + ": transform track '" + t.name() + "'";
        const auto mask = static_cast<std::uint8_t>(t.channels());
        // One time per key for all channels: the channels in the mask must share their times.
        std::span<const float> times;
        bool first = true;
        for (channel c : {channel::position, channel::rotation, channel::scale}) {
            if (!has_channel(t.channels(), c)) continue;
            if (t.mode(c) != interpolation::linear)
                return status{errc::invalid_argument, where + " uses " + std::string(to_string(t.mode(c))) +
                                                          " interpolation; .ani transform tracks are always linear"};
            if (first)
                times = t.times(c), first = false;
            else if (!std::equal(times.begin(), times.end(), t.times(c).begin(), t.times(c).end()))
                return status{errc::invalid_argument,
                              where + ": its channels have different key times; .ani stores one time per key"};
        }
        out.cstring(t.name());
        out.u8(mask);
        const float wp = t.weight(channel::position), wr = t.weight(channel::rotation), ws = t.weight(channel::scale);
        const bool uniform = wp == wr && wr == ws;
        if (version == ani_version::rbfx_track_weights) out.f32(uniform ? wp : 1.0f);
        if (!(uniform && (version == ani_version::rbfx_track_weights || wp == 1.0f)))
            weight_records.push_back({index, wp, wr, ws});
        out.u32(static_cast<std::uint32_t>(times.size()));
        for (std::size_t k = 0; k < times.size(); ++k) {
            out.f32(times[k]);
            if (mask & 1) detail::write_vec3(out, t.positions()[k]);
            if (mask & 2) detail::write_quat(out, t.rotations()[k]);
            if (mask & 4) detail::write_vec3(out, t.scales()[k]);
        }
        ++index;
    }

    if (version == ani_version::urho3d) {
        if (!a.variant_tracks().empty())
            return status{errc::invalid_argument, who + ": variant track '" + a.variant_tracks().front().name() +
                                                      "' needs version rbfx_variant_tracks or later"};
    } else {
        out.u32(static_cast<std::uint32_t>(a.variant_tracks().size()));
        for (const auto& t : a.variant_tracks()) {
            const std::string where = who + ": variant track '" + t.name() + "'";
            if (t.weight() != 1.0f && version != ani_version::rbfx_track_weights)
                return status{errc::invalid_argument, where + " has weight " + std::to_string(t.weight()) +
                                                          "; weights need version rbfx_track_weights"};
            const auto first = t.size() ? t.value(0) : typename basic_animation<ValueTypes>::value_type{};
            const std::uint8_t type_id =
                detail::urho_type_of_value(t.size() ? first : typename basic_animation<ValueTypes>::value_type{});
            if (t.size() && type_id == 0)
                return status{errc::invalid_argument, where + ": type " + t.type_name() + " has no .ani equivalent"};
            // An empty track has no value to take the type from; the type index decides.
            std::uint8_t stored_type = type_id;
            if (!t.size()) {
                typename basic_animation<ValueTypes>::value_type probe;
                [&]<std::size_t... I>(std::index_sequence<I...>) {
                    ((I == t.type_index() ? (void)probe.template emplace<I>() : (void)0), ...);
                }
                (std::make_index_sequence<default_value_types::size>{});
                stored_type = detail::urho_type_of_value(probe);
            }
            out.cstring(t.name());
            out.u8(stored_type);
            out.u8(detail::interpolation_to_urho(t.mode()));
            out.f32(t.tension());
            if (version == ani_version::rbfx_track_weights) out.f32(t.weight());
            out.u32(static_cast<std::uint32_t>(t.size()));
            for (std::size_t k = 0; k < t.size(); ++k) {
                out.f32(t.times()[k]);
                detail::write_value(out, t.value(k));
            }
            // Cubic tracks: the tangents follow all keys, in and out per key (zero when the
            // keys were added without tangents, as sampling treats them).
            if (t.mode() == interpolation::cubic)
                for (std::size_t k = 0; k < t.size(); ++k) {
                    detail::write_value(out, t.in_tangent(k));
                    detail::write_value(out, t.out_tangent(k));
                }
        }
    }

    if (!weight_records.empty() || !a.triggers().empty()) {
        out.raw(detail::ani_extension_id);
        out.u32(detail::ani_extension_version);
        out.u32(static_cast<std::uint32_t>(weight_records.size()));
        for (const auto& r : weight_records) out.u32(r.index), out.f32(r.p), out.f32(r.r), out.f32(r.s);
        out.u32(static_cast<std::uint32_t>(a.triggers().size()));
        for (const auto& tr : a.triggers()) {
            const std::uint8_t type_id = detail::urho_type_of_value(tr.payload);
            if (type_id == 0)
                return status{errc::invalid_argument, who + ": a trigger at time " + std::to_string(tr.time) +
                                                          " has a payload type with no .ani equivalent"};
            out.f32(tr.time);
            out.u8(type_id);
            detail::write_value(out, tr.payload);
        }
    }
    return std::move(out.bytes());
}

}  // namespace anim::io
#endif

#ifdef ANIM_DEFAULT_INSTANTIATION
namespace anim::io {
namespace detail {
ANIM_DEFAULT_INSTANTIATION result<std::shared_ptr<animation>> parse_ani<default_value_types>(std::span<const std::byte>,
                                                                                             std::string_view);
}  // namespace detail
ANIM_DEFAULT_INSTANTIATION result<std::vector<std::byte>> write_ani<default_value_types>(const animation&, ani_version);
}  // namespace anim::io
#endif
// ---- end anim/io/ani.hpp ----
// ---- begin anim/io/bvh.hpp ----
// Biovision BVH motion capture (text): the joint hierarchy into the embedded scene and one
// animation with per-channel keys. No dependency beyond the core. The grammar accepted, the
// naming (the same as the assimp path) and every limit are in docs/io.md.

// ---- begin anim/io/detail/imported_animation.hpp ----
// Importer-side form of an animation: per-channel key arrays as the file stores them, built
// into an anim::animation in one step once the whole file has been read (so a failure never
// leaves a half-built animation). Shared by the assimp and glTF importers.


#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace anim::io::detail {

template <class T>
struct imported_channel {
    std::vector<float> times;
    std::vector<T> values;
    std::vector<T> in_tangents, out_tangents;  // empty unless mode == cubic
    interpolation mode = interpolation::linear;
    bool present() const noexcept { return !times.empty(); }
};

struct imported_transform_track {
    std::string name;
    imported_channel<glm::vec3> position;
    imported_channel<glm::quat> rotation;
    imported_channel<glm::vec3> scale;

    channel_mask mask() const noexcept {
        channel m = channel::none;
        if (position.present()) m = m | channel::position;
        if (rotation.present()) m = m | channel::rotation;
        if (scale.present()) m = m | channel::scale;
        return m;
    }
};

struct imported_float_track {
    std::string name;
    imported_channel<float> keys;
};

struct imported_animation {
    std::string name;
    float length = 0.0f;
    std::vector<imported_transform_track> transforms;
    std::vector<imported_float_track> floats;
};

ANIM_COMPILED_INLINE status fill_transform_track(transform_track& track, const imported_transform_track& in);

/// The key-time rule of every reader (docs/io.md, "Key times"): when the earliest key of
/// the animation lies before 0, every key time is shifted by the same amount so that the
/// clip starts at 0, and a warning says so. (Key order does not matter: the tracks'
/// bulk paths sort.) The length is at least the last key.
ANIM_COMPILED_INLINE void normalise_key_times(imported_animation& a, std::string_view source,
                                              std::vector<std::string>& warnings);

/// Builds the finished animation; `source` (the file) prefixes any error. Applies the
/// key-time rule first (normalise_key_times).
template <class ValueTypes>
result<std::shared_ptr<basic_animation<ValueTypes>>> build_animation(imported_animation& in, std::string_view source,
                                                                     std::vector<std::string>& warnings) {
    normalise_key_times(in, source, warnings);
    auto out = std::make_shared<basic_animation<ValueTypes>>(in.name);
    const std::string where = std::string(source) + ": animation '" + in.name + "'";
    if (auto s = out->set_length(in.length); !s) return status{s.code(), where + ": " + s.message()};
    for (const auto& t : in.transforms) {
        const channel_mask mask = t.mask();
        if (mask == channel::none) continue;
        if (out->find_transform_track(t.name))
            return status{errc::duplicate_name, where + ": two transform tracks for node '" + t.name + "'"};
        auto& track = out->add_transform_track(t.name, mask);
        if (auto s = fill_transform_track(track, t); !s) return status{s.code(), where + ": " + s.message()};
    }
    if constexpr (ValueTypes::template contains<float>) {
        for (const auto& t : in.floats) {
            auto track = out->template add_variant_track<float>(t.name, t.keys.mode);
            if (!track) return status{track.error().code(), where + ": " + track.error().message()};
            // The bulk path: sorted once, O(n log n) in any key order.
            if (auto s = track->set_keys(t.keys.times, t.keys.values, t.keys.in_tangents, t.keys.out_tangents); !s)
                return status{s.code(), where + ": " + s.message()};
        }
    } else if (!in.floats.empty()) {
        warnings.push_back(where + ": " + std::to_string(in.floats.size()) +
                           " morph weight tracks left out: the value-type list has no float");
    }
    return out;
}

}  // namespace anim::io::detail

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

ANIM_COMPILED_INLINE status fill_transform_track(transform_track& track, const imported_transform_track& in) {
    if (in.position.present()) {
        track.set_interpolation(channel::position, in.position.mode);
        if (auto s = track.set_position_keys(in.position.times, in.position.values, in.position.in_tangents,
                                             in.position.out_tangents);
            !s)
            return s;
    }
    if (in.rotation.present()) {
        track.set_interpolation(channel::rotation, in.rotation.mode);
        if (auto s = track.set_rotation_keys(in.rotation.times, in.rotation.values, in.rotation.in_tangents,
                                             in.rotation.out_tangents);
            !s)
            return s;
    }
    if (in.scale.present()) {
        track.set_interpolation(channel::scale, in.scale.mode);
        if (auto s = track.set_scale_keys(in.scale.times, in.scale.values, in.scale.in_tangents, in.scale.out_tangents);
            !s)
            return s;
    }
    return {};
}

ANIM_COMPILED_INLINE void normalise_key_times(imported_animation& a, std::string_view source,
                                              std::vector<std::string>& warnings) {
    float earliest = 0.0f;
    float latest = 0.0f;
    const auto scan = [&](const std::vector<float>& times) {
        for (const float t : times) earliest = std::min(earliest, t), latest = std::max(latest, t);
    };
    for (const auto& t : a.transforms) scan(t.position.times), scan(t.rotation.times), scan(t.scale.times);
    for (const auto& t : a.floats) scan(t.keys.times);
    if (earliest < 0.0f) {
        const auto shift = [&](std::vector<float>& times) {
            for (float& t : times) t -= earliest;
        };
        for (auto& t : a.transforms) shift(t.position.times), shift(t.rotation.times), shift(t.scale.times);
        for (auto& t : a.floats) shift(t.keys.times);
        latest -= earliest;
        a.length -= earliest;
        warnings.push_back(std::string(source) + ": animation '" + a.name + "': the earliest key lies at " +
                           std::to_string(earliest) + " s; every key is shifted by " + std::to_string(-earliest) +
                           " s so that the clip starts at 0");
    }
    a.length = std::max(a.length, latest);
}

}  // namespace anim::io::detail
#endif
// ---- end anim/io/detail/imported_animation.hpp ----
// ---- begin anim/io/detail/scene_plan.hpp ----
// Importer-side form of a node tree: read completely and checked first, then created in the
// embedded scene in one pass that cannot fail (no half-built scene after a broken file).

// ---- begin anim/io/skeleton.hpp ----
// What a reader gives besides the clips: the file's node tree as plain data (names tracks
// bind by, parents, rest transforms, models), so that any scene graph can be built from it
// (docs/io.md, "Scene-free reads").


#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace anim::io {

struct skeleton_node {
    /// Unique within the file: what transform tracks bind by (docs/io.md, "Names").
    std::string name;
    /// As the file gives it; empty for an unnamed node (and for the root a reader adds).
    std::string file_name;
    /// Index in file_skeleton::nodes, always smaller than this node's; npos for the root.
    std::size_t parent = npos;
    /// The rest (bind) local transform from the file.
    transform rest;
    /// The node's index in the file (glTF: its index in "nodes"; BVH: joints and End Sites
    /// in file order; assimp: depth-first order); npos for a root a reader adds.
    std::size_t file_index = npos;
};

/// A node that carries a mesh with bones or morph targets.
struct skeleton_model {
    std::size_t node = npos;               // index in file_skeleton::nodes
    std::vector<std::size_t> bones;        // indices in file_skeleton::nodes, in the skin's order
    std::vector<float> morph_weights;      // initial weights; size = morph count
    std::vector<glm::mat4> inverse_binds;  // empty, or one per bone (docs/io.md, "Skinning")
};

struct file_skeleton {
    /// Parents before children, children in file order; nodes[0] is the root when not empty.
    std::vector<skeleton_node> nodes;
    /// In node order.
    std::vector<skeleton_model> models;

    /// Index of the node called `name` (the unique name), or npos. Linear: for set-up code.
    std::size_t find(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < nodes.size(); ++i)
            if (nodes[i].name == name) return i;
        return npos;
    }

    /// Calls set_local(i, nodes[i].rest) for every node: puts a scene built from this
    /// skeleton back into the file's rest pose (a foreign graph's adapter, say).
    template <class SetLocal>
    void apply_rest_pose(SetLocal&& set_local) const {
        for (std::size_t i = 0; i < nodes.size(); ++i) set_local(i, nodes[i].rest);
    }
};

}  // namespace anim::io
// ---- end anim/io/skeleton.hpp ----

#include <cassert>
#include <string>
#include <unordered_map>
#include <vector>

namespace anim::io::detail {

/// Deepest nesting of nodes any reader accepts, counted from a root of the file (level 1).
/// Real skeletons are a few dozen levels deep; the bound keeps a hostile file from building a
/// scene whose depth recursive code (an engine's, a user's) and per-node paths (O(depth)
/// each) would pay for (docs/io.md, "Limits").
inline constexpr std::size_t max_node_depth = 1000;

struct planned_node {
    std::string name;
    transform local;
    std::size_t parent = npos;         // index in scene_plan::nodes; npos for the root
    std::vector<std::size_t> bones;    // node indices; bones of the animated model on this node
    std::vector<float> morph_weights;  // initial weights; size = morph count
    bool has_model = false;
    std::size_t number = npos;  // what an unnamed node is numbered by (its index in the file), else npos
    // Empty, or one per bone, checked finite (docs/io.md, "Skinning").
    std::vector<glm::mat4> inverse_binds;
    std::size_t file_index = npos;  // the node's index in the file (docs/io.md); npos for an added root
};

struct scene_plan {
    std::vector<planned_node> nodes;  // parents before children, children in file order

    /// `number`: what an unnamed node is numbered by; `file_index`: npos means the plan index.
    std::size_t add(std::string name, const transform& local, std::size_t parent, std::size_t number = npos,
                    std::size_t file_index = npos) {
        const std::size_t index = nodes.size();
        nodes.push_back(
            {std::move(name), local, parent, {}, {}, false, number, {}, file_index == npos ? index : file_index});
        return nodes.size() - 1;
    }

    /// Names unique within the file: an unnamed node is "node<n>" (n = `number`, else the
    /// node's index in the plan), a repeated name gets "~<i>" appended on the later node (i =
    /// its index in the plan). A generated name never takes a name the file gives any node (or
    /// one generated before): then "~2", "~3", ... is appended until it is free. Tracks bind
    /// by name, so two nodes of one name could not be animated separately otherwise
    /// (docs/io.md). Linear in the total length of the names.
    void make_names_unique() {
        // Sets of names, as maps (<unordered_set> is not worth its parse).
        std::unordered_map<std::string, bool> given;
        for (const auto& n : nodes)
            if (!n.name.empty()) given.emplace(n.name, true);
        std::unordered_map<std::string, bool> used;
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            auto& n = nodes[i];
            // Generated names avoid every given one, so a given name is free until its first node.
            if (!n.name.empty() && used.emplace(n.name, true).second) continue;
            // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "literal" + string here.
            std::string base;
            if (n.name.empty())
                base.append("node").append(std::to_string(n.number != npos ? n.number : i));
            else
                base.append(n.name).append("~").append(std::to_string(i));
            std::string candidate = base;
            for (std::size_t k = 2; given.count(candidate) != 0 || used.count(candidate) != 0; ++k)
                candidate = std::string(base).append("~").append(std::to_string(k));
            used.emplace(candidate, true);
            n.name = std::move(candidate);
        }
    }

    /// Path of node `i` relative to the root node ("" for the root itself), as variant
    /// track names use it: "Child/Grandchild/".
    std::string path_from_root(std::size_t i) const {
        std::string path;
        while (i != npos && nodes[i].parent != npos) {
            path = nodes[i].name + "/" + path;
            i = nodes[i].parent;
        }
        return path;
    }

    /// The public description (docs/io.md, "Scene-free reads"); the plan is left empty.
    /// `file_name`: the names as the file gave them, captured before make_names_unique.
    file_skeleton to_skeleton(const std::vector<std::string>& file_names) {
        file_skeleton out;
        out.nodes.reserve(nodes.size());
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            auto& n = nodes[i];
            out.nodes.push_back({std::move(n.name), i < file_names.size() ? file_names[i] : std::string(), n.parent,
                                 n.local, n.file_index});
        }
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            auto& n = nodes[i];
            if (!n.has_model) continue;
            out.models.push_back({i, std::move(n.bones), std::move(n.morph_weights), std::move(n.inverse_binds)});
        }
        nodes.clear();
        return out;
    }

    /// The names as they stand (before make_names_unique: as the file gives them).
    std::vector<std::string> names() const {
        std::vector<std::string> out;
        out.reserve(nodes.size());
        for (const auto& n : nodes) out.push_back(n.name);
        return out;
    }
};

}  // namespace anim::io::detail
// ---- end anim/io/detail/scene_plan.hpp ----
// ---- begin anim/io/import.hpp ----
// What every reader and scene importer in anim/io takes and gives back (docs/io.md).


#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace anim::io {

struct import_options {
    bool import_animations = true;
    /// Create the file's node tree under `parent` (with bones and morph counts). Without
    /// it only animations are read and import_result::root stays null. Reads (read_*)
    /// always describe the tree.
    bool import_hierarchy = true;
};

/// A scene-free read: clips, the node tree as data, and what was tolerated.
template <class ValueTypes = default_value_types>
struct basic_read_result {
    /// In file order; names from the file (unnamed ones get "animation<i>").
    std::vector<std::shared_ptr<basic_animation<ValueTypes>>> animations;
    file_skeleton skeleton;
    /// What the reader tolerated and changed, one sentence each, naming the file.
    std::vector<std::string> warnings;
};
using read_result = basic_read_result<>;

template <class ValueTypes = default_value_types>
struct basic_import_result {
    using node_type = basic_scene_node<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;

    /// The node created for the file's root, a child of `parent`. Place the controller here:
    /// transform tracks carry the file's node names, variant tracks (morph weights) carry
    /// paths relative to this node.
    node_type* root = nullptr;
    /// In file order; names from the file (unnamed ones get "animation<i>").
    std::vector<std::shared_ptr<basic_animation<ValueTypes>>> animations;
    /// One per mesh-carrying node that has bones or morph targets, in node order
    /// (parallel to skeleton.models).
    std::vector<animated_model_type*> models;
    /// The created node of each skeleton node (parallel to skeleton.nodes).
    std::vector<node_type*> nodes;
    /// The created node of each file node index; null where the file's node is not in the
    /// scene (a glTF node outside the imported scene).
    std::vector<node_type*> file_nodes;
    file_skeleton skeleton;
    std::vector<std::string> warnings;

    /// The node created for the file's node `file_index`, or null.
    node_type* node_of_file_index(std::size_t file_index) const noexcept {
        return file_index < file_nodes.size() ? file_nodes[file_index] : nullptr;
    }

    /// Puts every created node back at the file's rest transform and every model's morph
    /// weights at the file's initial weights. Nodes the caller removed since must not be
    /// asked for (the pointers are not tracked).
    void restore_rest_pose() const {
        for (std::size_t i = 0; i < nodes.size(); ++i)
            if (nodes[i]) nodes[i]->set_local_transform(skeleton.nodes[i].rest);
        for (std::size_t m = 0; m < models.size(); ++m) {
            auto& weights = models[m]->morph_weights();
            const auto& initial = skeleton.models[m].morph_weights;
            for (std::size_t k = 0; k < weights.size() && k < initial.size(); ++k) weights[k] = initial[k];
        }
    }
};
using import_result = basic_import_result<>;

namespace detail {

/// Creates the skeleton's nodes under `parent` (with its models). Cannot fail: the read
/// checked everything before.
template <class ValueTypes>
void instantiate_skeleton(basic_import_result<ValueTypes>& out, basic_scene_node<ValueTypes>& parent) {
    const file_skeleton& sk = out.skeleton;
    out.nodes.assign(sk.nodes.size(), nullptr);
    std::size_t file_count = 0;
    for (const auto& n : sk.nodes)
        if (n.file_index != npos) file_count = std::max(file_count, n.file_index + 1);
    out.file_nodes.assign(file_count, nullptr);
    for (std::size_t i = 0; i < sk.nodes.size(); ++i) {
        auto& under = sk.nodes[i].parent == npos ? parent : *out.nodes[sk.nodes[i].parent];
        out.nodes[i] = &under.create_child(sk.nodes[i].name);
        out.nodes[i]->set_local_transform(sk.nodes[i].rest);
        if (sk.nodes[i].file_index != npos) out.file_nodes[sk.nodes[i].file_index] = out.nodes[i];
    }
    for (const auto& model : sk.models) {
        auto& m = out.nodes[model.node]->add_animated_model();
        std::vector<basic_scene_node<ValueTypes>*> bones;
        bones.reserve(model.bones.size());
        for (std::size_t b : model.bones) bones.push_back(out.nodes[b]);
        m.set_bones(std::move(bones));
        m.set_morph_count(model.morph_weights.size());
        m.morph_weights() = model.morph_weights;
        // Checked finite and one per bone by the reader: cannot fail here.
        if (!model.inverse_binds.empty()) (void)m.set_inverse_bind_matrices(model.inverse_binds);
        out.models.push_back(&m);
    }
    out.root = out.nodes.empty() ? nullptr : out.nodes[0];
}

/// The scene import every reader shares: `parent` must be a node of `scene`; on an error
/// nothing is created.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_into(result<basic_read_result<ValueTypes>> read,
                                                    basic_scene_node<ValueTypes>& parent,
                                                    const import_options& options) {
    if (!read) return read.error();
    basic_import_result<ValueTypes> out;
    out.animations = std::move(read->animations);
    out.skeleton = std::move(read->skeleton);
    out.warnings = std::move(read->warnings);
    if (options.import_hierarchy) instantiate_skeleton(out, parent);
    return out;
}

template <class ValueTypes>
status check_parent(const basic_scene<ValueTypes>& scene, const basic_scene_node<ValueTypes>& parent,
                    const std::string& source) {
    if (scene.node_id(&parent) == 0)
        return {errc::invalid_argument,
                source + ": the parent node '" + parent.name() + "' is not a node of the scene passed to the import"};
    return {};
}

}  // namespace detail

}  // namespace anim::io
// ---- end anim/io/import.hpp ----

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace anim::io {

namespace detail {

/// Cursor over the text that counts lines; errors read "<source>: line <n>: <what>".
class bvh_cursor {
public:
    bvh_cursor(std::string_view text, std::string_view source) noexcept
        : p_(text.data()), end_(text.data() + text.size()), source_(source) {}

    std::size_t line() const noexcept { return line_; }
    std::size_t remaining() const noexcept { return static_cast<std::size_t>(end_ - p_); }
    bool at_end() noexcept {
        skip_space();
        return p_ == end_;
    }

    status fail(std::string_view what) const { return fail_at(line_, what); }
    status fail_at(std::size_t line, std::string_view what) const {
        return {errc::parse_error, std::string(source_) + ": line " + std::to_string(line) + ": " + std::string(what)};
    }

    /// The next whitespace-separated word, or "" at the end of the text.
    std::string_view word() noexcept {
        skip_space();
        const char* start = p_;
        while (p_ != end_ && !is_space(*p_)) ++p_;
        return {start, static_cast<std::size_t>(p_ - start)};
    }

    /// The rest of the current line without surrounding blanks (joint names may hold spaces).
    std::string_view rest_of_line() noexcept {
        skip_blanks();
        const char* start = p_;
        while (p_ != end_ && *p_ != '\n') ++p_;
        const char* stop = p_;
        while (stop != start && is_space(stop[-1])) --stop;
        return {start, static_cast<std::size_t>(stop - start)};
    }

    /// Reads a finite number that ends at whitespace; on failure `why` says what was found.
    template <class T>
    bool number(T& out, std::string& why, bool same_line = false) {
        if (same_line)
            skip_blanks();
        else
            skip_space();
        if (p_ == end_ || *p_ == '\n') {
            why = "a number is missing";
            return false;
        }
        const char* start = p_;
        if (*p_ == '+') ++p_;  // from_chars does not take a leading '+'
        const auto [stop, ec] = std::from_chars(p_, end_, out);
        if (ec != std::errc{} || (stop != end_ && !is_space(*stop)) || !number_is_finite(out)) {
            p_ = start;
            // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "literal" + string here.
            why.assign(1, '\'').append(token_at(start));
            why.append(std::is_floating_point_v<T> ? "' is not a finite number"
                                                   : "' is not a count (a whole number >= 0)");
            return false;
        }
        p_ = stop;
        return true;
    }

    /// Skips blanks; true when the line ends here (the newline is consumed).
    bool end_of_line() noexcept {
        skip_blanks();
        if (p_ == end_) return true;
        if (*p_ != '\n') return false;
        ++p_;
        ++line_;
        return true;
    }

    /// At the start of something that looks like a number (after skipping whitespace).
    bool at_number() noexcept {
        skip_space();
        return p_ != end_ && ((*p_ >= '0' && *p_ <= '9') || *p_ == '-' || *p_ == '+' || *p_ == '.');
    }

    std::string_view token_here() noexcept {
        skip_blanks();
        return token_at(p_);
    }

private:
    static bool is_space(char c) noexcept {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
    }
    template <class T>
    static bool number_is_finite(T v) noexcept {
        if constexpr (std::is_floating_point_v<T>)
            return std::isfinite(v);
        else
            return true;
    }
    std::string_view token_at(const char* start) const noexcept {
        const char* stop = start;
        while (stop != end_ && !is_space(*stop) && stop - start < 40) ++stop;
        return {start, static_cast<std::size_t>(stop - start)};
    }
    void skip_space() noexcept {
        for (; p_ != end_ && is_space(*p_); ++p_)
            if (*p_ == '\n') ++line_;
    }
    void skip_blanks() noexcept {
        while (p_ != end_ && *p_ != '\n' && is_space(*p_)) ++p_;
    }

    const char* p_;
    const char* end_;
    std::string_view source_;
    std::size_t line_ = 1;
};

/// Deepest nesting of joints and End Sites accepted: the bound of every reader (docs/io.md).
inline constexpr std::size_t bvh_max_depth = max_node_depth;

/// One joint's channels in file order: 0..2 position x/y/z, 3..5 rotation about x/y/z.
struct bvh_joint {
    std::size_t node = 0;   // index in the scene plan
    std::size_t track = 0;  // index in imported_animation::transforms
    std::array<std::uint8_t, 6> kinds{};
    std::uint8_t count = 0;
    bool has_position = false;
    bool has_rotation = false;
};

inline int bvh_channel_kind(std::string_view name) noexcept {
    constexpr std::string_view names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
    for (int i = 0; i < 6; ++i)
        if (name == names[i]) return i;
    return -1;
}

struct bvh_file {
    scene_plan plan;
    std::vector<bvh_joint> joints;  // depth-first, file order
    imported_animation motion;
};

ANIM_COMPILED_INLINE status parse_bvh_hierarchy(bvh_cursor& in, bvh_file& out);

ANIM_COMPILED_INLINE status parse_bvh_motion(bvh_cursor& in, bvh_file& out, bool keep);

}  // namespace detail

/// Reads BVH text held in memory, no scene involved: the animation "Motion" (tracks carry
/// the joints' unique names) and the joint tree (docs/io.md, "Scene-free reads"). `source`
/// (usually the path) starts every error message.
template <class ValueTypes = default_value_types>
result<basic_read_result<ValueTypes>> read_bvh_text(std::string_view text, const std::string& source,
                                                    const import_options& options = {}) {
    detail::bvh_cursor in(text, source);
    detail::bvh_file file;
    if (auto s = detail::parse_bvh_hierarchy(in, file); !s) return s;
    const std::vector<std::string> file_names = file.plan.names();
    // Joint names are unique for binding; tracks are named after the unique names.
    file.plan.make_names_unique();
    if (auto s = detail::parse_bvh_motion(in, file, options.import_animations); !s) return s;

    basic_read_result<ValueTypes> out;
    if (options.import_animations) {
        auto built = detail::build_animation<ValueTypes>(file.motion, source, out.warnings);
        if (!built) return built.error();
        out.animations.push_back(std::move(*built));
    }
    out.skeleton = file.plan.to_skeleton(file_names);
    return out;
}

/// Reads the whole file at `path`, then read_bvh_text.
template <class ValueTypes = default_value_types>
result<basic_read_result<ValueTypes>> read_bvh(const std::string& path, const import_options& options = {}) {
    const auto text = detail::read_file_bytes(path);
    if (!text) return text.error();
    return read_bvh_text<ValueTypes>(*text, path, options);
}

/// read_bvh_text, then the joint tree created under `parent`, which must be a node of
/// `scene`. On error nothing is created.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_bvh_text(std::string_view text, const std::string& source,
                                                        basic_scene<ValueTypes>& scene,
                                                        basic_scene_node<ValueTypes>& parent,
                                                        const import_options& options = {}) {
    if (auto s = detail::check_parent(scene, parent, source); !s) return s;
    return detail::import_into(read_bvh_text<ValueTypes>(text, source, options), parent, options);
}

/// import_bvh_text under the scene's root.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_bvh_text(std::string_view text, const std::string& source,
                                                        basic_scene<ValueTypes>& scene,
                                                        const import_options& options = {}) {
    return import_bvh_text(text, source, scene, scene.root(), options);
}

/// Reads the whole file at `path`, then import_bvh_text.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_bvh(const std::string& path, basic_scene<ValueTypes>& scene,
                                                   basic_scene_node<ValueTypes>& parent,
                                                   const import_options& options = {}) {
    if (auto s = detail::check_parent(scene, parent, path); !s) return s;
    return detail::import_into(read_bvh<ValueTypes>(path, options), parent, options);
}

/// import_bvh under the scene's root.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_bvh(const std::string& path, basic_scene<ValueTypes>& scene,
                                                   const import_options& options = {}) {
    return import_bvh(path, scene, scene.root(), options);
}

}  // namespace anim::io

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

ANIM_COMPILED_INLINE status parse_bvh_hierarchy(bvh_cursor& in, bvh_file& out) {
    if (in.word() != "HIERARCHY") return in.fail("the file does not start with HIERARCHY (not a BVH file)");
    if (const auto root = in.word(); root != "ROOT")
        return in.fail("expected ROOT after HIERARCHY, found '" + std::string(root) + "'");

    struct open_node {
        std::size_t node;
        std::size_t joint;  // npos for an End Site
        std::size_t line;
        bool has_offset;
    };
    std::vector<open_node> open;
    // Opens a joint or End Site: its name has been read; the brace may end the name's line.
    const auto open_joint = [&](std::string_view name, bool end_site, bool brace_read) -> status {
        const std::size_t line = in.line();
        // A bound on the nesting, as in every reader (scene_plan.hpp, max_node_depth).
        if (open.size() >= bvh_max_depth)
            return in.fail("joints nested deeper than " + std::to_string(bvh_max_depth) + " levels");
        if (!brace_read) {
            if (const auto brace = in.word(); brace != "{")
                return in.fail("expected '{' after " + std::string(end_site ? "End Site" : name) + ", found '" +
                               std::string(brace) + "'");
        }
        const std::size_t parent = open.empty() ? npos : open.back().node;
        std::string node_name = end_site ? "EndSite_" + out.plan.nodes[parent].name : std::string(name);
        const std::size_t node = out.plan.add(std::move(node_name), transform{}, parent);
        std::size_t joint = npos;
        if (!end_site) {
            joint = out.joints.size();
            out.joints.push_back({});
            out.joints.back().node = node;
        }
        open.push_back({node, joint, line, false});
        return {};
    };
    const auto read_name = [&](std::string_view keyword, std::string_view& name, bool& brace) -> status {
        name = in.rest_of_line();
        brace = false;
        if (!name.empty() && name.back() == '{') {
            brace = true;
            name.remove_suffix(1);
            while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.remove_suffix(1);
        }
        if (name.empty()) return in.fail(std::string(keyword) + " without a name");
        return {};
    };

    std::string_view name;
    bool brace = false;
    if (auto s = read_name("ROOT", name, brace); !s) return s;
    if (auto s = open_joint(name, false, brace); !s) return s;
    std::string why;
    while (!open.empty()) {
        open_node& top = open.back();
        const std::string what = top.joint == npos
                                     ? "End Site of '" + out.plan.nodes[out.plan.nodes[top.node].parent].name + "'"
                                     : "joint '" + out.plan.nodes[top.node].name + "'";
        const std::string_view keyword = in.word();
        if (keyword == "OFFSET") {
            if (top.has_offset) return in.fail(what + " has a second OFFSET");
            glm::vec3& offset = out.plan.nodes[top.node].local.position;
            for (int axis = 0; axis < 3; ++axis)
                if (!in.number(offset[axis], why, true))
                    return in.fail("OFFSET of " + what + ": " + why + " (3 expected)");
            if (!in.end_of_line()) return in.fail("OFFSET of " + what + " has more than 3 numbers");
            top.has_offset = true;
        } else if (keyword == "CHANNELS") {
            if (top.joint == npos) return in.fail("an End Site has no CHANNELS");
            bvh_joint& j = out.joints[top.joint];
            if (j.count != 0) return in.fail(what + " has a second CHANNELS line");
            unsigned count = 0;
            if (!in.number(count, why, true)) return in.fail("CHANNELS of " + what + ": " + why);
            if (count > 6)
                return in.fail("CHANNELS of " + what + " says " + std::to_string(count) +
                               "; at most 6 exist (X/Y/Z position and rotation)");
            for (unsigned c = 0; c < count; ++c) {
                const std::string_view channel_name = in.token_here();
                if (channel_name.empty())
                    return in.fail("CHANNELS of " + what + " says " + std::to_string(count) + " but lists " +
                                   std::to_string(c));
                const int kind = bvh_channel_kind(channel_name);
                if (kind < 0)
                    return in.fail("CHANNELS of " + what + " says " + std::to_string(count) + " but channel #" +
                                   std::to_string(c) + " is '" + std::string(channel_name) +
                                   "' (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)");
                (void)in.word();
                for (unsigned k = 0; k < c; ++k)
                    if (j.kinds[k] == kind)
                        return in.fail(what + " lists channel " + std::string(channel_name) + " twice");
                j.kinds[c] = static_cast<std::uint8_t>(kind);
                (kind < 3 ? j.has_position : j.has_rotation) = true;
            }
            j.count = static_cast<std::uint8_t>(count);
            if (!in.end_of_line())
                return in.fail("CHANNELS of " + what + " says " + std::to_string(count) + " but lists more ('" +
                               std::string(in.token_here()) + "')");
        } else if (keyword == "JOINT") {
            if (top.joint == npos) return in.fail("an End Site cannot have joints");
            if (auto s = read_name("JOINT", name, brace); !s) return s;
            if (auto s = open_joint(name, false, brace); !s) return s;
        } else if (keyword == "End") {
            if (top.joint == npos) return in.fail("an End Site cannot have an End Site");
            if (const auto site = in.word(); site != "Site" && site != "Site{")
                return in.fail("expected 'End Site', found 'End " + std::string(site) + "'");
            else if (auto s = open_joint({}, true, site == "Site{"); !s)
                return s;
        } else if (keyword == "}") {
            open.pop_back();
        } else if (keyword.empty()) {
            return in.fail_at(top.line, "the file ends inside " + what + " (a '}' is missing)");
        } else {
            return in.fail("unexpected '" + std::string(keyword) + "' in " + what +
                           " (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
        }
    }
    return {};
}

ANIM_COMPILED_INLINE status parse_bvh_motion(bvh_cursor& in, bvh_file& out, bool keep) {
    const std::string_view motion = in.word();
    if (motion.empty()) return in.fail("the MOTION section is missing (the file ends after the hierarchy)");
    if (motion == "ROOT") return in.fail("a second ROOT: only one hierarchy per file is supported");
    if (motion != "MOTION") return in.fail("expected MOTION after the hierarchy, found '" + std::string(motion) + "'");
    std::string why;
    if (in.word() != "Frames:") return in.fail("expected 'Frames: <count>' after MOTION");
    std::uint64_t frames = 0;
    if (!in.number(frames, why, true)) return in.fail("Frames: " + why);
    // Key indices are 32-bit in anim's tracks.
    if (frames > 0xFFFFFFFEull) return in.fail("Frames: " + std::to_string(frames) + " is more than a track can hold");
    if (in.word() != "Frame" || in.word() != "Time:") return in.fail("expected 'Frame Time: <seconds>' after Frames");
    double frame_time = 0.0;
    if (!in.number(frame_time, why, true)) return in.fail("Frame Time: " + why);
    if (!(frame_time > 0.0)) return in.fail("Frame Time must be positive");
    if (!in.end_of_line()) return in.fail("unexpected '" + std::string(in.token_here()) + "' after Frame Time");

    std::size_t per_frame = 0;
    for (const auto& j : out.joints) per_frame += j.count;
    out.motion.name = "Motion";  // BVH has no clip name; assimp uses this one too
    out.motion.length = static_cast<float>(static_cast<double>(frames == 0 ? 0 : frames - 1) * frame_time);

    // One track per joint with channels, named after its (unique) node.
    auto& tracks = out.motion.transforms;
    for (auto& j : out.joints) {
        if (j.count == 0) continue;
        j.track = tracks.size();
        tracks.emplace_back();
        tracks.back().name = out.plan.nodes[j.node].name;
    }
    // Reserve no more than the rest of the text can hold (each value takes two bytes at
    // least), so a huge Frames count in a short file allocates nothing big.
    if (keep && per_frame > 0) {
        const std::size_t reserve =
            static_cast<std::size_t>(std::min<std::uint64_t>(frames, in.remaining() / (2 * per_frame) + 1));
        for (const auto& j : out.joints) {
            if (j.count == 0) continue;
            auto& t = tracks[j.track];
            if (j.has_position) t.position.times.reserve(reserve), t.position.values.reserve(reserve);
            if (j.has_rotation) t.rotation.times.reserve(reserve), t.rotation.values.reserve(reserve);
        }
    }

    constexpr float half_degree = 3.14159265358979323846f / 360.0f;
    const glm::vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    // One line of values; `store` false checks the line without keeping it.
    const auto read_frame = [&](std::uint64_t f, bool store) -> status {
        const std::size_t frame_line = in.line();
        const float time = static_cast<float>(static_cast<double>(f) * frame_time);
        std::size_t read = 0;
        for (const auto& j : out.joints) {
            if (j.count == 0) continue;
            float v[6];
            for (std::uint8_t c = 0; c < j.count; ++c, ++read)
                if (!in.number(v[c], why, true)) {
                    if (why == "a number is missing")
                        return in.fail_at(frame_line, "frame #" + std::to_string(f) + " has " + std::to_string(read) +
                                                          " values, expected " + std::to_string(per_frame));
                    return in.fail_at(frame_line, "frame #" + std::to_string(f) + " value #" + std::to_string(read) +
                                                      " (" + out.plan.nodes[j.node].name + "): " + why);
                }
            if (!store) continue;
            auto& t = tracks[j.track];
            if (j.has_position) {
                // Position channels replace the OFFSET's components; the others keep it.
                glm::vec3 p = out.plan.nodes[j.node].local.position;
                for (std::uint8_t c = 0; c < j.count; ++c)
                    if (j.kinds[c] < 3) p[j.kinds[c]] = v[c];
                t.position.times.push_back(time);
                t.position.values.push_back(p);
            }
            if (j.has_rotation) {
                // Rotations compose in the order the channels are listed: R = R1 * R2 * R3.
                glm::quat q(1.0f, 0.0f, 0.0f, 0.0f);
                for (std::uint8_t c = 0; c < j.count; ++c) {
                    if (j.kinds[c] < 3) continue;
                    const float half = v[c] * half_degree;
                    q = q * glm::quat(std::cos(half), std::sin(half) * axes[j.kinds[c] - 3]);
                }
                t.rotation.times.push_back(time);
                t.rotation.values.push_back(q);
            }
        }
        if (!in.end_of_line())
            return in.fail_at(frame_line, "frame #" + std::to_string(f) + " has more than the " +
                                              std::to_string(per_frame) + " values the channels need ('" +
                                              std::string(in.token_here()) + "')");
        return {};
    };
    if (per_frame == 0) {
        // Frames of zero values are empty lines: nothing may follow.
        if (!in.at_end())
            return in.fail("unexpected '" + std::string(in.token_here()) + "': the joints have no channels");
        return {};
    }
    for (std::uint64_t f = 0; f < frames; ++f) {
        if (in.at_end())
            return in.fail("frame #" + std::to_string(f) + " is missing: Frames says " + std::to_string(frames) +
                           " but the file ends after " + std::to_string(f));
        if (auto s = read_frame(f, keep); !s) return s;
    }
    // Real files sometimes hold more frame lines than Frames announces (assimp-testmodels'
    // Boxing_Toes.bvh: one more). Frames decides; the extra lines must still be whole frames.
    for (std::uint64_t f = frames; !in.at_end(); ++f) {
        if (!in.at_number())
            return in.fail("unexpected '" + std::string(in.token_here()) + "' after the " + std::to_string(frames) +
                           " frames (a BVH file holds one hierarchy and its motion)");
        if (auto s = read_frame(f, false); !s) return s;
    }
    return {};
}

}  // namespace anim::io::detail
#endif

#ifdef ANIM_DEFAULT_INSTANTIATION
namespace anim::io {
ANIM_DEFAULT_INSTANTIATION result<read_result> read_bvh_text<default_value_types>(std::string_view, const std::string&,
                                                                                  const import_options&);
ANIM_DEFAULT_INSTANTIATION result<read_result> read_bvh<default_value_types>(const std::string&, const import_options&);
}  // namespace anim::io
#endif
// ---- end anim/io/bvh.hpp ----
// ---- begin anim/io/compact.hpp ----
// The versioned binary form of compact clips (docs/compact_clips.md, "Binary form"): every
// size is checked against the input before anything is allocated, every index and value is
// checked before the clip is built, and writing what was read gives the same bytes.


#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim::io {

inline constexpr std::string_view compact_magic = "ANIMCOMP";
/// Version 2 stores frame groups (docs/compact_clips.md, "Binary form"); version 1, written
/// before them, is refused with a message saying so.
inline constexpr std::uint32_t compact_version = 2;

namespace detail {

ANIM_COMPILED_INLINE void write_compact_channel(byte_writer& out, const compact_channel& c);
ANIM_COMPILED_INLINE void write_compact_range(byte_writer& out, const compact_channel& c);
ANIM_COMPILED_INLINE void write_words(byte_writer& out, const std::vector<std::uint16_t>& words);

ANIM_COMPILED_INLINE void read_compact_channel(byte_reader& in, compact_channel& c);
ANIM_COMPILED_INLINE void read_compact_range(byte_reader& in, compact_channel& c);
/// `n` words; the caller has checked that they fit in the input.
ANIM_COMPILED_INLINE void read_words(byte_reader& in, std::vector<std::uint16_t>& words, std::size_t n);

}  // namespace detail

/// The binary form of `clip`; its size is clip.bytes().
ANIM_COMPILED_INLINE result<std::string> write_compact_binary(const compact_animation& clip);

/// Reads what write_compact_binary wrote. An error names the byte offset and what was wrong.
ANIM_COMPILED_INLINE result<compact_animation> read_compact_binary(std::string_view input);

}  // namespace anim::io

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

ANIM_COMPILED_INLINE void write_compact_channel(byte_writer& out, const compact_channel& c) {
    out.u32(c.group);
    out.u32(c.first);
    out.u8(c.step ? 1 : 0);
}

ANIM_COMPILED_INLINE void write_compact_range(byte_writer& out, const compact_channel& c) {
    for (int i = 0; i < 3; ++i) out.f32(c.min[i]);
    for (int i = 0; i < 3; ++i) out.f32(c.extent[i]);
}

ANIM_COMPILED_INLINE void write_words(byte_writer& out, const std::vector<std::uint16_t>& words) {
    for (std::uint16_t w : words) {
        out.u8(static_cast<std::uint8_t>(w & 0xffu));
        out.u8(static_cast<std::uint8_t>(w >> 8));
    }
}

ANIM_COMPILED_INLINE void read_compact_channel(byte_reader& in, compact_channel& c) {
    c.group = in.u32("frame group");
    c.first = in.u32("first key");
    const std::uint8_t step = in.u8("step flag");
    if (!in.failed() && step > 1) in.fail("step flag is " + std::to_string(step) + ", not 0 or 1");
    c.step = step == 1;
}

ANIM_COMPILED_INLINE void read_compact_range(byte_reader& in, compact_channel& c) {
    for (int i = 0; i < 3; ++i) c.min[i] = in.finite_f32("range minimum");
    for (int i = 0; i < 3; ++i) c.extent[i] = in.finite_f32("range extent");
}

ANIM_COMPILED_INLINE void read_words(byte_reader& in, std::vector<std::uint16_t>& words, std::size_t n) {
    words.resize(n);
    for (std::uint16_t& w : words) {
        const std::uint8_t lo = in.u8("key word");
        const std::uint8_t hi = in.u8("key word");
        w = static_cast<std::uint16_t>(lo | (hi << 8));
    }
}

}  // namespace anim::io::detail
#endif

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io {

ANIM_COMPILED_INLINE result<std::string> write_compact_binary(const compact_animation& clip) {
    const compact_parts& p = clip.parts();
    detail::byte_writer out;
    out.raw(compact_magic);
    out.u32(compact_version);
    out.f32(p.length);
    out.f32(p.frame_rate);
    out.f32(p.error_bound);
    out.f32(p.quantisation_error);
    out.u32(static_cast<std::uint32_t>(p.name.size()));
    out.raw(p.name);
    out.u32(static_cast<std::uint32_t>(p.tracks.size()));
    out.u32(static_cast<std::uint32_t>(p.groups.size()));
    out.u32(static_cast<std::uint32_t>(p.frames.size()));
    out.u32(static_cast<std::uint32_t>(p.positions.size() / 3));
    out.u32(static_cast<std::uint32_t>(p.rotations.size() / 3));
    out.u32(static_cast<std::uint32_t>(p.scales.size() / 3));
    for (const compact_group& g : p.groups) {
        out.u32(g.first);
        out.u32(g.count);
    }
    for (const compact_track& t : p.tracks) {
        out.u32(static_cast<std::uint32_t>(t.name.size()));
        out.raw(t.name);
        detail::write_compact_channel(out, t.position);
        detail::write_compact_channel(out, t.rotation);
        detail::write_compact_channel(out, t.scale);
        detail::write_compact_range(out, t.position);
        detail::write_compact_range(out, t.scale);
    }
    detail::write_words(out, p.frames);
    detail::write_words(out, p.positions);
    detail::write_words(out, p.rotations);
    detail::write_words(out, p.scales);
    const auto& bytes = out.bytes();
    return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

ANIM_COMPILED_INLINE result<compact_animation> read_compact_binary(std::string_view input) {
    detail::byte_reader in(std::as_bytes(std::span<const char>(input.data(), input.size())), "compact clip");
    char magic[8] = {};
    if (!in.read_bytes(magic, sizeof magic, "magic") || std::string_view(magic, sizeof magic) != compact_magic) {
        in.fail("does not start with \"ANIMCOMP\"");
        return in.error();
    }
    const std::uint32_t version = in.u32("version");
    if (!in.failed() && version == 1)
        in.fail("version 1 (before frame groups) is no longer read: build the clip again from its source");
    else if (!in.failed() && version != compact_version)
        in.fail("version " + std::to_string(version) + " is not 2 (the only version this reader knows)");
    compact_parts p;
    const auto at_least = [&in](float v, float lo, bool strict, std::string_view what) {
        if (!in.failed() && !(strict ? v > lo : v >= lo))
            in.fail(std::string(what).append(strict ? " is not positive" : " is negative"));
        return v;
    };
    p.length = at_least(in.finite_f32("length"), 0.0f, false, "length");
    p.frame_rate = at_least(in.finite_f32("frame rate"), 0.0f, true, "frame rate");
    if (!in.failed() && !(p.length * p.frame_rate <= 65535.0f))
        in.fail("length of " + std::to_string(p.length * p.frame_rate) + " frames exceeds frame index 65535");
    p.error_bound = at_least(in.finite_f32("error bound"), 0.0f, false, "error bound");
    p.quantisation_error = at_least(in.finite_f32("quantisation error"), 0.0f, false, "quantisation error");
    const auto text = [&in](std::string& s, std::string_view what) {
        const std::uint32_t n = in.count(what, 1);
        if (in.failed()) return;
        s.resize(n);
        in.read_bytes(s.data(), n, what);
    };
    text(p.name, "name length");
    const std::uint32_t tracks = in.count("track count", compact_animation::track_bytes);
    const std::uint32_t groups = in.count("frame group count", compact_animation::group_bytes);
    const std::uint64_t frames = in.u32("frame count");
    std::uint64_t keys[3] = {};
    for (std::uint64_t& k : keys) k = in.u32("key count");
    if (in.failed()) return in.error();
    p.groups.resize(groups);
    for (compact_group& g : p.groups) {
        g.first = in.u32("group's first frame");
        g.count = in.u32("group's frame count");
    }
    if (in.failed()) return in.error();
    p.tracks.resize(tracks);
    for (std::uint32_t t = 0; t < tracks && !in.failed(); ++t) {
        compact_track& track = p.tracks[t];
        text(track.name, "track name length");
        detail::read_compact_channel(in, track.position);
        detail::read_compact_channel(in, track.rotation);
        detail::read_compact_channel(in, track.scale);
        detail::read_compact_range(in, track.position);
        detail::read_compact_range(in, track.scale);
        in.add_context("track " + std::to_string(t));
    }
    if (in.failed()) return in.error();
    // Two bytes per frame, six per key: refused before the arrays are allocated when they
    // cannot fit.
    const std::uint64_t needed =
        compact_animation::frame_bytes * frames + compact_animation::value_bytes * (keys[0] + keys[1] + keys[2]);
    if (needed != in.remaining()) {
        in.fail(std::to_string(frames) + " frames and " + std::to_string(keys[0] + keys[1] + keys[2]) + " keys need " +
                    std::to_string(needed) + " bytes, " + std::to_string(in.remaining()) + " follow",
                "bad count: ");
        return in.error();
    }
    detail::read_words(in, p.frames, frames);
    detail::read_words(in, p.positions, 3 * keys[0]);
    detail::read_words(in, p.rotations, 3 * keys[1]);
    detail::read_words(in, p.scales, 3 * keys[2]);
    if (in.failed()) return in.error();
    auto clip = compact_animation::from_parts(std::move(p));
    if (!clip) return status{errc::parse_error, clip.error().message()};
    return clip;
}

}  // namespace anim::io
#endif
// ---- end anim/io/compact.hpp ----
// ---- end anim/anim.hpp ----
