// docs/design.md, "Bone evaluation": bone evaluation through an executor gives the same poses as serial evaluation,
// and deferring it leaves the skeleton alone until evaluate_bones runs.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};
using controller = anim::basic_embedded_controller<anim::default_value_types, deferred_bones>;

/// Runs the jobs on four threads that pull indices from a shared counter, so the order of
/// evaluation differs from run to run.
struct threads_executor {
    std::atomic<std::size_t>* calls;
    template <class Job>
    void run(std::size_t count, Job&& job) const {
        std::atomic<std::size_t> next{0};
        std::vector<std::thread> threads;
        for (int t = 0; t < 4; ++t)
            threads.emplace_back([&] {
                for (std::size_t i; (i = next.fetch_add(1)) < count;) {
                    job(i);
                    calls->fetch_add(1);
                }
            });
        for (auto& t : threads) t.join();
    }
};

struct crowd {
    anim::scene scene;
    std::vector<std::unique_ptr<controller>> controllers;
    std::vector<anim::scene_node*> bones;
    std::shared_ptr<anim::animation> wave = std::make_shared<anim::animation>("wave");

    crowd() {
        REQUIRE(wave->set_length(1.0f));
        for (int b = 0; b < 8; ++b) {
            auto& track = wave->add_transform_track("bone" + std::to_string(b));
            for (int k = 0; k < 5; ++k)
                REQUIRE(track.add_key({0.25f * static_cast<float>(k), glm::vec3(static_cast<float>(b + k)),
                                       glm::angleAxis(0.1f * static_cast<float>(k + b), glm::vec3(0, 1, 0))}));
        }
        for (int c = 0; c < 40; ++c) {
            auto& actor = scene.root().create_child("c" + std::to_string(c));
            auto& model = actor.add_animated_model();
            anim::scene_node* parent = &actor;
            for (int b = 0; b < 8; ++b) {
                parent = &parent->create_child("bone" + std::to_string(b));
                model.add_bone(*parent);
                bones.push_back(parent);
            }
            auto& ctrl = *controllers.emplace_back(std::make_unique<controller>(scene, actor));
            REQUIRE(ctrl.play_new(
                        anim::animation_parameters(wave).set_looped().set_time(0.01f * static_cast<float>(c))) == 0);
        }
    }
    void step() {
        for (auto& c : controllers) REQUIRE(c->update(0.05f));
    }
    std::vector<anim::transform> pose() const {
        std::vector<anim::transform> out;
        for (const auto* b : bones) out.push_back(b->local_transform());
        return out;
    }
};

}  // namespace

TEST_CASE("bone evaluation on threads matches serial evaluation bit for bit") {
    crowd serial, threaded;
    std::atomic<std::size_t> calls{0};
    for (int frame = 0; frame < 10; ++frame) {
        serial.step();
        threaded.step();
        const auto before = threaded.pose();
        anim::evaluate_bones(serial.controllers);
        anim::evaluate_bones(threaded.controllers, threads_executor{&calls});
        const auto a = serial.pose(), b = threaded.pose();
        REQUIRE(a.size() == b.size());
        CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(anim::transform)) == 0);
        CHECK(std::memcmp(before.data(), b.data(), b.size() * sizeof(anim::transform)) != 0);  // it did work
    }
    CHECK(calls.load() == 10 * 40);  // each controller exactly once per frame
}

TEST_CASE("with deferred bone evaluation, update() leaves bones to evaluate_bones") {
    crowd c;
    const auto rest = c.pose();
    c.step();
    const auto after_update = c.pose();
    CHECK(std::memcmp(rest.data(), after_update.data(), rest.size() * sizeof(anim::transform)) == 0);
    anim::evaluate_bones(c.controllers);
    // Character 0 at time 0.05 with keys every 0.25 s: bone 0 position = lerp(0, 1, 0.2) = 0.2.
    CHECK(c.bones[0]->position().x == doctest::Approx(0.2f));
    CHECK(c.bones[1]->position().x == doctest::Approx(1.2f));  // lerp(1, 2, 0.2)
}

TEST_CASE("deferred evaluate_bones before the first update, or after the skeleton changed, is safe") {
    crowd c;
    const auto rest = c.pose();
    anim::evaluate_bones(c.controllers);  // nothing bound yet: no effect, no crash
    CHECK(std::memcmp(rest.data(), c.pose().data(), rest.size() * sizeof(anim::transform)) == 0);
    c.step();
    auto& model = *c.scene.root().child(0).animated_model_component();
    model.set_bones({});  // skeleton emptied after update, before the pose step
    anim::evaluate_bones(c.controllers);
    CHECK(c.bones[0]->position() == rest[0].position);
}

namespace {
/// Accepts only plain function pointers: evaluate_bones hands out a capturing lambda, so this
/// executor must fail the concept instead of failing deep inside evaluate_bones.
struct function_pointer_executor {
    void run(std::size_t count, void (*job)(std::size_t)) const {
        for (std::size_t i = 0; i < count; ++i) job(i);
    }
};
struct no_run_executor {};
struct generic_executor {
    template <class Job>
    void run(std::size_t count, Job&& job) const {
        for (std::size_t i = 0; i < count; ++i) job(i);
    }
};
}  // namespace

TEST_CASE("bone_executor accepts executors that take a capturing callable, rejects the rest") {
    static_assert(anim::bone_executor<anim::serial_executor>);
    static_assert(anim::bone_executor<generic_executor>);
    static_assert(!anim::bone_executor<function_pointer_executor>);
    static_assert(!anim::bone_executor<no_run_executor>);
    // The concept's probe job is what evaluate_bones passes in spirit: a callable with state.
    std::size_t total = 0;
    generic_executor{}.run(4, [&](std::size_t i) { total += i; });
    CHECK(total == 6);
}
