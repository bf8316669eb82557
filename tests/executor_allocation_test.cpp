// The shipped executors (anim/executors/thread_pool.hpp, anim/executors/tbb.hpp) must not
// touch the heap per frame: anim::evaluate_bones through them, in steady state, allocates
// nothing on any thread (docs/executors.md).

#include <anim/anim.hpp>
#include <anim/executors/thread_pool.hpp>
#include <doctest/doctest.h>

#if defined(ANIM_HAVE_TBB)
#include <anim/executors/tbb.hpp>
#endif

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <atomic>
#include <memory>
#include <string>
#include <vector>

namespace {

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};
using deferred_controller = anim::basic_embedded_controller<anim::default_value_types, deferred_bones>;

/// Counts the allocations made while `work` runs.
template <class Work>
std::size_t allocations_during(Work&& work) {
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    work();
    anim_test::counting_allocations() = false;
    return anim_test::allocation_count().load();
}

/// A 1 s clip with one track per bone ("bone0", ...): five keys 0.25 s apart, key k at
/// x = k, rotated k / 4 rad about z.
std::shared_ptr<anim::animation> make_wave(int bones) {
    auto wave = std::make_shared<anim::animation>("wave");
    REQUIRE(wave->set_length(1.0f));
    for (int b = 0; b < bones; ++b) {
        auto& track = wave->add_transform_track("bone" + std::to_string(b));
        for (int k = 0; k < 5; ++k)
            REQUIRE(track.add_key({static_cast<float>(k) * 0.25f, glm::vec3(static_cast<float>(k), 0.0f, 0.0f),
                                   glm::angleAxis(static_cast<float>(k) * 0.25f, glm::vec3(0, 0, 1))}));
    }
    return wave;
}

}  // namespace

TEST_CASE("thread pool: evaluate_bones allocates nothing per frame in steady state") {
    constexpr int characters = 16;
    constexpr int bones = 3;
    const auto wave = make_wave(bones);

    anim::scene scene;
    std::vector<std::unique_ptr<deferred_controller>> controllers;
    std::vector<anim::scene_node*> first_bones;
    for (int c = 0; c < characters; ++c) {
        const anim_test::character character = anim_test::make_character(scene, "character" + std::to_string(c), bones);
        first_bones.push_back(character.bones[0]);
        auto& ctrl = *controllers.emplace_back(std::make_unique<deferred_controller>(scene, *character.actor));
        ctrl.play_new(anim::animation_parameters(wave).set_looped());
    }

    anim::thread_pool pool(2);
    const anim::thread_pool_executor executor{pool};
    const auto frame = [&] {
        bool ok = true;
        for (auto& c : controllers) ok = c->update(0.125f).ok() && ok;
        anim::evaluate_bones(controllers, executor);
        return ok;
    };
    for (int i = 0; i < 10; ++i) REQUIRE(frame());  // warm-up: bindings resolved, capacities settled

    // The counter sees allocations made on the pool's workers, so a zero below means zero.
    // (The pointer escapes through an atomic, so the compiler cannot elide the new/delete pair.)
    std::atomic<int> on_workers{0};
    std::atomic<int*> escaped{nullptr};
    const std::size_t job_allocations = allocations_during([&] {
        pool.parallel_for(64, [&](std::size_t) {
            delete escaped.exchange(new int(1));
            ++on_workers;
        });
    });
    delete escaped.exchange(nullptr);
    REQUIRE(on_workers.load() == 64);
    CHECK(job_allocations == 64);

    bool ok = true;
    const std::size_t frame_allocations = allocations_during([&] {
        for (int i = 0; i < 200; ++i) ok = frame() && ok;
    });
    CHECK(ok);
    CHECK(frame_allocations == 0);
    // 210 frames of 1/8 s (exact in binary) on a 1 s loop end at time 0.25: key 1, x = 1.
    for (const auto* bone : first_bones) CHECK(bone->local_transform().position.x == doctest::Approx(1.0f));
}

TEST_CASE("thread pool: update_controllers and update_and_evaluate_bones allocate nothing per frame") {
    constexpr int characters = 24;
    constexpr int bones = 3;
    const auto wave = make_wave(bones);
    REQUIRE(wave->add_trigger(0.5f, 1.0f));  // fired events must not allocate either

    anim::scene scene;
    std::vector<std::unique_ptr<deferred_controller>> controllers;
    std::vector<anim::scene_node*> first_bones;
    std::atomic<int> fired{0};
    for (int c = 0; c < characters; ++c) {
        const anim_test::character character = anim_test::make_character(scene, "character" + std::to_string(c), bones);
        first_bones.push_back(character.bones[0]);
        auto& ctrl = *controllers.emplace_back(std::make_unique<deferred_controller>(scene, *character.actor));
        ctrl.play_new(anim::animation_parameters(wave).set_looped());
        ctrl.set_trigger_callback(
            [&fired](deferred_controller&, const deferred_controller::trigger_event&) { ++fired; });
    }

    anim::thread_pool pool(1);  // one worker + the calling thread
    const anim::thread_pool_executor executor{pool};
    const auto frame = [&](int i) {
        // Alternate the two entry points; each frame advances every controller once.
        if (i % 2 == 0) return anim::update_and_evaluate_bones(controllers, 0.125f, executor).ok();
        const bool ok = anim::update_controllers(controllers, 0.125f, executor).ok();
        anim::evaluate_bones(controllers, executor);
        return ok;
    };
    for (int i = 0; i < 10; ++i) REQUIRE(frame(i));  // warm-up

    bool ok = true;
    const std::size_t frame_allocations = allocations_during([&] {
        for (int i = 0; i < 200; ++i) ok = frame(i) && ok;
    });
    CHECK(ok);
    CHECK(frame_allocations == 0);
    // 210 frames of 1/8 s on a 1 s loop from 0: time 26.25, the trigger at 0.5 crossed 26 times.
    CHECK(fired.load() == 26 * characters);
    for (const auto* bone : first_bones) CHECK(bone->local_transform().position.x == doctest::Approx(1.0f));
}

#if defined(ANIM_HAVE_TBB)
TEST_CASE("oneTBB executor: evaluate_bones and update_and_evaluate_bones call no operator new per frame") {
    constexpr int characters = 16;
    constexpr int bones = 3;
    const auto wave = make_wave(bones);

    anim::scene scene;
    std::vector<std::unique_ptr<deferred_controller>> controllers;
    std::vector<anim::scene_node*> first_bones;
    for (int c = 0; c < characters; ++c) {
        const anim_test::character character = anim_test::make_character(scene, "character" + std::to_string(c), bones);
        first_bones.push_back(character.bones[0]);
        auto& ctrl = *controllers.emplace_back(std::make_unique<deferred_controller>(scene, *character.actor));
        ctrl.play_new(anim::animation_parameters(wave).set_looped());
    }
    const anim::tbb_executor executor{};
    const auto frame = [&](int i) {
        if (i % 2 == 0) return anim::update_and_evaluate_bones(controllers, 0.125f, executor).ok();
        const bool ok = anim::update_controllers(controllers, 0.125f, executor).ok();
        anim::evaluate_bones(controllers, executor);
        return ok;
    };
    for (int i = 0; i < 10; ++i) REQUIRE(frame(i));  // warm-up: bindings, capacities, TBB's arena

    bool ok = true;
    const std::size_t frame_allocations = allocations_during([&] {
        for (int i = 0; i < 200; ++i) ok = frame(i) && ok;
    });
    CHECK(ok);
    CHECK(frame_allocations == 0);
    // 210 frames of 1/8 s on a 1 s loop end at time 0.25: key 1, x = 1.
    for (const auto* bone : first_bones) CHECK(bone->local_transform().position.x == doctest::Approx(1.0f));
}
#endif
