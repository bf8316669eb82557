// SPDX-License-Identifier: MIT
#pragma once
// Lookup of an animation's tracks by name hash in O(1), so that building an animation of n
// tracks (an importer adds them one by one, each first looking for its name) is O(n), not
// O(n^2) (docs/resource.md, "Tracks and storage").

#include <anim/core/hash.hpp>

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
        next_.reserve(next_.size() + 1);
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
