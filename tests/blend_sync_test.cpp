// Blend spaces kept in step (docs/blend_spaces.md, "Keeping the clips in step"): the clips
// share a sync group led by the heaviest clip, and each clip k plays at speed
// s_k = r * L_k / D* with D* = sum(b_k L_k) (b the blend weights, L the clip lengths), so every
// clip's cycle lasts D* / r. Every expected figure is worked out by hand next to it.

#include <anim/anim.hpp>
#include <anim/blend/blend_space_1d.hpp>
#include <anim/blend/blend_space_2d.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <limits>
#include <memory>
#include <string>

namespace {

using line_space = anim::blend_space_1d<anim::animation_controller>;
using plane_space = anim::blend_space_2d<anim::animation_controller>;

struct blend_sync_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    anim::animation_controller controller{scene, node};
    std::shared_ptr<anim::animation> walk = anim_test::empty_animation("walk", 1.2f);
    std::shared_ptr<anim::animation> run = anim_test::empty_animation("run", 0.8f);
    line_space locomotion{"locomotion"};

    blend_sync_fixture() { REQUIRE(locomotion.set_samples({{walk, 0.0f}, {run, 1.0f}})); }
    double clip_time(std::size_t i) const { return controller.get_animation_parameters(i)->get_time_precise(); }
};

constexpr double tight = 1e-5;

}  // namespace

TEST_CASE_FIXTURE(blend_sync_fixture, "blend space sync: walk 1.2 s / run 0.8 s at 0.5 play one 1.0 s cycle") {
    REQUIRE(locomotion.start(controller, 0.5f));
    // Both clips are in the group named after the blend space.
    CHECK(controller.get_animation_parameters(0)->sync_group == "locomotion");
    CHECK(controller.get_animation_parameters(1)->sync_group == "locomotion");
    // b = (0.5, 0.5): D* = 0.5 * 1.2 + 0.5 * 0.8 = 1.0 s; s_walk = 1.2 / 1.0, s_run = 0.8 / 1.0.
    CHECK(locomotion.speed(0) == doctest::Approx(1.2).epsilon(tight));
    CHECK(locomotion.speed(1) == doctest::Approx(0.8).epsilon(tight));
    CHECK(controller.get_animation_parameters(0)->speed == doctest::Approx(1.2).epsilon(tight));
    CHECK(controller.get_animation_parameters(1)->speed == doctest::Approx(0.8).epsilon(tight));
    // Instance weights (1, 0.5); each D_i = L_i / s_i = 1.0, so D = (1 * 1.0 + 0.5 * 1.0) / 1.5 = 1.0
    // (with speed 1 for both it would be (1 * 1.2 + 0.5 * 0.8) / 1.5 = 1.0667 s).
    // Equal blend weights: the first, walk, leads (pinned).
    CHECK(controller.get_sync_leader("locomotion") == 0);
    REQUIRE(controller.update(0.25f));  // phase 0.25 / 1.0: walk 0.25 * 1.2 = 0.3, run 0.25 * 0.8 = 0.2
    CHECK(clip_time(0) == doctest::Approx(0.3).epsilon(tight));
    CHECK(clip_time(1) == doctest::Approx(0.2).epsilon(tight));
    REQUIRE(controller.update(1.0f));  // one whole cycle later: the same times
    CHECK(clip_time(0) == doctest::Approx(0.3).epsilon(tight));
    CHECK(clip_time(1) == doctest::Approx(0.2).epsilon(tight));
}

TEST_CASE_FIXTURE(blend_sync_fixture, "blend space sync: parameter 0.25 and 0.75 give D* 1.1 s and 0.9 s") {
    REQUIRE(locomotion.start(controller, 0.25f));
    // b = (0.75, 0.25): D* = 0.75 * 1.2 + 0.25 * 0.8 = 0.9 + 0.2 = 1.1 s.
    // s_walk = 1.2 / 1.1 = 1.090909, s_run = 0.8 / 1.1 = 0.727273.
    CHECK(locomotion.speed(0) == doctest::Approx(1.2 / 1.1).epsilon(tight));
    CHECK(locomotion.speed(1) == doctest::Approx(0.8 / 1.1).epsilon(tight));
    CHECK(controller.get_sync_leader("locomotion") == 0);  // walk weighs 0.75
    REQUIRE(controller.update(0.55f));                     // phase 0.55 / 1.1 = 0.5: walk 0.6, run 0.4
    CHECK(clip_time(0) == doctest::Approx(0.6).epsilon(tight));
    CHECK(clip_time(1) == doctest::Approx(0.4).epsilon(tight));
    // b = (0.25, 0.75): D* = 0.25 * 1.2 + 0.75 * 0.8 = 0.3 + 0.6 = 0.9 s; run now leads.
    REQUIRE(locomotion.set_parameter(controller, 0.75f));
    CHECK(locomotion.speed(0) == doctest::Approx(1.2 / 0.9).epsilon(tight));
    CHECK(locomotion.speed(1) == doctest::Approx(0.8 / 0.9).epsilon(tight));
    CHECK(controller.get_sync_leader("locomotion") == 1);
    REQUIRE(controller.update(0.225f));  // phase 0.5 + 0.225 / 0.9 = 0.75: walk 0.9, run 0.6
    CHECK(clip_time(0) == doctest::Approx(0.9).epsilon(tight));
    CHECK(clip_time(1) == doctest::Approx(0.6).epsilon(tight));
}

TEST_CASE_FIXTURE(blend_sync_fixture,
                  "blend space sync: a playback rate scales every speed; bad rates change nothing") {
    REQUIRE(locomotion.set_playback_rate(2.0f));
    CHECK(locomotion.playback_rate() == 2.0f);
    REQUIRE(locomotion.start(controller, 0.5f));
    // D* = 1.0 s at r = 2: s_walk = 2 * 1.2 / 1.0 = 2.4, s_run = 2 * 0.8 = 1.6; the cycle lasts 0.5 s.
    CHECK(locomotion.speed(0) == doctest::Approx(2.4).epsilon(tight));
    CHECK(locomotion.speed(1) == doctest::Approx(1.6).epsilon(tight));
    REQUIRE(controller.update(0.125f));  // phase 0.125 / 0.5 = 0.25: walk 0.3, run 0.2
    CHECK(clip_time(0) == doctest::Approx(0.3).epsilon(tight));
    CHECK(clip_time(1) == doctest::Approx(0.2).epsilon(tight));

    const anim::status s = locomotion.set_playback_rate(std::numeric_limits<float>::quiet_NaN());
    CHECK(s.code() == anim::errc::non_finite);
    CHECK(s.message() == "blend_space_1d 'locomotion': set_playback_rate: playback rate is not finite");
    CHECK(locomotion.playback_rate() == 2.0f);
    // A new rate counts from the next set_parameter: r = 1 -> speeds 1.2 and 0.8 again.
    REQUIRE(locomotion.set_playback_rate(1.0f));
    CHECK(controller.get_animation_parameters(0)->speed == doctest::Approx(2.4).epsilon(tight));
    REQUIRE(locomotion.set_parameter(controller, 0.5f));
    CHECK(controller.get_animation_parameters(0)->speed == doctest::Approx(1.2).epsilon(tight));
    CHECK(controller.get_animation_parameters(1)->speed == doctest::Approx(0.8).epsilon(tight));
}

TEST_CASE_FIXTURE(blend_sync_fixture, "blend space sync: the run follows the walk between foot markers") {
    // Walk feet down at 0.1 (left) and 0.7 (right); run at 0.05 and 0.45.
    REQUIRE(walk->add_sync_marker("left foot down", 0.1f));
    REQUIRE(walk->add_sync_marker("right foot down", 0.7f));
    REQUIRE(run->add_sync_marker("left foot down", 0.05f));
    REQUIRE(run->add_sync_marker("right foot down", 0.45f));
    REQUIRE(locomotion.start(controller, 0.5f));
    // D* = 1.0 s. Walk leads: at 0.25 * 1.2 = 0.3, (0.3 - 0.1) / (0.7 - 0.1) = 1/3 from left to
    // right foot down; the run goes there: 0.05 + (0.45 - 0.05) / 3 = 0.183333 (not 0.2).
    REQUIRE(controller.update(0.25f));
    CHECK(clip_time(0) == doctest::Approx(0.3).epsilon(tight));
    CHECK(clip_time(1) == doctest::Approx(0.05 + 0.4 / 3.0).epsilon(tight));
    // 0.7 s on: walk 0.3 + 0.7 * 1.2 = 1.14, between right (0.7) and the next left (0.1 + 1.2):
    // (1.14 - 0.7) / 0.6 = 0.733333; run 0.45 + 0.733333 * (0.85 - 0.45) = 0.743333.
    REQUIRE(controller.update(0.7f));
    CHECK(clip_time(0) == doctest::Approx(1.14).epsilon(tight));
    CHECK(clip_time(1) == doctest::Approx(0.45 + 0.44 / 0.6 * 0.4).epsilon(tight));
}

TEST_CASE("blend space sync: a 2D space at (0, 0.5) plays idle 1.0 s and forward 1.2 s in one 1.1 s cycle") {
    anim::scene scene;
    auto& node = scene.root().create_child("Actor");
    anim::animation_controller controller(scene, node);
    auto idle = anim_test::empty_animation("idle", 1.0f);
    auto forward = anim_test::empty_animation("forward", 1.2f);
    auto right = anim_test::empty_animation("right", 0.8f);
    plane_space plane("strafe");
    REQUIRE(plane.set_samples({{idle, {0, 0}}, {forward, {0, 1}}, {right, {1, 0}}}));
    REQUIRE(plane.start(controller, {0.0f, 0.5f}));
    // Gradient band at p = (0, 0.5): idle min(1 - 0.5, 1 - 0) = 0.5; forward min(1 - 0.5,
    // 1 - dot((0, -0.5), (1, -1)) / 2 = 0.75) = 0.5; right: 1 - dot((-1, 0.5), (-1, 0)) / 1 = 0.
    // Normalised (0.5, 0.5, 0). D* = 0.5 * 1.0 + 0.5 * 1.2 + 0 * 0.8 = 1.1 s.
    CHECK(plane.weights()[0] == doctest::Approx(0.5).epsilon(tight));
    CHECK(plane.weights()[1] == doctest::Approx(0.5).epsilon(tight));
    CHECK(plane.weights()[2] == 0.0f);
    CHECK(plane.speed(0) == doctest::Approx(1.0 / 1.1).epsilon(tight));
    CHECK(plane.speed(1) == doctest::Approx(1.2 / 1.1).epsilon(tight));
    CHECK(plane.speed(2) == doctest::Approx(0.8 / 1.1).epsilon(tight));
    CHECK(controller.get_sync_leader("strafe") == 0);  // equal weights: the first, idle
    REQUIRE(controller.update(0.55f));  // phase 0.5: idle 0.5, forward 0.6, right (weight 0, follows) 0.4
    CHECK(controller.get_animation_parameters(0)->get_time_precise() == doctest::Approx(0.5).epsilon(tight));
    CHECK(controller.get_animation_parameters(1)->get_time_precise() == doctest::Approx(0.6).epsilon(tight));
    CHECK(controller.get_animation_parameters(2)->get_time_precise() == doctest::Approx(0.4).epsilon(tight));
}

TEST_CASE_FIXTURE(blend_sync_fixture, "blend space sync: set_parameter, sync and update allocate nothing per frame") {
    REQUIRE(walk->add_sync_marker("left foot down", 0.1f));
    REQUIRE(run->add_sync_marker("left foot down", 0.05f));
    REQUIRE(locomotion.start(controller, 0.0f));
    for (int i = 0; i < 10; ++i) {  // warm-up, both leaders pinned once
        REQUIRE(locomotion.set_parameter(controller, static_cast<float>(i % 2)));
        REQUIRE(controller.update(1.0f / 30.0f));
    }
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    bool ok = true;
    for (int i = 0; i < 300; ++i) {
        ok = locomotion.set_parameter(controller, static_cast<float>(i % 11) * 0.1f).ok() && ok;
        ok = controller.update(1.0f / 30.0f).ok() && ok;
    }
    anim_test::counting_allocations() = false;
    CHECK(ok);
    CHECK(anim_test::allocation_count().load() == 0);
}
