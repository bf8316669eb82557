// SPDX-License-Identifier: MIT
#pragma once
// ozz-animation 0.16 as the compact clips' peer (docs/benchmarks.md, "Compact clips"): the
// same clip on the same skeleton, reduced by offline::AnimationOptimizer and baked by
// AnimationBuilder. Only this interface is seen by compact_bench.cpp; ozz's headers stay in
// compact_ozz.cpp.

#include <anim/core/math.hpp>
#include <anim/resource/animation.hpp>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace compact_ozz {

/// One joint of the skeleton a clip plays on (parents before children).
struct joint {
    std::string name;
    std::size_t parent = anim::npos;
    anim::transform rest;
};

class form {
public:
    virtual ~form() = default;
    /// animation.size(): ozz's own count of the runtime animation's bytes.
    virtual std::size_t bytes() const = 0;
    /// The local pose of every joint at `time` (seconds), in `joints` order.
    virtual void sample_local(float time, std::vector<anim::transform>& local) = 0;
    /// SamplingJob for instance `i` (its own context) into a shared SoA buffer.
    virtual void sample_instance(std::size_t i, float time) = 0;
};

/// Optimised with `tolerance` and `distance` (ozz's Setting), baked; `instances` contexts.
std::unique_ptr<form> make_form(const anim::animation& clip, const std::vector<joint>& joints, float tolerance,
                                float distance, std::size_t instances);

}  // namespace compact_ozz
