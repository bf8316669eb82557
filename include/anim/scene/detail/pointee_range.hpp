// SPDX-License-Identifier: MIT
#pragma once
// A range of references over an array of owning pointers (how nodes hand out children and
// components).

#include <compare>
#include <cstddef>
#include <iterator>
#include <type_traits>

namespace anim::detail {

/// A random-access range of T& over an array of owning pointers, so callers see nodes and
/// components rather than how they are stored. Hand-written instead of std::views::transform
/// because some compiler/library pairs (clang 14 with libstdc++ 12) reject that in headers.
template <class T, class Holder>
class pointee_range {
public:
    class iterator {
    public:
        using iterator_concept = std::random_access_iterator_tag;
        using iterator_category = std::random_access_iterator_tag;
        using value_type = std::remove_const_t<T>;
        using difference_type = std::ptrdiff_t;
        using pointer = T*;
        using reference = T&;

        iterator() = default;
        explicit iterator(const Holder* at) noexcept : at_(at) {}

        reference operator*() const noexcept { return **at_; }
        pointer operator->() const noexcept { return at_->get(); }
        reference operator[](difference_type n) const noexcept { return *at_[n]; }
        iterator& operator++() noexcept {
            ++at_;
            return *this;
        }
        iterator operator++(int) noexcept {
            iterator old = *this;
            ++at_;
            return old;
        }
        iterator& operator--() noexcept {
            --at_;
            return *this;
        }
        iterator operator--(int) noexcept {
            iterator old = *this;
            --at_;
            return old;
        }
        iterator& operator+=(difference_type n) noexcept {
            at_ += n;
            return *this;
        }
        iterator& operator-=(difference_type n) noexcept {
            at_ -= n;
            return *this;
        }
        friend iterator operator+(iterator i, difference_type n) noexcept { return i += n; }
        friend iterator operator+(difference_type n, iterator i) noexcept { return i += n; }
        friend iterator operator-(iterator i, difference_type n) noexcept { return i -= n; }
        friend difference_type operator-(iterator a, iterator b) noexcept { return a.at_ - b.at_; }
        friend bool operator==(iterator, iterator) = default;
        friend auto operator<=>(iterator, iterator) = default;

    private:
        const Holder* at_ = nullptr;
    };

    pointee_range(const Holder* first, std::size_t count) noexcept : first_(first), count_(count) {}
    iterator begin() const noexcept { return iterator(first_); }
    iterator end() const noexcept { return iterator(first_ + count_); }
    std::size_t size() const noexcept { return count_; }
    bool empty() const noexcept { return count_ == 0; }
    T& operator[](std::size_t i) const noexcept { return *first_[i]; }
    T& front() const noexcept { return *first_[0]; }
    T& back() const noexcept { return *first_[count_ - 1]; }

private:
    const Holder* first_;
    std::size_t count_;
};

}  // namespace anim::detail
