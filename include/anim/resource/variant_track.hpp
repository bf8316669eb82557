#pragma once
// Variant track: keys {time, value} whose values all share one type from a compile-time list.
// Values live in one contiguous std::vector<T> inside a std::variant of vectors, so a track
// costs one allocation per array and sampling never converts types.

#include <anim/core/hash.hpp>
#include <anim/core/status.hpp>
#include <anim/core/type_list.hpp>
#include <anim/resource/sampling.hpp>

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
