// SPDX-License-Identifier: MIT
#pragma once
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
