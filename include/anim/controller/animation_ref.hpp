// SPDX-License-Identifier: MIT
#pragma once
// Lets the medium-level API take an animation as a raw pointer, a reference or a shared_ptr.

#include <memory>

namespace anim {

template <class Animation>
class animation_ref {
public:
    animation_ref(const Animation* clip) noexcept : ptr_(clip) {}
    animation_ref(const Animation& clip) noexcept : ptr_(&clip) {}
    template <class A>
    requires std::is_convertible_v<A*, const Animation*> animation_ref(const std::shared_ptr<A>& clip)
    noexcept : ptr_(clip.get()) {}

    const Animation* get() const noexcept { return ptr_; }

private:
    const Animation* ptr_;
};

}  // namespace anim
