// SPDX-License-Identifier: MIT
#pragma once
// Values by name with stable addresses: node variables and component attributes.

#include <map>  // also declares std::less<>, the transparent comparator used here
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace anim::detail {

/// Values by name, shared by node variables and component attributes. Ordered and
/// node-based, so the adapter's pointers to values survive insertions.
template <class Value>
class named_values {
public:
    using map = std::map<std::string, Value, std::less<>>;

    /// Creates or overwrites; true when an existing entry changed its type, which the owner
    /// reports as a structure change (bindings were type-checked against the old type).
    bool set(std::string name, Value value) {
        if (auto it = values_.find(name); it != values_.end()) {
            const bool retyped = it->second.index() != value.index();
            it->second = std::move(value);
            return retyped;
        }
        values_.emplace(std::move(name), std::move(value));
        return false;
    }
    const Value* find(std::string_view name) const {
        const auto it = values_.find(name);
        return it == values_.end() ? nullptr : &it->second;
    }
    Value* find(std::string_view name) { return const_cast<Value*>(std::as_const(*this).find(name)); }
    template <class T>
    const T* find_as(std::string_view name) const {
        const Value* v = find(name);
        return v ? std::get_if<T>(v) : nullptr;
    }
    /// True when something was removed (a structure change: bindings may point at it).
    bool erase(std::string_view name) {
        const auto it = values_.find(name);
        if (it == values_.end()) return false;
        values_.erase(it);
        return true;
    }
    /// The entry, created as `make()` if missing.
    template <class Make>
    Value& ensure(std::string_view name, Make make) {
        if (Value* v = find(name)) return *v;
        return values_.emplace(std::string(name), make()).first->second;
    }
    const map& entries() const noexcept { return values_; }

private:
    map values_;
};

}  // namespace anim::detail
