// SPDX-License-Identifier: MIT
#pragma once
// A map keyed by an adapter's handle type, for bind-time indices (docs/controller.md,
// "Binding"): hashed when std::hash knows the handle (pointers, integers), otherwise a
// linear list, since the adapter concept only asks handles to be regular.

#include <cstddef>
#include <concepts>
#include <functional>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace anim::detail {

template <class Handle>
concept hashable_handle = requires(const Handle& h) {
    { std::hash<Handle>{}(h) } -> std::convertible_to<std::size_t>;
};

template <class Handle, class Value>
class handle_map {
public:
    /// The value stored for h, or null.
    const Value* find(const Handle& h) const {
        if constexpr (hashable_handle<Handle>) {
            const auto it = map_.find(h);
            return it == map_.end() ? nullptr : &it->second;
        } else {
            for (const auto& [key, value] : map_)
                if (key == h) return &value;
            return nullptr;
        }
    }
    /// Stores v for h unless h is there already (the first entry wins).
    void emplace(const Handle& h, Value v) {
        if constexpr (hashable_handle<Handle>) {
            map_.emplace(h, std::move(v));
        } else {
            if (!find(h)) map_.emplace_back(h, std::move(v));
        }
    }
    bool empty() const noexcept { return map_.empty(); }
    void clear() noexcept { map_.clear(); }

private:
    std::conditional_t<hashable_handle<Handle>, std::unordered_map<Handle, Value>,
                       std::vector<std::pair<Handle, Value>>>
        map_;
};

}  // namespace anim::detail
