#pragma once
// ozz-animation as a peer of the crowd benchmark (docs/benchmarks.md, "ozz-animation as a
// peer"). Only this declaration is shared with crowd_bench.cpp, so that ozz's headers stay in
// crowd_ozz.cpp, the one translation unit built when CMake finds ozz (ANIM_OZZ_ROOT).

#include <anim/core/math.hpp>
#include <anim/executors/thread_pool.hpp>

#include <cstddef>
#include <memory>

namespace crowd_ozz {

/// The crowd of crowd_data.hpp on ozz's runtime: per character, two SamplingJobs (one cache
/// each, so forward playback stays incremental) and a 50/50 BlendingJob into a SoA local pose.
class crowd_fixture {
public:
    virtual ~crowd_fixture() = default;
    /// Advances every character by crowd_data::dt and samples and blends its pose; with a pool,
    /// characters are spread over its threads.
    virtual void frame(const anim::thread_pool_executor* pool) = 0;
    /// Joint `joint` (numbered as in crowd_data::joints()) of character `character`, converted
    /// from ozz's SoA pose. Not part of a frame: ozz users hand the SoA pose on as it is.
    virtual anim::transform joint_pose(std::size_t character, std::size_t joint) const = 0;
};

std::unique_ptr<crowd_fixture> make_crowd_fixture(std::size_t characters);

}  // namespace crowd_ozz
