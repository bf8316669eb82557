// Root motion of sync group members and ping-pong loops (docs/root_motion.md, "Sync groups"):
// a follower's motion follows the time its pose plays after the group is aligned. Clips are
// linear, so the motion over a stretch of clip time is proportional to it; every figure is
// worked out by hand next to it.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <memory>
#include <string>

namespace {

/// The leader "walk" (1.2 s, no root track, so it adds no motion) and the follower "run"
/// (0.8 s, the actor moves 3 along +x per cycle: 3.75 per second of clip time).
struct rms_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    anim::animation_controller controller{scene, node};
    std::shared_ptr<anim::animation> walk = anim_test::empty_animation("walk", 1.2f);
    std::shared_ptr<anim::animation> run = anim_test::line_animation("run", 0.8f, {3, 0, 0});

    void start(float leader_time) {
        anim::root_motion_settings s;
        s.bone = "";
        s.mode = anim::root_motion_mode::ground_translation;
        REQUIRE(controller.set_root_motion(s));
        using params = anim::animation_parameters;
        REQUIRE(controller.add_animation(params(walk).set_looped().set_sync_group("g").set_time(leader_time)) == 0);
        REQUIRE(controller.add_animation(params(run).set_looped().set_sync_group("g")) == 1);
        REQUIRE(controller.set_sync_leader("g", 0));
    }
    double clip_time(std::size_t i) const { return controller.get_animation_parameters(i)->get_time_precise(); }
    float travel(int steps, float dt) {
        float x = 0.0f;
        for (int i = 0; i < steps; ++i) {
            REQUIRE(controller.update(dt));
            x += controller.root_motion().translation.x;
        }
        return x;
    }
};

constexpr double rms_eps = 1e-5;

}  // namespace

TEST_CASE_FIXTURE(rms_fixture, "root motion x sync: a marker-aligned follower moves by the time its pose plays") {
    // Walk feet down at 0.1 and 0.5 (uneven: 0.4 s and 0.8 s apart), run at 0.05 and 0.45.
    REQUIRE(walk->add_sync_marker("left", 0.1f));
    REQUIRE(walk->add_sync_marker("right", 0.5f));
    REQUIRE(run->add_sync_marker("left", 0.05f));
    REQUIRE(run->add_sync_marker("right", 0.45f));
    start(0.2f);
    // Both weigh 1: D = (1.2 + 0.8) / 2 = 1.0 s. The run joins at the walk's place: walk 0.2 is
    // (0.2 - 0.1) / 0.4 = 0.25 from left to right, run 0.05 + 0.25 * 0.4 = 0.15 (no motion).
    REQUIRE(controller.update(0.0f));
    CHECK(clip_time(1) == doctest::Approx(0.15).epsilon(rms_eps));
    // update(0.2): phase + 0.2, walk 0.2 + 0.24 = 0.44, (0.44 - 0.1) / 0.4 = 0.85 -> run
    // 0.05 + 0.85 * 0.4 = 0.39. The schedule alone put the run at 0.15 + 0.2 * 0.8 = 0.31
    // (0.16 s: 0.6); the pose plays 0.39 - 0.15 = 0.24 s: 0.24 * 3.75 = 0.9.
    REQUIRE(controller.update(0.2f));
    CHECK(clip_time(0) == doctest::Approx(0.44).epsilon(rms_eps));
    CHECK(clip_time(1) == doctest::Approx(0.39).epsilon(rms_eps));
    CHECK(controller.root_motion().translation.x == doctest::Approx(0.9).epsilon(1e-4));
    // update(0.2): walk 0.44 + 0.24 = 0.68, between right (0.5) and left (0.1 + 1.2):
    // (0.68 - 0.5) / 0.8 = 0.225 -> run 0.45 + 0.225 * 0.4 = 0.54; 0.15 s: 0.15 * 3.75 = 0.5625.
    REQUIRE(controller.update(0.2f));
    CHECK(clip_time(1) == doctest::Approx(0.54).epsilon(rms_eps));
    CHECK(controller.root_motion().translation.x == doctest::Approx(0.5625).epsilon(1e-4));
    // Across the seam: walk 0.68 + 0.6 * 1.2 = 1.4 -> 0.2 (0.25 from left to right again) -> run
    // 0.15, having played 0.54 -> 0.8 | 0 -> 0.15 = 0.41 s: 0.41 * 3.75 = 1.5375.
    REQUIRE(controller.update(0.6f));
    CHECK(clip_time(1) == doctest::Approx(0.15).epsilon(rms_eps));
    CHECK(controller.root_motion().translation.x == doctest::Approx(1.5375).epsilon(1e-4));
    // The group is back where it started: 10 more cycles (10 s at D = 1.0 s, in 0.1 s steps)
    // bring the run 10 whole cycles: 10 * 3 = 30.
    CHECK(travel(100, 0.1f) == doctest::Approx(30.0).epsilon(1e-4));
    CHECK(clip_time(1) == doctest::Approx(0.15).epsilon(1e-4));
}

TEST_CASE_FIXTURE(rms_fixture, "root motion x sync: a phase-aligned follower moves 3 per cycle over 10 cycles") {
    start(0.0f);
    // D = 1.0 s; 10 leader cycles = 10 s in 0.07 s steps (142 steps = 9.94 s, then 0.06 s):
    // the run plays 10 cycles: 10 * 3 = 30.
    const float x = travel(142, 0.07f) + travel(1, 0.06f);
    CHECK(x == doctest::Approx(30.0).epsilon(1e-4));
}

TEST_CASE("root motion x ping-pong: there and back is 0, half a cycle the clip's displacement") {
    anim::scene scene;
    auto& node = scene.root().create_child("Actor");
    anim::animation_controller controller(scene, node);
    // 1.2 s, the actor moves 2 along +x (5/3 per second of clip time).
    auto walk = anim_test::line_animation("walk", 1.2f, {2, 0, 0});
    anim::root_motion_settings s;
    s.bone = "";
    s.mode = anim::root_motion_mode::ground_translation;
    REQUIRE(controller.set_root_motion(s));
    REQUIRE(controller.add_animation(anim::animation_parameters(walk).set_looped().set_ping_pong()) == 0);
    // Half a cycle, 0 -> 1.2 (lands on the end, one bounce): +2.
    REQUIRE(controller.update(1.2f));
    CHECK(controller.root_motion().translation.x == doctest::Approx(2.0).epsilon(1e-5));
    // The other half, 1.2 -> 0: -2.
    REQUIRE(controller.update(1.2f));
    CHECK(controller.root_motion().translation.x == doctest::Approx(-2.0).epsilon(1e-5));
    // A whole there-and-back cycle in one step, 0 -> 1.2 -> 0: 0.
    REQUIRE(controller.update(2.4f));
    CHECK(controller.root_motion().translation.x == doctest::Approx(0.0).epsilon(1e-5));
    // One bounce inside a step: 0 -> 0.3 (+0.5), then a 1.2 s step 0.3 -> 1.2 (0.9 s) -> 0.9
    // (0.3 s back): (0.9 - 0.3) * 5/3 = +1.
    REQUIRE(controller.update(0.3f));
    CHECK(controller.root_motion().translation.x == doctest::Approx(0.5).epsilon(1e-5));
    REQUIRE(controller.update(1.2f));
    CHECK(controller.get_animation_parameters(0)->get_time_precise() == doctest::Approx(0.9).epsilon(1e-5));
    CHECK(controller.root_motion().translation.x == doctest::Approx(1.0).epsilon(1e-5));
}
