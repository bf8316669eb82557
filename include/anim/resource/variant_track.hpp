// SPDX-License-Identifier: MIT
#pragma once
// Variant track: keys {time, value} whose values all share one type from a compile-time list.
// Values live in one contiguous std::vector<T> inside a std::variant of vectors, so a track
// costs one allocation per array and sampling never converts types. The work that depends on
// the value type (sampling, blending, reading keys) goes through a small table of functions
// per type, made where a track of that type is created: a unit that never creates a string
// track never compiles string sampling (docs/benchmarks.md, "Compile time"). For the same
// reason the key arrays are not a std::variant of vectors: they live in raw storage that the
// table creates, copies and destroys, so destroying an animation does not compile the
// destruction of 13 kinds of vector either.

#include <anim/core/config.hpp>
#include <anim/core/hash.hpp>
#include <anim/core/status.hpp>
#include <anim/core/type_list.hpp>
#include <anim/resource/interpolation.hpp>
#include <anim/resource/variant_blend.hpp>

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
