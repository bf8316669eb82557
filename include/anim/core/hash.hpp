// SPDX-License-Identifier: MIT
#pragma once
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
