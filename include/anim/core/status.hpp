// SPDX-License-Identifier: MIT
#pragma once
// Error reporting that works with and without exceptions: every fallible call returns a
// status (or result<T>) carrying a code and a message that says what and where.

#include <anim/core/config.hpp>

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
