// SPDX-License-Identifier: MIT
#pragma once
// Instance indices per animation: the smallest non-negative integer no other playing
// instance of the same animation uses, in O(log n) (docs/controller.md, "Instance list and
// indices"). Scanning the instance list for each candidate made adding n instances O(n^3).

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
        if (e.free.empty()) {
            // Room for every index in use, so release() never allocates (it runs in update()).
            e.free.reserve(e.next + 1);
            return e.next++;
        }
        std::pop_heap(e.free.begin(), e.free.end(), std::greater<>{});
        const std::size_t index = e.free.back();
        e.free.pop_back();
        return index;
    }

    /// Gives `index` of `key` back. The key is forgotten when its last index goes, so a
    /// new animation at a reused address starts from 0.
    void release(const Key* key, std::size_t index) {
        const auto it = entries_.find(key);
        if (it == entries_.end()) return;
        auto& e = it->second;
        if (--e.live == 0) {
            entries_.erase(it);
            return;
        }
        e.free.push_back(index);
        std::push_heap(e.free.begin(), e.free.end(), std::greater<>{});
    }

    /// Rebuilds from the (key, index) pairs of every playing instance, for code that sets
    /// instance indices itself (restoring or replacing the whole list).
    template <class Range, class KeyOf, class IndexOf>
    void rebuild(const Range& instances, KeyOf key_of, IndexOf index_of) {
        entries_.clear();
        std::unordered_map<const Key*, std::vector<std::size_t>> used;
        for (const auto& inst : instances) used[key_of(inst)].push_back(index_of(inst));
        for (auto& [key, indices] : used) {
            std::sort(indices.begin(), indices.end());
            auto& e = entries_[key];
            e.live = indices.size();
            e.next = indices.back() + 1;
            e.free.reserve(e.next);
            std::size_t expected = 0;
            for (const std::size_t i : indices) {
                for (; expected < i; ++expected) e.free.push_back(expected);
                expected = i + 1;
            }
            std::make_heap(e.free.begin(), e.free.end(), std::greater<>{});
        }
    }

    void clear() noexcept { entries_.clear(); }

private:
    struct entry {
        std::size_t next = 0;           ///< every index >= next is free
        std::size_t live = 0;           ///< indices in use
        std::vector<std::size_t> free;  ///< min-heap of the free indices below next
    };
    std::unordered_map<const Key*, entry> entries_;
};

}  // namespace anim
