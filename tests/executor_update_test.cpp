// docs/design.md, "Updating many controllers": anim::update_controllers and
// anim::update_and_evaluate_bones on a real 2-thread pool leave every node exactly as serial
// updates do, count failures and report the first failing position, and keep the others
// updating.

#include <anim/anim.hpp>
#include <anim/executors/thread_pool.hpp>
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace executor_update_test {

struct deferred : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};
using deferred_controller = anim::basic_embedded_controller<anim::default_value_types, deferred>;
using immediate_controller = anim::basic_embedded_controller<>;

constexpr int bone_count = 4;
constexpr float dt = 1.0f / 16.0f;  // exact in binary, like every start time below

/// Bone b's key k (every 0.25 s): x = b + k, so at time t the bone's x is b + 4t; a prop node
/// (not a bone) moves from z = 0 to z = 2 over the second; a trigger at 0.5 s.
std::shared_ptr<anim::animation> make_walk() {
    auto a = std::make_shared<anim::animation>("walk");
    REQUIRE(a->set_length(1.0f));
    for (int b = 0; b < bone_count; ++b) {
        auto& track = a->add_transform_track("bone" + std::to_string(b));
        for (int k = 0; k < 5; ++k)
            REQUIRE(track.add_key({0.25f * static_cast<float>(k), glm::vec3(static_cast<float>(b + k), 0.0f, 0.0f),
                                   glm::angleAxis(0.1f * static_cast<float>(k + b), glm::vec3(0, 1, 0))}));
    }
    auto& prop = a->add_transform_track("prop", anim::channel::position);
    REQUIRE(prop.add_key({0.0f, glm::vec3(0.0f)}));
    REQUIRE(prop.add_key({1.0f, glm::vec3(0.0f, 0.0f, 2.0f)}));
    REQUIRE(a->add_trigger(0.5f, 1.0f));
    return a;
}

/// Characters under one scene root, each with its own controller playing `walk` looped from
/// its own start time c / 128 s. Every node of the scene is listed in `nodes`.
template <class Controller>
struct crowd {
    anim::scene scene;
    std::shared_ptr<anim::animation> walk = make_walk();
    std::vector<std::unique_ptr<Controller>> controllers;
    std::vector<anim::scene_node*> nodes;
    std::vector<int> triggers;  // per character, written only by its own controller's callback

    explicit crowd(int count) : triggers(static_cast<std::size_t>(count), 0) {
        for (int c = 0; c < count; ++c) {
            auto& actor = scene.root().create_child("character" + std::to_string(c));
            auto& model = actor.add_animated_model();
            nodes.push_back(&actor);
            anim::scene_node* parent = &actor;
            for (int b = 0; b < bone_count; ++b) {
                parent = &parent->create_child("bone" + std::to_string(b));
                model.add_bone(*parent);
                nodes.push_back(parent);
            }
            nodes.push_back(&actor.create_child("prop"));
            auto& ctrl = *controllers.emplace_back(std::make_unique<Controller>(scene, actor));
            REQUIRE(ctrl.play_new(
                        anim::animation_parameters(walk).set_looped().set_time(static_cast<float>(c) / 128.0f)) == 0);
            int& fired = triggers[static_cast<std::size_t>(c)];
            ctrl.set_trigger_callback([&fired](Controller&, const typename Controller::trigger_event&) { ++fired; });
        }
    }
    std::vector<anim::transform> pose() const {
        std::vector<anim::transform> out;
        for (const auto* n : nodes) out.push_back(n->local_transform());
        return out;
    }
};

bool same_bits(const std::vector<anim::transform>& a, const std::vector<anim::transform>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(anim::transform)) == 0;
}

/// After `frames` frames from start c / 128: t = c / 128 + frames / 16 (below 1 for the sizes
/// used), bone b at x = b + 4t, the prop at z = 2t.
template <class Crowd>
void check_hand_values(const Crowd& c, int frames) {
    const std::size_t per_character = bone_count + 2;
    for (std::size_t i = 0; i < c.controllers.size(); ++i) {
        const float t = static_cast<float>(i) / 128.0f + static_cast<float>(frames) * dt;
        for (int b = 0; b < bone_count; ++b)
            CHECK(c.nodes[i * per_character + 1 + static_cast<std::size_t>(b)]->position().x ==
                  doctest::Approx(static_cast<float>(b) + 4.0f * t));
        CHECK(c.nodes[i * per_character + per_character - 1]->position().z == doctest::Approx(2.0f * t));
    }
}

TEST_CASE("update_controllers on a 2-thread pool leaves every node as serial updates do, bit for bit") {
    constexpr int characters = 48, frames = 10;
    anim::thread_pool pool(1);  // one worker + the calling thread
    const anim::thread_pool_executor executor{pool};

    crowd<deferred_controller> serial(characters), threaded(characters), combined(characters);
    crowd<immediate_controller> immediate_serial(characters), immediate_threaded(characters);
    for (int f = 0; f < frames; ++f) {
        for (auto& c : serial.controllers) REQUIRE(c->update(dt));
        anim::evaluate_bones(serial.controllers);
        for (auto& c : immediate_serial.controllers) REQUIRE(c->update(dt));

        const auto before = threaded.pose();
        const anim::update_report updated = anim::update_controllers(threaded.controllers, dt, executor);
        CHECK(updated.ok());
        CHECK(updated.failed() == 0);
        CHECK(updated.first_failed() == anim::npos);
        anim::evaluate_bones(threaded.controllers, executor);
        CHECK(anim::update_and_evaluate_bones(combined.controllers, dt, executor).ok());
        CHECK(anim::update_controllers(immediate_threaded.controllers, dt, executor).ok());

        const auto expected = serial.pose();
        CHECK(!same_bits(before, expected));  // the frame did move the crowd
        CHECK(same_bits(threaded.pose(), expected));
        CHECK(same_bits(combined.pose(), expected));
        CHECK(same_bits(immediate_threaded.pose(), immediate_serial.pose()));
        CHECK(same_bits(immediate_serial.pose(), expected));
    }
    check_hand_values(serial, frames);
    // Every character crossed the trigger at 0.5 s once (from at most 47/128 to at least 0.625),
    // each callback ran on whichever thread updated its controller.
    for (int c = 0; c < characters; ++c) {
        CHECK(serial.triggers[static_cast<std::size_t>(c)] == 1);
        CHECK(threaded.triggers[static_cast<std::size_t>(c)] == 1);
        CHECK(combined.triggers[static_cast<std::size_t>(c)] == 1);
        CHECK(immediate_threaded.triggers[static_cast<std::size_t>(c)] == 1);
    }
}

TEST_CASE("update_and_evaluate_bones evaluates the bones of deferring controllers in the same job") {
    crowd<deferred_controller> c(3);
    const auto rest = c.pose();
    for (auto& ctrl : c.controllers) REQUIRE(ctrl->update(dt));
    // update() alone moved the props but left the bones (deferred) at rest.
    CHECK(c.nodes[1]->local_transform().position == rest[1].position);
    CHECK(c.nodes[5]->position().z == doctest::Approx(2.0f * dt));
    CHECK(anim::update_and_evaluate_bones(c.controllers, dt).ok());  // serial executor by default
    check_hand_values(c, 2);
}

TEST_CASE("update_controllers counts failures, reports the first failing position and updates the others") {
    constexpr int characters = 40, frames = 30;
    anim::thread_pool pool(1);
    const anim::thread_pool_executor executor{pool};
    crowd<deferred_controller> c(characters);

    // Position 17: a controller whose node was removed from the scene (invalid_state);
    // position 5: one built on a null node (invalid_argument). Both fail every update; the
    // report must name position 5 whichever thread reaches its failure first.
    std::vector<deferred_controller*> range;
    for (auto& ctrl : c.controllers) range.push_back(ctrl.get());
    deferred_controller null_node(anim::embedded_adapter(c.scene), nullptr);
    auto& doomed = c.scene.root().create_child("doomed");
    deferred_controller removed_node(c.scene, doomed);
    REQUIRE(c.scene.root().remove_child(doomed));
    range.insert(range.begin() + 17, &removed_node);
    range.insert(range.begin() + 5, &null_node);
    int null_errors = 0, removed_errors = 0;
    null_node.set_error_callback([&](const anim::status&) { ++null_errors; });
    removed_node.set_error_callback([&](const anim::status&) { ++removed_errors; });

    for (int f = 0; f < frames; ++f) {
        const anim::update_report r = anim::update_and_evaluate_bones(range, 1.0f / 64.0f, executor);
        CHECK(!r.ok());
        CHECK(r.failed() == 2);
        REQUIRE(r.first_failed() == 5);
        CHECK(r.first_error().code() == anim::errc::invalid_argument);
        CHECK(r.first_error().message() == null_node.last_error().message());
        CHECK(r.first_error().message().find("null") != std::string::npos);
    }
    CHECK(removed_node.last_error().code() == anim::errc::invalid_state);
    CHECK(null_errors == frames);  // each failing controller told its own callback every frame
    CHECK(removed_errors == frames);
    // Everyone else moved 30 frames of 1/64 s = 0.46875 s: bone b at b + 4t, prop at 2t.
    for (std::size_t i = 0; i < c.controllers.size(); ++i) {
        const float t = static_cast<float>(i) / 128.0f + 30.0f / 64.0f;
        CHECK(c.nodes[i * (bone_count + 2) + 1]->position().x == doctest::Approx(4.0f * t));
        CHECK(c.nodes[i * (bone_count + 2) + bone_count + 1]->position().z == doctest::Approx(2.0f * t));
    }
}

/// Calls the jobs in order on the calling thread and keeps the job count it was given.
struct counting_executor {
    std::size_t* jobs;
    template <class Job>
    void run(std::size_t count, Job&& job) const {
        *jobs = count;
        for (std::size_t i = 0; i < count; ++i) job(i);
    }
};

TEST_CASE("update_and_evaluate_bones over a thousand controllers: jobs of 16, each controller updated once") {
    // 1,034 positions: from 1,024 on a job takes 16 consecutive controllers and prefetches the
    // next ones' state (docs/benchmarks.md, "Crowd (2026-12-25)"), so 64 jobs of 16 and one
    // of 10. Four null-node controllers fail at the first position, the first and last
    // position of the second job and the very last position.
    constexpr int characters = 1030, frames = 3;
    crowd<deferred_controller> c(characters), serial(characters);
    std::vector<std::unique_ptr<deferred_controller>> failing;
    std::vector<deferred_controller*> range;
    std::size_t next = 0;
    for (std::size_t p = 0; p < 1034; ++p) {
        if (p == 0 || p == 16 || p == 31 || p == 1033)
            range.push_back(
                failing.emplace_back(std::make_unique<deferred_controller>(anim::embedded_adapter(c.scene), nullptr))
                    .get());
        else
            range.push_back(c.controllers[next++].get());
    }
    REQUIRE(next == static_cast<std::size_t>(characters));

    anim::thread_pool pool(1);
    const anim::thread_pool_executor threaded{pool};
    for (int f = 0; f < frames; ++f) {
        for (auto& ctrl : serial.controllers) REQUIRE(ctrl->update(dt));
        anim::evaluate_bones(serial.controllers);
        std::size_t jobs = 0;
        const anim::update_report r = f == 1 ? anim::update_and_evaluate_bones(range, dt, threaded)
                                             : anim::update_and_evaluate_bones(range, dt, counting_executor{&jobs});
        if (f != 1) CHECK(jobs == 65);
        CHECK(r.failed() == 4);
        CHECK(r.first_failed() == 0);
        CHECK(r.first_error().code() == anim::errc::invalid_argument);
        CHECK(same_bits(c.pose(), serial.pose()));
    }
    // Each of the others moved exactly 3 frames: from its start time i / 128, which set_time
    // clamps into the clip's [0, 1 s] (1 s from character 128 on), by 3 / 16 s, wrapped into
    // the loop (every term exact in binary); bone b at b + 4t, the prop at 2t.
    for (std::size_t i = 0; i < c.controllers.size(); ++i) {
        const float start = std::min(static_cast<float>(i) / 128.0f, 1.0f);
        const float t = std::fmod(start + 3.0f / 16.0f, 1.0f);
        CHECK(c.nodes[i * (bone_count + 2) + 2]->position().x == doctest::Approx(1.0f + 4.0f * t));
        CHECK(c.nodes[i * (bone_count + 2) + bone_count + 1]->position().z == doctest::Approx(2.0f * t));
    }
    // Below 128 controllers a job is one controller, as before.
    std::size_t small_jobs = 0;
    crowd<deferred_controller> small(48);
    CHECK(anim::update_and_evaluate_bones(small.controllers, dt, counting_executor{&small_jobs}).ok());
    CHECK(small_jobs == 48);
}

TEST_CASE("update_controllers with a bad dt fails on every controller and changes nothing") {
    anim::thread_pool pool(1);
    const anim::thread_pool_executor executor{pool};
    crowd<deferred_controller> c(12);
    CHECK(anim::update_and_evaluate_bones(c.controllers, dt, executor).ok());
    const auto before = c.pose();
    const auto times = [&] {
        std::vector<double> t;
        for (auto& ctrl : c.controllers) t.push_back(ctrl->get_animation_parameters(0)->get_time_precise());
        return t;
    };
    const auto before_times = times();
    const anim::update_report r = anim::update_controllers(c.controllers, -1.0f, executor);
    CHECK(r.failed() == 12);
    CHECK(r.first_failed() == 0);
    CHECK(r.first_error().code() == anim::errc::invalid_argument);
    CHECK(r.first_error().message().find("dt") != std::string::npos);
    CHECK(same_bits(c.pose(), before));
    CHECK(times() == before_times);
}

TEST_CASE("update_controllers on an empty range does nothing and reports success") {
    std::vector<std::unique_ptr<deferred_controller>> none;
    anim::thread_pool pool(1);
    const anim::update_report r = anim::update_and_evaluate_bones(none, dt, anim::thread_pool_executor{pool});
    CHECK(r.ok());
    CHECK(r.failed() == 0);
    CHECK(r.first_failed() == anim::npos);
    CHECK(r.first_error().ok());
}

TEST_CASE("an exception from a callback on a pool thread reaches the caller, and the pool stays usable") {
    constexpr int characters = 32;
    anim::thread_pool pool(1);
    const anim::thread_pool_executor executor{pool};
    crowd<deferred_controller> c(characters);
    // Character 29 (in the last chunk, which either thread may take) throws at the trigger.
    int thrown = 0;
    c.controllers[29]->set_trigger_callback([&](deferred_controller&, const deferred_controller::trigger_event&) {
        ++thrown;
        throw std::runtime_error("trigger callback of character 29");
    });
    bool caught = false;
    for (int f = 0; f < 10 && !caught; ++f) {
        try {
            anim::update_and_evaluate_bones(c.controllers, dt, executor).ignore();
        } catch (const std::runtime_error& e) {
            caught = true;
            CHECK(std::string(e.what()) == "trigger callback of character 29");
        }
    }
    CHECK(caught);
    CHECK(thrown == 1);
    // The pool and the controllers go on: with the callback gone every update succeeds, and
    // character 29 (whose update threw after moving its instances) shows its new time.
    c.controllers[29]->set_trigger_callback(nullptr);
    const double before = c.controllers[29]->get_animation_parameters(0)->get_time_precise();
    CHECK(anim::update_and_evaluate_bones(c.controllers, dt, executor).ok());
    CHECK(c.controllers[29]->get_animation_parameters(0)->get_time_precise() == doctest::Approx(before + dt));
}

TEST_CASE("the thread pool rethrows on the caller when jobs on both threads throw") {
    anim::thread_pool pool(1);
    std::atomic<int> inside{0};
    std::atomic<int> ran{0};
    const auto job = [&](std::size_t i) {
        ++ran;
        ++inside;
        while (inside.load() < 2) std::this_thread::yield();  // both threads are in a job
        throw std::runtime_error("job " + std::to_string(i));
    };
    bool caught = false;
    try {
        pool.parallel_for(2, job);
    } catch (const std::runtime_error& e) {
        caught = true;
        const std::string what = e.what();
        CHECK((what == "job 0" || what == "job 1"));
    }
    CHECK(caught);
    CHECK(ran.load() == 2);
    // Still usable, and a call after a failed one runs every job again.
    std::atomic<int> sum{0};
    pool.parallel_for(100, [&](std::size_t i) { sum += static_cast<int>(i); });
    CHECK(sum.load() == 4950);
}

}  // namespace executor_update_test
