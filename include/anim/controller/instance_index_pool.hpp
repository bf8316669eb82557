// SPDX-License-Identifier: MIT
#pragma once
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
