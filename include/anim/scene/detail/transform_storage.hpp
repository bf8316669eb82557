// SPDX-License-Identifier: MIT
#pragma once
// Where an embedded scene keeps its nodes' local transforms: contiguous blocks owned by the
// scene, handed out in creation order (docs/scene_adapter.md, "Memory layout").

#include <anim/core/math.hpp>

#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

namespace anim::detail {

/// Fixed-size blocks of transform slots. A slot never moves while it is in use, so a node
/// can hand out `const transform&` to its own slot. Fresh slots are taken in order from the
/// last block, so nodes created one after another (a character's joints) get adjacent
/// transforms and a frame that writes them streams through memory instead of visiting one
/// heap object per node. Released slots go on an intrusive free list (no allocation on
/// release) and are reused first.
class transform_storage {
public:
    /// 1,024 transforms of 40 bytes: 40 KiB blocks. Few enough bytes for a small scene to
    /// waste; enough slots that a skeleton's joints rarely straddle two blocks (a 68-node
    /// character does in about 1 case of 15), which would cost its bone writes a pointer array
    /// (animated_model.hpp).
    static constexpr std::size_t block_size = 1024;

    transform_storage() = default;
    transform_storage(const transform_storage&) = delete;
    transform_storage& operator=(const transform_storage&) = delete;

    /// A slot holding the identity transform.
    transform* acquire();
    /// Gives `t` (from acquire(), not released since) back for reuse.
    void release(transform* t) noexcept;

    /// Slots in use.
    std::size_t size() const noexcept { return in_use_; }
    /// Slots allocated (in use or free).
    std::size_t capacity() const noexcept { return blocks_.size() * block_size; }

private:
    // A free slot holds the link to the next free slot instead of a transform. transform is
    // trivially destructible, so switching the active member needs no destructor call.
    union slot {
        transform value;
        slot* next_free;
        slot() noexcept : next_free(nullptr) {}
    };
    static_assert(std::is_trivially_destructible_v<transform>);

    std::vector<std::unique_ptr<slot[]>> blocks_;
    std::size_t used_in_last_block_ = block_size;  // no block yet: the next acquire allocates
    slot* free_ = nullptr;
    std::size_t in_use_ = 0;
};

inline transform* transform_storage::acquire() {
    slot* s = free_;
    if (s) {
        free_ = s->next_free;
    } else {
        if (used_in_last_block_ == block_size) {
            blocks_.push_back(std::unique_ptr<slot[]>(new slot[block_size]));
            used_in_last_block_ = 0;
        }
        s = &blocks_.back()[used_in_last_block_++];
    }
    ++in_use_;
    return ::new (static_cast<void*>(&s->value)) transform{};
}

inline void transform_storage::release(transform* t) noexcept {
    // value is the union's first member, so the slot starts where the transform does.
    slot* s = reinterpret_cast<slot*>(t);
    s->next_free = free_;
    free_ = s;
    --in_use_;
}

}  // namespace anim::detail
