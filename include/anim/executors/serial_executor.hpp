// SPDX-License-Identifier: MIT
#pragma once
// Bone-evaluation executors run independent jobs [0, count). The serial default runs them in
// order on the calling thread; a thread-pool executor only has to provide the same call.

#include <cstddef>

namespace anim {

struct serial_executor {
    template <class Job>
    void run(std::size_t count, Job&& job) const {
        for (std::size_t i = 0; i < count; ++i) job(i);
    }
};

}  // namespace anim
