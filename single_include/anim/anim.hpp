// anim 0.1.0 - header-only C++20 animation playback, single-header edition.
//
// GENERATED FILE - DO NOT EDIT. It was produced from include/anim/anim.hpp (32 headers)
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
// ---- begin anim/core/math.hpp ----
// Math types (GLM) plus the few helpers every part of the library shares.

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <ostream>

namespace anim {

/// Linear RGBA colour; a distinct type so that variant tracks can tell it from glm::vec4.
struct colour {
    float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;

    friend constexpr colour operator+(colour x, colour y) noexcept { return {x.r + y.r, x.g + y.g, x.b + y.b, x.a + y.a}; }
    friend constexpr colour operator-(colour x, colour y) noexcept { return {x.r - y.r, x.g - y.g, x.b - y.b, x.a - y.a}; }
    friend constexpr colour operator*(colour x, float s) noexcept { return {x.r * s, x.g * s, x.b * s, x.a * s}; }
    friend constexpr colour operator*(float s, colour x) noexcept { return x * s; }
    friend constexpr bool operator==(colour, colour) noexcept = default;
    friend std::ostream& operator<<(std::ostream& os, colour c) {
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
template <length_t L, class T, qualifier Q>
std::ostream& operator<<(std::ostream& os, const vec<L, T, Q>& v) {
    os << "vec" << L << "(";
    for (length_t i = 0; i < L; ++i) os << (i ? ", " : "") << v[i];
    return os << ")";
}
template <class T, qualifier Q>
std::ostream& operator<<(std::ostream& os, const qua<T, Q>& q) {
    return os << "quat(w=" << q.w << ", " << q.x << ", " << q.y << ", " << q.z << ")";
}
}  // namespace glm
// ---- end anim/core/math.hpp ----
// ---- begin anim/core/status.hpp ----
// Error reporting that works with and without exceptions: every fallible call returns a
// status (or result<T>) carrying a code and a message that says what and where.


#include <string>
#include <utility>

#if ANIM_HAS_EXCEPTIONS
#include <stdexcept>
#endif

namespace anim {

enum class errc : std::uint8_t {
    ok = 0,
    invalid_argument,   ///< a value is outside its allowed domain (negative length, fade, ...)
    non_finite,         ///< NaN or infinity where a finite number is required
    out_of_range,       ///< index past the end
    type_mismatch,      ///< a value of another type than the track/attribute holds
    duplicate_name,     ///< a track of another type already uses the name
    empty_track,        ///< a track without keys
    invalid_state,      ///< the call is not allowed in the current state
    unresolved_binding, ///< a track name that does not resolve in the scene
    parse_error,        ///< malformed text or file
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

class status {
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

/// A value or the status explaining why there is none.
template <class T>
class result {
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
// ---- begin anim/core/type_list.hpp ----
// Compile-time list of value types that variant tracks, node variables and attributes use.

#include <boost/hana/contains.hpp>
#include <boost/hana/index_if.hpp>
#include <boost/hana/length.hpp>
#include <boost/hana/equal.hpp>
#include <boost/hana/type.hpp>
#include <boost/hana/tuple.hpp>
#include <boost/hana/unique.hpp>
#include <boost/hana/sort.hpp>

#include <cstddef>
#include <variant>

namespace anim {

template <class... Ts>
struct type_list {
    static constexpr auto types = boost::hana::tuple_t<Ts...>;
    static constexpr std::size_t size = sizeof...(Ts);

    using variant = std::variant<Ts...>;

    template <class T>
    static constexpr bool contains = (std::is_same_v<T, Ts> || ...);

    /// Position of T in the list; only valid when contains<T>.
    template <class T>
    static constexpr std::size_t index_of =
        boost::hana::index_if(types, boost::hana::equal.to(boost::hana::type_c<T>)).value_or(
            boost::hana::size_c<sizeof...(Ts)>);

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
// not modify it while it plays.

// ---- begin anim/resource/transform_track.hpp ----
// Transform track: keyed position / rotation / scale of one node or bone. Keys are stored as
// structure-of-arrays so sampling touches only the channels it needs.

// ---- begin anim/resource/sampling.hpp ----
// Evaluates one channel of keys at a segment found by find_segment. Shared by transform and
// variant tracks so that every value type interpolates by the same rules.

// ---- begin anim/resource/interpolation.hpp ----
// Interpolation modes and the key-segment search shared by all track kinds.


#include <algorithm>
#include <cstdint>
#include <span>

namespace anim {

enum class interpolation : std::uint8_t {
    step,            ///< value of the key at or before t
    linear,          ///< lerp; shortest-path slerp for rotations
    cubic,           ///< Hermite with explicit tangents, glTF 2.0 convention (tangent * key interval)
    tension_spline,  ///< Hermite with tangents derived from neighbours: tension * (next - prev)
};

inline const char* to_string(interpolation mode) noexcept {
    switch (mode) {
    case interpolation::step: return "step";
    case interpolation::linear: return "linear";
    case interpolation::cubic: return "cubic";
    case interpolation::tension_spline: return "tension_spline";
    }
    return "unknown";
}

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
            if (k + 1 < n && times[k + 1] <= t) ++k;
            else {
                hint.index = static_cast<std::uint32_t>(k);
                return k;
            }
        }
        if (k + 1 < n && times[k + 1] <= t)
            k = static_cast<std::size_t>(std::upper_bound(times.begin() + static_cast<std::ptrdiff_t>(k), times.end(), t) -
                                         times.begin()) - 1;
    } else if (k > 0 && times[k - 1] <= t) {
        --k;
    } else {
        k = static_cast<std::size_t>(std::upper_bound(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(k), t) -
                                     times.begin()) - 1;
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
        return seg;   // otherwise hold the first key: first = second = 0
    }
    if (k == last) {  // at or after the last key
        if (looped && t > times[last]) wrap_segment(t - times[last]);
        else seg.first = seg.second = static_cast<std::uint32_t>(last);
        return seg;
    }
    seg.first = static_cast<std::uint32_t>(k);
    seg.second = static_cast<std::uint32_t>(k + 1);
    seg.duration = times[k + 1] - times[k];
    seg.factor = seg.duration > 0.0f ? (t - times[k]) / seg.duration : 0.0f;
    return seg;
}

}  // namespace anim
// ---- end anim/resource/interpolation.hpp ----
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


#include <cmath>
#include <concepts>
#include <cstdint>
#include <string>

namespace anim {

namespace detail {

template <class T>
concept linear_space = requires(const T& a, const T& b, float s) {
    { a + b } -> std::convertible_to<T>;
    { a - b } -> std::convertible_to<T>;
    { a * s } -> std::convertible_to<T>;
};

template <class T>
constexpr void hermite_weights(float s, T& h00, T& h10, T& h01, T& h11) {
    const T s2 = s * s;
    const T s3 = s2 * s;
    h00 = T(2) * s3 - T(3) * s2 + T(1);
    h10 = s3 - T(2) * s2 + s;
    h01 = T(-2) * s3 + T(3) * s2;
    h11 = s3 - s2;
}

template <class T>
bool finite_value(const T& v) {
    if constexpr (requires { anim::is_finite(v); }) return anim::is_finite(v);
    else return true;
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
        if constexpr (interpolable) return static_cast<T>(a + (b - a) * t);
        else return t < 1.0f ? a : b;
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
        if constexpr (additive) return static_cast<T>(base + (sample - reference) * w);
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

namespace detail {
template <class I>
I round_to(double v) {
    return static_cast<I>(std::llround(v));
}
}  // namespace detail

/// Integers interpolate linearly and round half away from zero; cubic falls back to step.
template <class T>
    requires(std::integral<T> && !std::same_as<T, bool>)
struct value_traits<T> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = false;
    static constexpr bool additive = true;
    static constexpr const char* name = sizeof(T) == 8 ? "int64" : "int";

    static T lerp(T a, T b, float t) {
        return detail::round_to<T>(static_cast<double>(a) + (static_cast<double>(b) - static_cast<double>(a)) * t);
    }
    static T hermite(T p0, T, T, T, float) { return p0; }
    static T add_difference(T base, T sample, T reference, float w) {
        return detail::round_to<T>(static_cast<double>(base) +
                                   (static_cast<double>(sample) - static_cast<double>(reference)) * w);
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
        for (glm::length_t i = 0; i < L; ++i) r[i] = value_traits<int>::add_difference(base[i], sample[i], reference[i], w);
        return r;
    }
    static bool finite(const V&) { return true; }
};

/// Rotations: shortest-path slerp, normalised Hermite, additive as
/// slerp(identity, sample * inverse(reference), w) * base.
template <>
struct value_traits<glm::quat> {
    static constexpr bool interpolable = true;
    static constexpr bool cubic = true;
    static constexpr bool additive = true;
    static constexpr const char* name = "quat";

    static glm::quat lerp(const glm::quat& a, const glm::quat& b, float t) { return slerp_shortest(a, b, t); }
    static glm::quat hermite(const glm::quat& p0, const glm::quat& m0, const glm::quat& p1, const glm::quat& m1,
                             float s) {
        float h00, h10, h01, h11;
        detail::hermite_weights(s, h00, h10, h01, h11);
        const glm::quat q = p0 * h00 + m0 * h10 + p1 * h01 + m1 * h11;
        const float len = glm::length(q);
        return len > 0.0f ? q / len : p0;
    }
    static glm::quat add_difference(const glm::quat& base, const glm::quat& sample, const glm::quat& reference,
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
    static const std::string& hermite(const std::string& p0, const std::string&, const std::string&,
                                      const std::string&, float) {
        return p0;
    }
    static const std::string& add_difference(const std::string& base, const std::string&, const std::string&,
                                             float) {
        return base;
    }
    static bool finite(const std::string&) { return true; }
};

namespace detail {
template <class T> inline constexpr const char* glm_name = nullptr;
template <> inline constexpr const char* glm_name<glm::vec2> = "vec2";
template <> inline constexpr const char* glm_name<glm::vec3> = "vec3";
template <> inline constexpr const char* glm_name<glm::vec4> = "vec4";
template <> inline constexpr const char* glm_name<colour> = "colour";
}  // namespace detail

/// Human-readable type name for error messages.
template <class T>
constexpr const char* value_type_name() {
    if constexpr (detail::glm_name<T> != nullptr) return detail::glm_name<T>;
    else return value_traits<T>::name;
}

/// Name of the type at `index` of a type list, for error messages.
template <class... Ts>
const char* value_type_name_at(const type_list<Ts...>*, std::size_t index) noexcept {
    static constexpr const char* names[] = {value_type_name<Ts>()...};
    return index < sizeof...(Ts) ? names[index] : "invalid type";
}

}  // namespace anim
// ---- end anim/resource/value_traits.hpp ----

#include <span>

namespace anim {

/// The mode a track of T really uses: types that cannot interpolate fall back to step, and
/// types without a meaningful cubic (integers) fall back to step for the cubic modes.
template <class T>
constexpr interpolation effective_interpolation(interpolation requested) noexcept {
    using traits = value_traits<T>;
    if (requested == interpolation::step || !traits::interpolable) return interpolation::step;
    if (requested == interpolation::linear) return interpolation::linear;
    return traits::cubic ? requested : interpolation::step;
}

namespace detail {

template <class T>
T align_hemisphere(const T& reference, const T& v) {
    if constexpr (std::is_same_v<T, glm::quat>) return glm::dot(reference, v) < 0.0f ? -v : v;
    else {
        (void)reference;
        return v;
    }
}

/// The tangent `m` of key `v`, for when `v` is moved into the hemisphere of `reference`: a
/// tangent belongs to its key's sign, so it flips with it (q and -q are the same rotation and
/// must give the same curve).
template <class T>
T align_tangent(const T& reference, const T& v, const T& m) {
    if constexpr (std::is_same_v<T, glm::quat>) return glm::dot(reference, v) < 0.0f ? -m : m;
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
    return static_cast<T>((align_hemisphere(values[i], values[next]) - align_hemisphere(values[i], values[prev])) *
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
    case interpolation::cubic:
        if constexpr (traits::cubic) {
            if (in_tangents.empty() || out_tangents.empty()) {
                const T zero = static_cast<T>(a - a);
                return traits::hermite(a, zero, detail::align_hemisphere(a, b), zero, seg.factor);
            }
            // glTF 2.0: tangents are per second, so they are scaled by the key interval.
            return traits::hermite(a, static_cast<T>(out_tangents[seg.first] * seg.duration),
                                   detail::align_hemisphere(a, b),
                                   static_cast<T>(detail::align_tangent(a, b, in_tangents[seg.second]) * seg.duration),
                                   seg.factor);
        }
        break;
    case interpolation::tension_spline:
        if constexpr (traits::cubic) {
            return traits::hermite(a, detail::spline_tangent(values, seg.first, tension, looped),
                                   detail::align_hemisphere(a, b),
                                   detail::align_tangent(a, b, detail::spline_tangent(values, seg.second, tension, looped)),
                                   seg.factor);
        }
        break;
    case interpolation::step: break;
    }
    return a;
}

}  // namespace anim
// ---- end anim/resource/sampling.hpp ----

#include <algorithm>
#include <string>
#include <string_view>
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

class transform_track {
public:
    explicit transform_track(std::string name, channel_mask channels = channel::all)
        : name_(std::move(name)), hash_(hash_name(name_)), channels_(channels) {}

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }

    channel_mask channels() const noexcept { return channels_; }
    void set_channels(channel_mask mask) noexcept { channels_ = mask; }

    interpolation mode() const noexcept { return mode_; }
    void set_interpolation(interpolation mode) noexcept { mode_ = mode; }
    float tension() const noexcept { return tension_; }
    status set_tension(float tension) {
        if (!is_finite(tension)) return error("tension", "is not finite", errc::non_finite);
        tension_ = tension;
        return {};
    }

    /// Blend weight of one channel (default 1); scales the instance weight when applied.
    float weight(channel c) const noexcept { return weights_[slot(c)]; }
    status set_weight(channel c, float w) {
        if (!is_finite(w) || w < 0.0f) return error("weight", "must be finite and >= 0");
        if (c == channel::all) weights_[0] = weights_[1] = weights_[2] = w;
        else weights_[slot(c)] = w;
        return {};
    }

    std::size_t size() const noexcept { return times_.size(); }
    bool empty() const noexcept { return times_.empty(); }
    bool has_tangents() const noexcept { return !position_tangents_.in.empty(); }

    std::span<const float> times() const noexcept { return times_; }
    std::span<const glm::vec3> positions() const noexcept { return positions_; }
    std::span<const glm::quat> rotations() const noexcept { return rotations_; }
    std::span<const glm::vec3> scales() const noexcept { return scales_; }

    transform_key key(std::size_t i) const {
        return {times_[i], positions_[i], rotations_[i], scales_[i]};
    }
    transform_tangents tangents(std::size_t i) const {
        if (!has_tangents()) return {};
        return {position_tangents_.in[i], position_tangents_.out[i], rotation_tangents_.in[i],
                rotation_tangents_.out[i],  scale_tangents_.in[i],    scale_tangents_.out[i]};
    }

    /// Inserts a key keeping keys sorted by time (a key at an existing time goes after it).
    /// Rejects non-finite components and zero rotations; the track is unchanged on error.
    status add_key(const transform_key& k) { return insert(k, nullptr); }
    status add_key(const transform_key& k, const transform_tangents& t) { return insert(k, &t); }

    void clear() {
        times_.clear();
        positions_.clear();
        rotations_.clear();
        scales_.clear();
        position_tangents_ = {};
        rotation_tangents_ = {};
        scale_tangents_ = {};
    }

    /// Samples the channels in `mask` into `out`; others are left untouched.
    void sample(float t, float length, bool looped, frame_hint& hint, transform& out,
                channel_mask mask = channel::all) const {
        if (times_.empty()) return;
        const key_segment seg = find_segment(times_, t, length, looped, hint);
        mask = mask & channels_;
        if (mode_ == interpolation::linear || mode_ == interpolation::step || seg.first == seg.second) {
            sample_linear(seg, mask, out);  // the common case, kept free of the generic dispatch
            return;
        }
        if (has_channel(mask, channel::position))
            out.position = sample_channel<glm::vec3>(positions_, position_tangents_.in, position_tangents_.out,
                                                     effective_interpolation<glm::vec3>(mode_), tension_, looped, seg);
        if (has_channel(mask, channel::rotation))
            out.rotation = sample_channel<glm::quat>(rotations_, rotation_tangents_.in, rotation_tangents_.out,
                                                     effective_interpolation<glm::quat>(mode_), tension_, looped, seg);
        if (has_channel(mask, channel::scale))
            out.scale = sample_channel<glm::vec3>(scales_, scale_tangents_.in, scale_tangents_.out,
                                                  effective_interpolation<glm::vec3>(mode_), tension_, looped, seg);
    }

    transform sample(float t, float length, bool looped, frame_hint& hint) const {
        transform out;
        sample(t, length, looped, hint, out);
        return out;
    }

    /// The first key: the reference pose that additive blending subtracts.
    transform reference() const {
        transform r;
        if (!times_.empty()) r = {positions_[0], rotations_[0], scales_[0]};
        return r;
    }

private:
    void sample_linear(const key_segment& seg, channel_mask mask, transform& out) const {
        const std::size_t i = seg.first, j = seg.second;
        if (i == j || mode_ == interpolation::step) {
            if (has_channel(mask, channel::position)) out.position = positions_[i];
            if (has_channel(mask, channel::rotation)) out.rotation = rotations_[i];
            if (has_channel(mask, channel::scale)) out.scale = scales_[i];
            return;
        }
        const float f = seg.factor;
        if (has_channel(mask, channel::position)) out.position = positions_[i] + (positions_[j] - positions_[i]) * f;
        if (has_channel(mask, channel::rotation)) out.rotation = slerp_shortest(rotations_[i], rotations_[j], f);
        if (has_channel(mask, channel::scale)) out.scale = scales_[i] + (scales_[j] - scales_[i]) * f;
    }

    static constexpr std::size_t slot(channel c) noexcept {
        return c == channel::rotation ? 1 : c == channel::scale ? 2 : 0;
    }

    // Non-finite input reports errc::non_finite, as everywhere else in the library.
    status error(std::string_view what, std::string_view why, errc code = errc::invalid_argument) const {
        return {code, "transform track '" + name_ + "': " + std::string(what) + " " + std::string(why)};
    }

    status key_error(errc code, std::string_view why, float time) const {
        return {code, "transform track '" + name_ + "': key #" + std::to_string(times_.size()) + " (time " +
                          std::to_string(time) + ") " + std::string(why)};
    }

    template <class T>
    struct channel_tangents {
        std::vector<T> in, out;
    };

    status insert(const transform_key& k, const transform_tangents* t) {
        if (!is_finite(k.time)) return key_error(errc::non_finite, "has a non-finite time", k.time);
        if (!is_finite(k.position)) return key_error(errc::non_finite, "has a non-finite position", k.time);
        if (!is_finite(k.rotation)) return key_error(errc::non_finite, "has a non-finite rotation", k.time);
        if (!is_finite(k.scale)) return key_error(errc::non_finite, "has a non-finite scale", k.time);
        const float len = glm::length(k.rotation);
        if (!(len > 1e-6f)) return key_error(errc::invalid_argument, "has a zero rotation quaternion", k.time);
        if (t && !(is_finite(t->in_position) && is_finite(t->out_position) && is_finite(t->in_rotation) &&
                   is_finite(t->out_rotation) && is_finite(t->in_scale) && is_finite(t->out_scale)))
            return key_error(errc::non_finite, "has a non-finite tangent", k.time);

        const auto at = static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), k.time) - times_.begin());
        const auto pos = [at](auto& v) { return v.begin() + static_cast<std::ptrdiff_t>(at); };
        if (t && !has_tangents()) {
            // Keys added before the first tangent get zero tangents.
            for (auto* c : {&position_tangents_, &scale_tangents_}) c->in.resize(times_.size()), c->out.resize(times_.size());
            rotation_tangents_.in.resize(times_.size(), glm::quat(0, 0, 0, 0));
            rotation_tangents_.out.resize(times_.size(), glm::quat(0, 0, 0, 0));
        }
        times_.insert(pos(times_), k.time);
        positions_.insert(pos(positions_), k.position);
        rotations_.insert(pos(rotations_), k.rotation / len);
        scales_.insert(pos(scales_), k.scale);
        // `t` too: on an empty track the resize above leaves the arrays empty, so
        // has_tangents() alone would drop the first key's tangents.
        if (t || has_tangents()) {
            const transform_tangents tk = t ? *t : transform_tangents{};
            position_tangents_.in.insert(pos(position_tangents_.in), tk.in_position);
            position_tangents_.out.insert(pos(position_tangents_.out), tk.out_position);
            rotation_tangents_.in.insert(pos(rotation_tangents_.in), tk.in_rotation);
            rotation_tangents_.out.insert(pos(rotation_tangents_.out), tk.out_rotation);
            scale_tangents_.in.insert(pos(scale_tangents_.in), tk.in_scale);
            scale_tangents_.out.insert(pos(scale_tangents_.out), tk.out_scale);
        }
        return {};
    }

    std::string name_;
    name_hash hash_;
    channel_mask channels_;
    interpolation mode_ = interpolation::linear;
    float tension_ = 0.5f;
    float weights_[3] = {1.0f, 1.0f, 1.0f};
    std::vector<float> times_;
    std::vector<glm::vec3> positions_;
    std::vector<glm::quat> rotations_;
    std::vector<glm::vec3> scales_;
    channel_tangents<glm::vec3> position_tangents_;
    channel_tangents<glm::quat> rotation_tangents_;
    channel_tangents<glm::vec3> scale_tangents_;
};

}  // namespace anim
// ---- end anim/resource/transform_track.hpp ----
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

}  // namespace detail

}  // namespace anim
// ---- end anim/resource/trigger.hpp ----
// ---- begin anim/resource/variant_track.hpp ----
// Variant track: keys {time, value} whose values all share one type from a compile-time list.
// Values live in one contiguous std::vector<T> inside a std::variant of vectors, so a track
// costs one allocation per array and sampling never converts types.


#include <algorithm>
#include <string>
#include <variant>
#include <vector>

namespace anim {

template <class ValueTypes>
class basic_variant_track;

template <class... Ts>
class basic_variant_track<type_list<Ts...>> {
public:
    using value_types = type_list<Ts...>;
    using value_type = std::variant<Ts...>;

    template <class T>
    static constexpr bool holds_type = value_types::template contains<T>;

    /// Creates a track whose keys have the type at `type_index` in the list.
    basic_variant_track(std::string name, std::size_t type_index, interpolation mode = interpolation::linear)
        : name_(std::move(name)), hash_(hash_name(name_)), mode_(mode) {
        emplace_storage(type_index);
    }

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }
    std::size_t type_index() const noexcept { return values_.index(); }
    const char* type_name() const noexcept { return type_name_of(values_.index()); }
    template <class T>
    bool holds() const noexcept {
        return std::holds_alternative<std::vector<T>>(values_);
    }

    interpolation mode() const noexcept { return mode_; }
    void set_interpolation(interpolation mode) noexcept { mode_ = mode; }
    /// The mode used after falling back for types that cannot interpolate.
    interpolation effective_mode() const noexcept {
        return std::visit([this]<class T>(const std::vector<T>&) { return effective_interpolation<T>(mode_); },
                          values_);
    }
    float tension() const noexcept { return tension_; }
    status set_tension(float tension) {
        if (!is_finite(tension)) return {errc::non_finite, "variant track '" + name_ + "': tension is not finite"};
        tension_ = tension;
        return {};
    }

    float weight() const noexcept { return weight_; }
    status set_weight(float w) {
        if (!is_finite(w) || w < 0.0f)
            return {errc::invalid_argument, "variant track '" + name_ + "': weight must be finite and >= 0"};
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
        const auto& v = std::get<std::vector<T>>(values_);
        if constexpr (std::is_same_v<T, bool>) return (v);
        else return std::span<const T>(v);
    }

    value_type value(std::size_t i) const {
        return std::visit([i](const auto& v) { return value_type(v[i]); }, values_);
    }

    /// Adds a key of statically known type; a run-time type mismatch is an error.
    template <class T>
        requires holds_type<T>
    status add_key(float time, const T& value) {
        return insert<T>(time, value, nullptr, nullptr);
    }
    /// Adds a key with glTF-style in/out tangents (per second) for interpolation::cubic.
    template <class T>
        requires holds_type<T>
    status add_key(float time, const T& value, const T& in_tangent, const T& out_tangent) {
        return insert<T>(time, value, &in_tangent, &out_tangent);
    }
    /// Adds a key whose type is known only at run time.
    status add_key(float time, const value_type& value) {
        return std::visit([&]<class T>(const T& v) { return insert<T>(time, v, nullptr, nullptr); }, value);
    }
    /// Convenience for string tracks.
    status add_key(float time, const char* text)
        requires holds_type<std::string>
    {
        return insert<std::string>(time, std::string(text), nullptr, nullptr);
    }

    /// Samples into `out`, reusing its storage when it already holds the track's type (no
    /// allocation per frame for strings once their capacity suffices).
    void sample(float t, float length, bool looped, frame_hint& hint, value_type& out) const {
        if (times_.empty()) return;
        const key_segment seg = find_segment(times_, t, length, looped, hint);
        std::visit(
            [&]<class T>(const std::vector<T>& values) {
                T* slot = std::get_if<T>(&out);
                if (!slot) slot = &out.template emplace<T>();
                // Copy-assigning a key reuses the slot's storage (strings); building a new
                // value through sample_typed would allocate every frame.
                if (seg.first == seg.second || effective_interpolation<T>(mode_) == interpolation::step)
                    *slot = values[seg.first];
                else
                    *slot = sample_typed<T>(values, seg, looped);
            },
            values_);
    }

    template <class T>
    T sample_as(float t, float length, bool looped, frame_hint& hint) const {
        static_assert(holds_type<T>, "T is not in this track's value type list");
        const auto& values = std::get<std::vector<T>>(values_);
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
    template <class T>
    T sample_typed(const std::vector<T>& values, const key_segment& seg, bool looped) const {
        // std::vector<bool> is bit-packed and cannot become a span; bool always samples as
        // step, which is the key at the segment start.
        if constexpr (std::is_same_v<T, bool>) {
            (void)looped;
            return values[seg.first];
        } else {
            std::span<const T> in, out;
            if (const auto* tin = std::get_if<std::vector<T>>(&in_tangents_)) in = *tin;
            if (const auto* tout = std::get_if<std::vector<T>>(&out_tangents_)) out = *tout;
            return sample_channel<T>(values, in, out, effective_interpolation<T>(mode_), tension_, looped, seg);
        }
    }

    void emplace_storage(std::size_t index) {
        // Reaching an index past the list is a programming error: fall back to the first type.
        if (index >= sizeof...(Ts)) index = 0;
        [&]<std::size_t... I>(std::index_sequence<I...>) {
            ((I == index ? (void)values_.template emplace<I>() : (void)0), ...);
        }(std::index_sequence_for<Ts...>{});
    }

    template <class T>
    status insert(float time, const T& value, const T* in_tangent, const T* out_tangent) {
        const std::string where = "variant track '" + name_ + "': key #" + std::to_string(times_.size());
        auto* values = std::get_if<std::vector<T>>(&values_);
        if (!values)
            return {errc::type_mismatch, where + " has type " + std::string(value_type_name<T>()) +
                                             " but the track holds " + type_name()};
        if (!is_finite(time)) return {errc::non_finite, where + " has a non-finite time"};
        if (!value_traits<T>::finite(value)) return {errc::non_finite, where + " (time " + std::to_string(time) + ") has a non-finite value"};
        if ((in_tangent && !value_traits<T>::finite(*in_tangent)) || (out_tangent && !value_traits<T>::finite(*out_tangent)))
            return {errc::non_finite, where + " (time " + std::to_string(time) + ") has a non-finite tangent"};

        const auto at = static_cast<std::ptrdiff_t>(std::upper_bound(times_.begin(), times_.end(), time) - times_.begin());
        const bool with_tangents = in_tangent != nullptr;
        auto* ins = std::get_if<std::vector<T>>(&in_tangents_);
        if (with_tangents && !ins) {
            // First key with tangents: earlier keys get zero tangents.
            const T zero = zero_of(value);
            in_tangents_.template emplace<std::vector<T>>(times_.size(), zero);
            out_tangents_.template emplace<std::vector<T>>(times_.size(), zero);
            ins = std::get_if<std::vector<T>>(&in_tangents_);
        }
        times_.insert(times_.begin() + at, time);
        values->insert(values->begin() + at, value);
        if (ins) {
            auto& outs = std::get<std::vector<T>>(out_tangents_);
            ins->insert(ins->begin() + at, in_tangent ? *in_tangent : zero_of(value));
            outs.insert(outs.begin() + at, out_tangent ? *out_tangent : zero_of(value));
        }
        return {};
    }

    template <class T>
    static T zero_of(const T& v) {
        if constexpr (detail::linear_space<T>) return static_cast<T>(v - v);
        else return T{};
    }

    std::string name_;
    name_hash hash_;
    interpolation mode_;
    float tension_ = 0.5f;
    float weight_ = 1.0f;
    std::vector<float> times_;
    std::variant<std::vector<Ts>...> values_;
    // Tangents exist only once a key was added with them (same alternative as values_).
    std::variant<std::monostate, std::vector<Ts>...> in_tangents_, out_tangents_;
};

/// A variant track whose value type is known at compile time: add_key only accepts exactly
/// T, so adding a key of another type does not compile.
template <class T, class Track>
class typed_variant_track {
public:
    explicit typed_variant_track(Track* track = nullptr) noexcept : track_(track) {}

    template <class U>
        requires std::same_as<std::remove_cvref_t<U>, T>
    status add_key(float time, U&& value) {
        return track_->template add_key<T>(time, value);
    }
    template <class U>
        requires std::same_as<std::remove_cvref_t<U>, T>
    status add_key(float time, U&& value, const T& in_tangent, const T& out_tangent) {
        return track_->template add_key<T>(time, value, in_tangent, out_tangent);
    }

    Track& track() const noexcept { return *track_; }
    Track* operator->() const noexcept { return track_; }

private:
    Track* track_;
};

}  // namespace anim
// ---- end anim/resource/variant_track.hpp ----

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <string_view>

namespace anim {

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
    explicit basic_animation(std::string name) : name_(std::move(name)), hash_(hash_name(name_)) {}

    const std::string& name() const noexcept { return name_; }
    name_hash hash() const noexcept { return hash_; }
    void set_name(std::string name) {
        name_ = std::move(name);
        hash_ = hash_name(name_);
    }

    float length() const noexcept { return length_; }
    status set_length(float length) {
        if (!is_finite(length)) return {errc::non_finite, "animation '" + name_ + "': length is not finite"};
        if (length < 0.0f)
            return {errc::invalid_argument, "animation '" + name_ + "': length " + std::to_string(length) + " is negative"};
        length_ = length;
        return {};
    }

    // --- transform tracks --------------------------------------------------------------

    /// Creates the track, or returns the existing one of that name. References stay valid
    /// while tracks are added.
    transform_track& add_transform_track(std::string_view name, channel_mask channels = channel::all) {
        if (auto* existing = find_transform_track_mutable(hash_name(name), name)) return *existing;
        return transform_tracks_.emplace_back(std::string(name), channels);
    }
    const transform_track* find_transform_track(std::string_view name) const {
        return find_in(transform_tracks_, hash_name(name), name);
    }
    const transform_track* find_transform_track(name_hash hash) const { return find_in(transform_tracks_, hash); }
    transform_track* find_transform_track_mutable(name_hash hash, std::string_view name) {
        return const_cast<transform_track*>(find_in(transform_tracks_, hash, name));
    }
    const std::deque<transform_track>& transform_tracks() const noexcept { return transform_tracks_; }
    std::deque<transform_track>& transform_tracks() noexcept { return transform_tracks_; }

    // --- variant tracks ----------------------------------------------------------------

    /// Creates a track of type T (or returns the existing one of that name and type). A
    /// track of another type with that name is an error.
    template <class T>
    result<typed_variant_track<T, variant_track>> add_variant_track(std::string_view name,
                                                                     interpolation mode = interpolation::linear) {
        static_assert(ValueTypes::template contains<T>, "T is not in the animation's value type list");
        auto track = add_variant_track(name, ValueTypes::template index_of<T>, mode);
        if (!track) return track.error();
        return typed_variant_track<T, variant_track>(*track);
    }

    /// Run-time typed variant: `type_index` is the position in the value type list.
    result<variant_track*> add_variant_track(std::string_view name, std::size_t type_index,
                                             interpolation mode = interpolation::linear) {
        if (type_index >= ValueTypes::size)
            return status{errc::out_of_range, "variant track '" + std::string(name) + "': type index " +
                                                  std::to_string(type_index) + " is not in the value type list"};
        const name_hash hash = hash_name(name);
        if (auto* existing = const_cast<variant_track*>(find_in(variant_tracks_, hash, name))) {
            if (existing->type_index() != type_index)
                return status{errc::duplicate_name, "variant track '" + std::string(name) + "' already exists with type " +
                                                        existing->type_name() + ", requested " +
                                                        variant_track::type_name_of(type_index)};
            return existing;
        }
        return &variant_tracks_.emplace_back(std::string(name), type_index, mode);
    }
    const variant_track* find_variant_track(std::string_view name) const {
        return find_in(variant_tracks_, hash_name(name), name);
    }
    const variant_track* find_variant_track(name_hash hash) const { return find_in(variant_tracks_, hash); }
    const std::deque<variant_track>& variant_tracks() const noexcept { return variant_tracks_; }
    std::deque<variant_track>& variant_tracks() noexcept { return variant_tracks_; }

    // --- triggers ------------------------------------------------------------------------

    status add_trigger(float time, value_type payload) {
        if (!is_finite(time))
            return {errc::non_finite, "animation '" + name_ + "': trigger #" + std::to_string(triggers_.size()) +
                                          " has a non-finite time"};
        auto at = std::upper_bound(triggers_.begin(), triggers_.end(), time,
                                   [](float t, const trigger_type& tr) { return t < tr.time; });
        triggers_.insert(at, trigger_type{time, std::move(payload)});
        return {};
    }
    std::span<const trigger_type> triggers() const noexcept { return triggers_; }

    /// Checks the whole resource: every track has keys and every key time and trigger lies
    /// in [0, length]. Returns the first problem found, naming the track and key.
    status validate() const {
        for (const auto& t : transform_tracks_)
            if (auto s = check_times("transform track", t.name(), t.times()); !s) return s;
        for (const auto& t : variant_tracks_)
            if (auto s = check_times("variant track", t.name(), t.times()); !s) return s;
        for (std::size_t i = 0; i < triggers_.size(); ++i)
            if (triggers_[i].time < 0.0f || triggers_[i].time > length_)
                return {errc::out_of_range, "animation '" + name_ + "': trigger #" + std::to_string(i) + " at time " +
                                                std::to_string(triggers_[i].time) + " lies outside [0, " +
                                                std::to_string(length_) + "]"};
        return {};
    }

private:
    status check_times(const char* family, const std::string& track, std::span<const float> times) const {
        const std::string where = std::string(family) + " '" + track + "' of animation '" + name_ + "'";
        if (times.empty()) return {errc::empty_track, where + " has no keys"};
        for (std::size_t i = 0; i < times.size(); ++i)
            if (times[i] < 0.0f || times[i] > length_)
                return {errc::out_of_range, where + ": key #" + std::to_string(i) + " at time " + std::to_string(times[i]) +
                                                " lies outside [0, " + std::to_string(length_) + "]"};
        return {};
    }

    template <class Track>
    static const Track* find_in(const std::deque<Track>& tracks, name_hash hash, std::string_view name) {
        for (const auto& t : tracks)
            if (t.hash() == hash && t.name() == name) return &t;
        return nullptr;
    }
    template <class Track>
    static const Track* find_in(const std::deque<Track>& tracks, name_hash hash) {
        for (const auto& t : tracks)
            if (t.hash() == hash) return &t;
        return nullptr;
    }

    std::string name_;
    name_hash hash_ = hash_name("");
    float length_ = 0.0f;
    std::deque<transform_track> transform_tracks_;
    std::deque<variant_track> variant_tracks_;
    std::vector<trigger_type> triggers_;
};

using animation = basic_animation<>;

}  // namespace anim
// ---- end anim/resource/animation.hpp ----

// ---- begin anim/parameters/animation_parameters.hpp ----
// How one instance of an animation plays (SPEC §2). Plain data with chainable builders; the
// controller validates it when it is added or updated.

// ---- begin anim/parameters/blend_mode.hpp ----

#include <cstdint>
#include <ostream>

namespace anim {

/// How an instance combines with what earlier instances produced (SPEC §5).
enum class blend_mode : std::uint8_t {
    lerp,      ///< move toward the sample by the weight; the first writer sets the value
    additive,  ///< add (sample - first key) * weight; no effect without an earlier writer
};

inline const char* to_string(blend_mode mode) noexcept { return mode == blend_mode::lerp ? "lerp" : "additive"; }
inline std::ostream& operator<<(std::ostream& os, blend_mode mode) { return os << to_string(mode); }

}  // namespace anim
// ---- end anim/parameters/blend_mode.hpp ----

#include <algorithm>
#include <cmath>
#include <memory>
#include <ostream>
#include <string>

namespace anim {

template <class Animation>
class basic_animation_parameters {
public:
    using animation_type = Animation;
    using animation_ptr = std::shared_ptr<const Animation>;

    basic_animation_parameters() = default;
    /// Plays `animation` with the defaults of SPEC §2; the time range is [0, length].
    explicit basic_animation_parameters(animation_ptr animation)
        : animation_(std::move(animation)),
          animation_name_hash_(animation_ ? animation_->hash() : hash_name("")),
          time_max_(animation_ ? animation_->length() : 0.0f) {}

    const animation_ptr& animation() const noexcept { return animation_; }
    name_hash animation_name_hash() const noexcept { return animation_name_hash_; }

    // --- fields (SPEC §2; defaults in the initialisers) ----------------------------------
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

    // --- time, always inside [time_min, time_max] ------------------------------------------
    // Kept in double so that hours of playback in small steps advance exactly; get_time()
    // rounds to float, get_time_precise() is the stored value (docs/controller.md, "Time").
    float get_time() const noexcept { return static_cast<float>(time_); }
    double get_time_precise() const noexcept { return time_; }
    float time_min() const noexcept { return time_min_; }
    float time_max() const noexcept { return time_max_; }

    /// Sets the time clamped into [time_min, time_max].
    basic_animation_parameters& set_time(float t) noexcept { return set_time_precise(static_cast<double>(t)); }
    /// Same, keeping double precision (what the scheduling policy and snapshots use).
    basic_animation_parameters& set_time_precise(double t) noexcept {
        time_ = std::isnan(t) ? t : std::clamp(t, static_cast<double>(time_min_), static_cast<double>(time_max_));
        return *this;
    }
    /// Sets the range (given in either order) and clamps the time into it.
    basic_animation_parameters& set_time_range(float min, float max) noexcept {
        if (min > max) std::swap(min, max);
        time_min_ = min;
        time_max_ = max;
        return set_time_precise(time_);
    }

    // --- chainable builders (SPEC §7) ----------------------------------------------------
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
    basic_animation_parameters& set_auto_fade_out(float seconds) noexcept { return auto_fade_out_time = seconds, *this; }
    basic_animation_parameters& set_keep_on_completion(bool value = true) noexcept {
        return remove_on_completion = !value, *this;
    }
    basic_animation_parameters& set_keep_on_zero_weight(bool value = true) noexcept {
        return remove_on_zero_weight = !value, *this;
    }

    /// Checks every field; the controller calls it before accepting parameters.
    status validate() const {
        const std::string who = "animation parameters of '" + (animation_ ? animation_->name() : std::string()) + "': ";
        auto finite = [&](float v, const char* field) -> status {
            if (std::isfinite(v)) return {};
            return {errc::non_finite, who + field + " is not finite"};
        };
        if (!animation_) return {errc::invalid_argument, who + "animation is null"};
        if (!std::isfinite(time_)) return {errc::non_finite, who + "time is not finite"};
        for (auto [v, field] : {std::pair{time_min_, "time min"}, {time_max_, "time max"},
                                {speed, "speed"}, {weight, "weight"}, {target_weight, "target weight"},
                                {target_weight_delay, "target weight delay"}, {auto_fade_out_time, "auto fade-out time"}})
            if (auto s = finite(v, field); !s) return s;
        if (target_weight_delay < 0.0f) return {errc::invalid_argument, who + "target weight delay is negative"};
        if (auto_fade_out_time < 0.0f) return {errc::invalid_argument, who + "auto fade-out time is negative"};
        return {};
    }

    friend bool operator==(const basic_animation_parameters&, const basic_animation_parameters&) = default;

    friend std::ostream& operator<<(std::ostream& os, const basic_animation_parameters& p) {
        os << "{animation=" << (p.animation_ ? "'" + p.animation_->name() + "'" : std::string("null"))
           << " instance_index=" << p.instance_index << " looped=" << p.looped
           << " remove_on_completion=" << p.remove_on_completion << " layer=" << p.layer
           << " blend_mode=" << p.blend_mode << " start_bone='" << p.start_bone << "'"
           << " auto_fade_out_time=" << p.auto_fade_out_time << " time=" << p.time_ << " [" << p.time_min_ << ", "
           << p.time_max_ << "] speed=" << p.speed << " remove_on_zero_weight=" << p.remove_on_zero_weight
           << " weight=" << p.weight << " target_weight=" << p.target_weight
           << " target_weight_delay=" << p.target_weight_delay << "}";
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

// ---- begin anim/policies/blending.hpp ----
// Blending policy: how a sampled value combines with what earlier instances wrote (SPEC §5).
// The default defers to value_traits<T>, the customisation point for user types.


namespace anim {

struct default_blending {
    /// Lerp blend of a later instance. Values that cannot interpolate are replaced whenever the
    /// weight is positive, like step tracks.
    template <class T>
    static void lerp(T& current, const T& sample, float weight, bool step) {
        if (weight >= 1.0f || step || !value_traits<T>::interpolable) current = sample;
        else current = value_traits<T>::lerp(current, sample, weight);
    }

    /// Additive blend: current + (sample - reference) * weight. Types without a meaningful
    /// addition (bool, string) are left unchanged.
    template <class T>
    static void add(T& current, const T& sample, const T& reference, float weight) {
        if constexpr (value_traits<T>::additive) current = value_traits<T>::add_difference(current, sample, reference, weight);
    }
};

}  // namespace anim
// ---- end anim/policies/blending.hpp ----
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
// Fading policy: the weight ramp (SPEC §3 steps 2 and 3).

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
        const float f = std::min(1.0f, dt / p.target_weight_delay);
        p.weight = p.weight + (p.target_weight - p.weight) * f;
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
// ---- begin anim/policies/scheduling.hpp ----
// Scheduling policy: how one instance's time advances in update(dt) (SPEC §3 step 1).
// A replacement provides the same static `advance` and `order` functions.

#include <algorithm>
#include <cmath>

namespace anim {

/// What one time step did; the controller uses it for completion, auto fade-out and triggers.
struct time_step {
    float from = 0.0f;       ///< time before the step
    float to = 0.0f;         ///< time after the step
    bool moved = false;      ///< time changed or wrapped
    bool forward = true;     ///< direction of travel
    bool wrapped = false;    ///< crossed the loop seam
    bool full_cycle = false; ///< travelled at least one whole loop
    bool completed = false;  ///< non-looped instance reached its end in this step
    float overtime = 0.0f;   ///< real seconds past the end (unscaled by speed)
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
        const double min = p.time_min(), max = p.time_max();
        const double range = max - min;
        const double t = now + s;
        // The end is reached when the result, as the float get_time() reports, is at the end:
        // a step that lands on max up to float rounding wraps or completes in that step.
        const bool past_max = s > 0.0 && static_cast<float>(t) >= p.time_max();
        const bool past_min = s < 0.0 && static_cast<float>(t) <= p.time_min();
        if (p.looped) {
            if (range <= 1e-6) return step;  // degenerate range: time stays
            double next = t;
            if (past_max) {
                next = min + std::fmod(std::max(0.0, t - max), range);
                step.wrapped = true;
            } else if (past_min) {
                next = max - std::fmod(std::max(0.0, min - t), range);
                step.wrapped = true;
            }
            step.full_cycle = std::abs(s) >= range;
            p.set_time_precise(next);
        } else {
            const double rate = std::abs(static_cast<double>(p.speed));
            if (past_max) {
                step.completed = true;
                step.overtime = static_cast<float>(std::max(0.0, t - max) / rate);
                p.set_time_precise(max);
            } else if (past_min) {
                step.completed = true;
                step.overtime = static_cast<float>(std::max(0.0, min - t) / rate);
                p.set_time_precise(min);
            } else {
                p.set_time_precise(std::clamp(t, min, max));
            }
        }
        step.to = p.get_time();
        step.moved = step.wrapped || p.get_time_precise() != now;
        return step;
    }

    /// Application order: stable by layer, so insertion order is kept within a layer.
    /// Insertion sort by rotation: stable, in place and allocation-free (std::stable_sort may
    /// allocate), and O(n) for the usual already-sorted list.
    template <class Instances, class LayerOf>
    static void order(Instances& instances, LayerOf layer_of) {
        const auto less = [&](const auto& a, const auto& b) { return layer_of(a) < layer_of(b); };
        for (auto it = instances.begin(); it != instances.end(); ++it) {
            const auto pos = std::upper_bound(instances.begin(), it, *it, less);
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

/// Blending of one value type T: `static void lerp(T& current, const T& sample, float weight,
/// bool step)` and `static void add(T& current, const T& sample, const T& reference, float weight)`.
template <class P, class T>
concept blends = requires(T& current, const T& value, float weight, bool step) {
    P::lerp(current, value, weight, step);
    P::add(current, value, value, weight);
};

namespace detail {
template <class P, class List>
struct blends_all;
template <class P, class... Ts>
struct blends_all<P, type_list<Ts...>> {
    static constexpr bool value = (blends<P, Ts> && ...);
};
}  // namespace detail

/// Blending of every value type of variant tracks (ValueTypes) and of the transform channels
/// (glm::vec3 for position and scale, glm::quat for rotation).
template <class P, class ValueTypes>
concept blending_policy =
    blends<P, glm::vec3> && blends<P, glm::quat> && detail::blends_all<P, ValueTypes>::value;

/// A complete bundle: member types `scheduling`, `fading`, `blending` and a
/// `static constexpr bool defer_bone_evaluation`.
template <class P, class Params, class ValueTypes>
concept controller_policies = requires {
    typename P::scheduling;
    typename P::fading;
    typename P::blending;
    { P::defer_bone_evaluation } -> std::convertible_to<bool>;
} && scheduling_policy<typename P::scheduling, Params> && fading_policy<typename P::fading, Params> &&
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
    } else if constexpr (!requires { { P::defer_bone_evaluation } -> std::convertible_to<bool>; }) {
        static_assert(dependent_false<P>, "anim: the policy bundle has no 'static constexpr bool defer_bone_evaluation'");
    } else if constexpr (!requires(Params& p, float dt) {
                             { P::scheduling::advance(p, dt) } -> std::same_as<time_step>;
                         }) {
        static_assert(dependent_false<P>, "anim: scheduling policy needs 'static time_step advance(Params&, float dt)'");
    } else if constexpr (!requires(std::vector<std::size_t>& order, unsigned (*layer_of)(std::size_t)) {
                             P::scheduling::order(order, layer_of);
                         }) {
        static_assert(dependent_false<P>,
                      "anim: scheduling policy needs 'static void order(std::vector<std::size_t>&, LayerOf)'");
    } else if constexpr (!requires(Params& p, float dt) { P::fading::update_weight(p, dt); }) {
        static_assert(dependent_false<P>, "anim: fading policy needs 'static void update_weight(Params&, float dt)'");
    } else if constexpr (!requires(Params& p, float t) { P::fading::begin_auto_fade_out(p, t); }) {
        static_assert(dependent_false<P>,
                      "anim: fading policy needs 'static void begin_auto_fade_out(Params&, float overtime)'");
    } else if constexpr (!requires(glm::vec3& c, const glm::vec3& v, float w, bool s) {
                             P::blending::lerp(c, v, w, s);
                         } ||
                         !requires(glm::quat& c, const glm::quat& v, float w, bool s) {
                             P::blending::lerp(c, v, w, s);
                         }) {
        static_assert(dependent_false<P>, "anim: blending policy needs 'static void lerp(T& current, const T& "
                                          "sample, float weight, bool step)' for glm::vec3 and glm::quat");
    } else if constexpr (!requires(glm::vec3& c, const glm::vec3& v, float w) { P::blending::add(c, v, v, w); } ||
                         !requires(glm::quat& c, const glm::quat& v, float w) { P::blending::add(c, v, v, w); }) {
        static_assert(dependent_false<P>, "anim: blending policy needs 'static void add(T& current, const T& "
                                          "sample, const T& reference, float weight)' for glm::vec3 and glm::quat");
    } else if constexpr (!detail::blends_all<typename P::blending, ValueTypes>::value) {
        static_assert(dependent_false<P>, "anim: blending policy needs lerp(T&, const T&, float, bool) and "
                                          "add(T&, const T&, const T&, float) for every type of the value type list");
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
concept bone_executor = requires(E& e, const detail::capturing_bone_job& job) { e.run(std::size_t{}, job); };

namespace detail {
template <class T>
decltype(auto) deref(T& v) {
    if constexpr (std::is_pointer_v<std::remove_cvref_t<T>> || requires { v.get(); *v; }) return *v;
    else return (v);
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
concept scene_adapter =
    requires { typename A::node_handle; typename A::skeleton_handle; typename A::attribute_handle; typename A::value_types; } &&
    is_type_list<typename A::value_types>::value &&
    std::regular<typename A::node_handle> && std::equality_comparable<typename A::skeleton_handle> &&
    std::copyable<typename A::attribute_handle> &&
    requires(A& a, const A& ca, typename A::node_handle n, typename A::skeleton_handle s, typename A::attribute_handle h,
             std::size_t i, const transform& t, const attribute_path& path,
             const typename A::value_types::variant& value) {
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
            found = status{errc::type_mismatch,
                           where + " has type " + std::string(value_type_name<member_type>()) +
                               " but the track has type " +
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
// ---- begin anim/scene/embedded_scene.hpp ----
// The embedded default scene graph, for users who have none of their own (and for the
// library's tests and examples). A scene owns a tree of named nodes; each node has a local
// transform, named variables and components. Components are a type name plus named
// attributes; the animated model component adds a skeleton (bones are scene nodes) and morph
// weights. basic_embedded_adapter (embedded_adapter.hpp) connects it to the controller.
//
// Addresses are stable: nodes, components, variables and attributes are never moved once
// created, so the adapter resolves a track once to a pointer and writes through it every
// frame. Anything that can invalidate such a pointer or change what a path resolves to bumps
// scene::structure_version(), which tells the controller to re-resolve.
//
// World transforms are computed on demand from the parent chain rather than cached, so
// writing the local transforms of different nodes from different threads is race-free (bone
// pose evaluation of different skeletons runs concurrently).


#include <algorithm>
#include <cassert>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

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

namespace detail {

template <class T>
T default_value() {
    // A zero quaternion is not a rotation; identity is the neutral default.
    if constexpr (std::is_same_v<T, glm::quat>) return identity_rotation();
    else return T{};
}

/// A value holding the default of the type at `index` (precondition: index < size).
template <class... Ts>
std::variant<Ts...> default_value_at(const type_list<Ts...>*, std::size_t index) {
    std::variant<Ts...> out;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((I == index ? (void)out.template emplace<I>(default_value<Ts>()) : (void)0), ...);
    }(std::index_sequence_for<Ts...>{});
    return out;
}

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
        iterator& operator++() noexcept { ++at_; return *this; }
        iterator operator++(int) noexcept { iterator old = *this; ++at_; return old; }
        iterator& operator--() noexcept { --at_; return *this; }
        iterator operator--(int) noexcept { iterator old = *this; --at_; return old; }
        iterator& operator+=(difference_type n) noexcept { at_ += n; return *this; }
        iterator& operator-=(difference_type n) noexcept { at_ -= n; return *this; }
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

}  // namespace detail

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
        this->node().bump_structure();
        return bones_.size() - 1;
    }
    /// Replaces the whole bone list. Precondition: no null entries, all of the same scene.
    void set_bones(std::vector<node_type*> bones) {
        assert(std::none_of(bones.begin(), bones.end(), [](const node_type* b) { return b == nullptr; }));
        bones_ = std::move(bones);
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

private:
    friend class basic_scene_node<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    explicit basic_animated_model(node_type& node) : base(node, std::string(component_type_name)) {}

    /// Drops bones that are about to be destroyed; `dying` is sorted.
    bool forget_bones(const std::vector<const node_type*>& dying) {
        const auto before = bones_.size();
        std::erase_if(bones_, [&](const node_type* b) { return std::binary_search(dying.begin(), dying.end(), b); });
        return bones_.size() != before;
    }

    std::vector<node_type*> bones_;
    std::vector<float> morph_weights_;
};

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

    scene_type& scene() const noexcept { return *scene_; }

    // --- name and hierarchy --------------------------------------------------------------

    const std::string& name() const noexcept { return name_; }
    /// A real rename bumps the structure version (bindings are by name); the same name does not.
    void set_name(std::string name) {
        if (name == name_) return;
        name_ = std::move(name);
        bump_structure();
    }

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
    basic_scene_node& create_child(std::string name) {
        children_.push_back(std::unique_ptr<basic_scene_node>(new basic_scene_node(*scene_, this, std::move(name))));
        bump_structure();
        return *children_.back();
    }

    /// Destroys a direct child and its subtree; bones of animated models elsewhere in the
    /// scene that lived in that subtree are dropped from their bone lists. Returns false
    /// (and does nothing) if `child` is not a direct child.
    bool remove_child(basic_scene_node& child) {
        const auto it = std::find_if(children_.begin(), children_.end(),
                                     [&](const std::unique_ptr<basic_scene_node>& c) { return c.get() == &child; });
        if (it == children_.end()) return false;
        std::vector<const basic_scene_node*> dying;
        child.collect_subtree(dying);
        std::sort(dying.begin(), dying.end());
        std::unique_ptr<basic_scene_node> doomed = std::move(*it);
        children_.erase(it);
        scene_->root().forget_bones(dying);
        bump_structure();
        return true;
    }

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
    /// search order the controller uses for transform tracks). Excludes this node.
    const basic_scene_node* find_descendant(std::string_view name) const noexcept {
        for (const auto& c : children_) {
            if (c->name_ == name) return c.get();
            if (const auto* found = std::as_const(*c).find_descendant(name)) return found;
        }
        return nullptr;
    }
    basic_scene_node* find_descendant(std::string_view name) noexcept {
        return const_cast<basic_scene_node*>(std::as_const(*this).find_descendant(name));
    }
    /// Whether this node is `other` or lies below it.
    bool is_in_subtree_of(const basic_scene_node& other) const noexcept {
        for (const basic_scene_node* n = this; n; n = n->parent_)
            if (n == &other) return true;
        return false;
    }

    // --- transform -----------------------------------------------------------------------

    const glm::vec3& position() const noexcept { return local_.position; }
    void set_position(const glm::vec3& p) noexcept { local_.position = p; }
    const glm::quat& rotation() const noexcept { return local_.rotation; }
    void set_rotation(const glm::quat& q) noexcept { local_.rotation = q; }
    const glm::vec3& scale() const noexcept { return local_.scale; }
    void set_scale(const glm::vec3& s) noexcept { local_.scale = s; }
    const transform& local_transform() const noexcept { return local_; }
    void set_local_transform(const transform& t) noexcept { local_ = t; }

    /// T * R * S of this node.
    glm::mat4 local_matrix() const noexcept { return detail::to_matrix(local_); }
    /// Product of the local matrices from the root down to this node.
    glm::mat4 world_matrix() const noexcept {
        glm::mat4 m = local_matrix();
        for (const basic_scene_node* p = parent_; p; p = p->parent_) m = p->local_matrix() * m;
        return m;
    }
    /// World position, rotation and scale composed component-wise; equals world_matrix()
    /// whenever no ancestor combines a non-uniform scale with a rotated child (shear).
    transform world_transform() const noexcept {
        transform t = local_;
        for (const basic_scene_node* p = parent_; p; p = p->parent_) t = detail::compose(p->local_, t);
        return t;
    }

    // --- variables -------------------------------------------------------------------------

    /// Creates or overwrites. Changing an existing variable's type bumps the structure version.
    void set_variable(std::string name, value_type value) {
        if (variables_.set(std::move(name), std::move(value))) bump_structure();
    }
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

    component_type& add_component(std::string type_name) {
        components_.push_back(std::unique_ptr<component_type>(new component_type(*this, std::move(type_name))));
        bump_structure();
        return *components_.back();
    }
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
    animated_model_type& add_animated_model() {
        if (animated_model_) return *animated_model_;
        auto model = std::unique_ptr<animated_model_type>(new animated_model_type(*this));
        animated_model_ = model.get();
        components_.push_back(std::move(model));
        bump_structure();
        return *animated_model_;
    }
    /// Destroys a component of this node. Returns false if it is not one.
    bool remove_component(component_type& c) {
        const auto it = std::find_if(components_.begin(), components_.end(),
                                     [&](const std::unique_ptr<component_type>& p) { return p.get() == &c; });
        if (it == components_.end()) return false;
        if (it->get() == animated_model_) animated_model_ = nullptr;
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

    basic_scene_node(scene_type& scene, basic_scene_node* parent, std::string name)
        : scene_(&scene), parent_(parent), name_(std::move(name)) {}

    void bump_structure() noexcept { ++scene_->structure_version_; }

    void collect_subtree(std::vector<const basic_scene_node*>& out) const {
        out.push_back(this);
        for (const auto& c : children_) c->collect_subtree(out);
    }
    void forget_bones(const std::vector<const basic_scene_node*>& dying) {
        if (animated_model_) animated_model_->forget_bones(dying);
        for (const auto& c : children_) c->forget_bones(dying);
    }

    value_type* find_variable_mutable(std::string_view name) { return variables_.find(name); }
    /// The variable, created with the default of type `type_index` if missing.
    value_type& ensure_variable(std::string_view name, std::size_t type_index) {
        return variables_.ensure(name, [&] { return detail::default_value_at(static_cast<const ValueTypes*>(nullptr), type_index); });
    }

    scene_type* scene_;
    basic_scene_node* parent_;
    std::string name_;
    transform local_;
    std::vector<std::unique_ptr<basic_scene_node>> children_;
    detail::named_values<value_type> variables_;
    std::vector<std::unique_ptr<component_type>> components_;
    animated_model_type* animated_model_ = nullptr;  // also owned by components_
};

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

    explicit basic_scene(std::string root_name = {}) : root_(new node_type(*this, nullptr, std::move(root_name))) {}
    basic_scene(const basic_scene&) = delete;
    basic_scene& operator=(const basic_scene&) = delete;

    node_type& root() noexcept { return *root_; }
    const node_type& root() const noexcept { return *root_; }

    /// Incremented on every add/remove/rename of a node, add/remove of a component, change
    /// of a skeleton's bone list or morph count, removal of a variable or attribute and type
    /// change of one. Never by transform, variable or attribute value writes.
    std::uint64_t structure_version() const noexcept { return structure_version_; }

private:
    friend class basic_scene_node<ValueTypes>;

    std::uint64_t structure_version_ = 0;
    // Declared last so that the tree dies while the scene's members still exist.
    std::unique_ptr<node_type> root_;
};

using scene = basic_scene<>;
using scene_node = basic_scene_node<>;
using component = basic_component<>;
using animated_model = basic_animated_model<>;
template <reflected_struct S>
using reflected_component = basic_reflected_component<default_value_types, S>;

}  // namespace anim
// ---- end anim/scene/embedded_scene.hpp ----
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
#include <string_view>
#include <variant>

namespace anim {

/// What a variant track writes to, resolved from its attribute path.
template <class ValueTypes>
struct embedded_attribute_handle {
    enum class kind : std::uint8_t {
        none,      ///< unresolved; writes do nothing
        position,  ///< node's local position (vec3)
        rotation,  ///< node's local rotation (quat)
        scale,     ///< node's local scale (vec3)
        name,      ///< node's name (string); a changed name bumps the structure version
        value,     ///< a node variable or a component attribute, via `value`
        morph,     ///< morph weight `index` of `model` (float)
        member,    ///< a member of a reflected component's struct, via `member`
    };

    kind target = kind::none;
    std::size_t type_index = 0;                           ///< position in ValueTypes of the value written
    basic_scene_node<ValueTypes>* node = nullptr;         ///< position, rotation, scale, name
    typename ValueTypes::variant* value = nullptr;        ///< value
    basic_animated_model<ValueTypes>* model = nullptr;    ///< morph
    std::size_t index = 0;                                ///< morph
    reflected_member<ValueTypes> member{};                ///< member

    friend bool operator==(const embedded_attribute_handle&, const embedded_attribute_handle&) = default;
};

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
    transform bone_pose(skeleton_handle s, std::size_t i) const noexcept { return s->bone_node(i).local_transform(); }
    /// Touches only bone i's node, so different skeletons can be posed concurrently.
    void set_bone_pose(skeleton_handle s, std::size_t i, const transform& t) const noexcept {
        s->bone_node(i).set_local_transform(t);
    }

    // --- variant attributes ----------------------------------------------------------------

    /// Resolves `path` on node n (path.nodes is ignored: the caller has walked it). Node
    /// attributes: Position (vec3), Rotation (quat), Scale (vec3), Name (string) and
    /// Variables/NAME (created with the default of the track's type if missing). Component
    /// "AnimatedModel": Morphs/N (float). Any component: its attribute of that name.
    result<attribute_handle> resolve_attribute(node_handle n, const attribute_path& path, std::size_t type_index) {
        if (!n) return status{errc::unresolved_binding, "no target node"};
        if (type_index >= ValueTypes::size)
            return status{errc::type_mismatch, "type index " + std::to_string(type_index) + " is not in the value type list"};
        if (path.component.empty()) return resolve_node_attribute(*n, path, type_index);

        component_type* c = n->find_component(path.component, path.component_index);
        if (!c) {
            const std::size_t have = n->component_count(path.component);
            return status{errc::unresolved_binding,
                          "node '" + n->name() + "' has no component " + describe(path.component, path.component_index) +
                              " (it has " + std::to_string(have) + " of that type)"};
        }
        const std::string where = "component " + describe(path.component, path.component_index) + " of node '" +
                                  n->name() + "'";
        if (c == n->animated_model_component() && path.attribute == "Morphs")
            return resolve_morph(*n->animated_model_component(), path, type_index, where);

        if (!path.sub.empty()) return no_sub_attribute(path, where);
        if (c->reflected()) {
            auto member = c->reflect(path.attribute, type_index, where);
            if (!member) return member.error();
            attribute_handle h;
            h.target = attribute_handle::kind::member;
            h.type_index = type_index;
            h.member = *member;
            return h;
        }
        value_type* v = c->find_attribute_mutable(path.attribute);
        if (!v)
            return status{errc::unresolved_binding, where + " has no attribute '" + std::string(path.attribute) + "'"};
        if (v->index() != type_index)
            return mismatch("attribute '" + std::string(path.attribute) + "' of " + where, v->index(), type_index);
        return value_handle(*v, type_index);
    }

    /// Writes `value` (of the resolved type) through h. A value whose type no longer matches
    /// the target (the user changed an attribute's type since resolution) is dropped.
    void write_attribute(const attribute_handle& h, const value_type& value) const {
        using kind = typename attribute_handle::kind;
        switch (h.target) {
        case kind::none: return;
        case kind::position:
            if constexpr (ValueTypes::template contains<glm::vec3>)
                if (const auto* p = std::get_if<glm::vec3>(&value)) h.node->set_position(*p);
            return;
        case kind::rotation:
            if constexpr (ValueTypes::template contains<glm::quat>)
                if (const auto* q = std::get_if<glm::quat>(&value)) h.node->set_rotation(*q);
            return;
        case kind::scale:
            if constexpr (ValueTypes::template contains<glm::vec3>)
                if (const auto* s = std::get_if<glm::vec3>(&value)) h.node->set_scale(*s);
            return;
        case kind::name:
            if constexpr (ValueTypes::template contains<std::string>)
                if (const auto* s = std::get_if<std::string>(&value)) h.node->set_name(*s);
            return;
        case kind::value:
            if (h.value->index() == value.index()) *h.value = value;
            return;
        case kind::morph:
            if constexpr (ValueTypes::template contains<float>) {
                // Bounds-checked because morph_weights() can be resized without a version bump.
                auto& weights = h.model->morph_weights();
                if (const auto* w = std::get_if<float>(&value); w && h.index < weights.size()) weights[h.index] = *w;
            }
            return;
        case kind::member: h.member.assign(value); return;
        }
    }

    std::uint64_t structure_version() const noexcept { return scene_->structure_version(); }

private:
    result<attribute_handle> resolve_node_attribute(node_type& n, const attribute_path& path, std::size_t type_index) {
        using kind = typename attribute_handle::kind;
        const std::string where = "node '" + n.name() + "'";
        const std::string_view attr = path.attribute;
        if (attr == "Variables") return resolve_variable(n, path, type_index, where);
        if (!path.sub.empty() && (attr == "Position" || attr == "Rotation" || attr == "Scale" || attr == "Name"))
            return no_sub_attribute(path, where);
        if (attr == "Position") return node_handle_of<glm::vec3>(n, kind::position, type_index, where);
        if (attr == "Rotation") return node_handle_of<glm::quat>(n, kind::rotation, type_index, where);
        if (attr == "Scale") return node_handle_of<glm::vec3>(n, kind::scale, type_index, where);
        if (attr == "Name") return node_handle_of<std::string>(n, kind::name, type_index, where);
        return status{errc::unresolved_binding, where + " has no attribute '" + std::string(attr) +
                                                    "' (node attributes: Position, Rotation, Scale, Name, Variables)"};
    }

    result<attribute_handle> resolve_variable(node_type& n, const attribute_path& path, std::size_t type_index,
                                              const std::string& where) {
        if (path.sub.empty())
            return status{errc::unresolved_binding, "attribute 'Variables' of " + where + " needs a variable name"};
        value_type& v = n.ensure_variable(path.sub, type_index);
        if (v.index() != type_index)
            return mismatch("variable '" + std::string(path.sub) + "' of " + where, v.index(), type_index);
        return value_handle(v, type_index);
    }

    result<attribute_handle> resolve_morph(animated_model_type& model, const attribute_path& path,
                                           std::size_t type_index, const std::string& where) {
        if (path.sub.empty())
            return status{errc::unresolved_binding, "attribute 'Morphs' of " + where + " needs a morph index"};
        std::size_t index = 0;
        const char* first = path.sub.data();
        const char* last = first + path.sub.size();
        const auto [end, ec] = std::from_chars(first, last, index);
        if (ec != std::errc{} || end != last)
            return status{errc::unresolved_binding,
                          "morph index '" + std::string(path.sub) + "' of " + where + " is not a decimal number"};
        if (index >= model.morph_count())
            return status{errc::unresolved_binding, where + " has no morph " + std::to_string(index) + " (it has " +
                                                        std::to_string(model.morph_count()) + ")"};
        if (auto s = expect<float>("morph " + std::to_string(index) + " of " + where, type_index); !s) return s;
        attribute_handle h;
        h.target = attribute_handle::kind::morph;
        h.type_index = type_index;
        h.model = &model;
        h.index = index;
        return h;
    }

    template <class T>
    static result<attribute_handle> node_handle_of(node_type& n, typename attribute_handle::kind k,
                                                   std::size_t type_index, const std::string& where) {
        if (auto s = expect<T>("attribute '" + std::string(kind_name(k)) + "' of " + where, type_index); !s) return s;
        attribute_handle h;
        h.target = k;
        h.type_index = type_index;
        h.node = &n;
        return h;
    }

    static attribute_handle value_handle(value_type& v, std::size_t type_index) {
        attribute_handle h;
        h.target = attribute_handle::kind::value;
        h.type_index = type_index;
        h.value = &v;
        return h;
    }

    /// The target holds a T; the track must too.
    template <class T>
    static status expect(const std::string& what, std::size_t type_index) {
        if constexpr (!ValueTypes::template contains<T>) {
            return {errc::type_mismatch, what + " has type " + std::string(value_type_name<T>()) +
                                             ", which is not in the value type list"};
        } else {
            if (type_index == ValueTypes::template index_of<T>) return {};
            return mismatch(what, ValueTypes::template index_of<T>, type_index);
        }
    }

    static status mismatch(const std::string& what, std::size_t have, std::size_t want) {
        return {errc::type_mismatch, what + " has type " + type_name(have) + " but the track has type " + type_name(want)};
    }

    static status no_sub_attribute(const attribute_path& path, const std::string& where) {
        return {errc::unresolved_binding, "attribute '" + std::string(path.attribute) + "' of " + where +
                                              " has no sub-attribute '" + std::string(path.sub) + "'"};
    }

    static std::string type_name(std::size_t index) {
        return value_type_name_at(static_cast<const ValueTypes*>(nullptr), index);
    }

    static std::string describe(std::string_view component_name, std::size_t index) {
        // Built by appending: g++ 12 reports a false -Wrestrict on "'" + std::string(...) at -O2+.
        std::string text;
        text.append("'").append(component_name).append("' #").append(std::to_string(index));
        return text;
    }

    static const char* kind_name(typename attribute_handle::kind k) noexcept {
        using kind = typename attribute_handle::kind;
        switch (k) {
        case kind::position: return "Position";
        case kind::rotation: return "Rotation";
        case kind::scale: return "Scale";
        case kind::name: return "Name";
        case kind::value: return "value";
        case kind::morph: return "Morphs";
        case kind::member: return "member";
        case kind::none: break;
        }
        return "none";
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
    animation_ref(const Animation* animation) noexcept : ptr_(animation) {}
    animation_ref(const Animation& animation) noexcept : ptr_(&animation) {}
    template <class A>
        requires std::is_convertible_v<A*, const Animation*>
    animation_ref(const std::shared_ptr<A>& animation) noexcept : ptr_(animation.get()) {}

    const Animation* get() const noexcept { return ptr_; }

private:
    const Animation* ptr_;
};

}  // namespace anim
// ---- end anim/controller/animation_ref.hpp ----
// ---- begin anim/controller/binding.hpp ----
// Track bindings: which scene target each track of each playing instance writes, resolved
// once (names, paths and searches happen here, never per frame) and the per-frame blending
// of all instances into those targets (SPEC §5).


#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace anim {

/// One playing instance: its parameters plus the cached bindings and key hints of its tracks
/// (parallel to the animation's track lists).
template <class Parameters>
struct controller_instance {
    using value_type = typename Parameters::animation_type::value_type;

    explicit controller_instance(Parameters p) : params(std::move(p)) {}

    Parameters params;
    bool remove = false;
    bool bound = false;  ///< false until resolved, and again after a start bone or blend mode change
    std::vector<frame_hint> transform_hints, variant_hints;
    std::vector<std::uint32_t> transform_targets;  ///< node target, bone_flag | bone target, or no_target
    std::vector<std::uint32_t> variant_targets;
    std::vector<value_type> variant_references;    ///< first keys, for additive blending
};

template <class Adapter>
class binding_table {
public:
    using node_handle = typename Adapter::node_handle;
    using skeleton_handle = typename Adapter::skeleton_handle;
    using attribute_handle = typename Adapter::attribute_handle;
    using value_type = typename Adapter::value_types::variant;

    static constexpr std::uint32_t no_target = 0xFFFFFFFFu;
    static constexpr std::uint32_t bone_flag = 0x80000000u;

    const std::vector<status>& errors() const noexcept { return errors_; }

    /// Brings the bindings up to date: everything is re-resolved when the scene's structure
    /// changed; otherwise only instances that are new, changed their start bone or blend
    /// mode, or whose animation's track lists no longer match the cached ones.
    template <class Instances>
    void refresh(Adapter& a, node_handle root, Instances& instances) {
        if (!initialised_ || a.structure_version() != version_) {
            nodes_.clear();
            bones_.clear();
            variants_.clear();
            initialised_ = false;
            for (auto& inst : instances) bind(a, root, inst);
            return;
        }
        for (auto& inst : instances) {
            const auto& animation = *inst.params.animation();
            if (!inst.bound || inst.transform_targets.size() != animation.transform_tracks().size() ||
                inst.variant_targets.size() != animation.variant_tracks().size())
                bind(a, root, inst);
        }
    }

    /// Resolves every track of one instance. Unresolvable tracks are reported once.
    template <class Instance>
    void bind(Adapter& a, node_handle root, Instance& inst) {
        if (!initialised_) {
            skeleton_ = a.skeleton(root);
            version_ = a.structure_version();
            initialised_ = true;
        }
        const auto& params = inst.params;
        const auto& animation = *params.animation();
        const std::size_t transform_count = animation.transform_tracks().size();
        const std::size_t variant_count = animation.variant_tracks().size();
        inst.transform_hints.assign(transform_count, frame_hint{});
        inst.variant_hints.assign(variant_count, frame_hint{});
        inst.transform_targets.assign(transform_count, no_target);
        inst.variant_targets.assign(variant_count, no_target);
        inst.variant_references.assign(variant_count, value_type{});
        inst.bound = true;

        // Start bone: a bone of the skeleton, else a node below the controller's node.
        node_handle search_root = root;
        bool start_ok = true;
        if (!params.start_bone.empty()) {
            search_root = find_start(a, root, params.start_bone);
            if (search_root == node_handle{}) {
                start_ok = false;
                report("start bone '" + params.start_bone + "'",
                       {errc::unresolved_binding, "animation '" + animation.name() + "': start bone '" +
                                                      params.start_bone + "' not found; its transform tracks are skipped"});
            }
        }

        std::size_t j = 0;
        for (const auto& track : animation.transform_tracks()) {
            if (start_ok) inst.transform_targets[j] = bind_transform(a, root, search_root, params.start_bone, track.name());
            ++j;
        }
        j = 0;
        for (const auto& track : animation.variant_tracks()) {
            inst.variant_targets[j] = bind_variant(a, root, track.name(), track.type_index());
            if (params.blend_mode == blend_mode::additive) inst.variant_references[j] = track.reference();
            ++j;
        }
    }

    /// Blends every instance's plain-node and variant tracks and writes the results.
    template <class Policies, class Instances>
    void apply_nodes(Adapter& a, Instances& instances) {
        for (auto& t : nodes_) t.written = channel::none;
        for (auto& t : variants_) t.written = false;
        using blending = typename Policies::blending;
        for (auto& inst : instances) {
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f)) continue;
            const auto& animation = *inst.params.animation();
            std::size_t j = 0;
            for (const auto& track : animation.transform_tracks()) {
                const std::uint32_t target = inst.transform_targets[j];
                if (target != no_target && !(target & bone_flag)) {
                    auto& t = nodes_[target];
                    blend_transform<blending>(t.value, t.written, track, inst.transform_hints[j], inst.params, w);
                }
                ++j;
            }
            j = 0;
            for (const auto& track : animation.variant_tracks()) {
                const std::uint32_t target = inst.variant_targets[j];
                if (target != no_target)
                    blend_variant<blending>(variants_[target], track, inst.variant_hints[j], inst.variant_references[j],
                                            inst.params, w);
                ++j;
            }
        }
        for (auto& t : nodes_)
            if (t.written != channel::none) a.set_local_transform(t.node, merge(a.local_transform(t.node), t.value, t.written));
        for (auto& t : variants_)
            if (t.written) a.write_attribute(t.handle, t.value);
    }

    /// Blends every instance's bone tracks into the skeleton pose.
    template <class Policies, class Instances>
    void apply_bones(Adapter& a, Instances& instances) {
        // Deferred evaluation may run after the scene changed or before new instances were
        // bound; stale bone indices must not reach the adapter, so wait for the next refresh.
        if (bones_.empty() || !initialised_ || a.structure_version() != version_) return;
        for (auto& t : bones_) t.written = channel::none;
        using blending = typename Policies::blending;
        for (auto& inst : instances) {
            const float w = std::clamp(inst.params.weight, 0.0f, 1.0f);
            if (!(w > 0.0f) || !inst.bound ||
                inst.transform_targets.size() != inst.params.animation()->transform_tracks().size())
                continue;
            std::size_t j = 0;
            for (const auto& track : inst.params.animation()->transform_tracks()) {
                const std::uint32_t target = inst.transform_targets[j];
                if (target != no_target && (target & bone_flag)) {
                    auto& t = bones_[target & ~bone_flag];
                    blend_transform<blending>(t.value, t.written, track, inst.transform_hints[j], inst.params, w);
                }
                ++j;
            }
        }
        for (auto& t : bones_)
            if (t.written != channel::none)
                a.set_bone_pose(skeleton_, t.bone, merge(a.bone_pose(skeleton_, t.bone), t.value, t.written));
    }

private:
    struct node_target {
        node_handle node;
        transform value;
        channel written = channel::none;
    };
    struct bone_target {
        std::size_t bone;
        transform value;
        channel written = channel::none;
    };
    struct variant_target {
        std::string key;
        std::size_t type_index;
        attribute_handle handle;
        value_type value;
        value_type scratch;
        bool written = false;
    };

    static transform merge(transform current, const transform& value, channel written) {
        if (has_channel(written, channel::position)) current.position = value.position;
        if (has_channel(written, channel::rotation)) current.rotation = value.rotation;
        if (has_channel(written, channel::scale)) current.scale = value.scale;
        return current;
    }

    template <class Blending, class Params>
    static void blend_transform(transform& acc, channel& written, const transform_track& track, frame_hint& hint,
                                const Params& p, float w) {
        if (track.empty()) return;  // contributes nothing, not even as a first writer
        const channel mask = track.channels();
        transform sample = acc;
        track.sample(p.get_time(), p.animation()->length(), p.looped, hint, sample, mask);
        const float weights[3] = {w * track.weight(channel::position), w * track.weight(channel::rotation),
                                  w * track.weight(channel::scale)};
        // Only channels this track has and whose weight is positive take part.
        const auto active = [&](channel c, int slot) { return has_channel(mask, c) && weights[slot] > 0.0f; };
        if (p.blend_mode == blend_mode::additive) {
            // Additive needs something written before; the reference is the first key.
            const transform reference = track.reference();
            if (active(channel::position, 0) && has_channel(written, channel::position))
                Blending::add(acc.position, sample.position, reference.position, weights[0]);
            if (active(channel::rotation, 1) && has_channel(written, channel::rotation))
                Blending::add(acc.rotation, sample.rotation, reference.rotation, weights[1]);
            if (active(channel::scale, 2) && has_channel(written, channel::scale))
                Blending::add(acc.scale, sample.scale, reference.scale, weights[2]);
            return;
        }
        const auto lerp = [&](channel c, auto& value, const auto& sampled, float cw) {
            if (!has_channel(written, c)) {
                value = sampled;  // the first writer sets the value at full weight
                written = written | c;
            } else {
                Blending::lerp(value, sampled, cw, false);
            }
        };
        if (active(channel::position, 0)) lerp(channel::position, acc.position, sample.position, weights[0]);
        if (active(channel::rotation, 1)) lerp(channel::rotation, acc.rotation, sample.rotation, weights[1]);
        if (active(channel::scale, 2)) lerp(channel::scale, acc.scale, sample.scale, weights[2]);
    }

    template <class Blending, class Track, class Params>
    static void blend_variant(variant_target& t, const Track& track, frame_hint& hint, const value_type& reference,
                              const Params& p, float w) {
        const float cw = w * track.weight();
        if (!(cw > 0.0f) || track.empty()) return;
        track.sample(p.get_time(), p.animation()->length(), p.looped, hint, t.scratch);
        const bool additive = p.blend_mode == blend_mode::additive;
        const bool step = track.effective_mode() == interpolation::step;
        std::visit(
            [&]<class T>(const T& sampled) {
                T* value = std::get_if<T>(&t.value);
                if (additive) {
                    if (t.written && value) Blending::add(*value, sampled, std::get<T>(reference), cw);
                } else if (!t.written || !value) {
                    if (value) *value = sampled;
                    else t.value.template emplace<T>(sampled);
                    t.written = true;
                } else {
                    Blending::lerp(*value, sampled, cw, step);
                }
            },
            t.scratch);
    }

    // --- resolution (bind time only) ---------------------------------------------------------

    static node_handle find_descendant(const Adapter& a, node_handle parent, std::string_view name) {
        const std::size_t count = a.child_count(parent);
        for (std::size_t i = 0; i < count; ++i) {
            const node_handle child = a.child(parent, i);
            if (std::string_view(a.name(child)) == name) return child;
            if (const node_handle found = find_descendant(a, child, name); found != node_handle{}) return found;
        }
        return {};
    }

    static node_handle find_child(const Adapter& a, node_handle parent, std::string_view name) {
        const std::size_t count = a.child_count(parent);
        for (std::size_t i = 0; i < count; ++i)
            if (const node_handle child = a.child(parent, i); std::string_view(a.name(child)) == name) return child;
        return {};
    }

    static bool is_within(const Adapter& a, node_handle n, node_handle ancestor) {
        for (; n != node_handle{}; n = a.parent(n))
            if (n == ancestor) return true;
        return false;
    }

    std::size_t find_bone(const Adapter& a, std::string_view name) const {
        if (skeleton_ == skeleton_handle{}) return npos;
        const std::size_t count = a.bone_count(skeleton_);
        for (std::size_t i = 0; i < count; ++i)
            if (std::string_view(a.name(a.bone_node(skeleton_, i))) == name) return i;
        return npos;
    }

    std::size_t bone_of_node(const Adapter& a, node_handle n) const {
        if (skeleton_ == skeleton_handle{}) return npos;
        const std::size_t count = a.bone_count(skeleton_);
        for (std::size_t i = 0; i < count; ++i)
            if (a.bone_node(skeleton_, i) == n) return i;
        return npos;
    }

    node_handle find_start(const Adapter& a, node_handle root, std::string_view name) const {
        if (const std::size_t bone = find_bone(a, name); bone != npos) return a.bone_node(skeleton_, bone);
        if (std::string_view(a.name(root)) == name) return root;
        return find_descendant(a, root, name);
    }

    std::uint32_t node_target_for(const Adapter& a, node_handle n) {
        if (const std::size_t bone = bone_of_node(a, n); bone != npos) return bone_target_for(bone);
        for (std::size_t i = 0; i < nodes_.size(); ++i)
            if (nodes_[i].node == n) return static_cast<std::uint32_t>(i);
        nodes_.push_back({n, a.local_transform(n), channel::none});
        return static_cast<std::uint32_t>(nodes_.size() - 1);
    }

    std::uint32_t bone_target_for(std::size_t bone) {
        for (std::size_t i = 0; i < bones_.size(); ++i)
            if (bones_[i].bone == bone) return static_cast<std::uint32_t>(i) | bone_flag;
        bones_.push_back({bone, transform{}, channel::none});
        return static_cast<std::uint32_t>(bones_.size() - 1) | bone_flag;
    }

    /// Empty name: the controller's node. A track named like the start bone: the start bone.
    /// Otherwise a skeleton bone of that name (inside the start bone's sub-tree, if any) wins;
    /// else the first descendant of that name, depth-first pre-order.
    std::uint32_t bind_transform(const Adapter& a, node_handle root, node_handle search_root,
                                 const std::string& start_bone, const std::string& name) {
        if (name.empty()) return node_target_for(a, root);
        if (!start_bone.empty() && name == start_bone) return node_target_for(a, search_root);
        if (const std::size_t bone = find_bone(a, name); bone != npos) {
            if (start_bone.empty() || is_within(a, a.bone_node(skeleton_, bone), search_root))
                return bone_target_for(bone);
        }
        if (const node_handle n = find_descendant(a, search_root, name); n != node_handle{})
            return node_target_for(a, n);
        report("transform track '" + name + "'",
               {errc::unresolved_binding, "transform track '" + name + "': no node or bone of that name under '" +
                                              std::string(a.name(search_root)) + "'"});
        return no_target;
    }

    std::uint32_t bind_variant(Adapter& a, node_handle root, const std::string& name, std::size_t type_index) {
        for (std::size_t i = 0; i < variants_.size(); ++i)
            if (variants_[i].key == name && variants_[i].type_index == type_index) return static_cast<std::uint32_t>(i);
        const std::string who = "variant track '" + name + "'";
        auto path = parse_attribute_path(name);
        if (!path) {
            report(who, path.error());
            return no_target;
        }
        node_handle n = root;
        for (std::string_view part : path->nodes) {
            n = find_child(a, n, part);
            if (n == node_handle{}) {
                report(who, {errc::unresolved_binding, who + ": node '" + std::string(part) + "' not found"});
                return no_target;
            }
        }
        auto handle = a.resolve_attribute(n, *path, type_index);
        if (!handle) {
            report(who, {handle.error().code(), who + ": " + handle.error().message()});
            return no_target;
        }
        variants_.push_back({name, type_index, *handle, value_type{}, value_type{}, false});
        return static_cast<std::uint32_t>(variants_.size() - 1);
    }

    void report(std::string key, status s) {
        if (std::find(reported_.begin(), reported_.end(), key) != reported_.end()) return;
        reported_.push_back(std::move(key));
        errors_.push_back(std::move(s));
    }

    std::vector<node_target> nodes_;
    std::vector<bone_target> bones_;
    std::vector<variant_target> variants_;
    skeleton_handle skeleton_{};
    std::uint64_t version_ = 0;
    bool initialised_ = false;
    std::vector<std::string> reported_;
    std::vector<status> errors_;
};

}  // namespace anim
// ---- end anim/controller/binding.hpp ----
// ---- begin anim/controller/basic_animation_controller.hpp ----
// The animation controller: schedules, fades, layers and blends animation instances on the
// sub-tree of one scene node (SPEC §3–§5). It is a template over a scene adapter (how to talk
// to the scene graph) and a policy bundle (scheduling, fading, blending, bone evaluation).
//
// Errors never throw: calls that can fail return a status, npos or false, remember the
// status in last_error() and pass it to the error callback if one is set.


#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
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
        animation_ptr animation;        ///< keeps the payload alive even if the instance is gone
        std::size_t instance_index = 0; ///< the instance's instance_index (not its list position)
        const trigger_type* trigger = nullptr;
    };
    using trigger_callback = std::function<void(basic_animation_controller&, const trigger_event&)>;
    using error_callback = std::function<void(const status&)>;

    static constexpr std::size_t npos = anim::npos;

    /// Animates `node` and its descendants through `adapter`.
    basic_animation_controller(Adapter adapter, node_handle node) : adapter_(std::move(adapter)), node_(node) {}

    /// Convenience for adapters built from a scene object: `controller(scene, node)`.
    template <class Scene, class Node>
        requires(std::constructible_from<Adapter, Scene&> && std::convertible_to<Node*, node_handle>)
    basic_animation_controller(Scene& scene, Node& node) : adapter_(scene), node_(&node) {}
    /// Same, with the node given as a handle: `controller(scene, &node)`.
    template <class Scene>
        requires(std::constructible_from<Adapter, Scene&> && !std::same_as<std::remove_cv_t<Scene>, Adapter>)
    basic_animation_controller(Scene& scene, node_handle node) : adapter_(scene), node_(node) {}

    basic_animation_controller(const basic_animation_controller&) = delete;
    basic_animation_controller& operator=(const basic_animation_controller&) = delete;

    Adapter& adapter() noexcept { return adapter_; }
    node_handle node() const noexcept { return node_; }

    void set_trigger_callback(trigger_callback callback) { on_trigger_ = std::move(callback); }
    void set_error_callback(error_callback callback) { on_error_ = std::move(callback); }
    /// The status of the most recent failed call (ok if none failed yet).
    const status& last_error() const noexcept { return last_error_; }
    /// Track bindings that could not be resolved, each reported once (track name and reason).
    const std::vector<status>& binding_errors() const noexcept { return bindings_.errors(); }

    // --- low-level API -----------------------------------------------------------------

    std::size_t get_num_animations() const noexcept { return instances_.size(); }

    /// The parameters at list position `index`, or "none" (has_value() false, null
    /// animation) when out of range.
    parameters_lookup<parameters> get_animation_parameters(std::size_t index) const {
        if (index >= instances_.size()) return {};
        return parameters_lookup<parameters>(instances_[index].params);
    }

    /// Appends an instance; the controller assigns its instance index. Returns its position,
    /// or npos if the parameters are invalid.
    std::size_t add_animation(parameters p) {
        if (auto s = p.validate(); !s) return report_error(std::move(s)), npos;
        p.instance_index = free_instance_index(p.animation().get());
        instances_.emplace_back(std::move(p));  // bound lazily, on the next update or apply
        reserve_trigger_events();
        return instances_.size() - 1;
    }

    /// Replaces the parameters of instance `index`; animation and instance index must stay.
    status update_animation(std::size_t index, const parameters& p) {
        if (index >= instances_.size()) return fail(out_of_range("update_animation", index));
        auto& inst = instances_[index];
        if (p.animation() != inst.params.animation())
            return fail({errc::invalid_argument, "update_animation: instance " + std::to_string(index) +
                                                     " plays another animation; the animation cannot change"});
        if (p.instance_index != inst.params.instance_index)
            return fail({errc::invalid_argument, "update_animation: instance index of instance " + std::to_string(index) +
                                                     " is " + std::to_string(inst.params.instance_index) +
                                                     " and cannot change to " + std::to_string(p.instance_index)});
        if (auto s = p.validate(); !s) return fail(std::move(s));
        const bool rebind = p.start_bone != inst.params.start_bone || p.blend_mode != inst.params.blend_mode;
        inst.params = p;
        if (rebind) inst.bound = false;
        return {};
    }

    /// Removes instance `index` at once.
    status remove_animation(std::size_t index) {
        if (index >= instances_.size()) return fail(out_of_range("remove_animation", index));
        instances_.erase(instances_.begin() + static_cast<std::ptrdiff_t>(index));
        return {};
    }

    // --- medium-level API --------------------------------------------------------------

    /// Highest list position playing `animation`, or npos.
    std::size_t find_last_animation(ref animation) const noexcept {
        for (std::size_t i = instances_.size(); i-- > 0;)
            if (instances_[i].params.animation().get() == animation.get()) return i;
        return npos;
    }
    /// Highest list position playing `animation` in `layer`, or npos.
    std::size_t find_last_animation(ref animation, unsigned layer) const noexcept {
        for (std::size_t i = instances_.size(); i-- > 0;)
            if (instances_[i].params.animation().get() == animation.get() && instances_[i].params.layer == layer)
                return i;
        return npos;
    }
    parameters_lookup<parameters> get_last_animation_parameters(ref animation) const {
        return get_animation_parameters(find_last_animation(animation));
    }
    bool is_playing(ref animation) const noexcept { return find_last_animation(animation) != npos; }

    /// Appends a new instance; with fade > 0 it starts at weight 0 and reaches its target
    /// weight in `fade` seconds.
    std::size_t play_new(parameters p, float fade = 0.0f) {
        if (auto s = check_fade("play_new", fade); !s) return report_error(std::move(s)), npos;
        if (fade > 0.0f) {
            p.weight = 0.0f;
            p.target_weight_delay = fade;
        }
        return add_animation(std::move(p));
    }

    std::size_t play_new_exclusive(parameters p, float fade = 0.0f) {
        const unsigned layer = p.layer;
        const std::size_t index = play_new(std::move(p), fade);
        if (index != npos) stop_layer_except(layer, index, fade);
        return index;
    }

    /// Reuses the last instance of p's animation in p's layer (taking p's speed, its
    /// remove-on-zero-weight flag and fading to its target weight), or plays a new one.
    std::size_t play_existing(const parameters& p, float fade = 0.0f) {
        if (auto s = check_fade("play_existing", fade); !s) return report_error(std::move(s)), npos;
        if (auto s = p.validate(); !s) return report_error(std::move(s)), npos;
        const std::size_t index = find_last_animation(p.animation().get(), p.layer);
        if (index == npos) return play_new(p, fade);
        auto& existing = instances_[index].params;
        existing.speed = p.speed;
        existing.remove_on_zero_weight = p.remove_on_zero_weight;
        if (existing.target_weight != p.target_weight) {
            existing.target_weight = p.target_weight;
            existing.target_weight_delay = fade;
        }
        return index;
    }

    std::size_t play_existing_exclusive(const parameters& p, float fade = 0.0f) {
        const std::size_t index = play_existing(p, fade);
        if (index != npos) stop_layer_except(p.layer, index, fade);
        return index;
    }

    /// Fades the last instance of `animation` to `weight` over `time` seconds.
    bool fade(ref animation, float weight, float time) {
        if (!std::isfinite(weight)) return report_error({errc::non_finite, "fade: weight is not finite"}), false;
        if (auto s = check_fade("fade", time); !s) return report_error(std::move(s)), false;
        auto* p = last_params(animation);
        if (!p) return false;
        p->target_weight = weight;
        p->target_weight_delay = time;
        return true;
    }

    /// Fades out and removes the last instance of `animation`.
    bool stop(ref animation, float fade = 0.0f) {
        if (auto s = check_fade("stop", fade); !s) return report_error(std::move(s)), false;
        auto* p = last_params(animation);
        if (p) remove_delayed(*p, fade);
        return p != nullptr;
    }
    /// Fades out and removes every instance in `layer`; returns how many.
    std::size_t stop_layer(unsigned layer, float fade = 0.0f) { return stop_if("stop_layer", fade, [&](std::size_t i) { return instances_[i].params.layer == layer; }); }
    /// Like stop_layer but keeps the instance at list position `except`.
    std::size_t stop_layer_except(unsigned layer, std::size_t except, float fade = 0.0f) {
        return stop_if("stop_layer_except", fade,
                       [&](std::size_t i) { return i != except && instances_[i].params.layer == layer; });
    }
    std::size_t stop_all(float fade = 0.0f) {
        return stop_if("stop_all", fade, [](std::size_t) { return true; });
    }

    bool update_animation_time(ref animation, float time) {
        if (!std::isfinite(time)) return report_error({errc::non_finite, "update_animation_time: time is not finite"}), false;
        auto* p = last_params(animation);
        if (p) p->set_time(time);
        return p != nullptr;
    }
    /// fade == 0 sets weight and target at once; otherwise fades to `weight` over `fade` s.
    bool update_animation_weight(ref animation, float weight, float fade = 0.0f) {
        if (!std::isfinite(weight)) return report_error({errc::non_finite, "update_animation_weight: weight is not finite"}), false;
        if (auto s = check_fade("update_animation_weight", fade); !s) return report_error(std::move(s)), false;
        auto* p = last_params(animation);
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
    bool update_animation_speed(ref animation, float speed) {
        if (!std::isfinite(speed)) return report_error({errc::non_finite, "update_animation_speed: speed is not finite"}), false;
        auto* p = last_params(animation);
        if (p) p->speed = speed;
        return p != nullptr;
    }

    // --- update ----------------------------------------------------------------------------

    /// Advances every instance by dt seconds (SPEC §3), applies them to the scene (§5) and then
    /// reports crossed triggers. dt must be finite and >= 0; otherwise nothing changes.
    status update(float dt) {
        if (!std::isfinite(dt) || dt < 0.0f)
            return fail({errc::invalid_argument, "update: dt " + std::to_string(dt) + " must be finite and >= 0"});
        using scheduling = typename Policies::scheduling;
        using fading = typename Policies::fading;

        if (!firing_) pending_triggers_.clear();
        for (auto& inst : instances_) {
            parameters& p = inst.params;
            const time_step step = scheduling::advance(p, dt);
            fading::update_weight(p, dt);
            if (step.completed) fading::begin_auto_fade_out(p, step.overtime);
            if (step.moved) collect_triggers(p, step);
            const bool completed_removal = step.completed && p.remove_on_completion && p.auto_fade_out_time == 0.0f;
            const bool zero_weight_removal =
                p.remove_on_zero_weight && p.weight < zero_weight && p.target_weight < zero_weight;
            inst.remove = completed_removal || zero_weight_removal;
        }
        std::erase_if(instances_, [](const instance_type& inst) { return inst.remove; });
        scheduling::order(instances_, [](const instance_type& inst) { return inst.params.layer; });

        apply();

        // Callbacks may change the controller, even update it: they run from a second buffer,
        // and events of a nested update() are fired by this outer loop once it finishes.
        if (!firing_ && on_trigger_) {
            firing_ = true;
            while (!pending_triggers_.empty()) {
                firing_triggers_.swap(pending_triggers_);
                for (std::size_t k = 0; k < firing_triggers_.size(); ++k) on_trigger_(*this, firing_triggers_[k]);
                firing_triggers_.clear();
            }
            firing_ = false;
            reserve_trigger_events();
        }
        return {};
    }

    /// Applies the current state to the scene without advancing time.
    void apply() {
        const std::size_t known = bindings_.errors().size();
        bindings_.refresh(adapter_, node_, instances_);
        forward_binding_errors(known);
        bindings_.template apply_nodes<Policies>(adapter_, instances_);
        if constexpr (!Policies::defer_bone_evaluation) evaluate_bones();
    }

    /// Evaluates bone tracks into the skeleton's pose. Touches only this controller's
    /// instances and skeleton, so different controllers may run it concurrently.
    void evaluate_bones() { bindings_.template apply_bones<Policies>(adapter_, instances_); }

private:
    using instance_type = controller_instance<parameters>;
    using bindings_type = binding_table<Adapter>;
    static constexpr float zero_weight = 1e-4f;

    void report_error(status s) {
        last_error_ = std::move(s);
        if (on_error_) on_error_(last_error_);
    }
    status fail(status s) {
        report_error(s);
        return s;
    }
    static status out_of_range(const char* where, std::size_t index) {
        return {errc::out_of_range, std::string(where) + ": index " + std::to_string(index) + " is out of range"};
    }
    static status check_fade(const char* where, float fade) {
        if (!std::isfinite(fade)) return {errc::non_finite, std::string(where) + ": fade time is not finite"};
        if (fade < 0.0f) return {errc::invalid_argument, std::string(where) + ": fade time " + std::to_string(fade) + " is negative"};
        return {};
    }

    void forward_binding_errors(std::size_t from) {
        for (std::size_t i = from; i < bindings_.errors().size(); ++i) report_error(bindings_.errors()[i]);
    }

    parameters* last_params(ref animation) {
        const std::size_t index = find_last_animation(animation);
        return index == npos ? nullptr : &instances_[index].params;
    }

    /// Smallest non-negative integer not used by another instance of the same animation.
    std::size_t free_instance_index(const animation_type* animation) const {
        for (std::size_t candidate = 0;; ++candidate) {
            const bool used = std::any_of(instances_.begin(), instances_.end(), [&](const instance_type& inst) {
                return inst.params.animation().get() == animation && inst.params.instance_index == candidate;
            });
            if (!used) return candidate;
        }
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
        if (auto s = check_fade(where, fade); !s) return report_error(std::move(s)), 0;
        std::size_t count = 0;
        for (std::size_t i = 0; i < instances_.size(); ++i)
            if (pred(i)) remove_delayed(instances_[i].params, fade), ++count;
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

    void collect_triggers(const parameters& p, const time_step& step) {
        const auto& animation = p.animation();
        if (animation->triggers().empty()) return;
        detail::for_each_crossed(animation->triggers(), step.from, step.to, step.forward, step.wrapped,
                                 step.full_cycle, p.time_min(), p.time_max(), [&](const trigger_type& tr) {
                                     pending_triggers_.push_back({animation, p.instance_index, &tr});
                                 });
    }

    Adapter adapter_;
    node_handle node_;
    std::vector<instance_type> instances_;
    bindings_type bindings_;
    std::vector<trigger_event> pending_triggers_, firing_triggers_;
    bool firing_ = false;
    trigger_callback on_trigger_;
    error_callback on_error_;
    status last_error_;
};

}  // namespace anim
// ---- end anim/controller/basic_animation_controller.hpp ----
// ---- begin anim/controller/animation_controller.hpp ----
// The controller on the library's embedded scene graph: what most users start with.
//   anim::scene scene; auto& actor = scene.root().create_child("Actor");
//   anim::animation_controller controller(scene, actor);


namespace anim {

template <class ValueTypes = default_value_types, class Policies = default_policies>
using basic_embedded_controller = basic_animation_controller<basic_embedded_adapter<ValueTypes>, Policies>;

using animation_controller = basic_embedded_controller<>;

}  // namespace anim
// ---- end anim/controller/animation_controller.hpp ----
// ---- end anim/anim.hpp ----
