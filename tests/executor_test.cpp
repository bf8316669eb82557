// docs/design.md, "Bone evaluation": bone evaluation through an executor gives the same poses as serial evaluation,
// and deferring it leaves the skeleton alone until evaluate_bones runs.

#include <anim/anim.hpp>
#include <anim/executors/thread_pool.hpp>
#include <doctest/doctest.h>

#if defined(ANIM_HAVE_TBB)
#include <anim/executors/tbb.hpp>
#endif

#include <atomic>
#include <cstring>
#include <memory>
#include <stdexcept>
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
            auto& track = wave->add_transform_track(std::string("bone").append(std::to_string(b)));
            for (int k = 0; k < 5; ++k)
                REQUIRE(track.add_key({0.25f * static_cast<float>(k), glm::vec3(static_cast<float>(b + k)),
                                       glm::angleAxis(0.1f * static_cast<float>(k + b), glm::vec3(0, 1, 0))}));
        }
        for (int c = 0; c < 40; ++c) {
            auto& actor = scene.root().create_child(std::string("c").append(std::to_string(c)));
            auto& model = actor.add_animated_model();
            anim::scene_node* parent = &actor;
            for (int b = 0; b < 8; ++b) {
                parent = &parent->create_child(std::string("bone").append(std::to_string(b)));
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

namespace {
/// Plays `frames` frames on `threaded` through `executor` and on `reference` serially, and
/// checks after each that every bone is bit-identical and that the frame moved the bones.
template <class Executor>
void check_matches_serial(crowd& reference, crowd& threaded, const Executor& executor, int frames) {
    for (int frame = 0; frame < frames; ++frame) {
        const auto before = threaded.pose();
        if (frame % 2 == 0) {
            reference.step();
            threaded.step();
            anim::evaluate_bones(reference.controllers);
            anim::evaluate_bones(threaded.controllers, executor);
        } else {
            REQUIRE(anim::update_and_evaluate_bones(reference.controllers, 0.05f).ok());
            REQUIRE(anim::update_and_evaluate_bones(threaded.controllers, 0.05f, executor).ok());
        }
        const auto a = reference.pose(), b = threaded.pose();
        REQUIRE(a.size() == b.size());
        CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(anim::transform)) == 0);
        CHECK(std::memcmp(before.data(), b.data(), b.size() * sizeof(anim::transform)) != 0);
    }
}
}  // namespace

TEST_CASE("the shipped thread pool executor matches serial evaluation bit for bit, for any pool size") {
    static_assert(anim::bone_executor<anim::thread_pool_executor>);
    for (unsigned workers : {0u, 1u, 3u}) {
        CAPTURE(workers);
        anim::thread_pool pool(workers);
        CHECK(pool.size() == workers);
        crowd reference, threaded;
        check_matches_serial(reference, threaded, anim::thread_pool_executor{pool}, 8);
    }
}

TEST_CASE("the shipped thread pool runs every index once: chunks, nested calls and calls from two threads") {
    anim::thread_pool pool(2);
    // 1000 jobs in chunks (the executor) and one by one (the pool): each index exactly once.
    for (std::size_t count : {std::size_t{1}, std::size_t{7}, std::size_t{1000}}) {
        std::vector<std::atomic<int>> runs(count);
        anim::thread_pool_executor{pool}.run(count, [&](std::size_t i) { ++runs[i]; });
        int total = 0;
        for (auto& r : runs) total += r.load() == 1 ? 1 : 0;
        CHECK(total == static_cast<int>(count));
    }
    // A job that calls into its own pool gets the inner loop run in place: 8 x 8 = 64 runs.
    std::atomic<int> inner{0};
    pool.parallel_for(8, [&](std::size_t) { pool.parallel_for(8, [&](std::size_t) { ++inner; }); });
    CHECK(inner.load() == 64);
    // Two threads calling at once take turns: 2 x 500 x (0 + 1 + ... + 9) = 45,000.
    std::atomic<int> sum{0};
    const auto caller = [&] {
        for (int k = 0; k < 500; ++k) pool.parallel_for(10, [&](std::size_t i) { sum += static_cast<int>(i); });
    };
    std::thread other(caller);
    caller();
    other.join();
    CHECK(sum.load() == 45000);
}

TEST_CASE("the shipped thread pool executor forwards a job's exception and stays usable") {
    anim::thread_pool pool(2);
    const anim::thread_pool_executor executor{pool};
    std::atomic<int> ran{0};
    bool caught = false;
    try {
        executor.run(100, [&](std::size_t i) {
            ++ran;
            if (i == 37) throw std::runtime_error("job 37");
        });
    } catch (const std::runtime_error& e) {
        caught = true;
        CHECK(std::string(e.what()) == "job 37");
    }
    CHECK(caught);
    CHECK(ran.load() >= 1);
    CHECK(ran.load() <= 100);  // jobs not started when it threw are skipped
    std::atomic<int> after{0};
    executor.run(100, [&](std::size_t) { ++after; });
    CHECK(after.load() == 100);
}

#if defined(ANIM_HAVE_TBB)
TEST_CASE("the shipped oneTBB executor matches serial evaluation bit for bit and forwards exceptions") {
    static_assert(anim::bone_executor<anim::tbb_executor>);
    {
        crowd reference, threaded;
        check_matches_serial(reference, threaded, anim::tbb_executor{}, 8);
    }
    {
        crowd reference, threaded;
        check_matches_serial(reference, threaded, anim::tbb_executor{8}, 4);  // grain of 8 controllers
    }
    std::vector<std::atomic<int>> runs(1000);
    anim::tbb_executor{}.run(runs.size(), [&](std::size_t i) { ++runs[i]; });
    int once = 0;
    for (auto& r : runs) once += r.load() == 1 ? 1 : 0;
    CHECK(once == 1000);
    std::atomic<int> none{0};
    anim::tbb_executor{}.run(0, [&](std::size_t) { ++none; });
    CHECK(none.load() == 0);

    bool caught = false;
    try {
        anim::tbb_executor{}.run(100, [&](std::size_t i) {
            if (i == 37) throw std::runtime_error("job 37");
        });
    } catch (const std::runtime_error& e) {
        caught = true;
        CHECK(std::string(e.what()) == "job 37");
    }
    CHECK(caught);
    std::atomic<int> after{0};
    anim::tbb_executor{}.run(100, [&](std::size_t) { ++after; });
    CHECK(after.load() == 100);
}
#endif
