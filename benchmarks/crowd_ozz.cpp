// The crowd scenario on ozz-animation's runtime jobs (docs/benchmarks.md, "ozz-animation as a
// peer"). Built only when CMake finds ozz; the skeleton and both clips come from
// crowd_data.hpp and are baked with ozz's offline builders, so ozz samples the same keys as
// every other variant.

#include "crowd_ozz.hpp"

#include "crowd_data.hpp"

#include <ozz/animation/offline/animation_builder.h>
#include <ozz/animation/offline/raw_animation.h>
#include <ozz/animation/offline/raw_skeleton.h>
#include <ozz/animation/offline/skeleton_builder.h>
#include <ozz/animation/runtime/animation.h>
#include <ozz/animation/runtime/blending_job.h>
#include <ozz/animation/runtime/sampling_job.h>
#include <ozz/animation/runtime/skeleton.h>
#include <ozz/base/maths/soa_transform.h>

#include <array>
#include <concepts>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

// ozz 0.14 renamed SamplingCache to SamplingJob::Context (job member `context`) and the bind
// pose to the rest pose. Both spellings are accepted so that this file builds against the
// measured copy and a current release alike (only the first is tested here).
namespace ozz::animation {
class SamplingCache;
}

namespace crowd_ozz {
namespace {

using namespace crowd_data;

template <class Job>
concept job_has_context = requires(Job job) {
    job.context;
};

template <class Job, bool = job_has_context<Job>>
struct sampling_state_of {
    using type = typename Job::Context;
};
template <class Job>
struct sampling_state_of<Job, false> {
    using type = ozz::animation::SamplingCache;
};
using sampling_state = sampling_state_of<ozz::animation::SamplingJob>::type;

template <class Job>
void attach(Job& job, sampling_state& state) {
    if constexpr (job_has_context<Job>)
        job.context = &state;
    else
        job.cache = &state;
}

template <class Job, class Skeleton>
void set_rest_pose(Job& job, const Skeleton& skeleton) {
    if constexpr (requires { job.rest_pose = skeleton.joint_rest_poses(); })
        job.rest_pose = skeleton.joint_rest_poses();
    else
        job.bind_pose = skeleton.joint_bind_poses();
}

constexpr std::size_t soa_joints = (joint_count + 3) / 4;

ozz::math::Float3 to_ozz(const glm::vec3& v) { return {v.x, v.y, v.z}; }
ozz::math::Quaternion to_ozz(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }

[[noreturn]] void fail(const char* what) {
    std::fprintf(stderr, "crowd_bench (ozz): %s\n", what);
    std::abort();
}

/// The raw skeleton mirrors crowd_data's joint table (children in table order).
void add_children(ozz::animation::offline::RawSkeleton::Joint::Children& out, int parent) {
    for (std::size_t j = 0; j < joint_count; ++j) {
        if (joints()[j].parent != parent) continue;
        auto& joint = out.emplace_back();
        joint.name = joints()[j].name;
        joint.transform = ozz::math::Transform::identity();
        add_children(joint.children, static_cast<int>(j));
    }
}

/// ozz orders joints its own way (depth first); tracks must follow that order.
std::vector<std::size_t> crowd_index_of_ozz_joints(const ozz::animation::Skeleton& skeleton) {
    std::vector<std::size_t> index;
    for (const char* name : skeleton.joint_names()) {
        std::size_t j = 0;
        while (j < joint_count && std::string_view(joints()[j].name) != name) ++j;
        if (j == joint_count) fail("a skeleton joint has no crowd_data counterpart");
        index.push_back(j);
    }
    return index;
}

ozz::unique_ptr<ozz::animation::Animation> bake_clip(int c, const std::vector<std::size_t>& crowd_index) {
    ozz::animation::offline::RawAnimation raw;
    raw.duration = clip_length(c);
    raw.tracks.resize(joint_count);
    for (std::size_t t = 0; t < joint_count; ++t) {
        auto& track = raw.tracks[t];
        for (int k = 0; k < clip_keys[c]; ++k) {
            const anim::transform key = clip_key(c, crowd_index[t], k);
            const float time = static_cast<float>(k) / key_rate;
            track.translations.push_back({time, to_ozz(key.position)});
            track.rotations.push_back({time, to_ozz(key.rotation)});
            track.scales.push_back({time, to_ozz(key.scale)});
        }
    }
    auto baked = ozz::animation::offline::AnimationBuilder()(raw);
    if (!baked) fail("AnimationBuilder rejected a clip");
    return baked;
}

class ozz_crowd final : public crowd_fixture {
public:
    explicit ozz_crowd(std::size_t count) : characters_(count) {
        ozz::animation::offline::RawSkeleton raw;
        add_children(raw.roots, -1);
        skeleton_ = ozz::animation::offline::SkeletonBuilder()(raw);
        if (!skeleton_ || static_cast<std::size_t>(skeleton_->num_joints()) != joint_count)
            fail("SkeletonBuilder rejected the skeleton");
        ozz_index_of_crowd_joint_.resize(joint_count);
        const std::vector<std::size_t> crowd_index = crowd_index_of_ozz_joints(*skeleton_);
        for (std::size_t t = 0; t < joint_count; ++t) ozz_index_of_crowd_joint_[crowd_index[t]] = t;
        for (int c = 0; c < 2; ++c) clips_[static_cast<std::size_t>(c)] = bake_clip(c, crowd_index);
        for (std::size_t i = 0; i < count; ++i)
            for (std::size_t c = 0; c < 2; ++c) {
                characters_[i].layers[c].time = start_time(i, static_cast<int>(c));
                characters_[i].layers[c].cache.Resize(static_cast<int>(joint_count));
            }
        frame(nullptr);  // warms the caches outside the timed loop, like the other fixtures
    }

    void frame(const anim::thread_pool_executor* pool) override {
        if (pool)
            pool->run(characters_.size(), [this](std::size_t i) { character(i); });
        else
            for (std::size_t i = 0; i < characters_.size(); ++i) character(i);
    }

    anim::transform joint_pose(std::size_t character, std::size_t joint) const override {
        const std::size_t o = ozz_index_of_crowd_joint_[joint];
        const ozz::math::SoaTransform& soa = characters_[character].pose[o / 4];
        const auto lane = [o](const ozz::math::SimdFloat4& v) {
            alignas(16) float f[4];
            ozz::math::StorePtr(v, f);
            return f[o % 4];
        };
        anim::transform t;
        t.position = {lane(soa.translation.x), lane(soa.translation.y), lane(soa.translation.z)};
        t.rotation = glm::quat(lane(soa.rotation.w), lane(soa.rotation.x), lane(soa.rotation.y), lane(soa.rotation.z));
        t.scale = {lane(soa.scale.x), lane(soa.scale.y), lane(soa.scale.z)};
        return t;
    }

private:
    /// One clip instance: its time and the sampling cache ozz keeps between frames.
    struct layer {
        double time = 0.0;
        sampling_state cache;
    };
    struct character_state {
        std::array<layer, 2> layers;
        std::array<ozz::math::SoaTransform, soa_joints> pose;  ///< blended local pose
    };

    void character(std::size_t i) {
        character_state& ch = characters_[i];
        // The sampled layers are scratch: only the blended pose is kept per character.
        std::array<std::array<ozz::math::SoaTransform, soa_joints>, 2> sampled;
        std::array<ozz::animation::BlendingJob::Layer, 2> blend_layers;
        for (std::size_t c = 0; c < 2; ++c) {
            layer& l = ch.layers[c];
            const float length = clip_length(static_cast<int>(c));
            // Same clock as the reference loop: double time, looped by subtracting the length.
            l.time += dt;
            if (l.time >= length) l.time -= length;
            ozz::animation::SamplingJob sampling;
            sampling.animation = clips_[c].get();
            attach(sampling, l.cache);
            sampling.ratio = static_cast<float>(l.time) / length;
            sampling.output = ozz::make_span(sampled[c]);
            if (!sampling.Run()) fail("SamplingJob failed");
            blend_layers[c].weight = 0.5f;
            blend_layers[c].transform = ozz::make_span(sampled[c]);
        }
        ozz::animation::BlendingJob blending;
        blending.layers = ozz::make_span(blend_layers);
        set_rest_pose(blending, *skeleton_);
        blending.output = ozz::make_span(ch.pose);
        if (!blending.Run()) fail("BlendingJob failed");
    }

    ozz::unique_ptr<ozz::animation::Skeleton> skeleton_;
    std::array<ozz::unique_ptr<ozz::animation::Animation>, 2> clips_;
    std::vector<std::size_t> ozz_index_of_crowd_joint_;
    std::vector<character_state> characters_;
};

}  // namespace

std::unique_ptr<crowd_fixture> make_crowd_fixture(std::size_t characters) {
    return std::make_unique<ozz_crowd>(characters);
}

}  // namespace crowd_ozz
