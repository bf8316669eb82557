// SPDX-License-Identifier: MIT
#pragma once
// Bounds-checked little-endian reading of a byte span: every read either succeeds or records
// one error that names the source, the byte offset and what was being read. Used by the
// binary readers in anim/io (see docs/io.md); no read ever goes past the end.

#include <anim/core/math.hpp>
#include <anim/core/status.hpp>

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
