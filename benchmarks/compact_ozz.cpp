// ozz-animation 0.16 as the compact clips' peer (docs/benchmarks.md, "Compact clips"). Built
// only when CMake finds ozz (ANIM_OZZ_ROOT); its headers are system includes.

#include "compact_ozz.hpp"

#include <ozz/animation/offline/animation_builder.h>
#include <ozz/animation/offline/animation_optimizer.h>
#include <ozz/animation/offline/raw_animation.h>
#include <ozz/animation/offline/raw_skeleton.h>
#include <ozz/animation/offline/skeleton_builder.h>
#include <ozz/animation/runtime/animation.h>
#include <ozz/animation/runtime/sampling_job.h>
#include <ozz/animation/runtime/skeleton.h>
#include <ozz/base/maths/soa_transform.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace compact_ozz {
namespace {

[[noreturn]] void fail(const char* what) {
    std::fprintf(stderr, "compact_bench (ozz): %s\n", what);
    std::abort();
}

ozz::math::Float3 to_ozz(const glm::vec3& v) { return {v.x, v.y, v.z}; }
ozz::math::Quaternion to_ozz(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }

/// Joints are named by their index in `joints`, so that ozz's own (depth-first) order maps
/// back without relying on unique names.
void add_children(ozz::animation::offline::RawSkeleton::Joint::Children& out, const std::vector<joint>& joints,
                  std::size_t parent) {
    for (std::size_t j = 0; j < joints.size(); ++j) {
        if (joints[j].parent != parent) continue;
        auto& o = out.emplace_back();
        o.name = std::to_string(j).c_str();
        o.transform.translation = to_ozz(joints[j].rest.position);
        o.transform.rotation = to_ozz(joints[j].rest.rotation);
        o.transform.scale = to_ozz(joints[j].rest.scale);
        add_children(o.children, joints, j);
    }
}

class ozz_form final : public form {
public:
    ozz_form(const anim::animation& clip, const std::vector<joint>& joints, float tolerance, float distance,
             std::size_t instances) {
        ozz::animation::offline::RawSkeleton raw_skeleton;
        add_children(raw_skeleton.roots, joints, anim::npos);
        skeleton_ = ozz::animation::offline::SkeletonBuilder()(raw_skeleton);
        if (!skeleton_ || static_cast<std::size_t>(skeleton_->num_joints()) != joints.size())
            fail("SkeletonBuilder rejected the skeleton");
        for (const char* name : skeleton_->joint_names()) ours_.push_back(std::stoul(name));

        // Every joint gets a track in ozz's order: the clip's keys, or its rest pose.
        ozz::animation::offline::RawAnimation raw;
        raw.duration = clip.length();
        raw.tracks.resize(joints.size());
        for (std::size_t o = 0; o < joints.size(); ++o) {
            const joint& j = joints[ours_[o]];
            auto& track = raw.tracks[o];
            const anim::transform_track* source = clip.find_transform_track(j.name);
            if (source && !source->positions().empty())
                for (std::size_t k = 0; k < source->positions().size(); ++k)
                    track.translations.push_back({source->position_times()[k], to_ozz(source->positions()[k])});
            else
                track.translations.push_back({0.0f, to_ozz(j.rest.position)});
            if (source && !source->rotations().empty())
                for (std::size_t k = 0; k < source->rotations().size(); ++k)
                    track.rotations.push_back({source->rotation_times()[k], to_ozz(source->rotations()[k])});
            else
                track.rotations.push_back({0.0f, to_ozz(j.rest.rotation)});
            if (source && !source->scales().empty())
                for (std::size_t k = 0; k < source->scales().size(); ++k)
                    track.scales.push_back({source->scale_times()[k], to_ozz(source->scales()[k])});
            else
                track.scales.push_back({0.0f, to_ozz(j.rest.scale)});
        }
        if (!raw.Validate()) fail("the raw animation does not validate");
        ozz::animation::offline::AnimationOptimizer optimizer;
        optimizer.setting = ozz::animation::offline::AnimationOptimizer::Setting(tolerance, distance);
        ozz::animation::offline::RawAnimation optimized;
        if (!optimizer(raw, *skeleton_, &optimized)) fail("AnimationOptimizer failed");
        animation_ = ozz::animation::offline::AnimationBuilder()(optimized);
        if (!animation_) fail("AnimationBuilder rejected the clip");
        soa_.resize(static_cast<std::size_t>(skeleton_->num_soa_joints()));
        for (std::size_t i = 0; i < instances + 1; ++i)
            contexts_.push_back(std::make_unique<ozz::animation::SamplingJob::Context>(skeleton_->num_joints()));
    }

    std::size_t bytes() const override { return animation_->size(); }

    void sample_local(float time, std::vector<anim::transform>& local) override {
        run(*contexts_.back(), time);
        local.resize(ours_.size());
        for (std::size_t o = 0; o < ours_.size(); ++o) {
            const ozz::math::SoaTransform& soa = soa_[o / 4];
            const auto lane = [o](const ozz::math::SimdFloat4& v) {
                alignas(16) float f[4];
                ozz::math::StorePtr(v, f);
                return f[o % 4];
            };
            anim::transform& t = local[ours_[o]];
            t.position = {lane(soa.translation.x), lane(soa.translation.y), lane(soa.translation.z)};
            t.rotation =
                glm::quat(lane(soa.rotation.w), lane(soa.rotation.x), lane(soa.rotation.y), lane(soa.rotation.z));
            t.scale = {lane(soa.scale.x), lane(soa.scale.y), lane(soa.scale.z)};
        }
    }

    void sample_instance(std::size_t i, float time) override { run(*contexts_[i], time); }

private:
    void run(ozz::animation::SamplingJob::Context& context, float time) {
        ozz::animation::SamplingJob job;
        job.animation = animation_.get();
        job.context = &context;
        job.ratio = animation_->duration() > 0.0f ? time / animation_->duration() : 0.0f;
        job.output = ozz::make_span(soa_);
        if (!job.Run()) fail("SamplingJob failed");
    }

    ozz::unique_ptr<ozz::animation::Skeleton> skeleton_;
    ozz::unique_ptr<ozz::animation::Animation> animation_;
    std::vector<std::size_t> ours_;  ///< our joint index of ozz joint o
    std::vector<ozz::math::SoaTransform> soa_;
    std::vector<std::unique_ptr<ozz::animation::SamplingJob::Context>> contexts_;
};

}  // namespace

std::unique_ptr<form> make_form(const anim::animation& clip, const std::vector<joint>& joints, float tolerance,
                                float distance, std::size_t instances) {
    return std::make_unique<ozz_form>(clip, joints, tolerance, distance, instances);
}

}  // namespace compact_ozz
