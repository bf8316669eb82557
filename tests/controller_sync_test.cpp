// Sync groups, sync markers and ping-pong looping (docs/sync.md). Expected values are worked
// out by hand in the comments: a group of members i with time ranges R_i and speeds s_i plays
// at D = sum(w_i R_i / |s_i|) / sum(w_i) seconds per cycle, so its phase grows by dt / D.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#ifdef ANIM_HAVE_ASSIMP
#include <anim/scene/adapters/assimp_adapter.hpp>
#endif
#ifdef ANIM_HAVE_OSG
#include <anim/scene/adapters/osg_adapter.hpp>
#endif

#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using params = anim::animation_parameters;

struct sync_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    anim::animation_controller controller{scene, node};
    std::shared_ptr<anim::animation> walk = anim_test::empty_animation("walk", 1.2f);
    std::shared_ptr<anim::animation> run = anim_test::empty_animation("run", 0.8f);
    std::vector<std::string> fired;

    sync_fixture() {
        controller.set_trigger_callback(
            [this](auto&, const auto& event) { fired.push_back(std::get<std::string>(event.trigger->payload)); });
    }
    double time(std::size_t i) const { return controller.get_animation_parameters(i)->get_time_precise(); }
    params looped(const std::shared_ptr<anim::animation>& a, float weight) const {
        return params(a).set_looped().set_weight(weight).set_sync_group("loco");
    }
};

constexpr double eps = 1e-6;

}  // namespace

TEST_CASE_FIXTURE(sync_fixture, "sync: walk 1.2 s and run 0.8 s at 50/50 share one phase at the blended rate") {
    REQUIRE(controller.add_animation(looped(walk, 0.5f)) == 0);
    REQUIRE(controller.add_animation(looped(run, 0.5f)) == 1);
    // Equal weights: the leader is the first in application order, walk.
    CHECK(controller.get_sync_leader("loco") == 0);
    // D = (0.5 * 1.2 + 0.5 * 0.8) / (0.5 + 0.5) = 1.0 s.
    REQUIRE(controller.update(0.25f));  // phase 0.25: walk 0.25 * 1.2 = 0.3, run 0.25 * 0.8 = 0.2
    CHECK(time(0) == doctest::Approx(0.3).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.2).epsilon(eps));
    REQUIRE(controller.update(0.5f));  // phase 0.75: walk 0.9, run 0.6
    CHECK(time(0) == doctest::Approx(0.9).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.6).epsilon(eps));
    REQUIRE(controller.update(0.5f));  // phase 1.25 wraps to 0.25: walk 0.3, run 0.2
    CHECK(time(0) == doctest::Approx(0.3).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.2).epsilon(eps));
    // Without the group each plays at its own speed: walk 0.3 + 0.1 = 0.4, run 0.2 + 0.1 = 0.3.
    REQUIRE(controller.update_animation(0, params(*controller.get_animation_parameters(0)).set_sync_group("")));
    REQUIRE(controller.update_animation(1, params(*controller.get_animation_parameters(1)).set_sync_group("")));
    REQUIRE(controller.update(0.1f));
    CHECK(time(0) == doctest::Approx(0.4).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.3).epsilon(eps));
}

TEST_CASE_FIXTURE(sync_fixture, "sync: uneven weights and speeds set the rate; the heaviest member leads") {
    SUBCASE("walk 0.25, run 0.75") {
        REQUIRE(controller.add_animation(looped(walk, 0.25f)) == 0);
        REQUIRE(controller.add_animation(looped(run, 0.75f)) == 1);
        CHECK(controller.get_sync_leader("loco") == 1);
        // D = 0.25 * 1.2 + 0.75 * 0.8 = 0.3 + 0.6 = 0.9 s; dt 0.45 -> phase 0.5: walk 0.6, run 0.4.
        REQUIRE(controller.update(0.45f));
        CHECK(time(0) == doctest::Approx(0.6).epsilon(eps));
        CHECK(time(1) == doctest::Approx(0.4).epsilon(eps));
    }
    SUBCASE("run at speed 2") {
        REQUIRE(controller.add_animation(looped(walk, 1.0f)) == 0);
        REQUIRE(controller.add_animation(looped(run, 1.0f).set_speed(2.0f)) == 1);
        // D = (1.2 / 1 + 0.8 / 2) / 2 = (1.2 + 0.4) / 2 = 0.8 s; dt 0.2 -> phase 0.25: walk 0.3, run 0.2.
        REQUIRE(controller.update(0.2f));
        CHECK(time(0) == doctest::Approx(0.3).epsilon(eps));
        CHECK(time(1) == doctest::Approx(0.2).epsilon(eps));
    }
    SUBCASE("a leader playing backwards takes the group backwards") {
        REQUIRE(controller.add_animation(looped(walk, 1.0f).set_speed(-1.0f).set_time(0.6f)) == 0);
        REQUIRE(controller.add_animation(looped(run, 0.5f)) == 1);
        // D = (1 * 1.2 + 0.5 * 0.8) / 1.5 = 1.6 / 1.5 s; dt 0.4 -> phase 0.5 - 0.4 * 1.5 / 1.6 = 0.125:
        // walk 0.125 * 1.2 = 0.15, run 0.125 * 0.8 = 0.1.
        REQUIRE(controller.update(0.4f));
        CHECK(time(0) == doctest::Approx(0.15).epsilon(eps));
        CHECK(time(1) == doctest::Approx(0.1).epsilon(eps));
    }
    SUBCASE("a zero-weight member follows and does not count in the rate") {
        REQUIRE(controller.add_animation(looped(walk, 1.0f).set_time(0.3f)) == 0);
        REQUIRE(controller.add_animation(looped(run, 0.0f).set_keep_on_zero_weight()) == 1);
        // D = 1.2 (walk alone); dt 0.6 -> phase 0.25 + 0.5 = 0.75: walk 0.9, run 0.6.
        REQUIRE(controller.update(0.6f));
        CHECK(time(0) == doctest::Approx(0.9).epsilon(eps));
        CHECK(time(1) == doctest::Approx(0.6).epsilon(eps));
    }
}

TEST_CASE_FIXTURE(sync_fixture, "sync: a pinned leader leads until it leaves; bad pins change nothing") {
    REQUIRE(controller.add_animation(looped(walk, 0.25f)) == 0);
    REQUIRE(controller.add_animation(looped(run, 0.75f).set_time(0.4f)) == 1);
    REQUIRE(controller.add_animation(params(walk).set_looped()) == 2);  // in no group
    CHECK(controller.get_sync_leader("loco") == 1);
    CHECK(controller.get_sync_leader("none") == anim::npos);

    const auto out_of_range = controller.set_sync_leader("loco", 7);
    CHECK(out_of_range.code() == anim::errc::out_of_range);
    const auto other_group = controller.set_sync_leader("loco", 2);
    CHECK(other_group.code() == anim::errc::invalid_argument);
    CHECK(other_group.message() == "set_sync_leader: instance 2 is in sync group '', not 'loco'");
    CHECK(controller.get_sync_leader("loco") == 1);

    REQUIRE(controller.set_sync_leader("loco", 0));
    CHECK(controller.get_sync_leader("loco") == 0);
    // Walk leads at phase 0: run goes from 0.4 to 0 even though it weighs more.
    REQUIRE(controller.update(0.0f));
    CHECK(time(1) == 0.0);
    // D = 0.9 as before (the pin does not change the rate); dt 0.45 -> phase 0.5: walk 0.6, run 0.4.
    REQUIRE(controller.update(0.45f));
    CHECK(time(0) == doctest::Approx(0.6).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.4).epsilon(eps));
    REQUIRE(controller.clear_sync_leader("loco"));
    CHECK(controller.get_sync_leader("loco") == 1);

    // A removed pinned leader is forgotten at the next update: a new walk that gets the same
    // instance index does not lead.
    REQUIRE(controller.set_sync_leader("loco", 0));
    REQUIRE(controller.remove_animation(0));
    REQUIRE(controller.update(0.0f));
    REQUIRE(controller.add_animation(looped(walk, 0.25f)) == 2);
    CHECK(controller.get_animation_parameters(2)->instance_index == 0);
    CHECK(controller.get_sync_leader("loco") == 0);  // run, now at position 0
}

TEST_CASE_FIXTURE(sync_fixture, "sync: entering mid-cycle jumps to the leader, leaving keeps the time") {
    REQUIRE(controller.add_animation(looped(walk, 1.0f).set_time(0.6f)) == 0);
    REQUIRE(controller.update(0.0f));
    REQUIRE(controller.add_animation(looped(run, 1.0f)) == 1);
    // Walk at 0.6 is phase 0.5; run enters and jumps to 0.5 * 0.8 = 0.4 before it moves, then
    // D = (1.2 + 0.8) / 2 = 1.0 and dt 0.25 -> phase 0.75: walk 0.9, run 0.6.
    REQUIRE(controller.update(0.25f));
    CHECK(time(0) == doctest::Approx(0.9).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.6).epsilon(eps));
    // Run leaves: it continues from 0.6 at its own speed, 0.6 + 0.1 = 0.7; walk alone: 0.9 + 0.1.
    REQUIRE(controller.update_animation(1, params(*controller.get_animation_parameters(1)).set_sync_group("")));
    REQUIRE(controller.update(0.1f));
    CHECK(time(0) == doctest::Approx(1.0).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.7).epsilon(eps));

    // A newcomer heavier than everyone leads and keeps its time: walk jumps to run's phase.
    REQUIRE(controller.add_animation(looped(run, 1.0f).set_time(0.2f).set_weight(1.0f)) == 2);
    REQUIRE(controller.update_animation(0, params(*controller.get_animation_parameters(0)).set_weight(0.5f)));
    REQUIRE(controller.update(0.0f));
    CHECK(time(2) == doctest::Approx(0.2).epsilon(eps));
    CHECK(time(0) == doctest::Approx(0.3).epsilon(eps));  // phase 0.2 / 0.8 = 0.25 -> 0.25 * 1.2
}

TEST_CASE_FIXTURE(sync_fixture, "sync: when the leader is removed the group picks a new one") {
    REQUIRE(controller.add_animation(looped(walk, 1.0f)) == 0);
    REQUIRE(controller.add_animation(looped(run, 1.0f)) == 1);
    REQUIRE(controller.update(0.25f));  // D = 1.0: walk 0.3, run 0.2
    REQUIRE(controller.remove_animation(0));
    CHECK(controller.get_sync_leader("loco") == 0);
    // Run alone: D = 0.8 / 1 and dt 0.2 -> run 0.2 + 0.2 = 0.4 (its own speed again).
    REQUIRE(controller.update(0.2f));
    CHECK(time(0) == doctest::Approx(0.4).epsilon(eps));
}

TEST_CASE_FIXTURE(sync_fixture, "sync: followers cross their own triggers; completion follows the time they get") {
    REQUIRE(run->add_trigger(0.3f, std::string("run step")));
    REQUIRE(controller.add_animation(looped(walk, 1.0f)) == 0);
    REQUIRE(controller.add_animation(looped(run, 1.0f)) == 1);
    REQUIRE(controller.update(0.25f));  // run 0 -> 0.2
    CHECK(fired.empty());
    REQUIRE(controller.update(0.25f));  // run 0.2 -> 0.4 crosses 0.3
    CHECK(fired == std::vector<std::string>{"run step"});

    // A non-looped follower completes when its phase reaches 1 and is removed.
    fired.clear();
    REQUIRE(controller.add_animation(params(run).set_sync_group("loco").set_weight(0.0f).set_keep_on_zero_weight()) ==
            2);
    // Phase now 0.5; the newcomer jumps to 0.4, then D = 1.0 (its weight 0 does not count) and
    // dt 0.6 -> phase 1.1: it completes at 0.8 and goes; the looped run wraps to 0.1 * 0.8.
    REQUIRE(controller.update(0.6f));
    CHECK(controller.get_num_animations() == 2);
    CHECK(time(1) == doctest::Approx(0.08).epsilon(1e-4));
    CHECK(fired.empty());  // the looped run travelled (0.4, 0.8] and [0, 0.08]; the other (0.4, 0.8]
}

TEST_CASE_FIXTURE(sync_fixture, "sync markers: followers keep the position between markers of the same names") {
    // Walk: L at 0.1, R at 0.7 of 1.2 s; run: L at 0.05, R at 0.45 of 0.8 s.
    REQUIRE(walk->add_sync_marker("R", 0.7f));
    REQUIRE(walk->add_sync_marker("L", 0.1f));
    REQUIRE(walk->sync_markers()[0].name == "L");  // kept sorted by time
    REQUIRE(run->add_sync_marker("L", 0.05f));
    REQUIRE(run->add_sync_marker("R", 0.45f));
    REQUIRE(controller.add_animation(looped(walk, 1.0f).set_time(0.4f)) == 0);
    REQUIRE(controller.add_animation(looped(run, 0.5f)) == 1);
    REQUIRE(controller.update(0.0f));
    // Walk 0.4 is (0.4 - 0.1) / (0.7 - 0.1) = 0.5 of L -> R; run 0.05 + 0.5 * (0.45 - 0.05) = 0.25.
    CHECK(time(1) == doctest::Approx(0.25).epsilon(eps));
    // Walk 1.0 is (1.0 - 0.7) / (1.3 - 0.7) = 0.5 of R -> next L (0.1 + 1.2); run 0.45 + 0.5 * 0.4 = 0.65.
    REQUIRE(controller.update_animation(0, params(*controller.get_animation_parameters(0)).set_time(1.0f)));
    REQUIRE(controller.update(0.0f));
    CHECK(time(1) == doctest::Approx(0.65).epsilon(eps));
    // Walk 0.04 lies before L: R (0.7 - 1.2 = -0.5) -> L, (0.04 + 0.5) / 0.6 = 0.9;
    // run 0.45 + 0.9 * 0.4 = 0.81, past 0.8, wraps to 0.01.
    REQUIRE(controller.update_animation(0, params(*controller.get_animation_parameters(0)).set_time(0.04f)));
    REQUIRE(controller.update(0.0f));
    CHECK(time(1) == doctest::Approx(0.01).epsilon(1e-4));
}

TEST_CASE_FIXTURE(sync_fixture, "sync markers: without a matching pair followers fall back to phase") {
    REQUIRE(walk->add_sync_marker("L", 0.1f));
    REQUIRE(walk->add_sync_marker("R", 0.7f));
    REQUIRE(run->add_sync_marker("X", 0.05f));
    REQUIRE(controller.add_animation(looped(walk, 1.0f).set_time(0.6f)) == 0);
    REQUIRE(controller.add_animation(looped(run, 0.5f)) == 1);
    REQUIRE(controller.update(0.0f));
    CHECK(time(1) == doctest::Approx(0.4).epsilon(eps));  // phase 0.6 / 1.2 = 0.5 -> 0.5 * 0.8
}

TEST_CASE("sync markers: bad markers are rejected with what and where, nothing changes") {
    auto a = anim_test::empty_animation("walk", 1.2f);
    const auto nan = a->add_sync_marker("L", std::numeric_limits<float>::quiet_NaN());
    CHECK(nan.code() == anim::errc::non_finite);
    CHECK(nan.message() == "animation 'walk': sync marker 'L' has a non-finite time");
    const auto late = a->add_sync_marker("R", 2.0f);
    CHECK(late.code() == anim::errc::out_of_range);
    CHECK(late.message() == "animation 'walk': sync marker 'R' at time 2.000000 lies outside [0, 1.200000]");
    CHECK(a->add_sync_marker("", 0.1f).code() == anim::errc::invalid_argument);
    CHECK(a->sync_markers().empty());
    // A length shortened below a marker makes the animation invalid.
    REQUIRE(a->add_sync_marker("R", 1.0f));
    REQUIRE(a->set_length(0.5f));
    CHECK(a->validate().code() == anim::errc::out_of_range);
}

TEST_CASE_FIXTURE(sync_fixture, "ping-pong: bounces at the ends, O(1) for big steps, either direction") {
    auto a = anim_test::empty_animation("A", 1.0f);
    SUBCASE("forward") {
        REQUIRE(controller.add_animation(params(a).set_looped().set_ping_pong()) == 0);
        REQUIRE(controller.update(0.75f));  // 0 -> 0.75
        CHECK(time(0) == 0.75);
        REQUIRE(controller.update(0.5f));  // 0.75 -> 1 (bounce) -> 0.75 going down
        CHECK(time(0) == 0.75);
        CHECK(controller.get_animation_parameters(0)->ping_pong_reversed);
        REQUIRE(controller.update(0.5f));  // 0.75 -> 0.25
        CHECK(time(0) == 0.25);
        REQUIRE(controller.update(0.5f));  // 0.25 -> 0 (bounce) -> 0.25 going up
        CHECK(time(0) == 0.25);
        CHECK_FALSE(controller.get_animation_parameters(0)->ping_pong_reversed);
        // A back-and-forth takes 2 s. 0.25 up + 1001 s = 500 round trips + 1 s: 0.75 going down.
        REQUIRE(controller.update(1001.0f));
        CHECK(time(0) == 0.75);
        CHECK(controller.get_animation_parameters(0)->ping_pong_reversed);
        // 1e9 s (exact in float) is 5e8 round trips: back at 0.75 going down, in one step.
        REQUIRE(controller.update(1e9f));
        CHECK(time(0) == 0.75);
        CHECK(controller.get_animation_parameters(0)->ping_pong_reversed);
    }
    SUBCASE("negative speed") {
        REQUIRE(controller.add_animation(params(a).set_looped().set_ping_pong().set_speed(-1.0f).set_time(0.5f)) == 0);
        REQUIRE(controller.update(0.75f));  // 0.5 -> 0 (bounce) -> 0.25 going up
        CHECK(time(0) == 0.25);
        CHECK(controller.get_animation_parameters(0)->ping_pong_reversed);  // against the sign of speed
        REQUIRE(controller.update(0.5f));                                   // 0.25 -> 0.75
        CHECK(time(0) == 0.75);
    }
    SUBCASE("not looped: ping-pong does nothing, the instance completes") {
        REQUIRE(controller.add_animation(params(a).set_ping_pong().set_time(0.5f)) == 0);
        REQUIRE(controller.update(0.75f));
        CHECK(controller.get_num_animations() == 0);
    }
}

TEST_CASE_FIXTURE(sync_fixture, "ping-pong: triggers on both legs of a bounce fire once, in the order travelled") {
    auto a = anim_test::empty_animation("A", 1.0f);
    REQUIRE(a->add_trigger(0.5f, std::string("mid")));
    REQUIRE(a->add_trigger(0.875f, std::string("late")));
    REQUIRE(a->add_trigger(1.0f, std::string("end")));
    REQUIRE(a->add_trigger(0.0f, std::string("start")));
    REQUIRE(controller.add_animation(params(a).set_looped().set_ping_pong().set_time(0.75f)) == 0);
    REQUIRE(controller.update(0.375f));  // 0.75 -> 1 -> 0.875: (0.75, 1] has late, end; [0.875, 1) late again
    CHECK(time(0) == 0.875);
    CHECK(fired == std::vector<std::string>{"late", "end"});
    fired.clear();
    REQUIRE(controller.update(0.5f));  // 0.875 -> 0.375 going down: [0.375, 0.875) has mid
    CHECK(fired == std::vector<std::string>{"mid"});
    fired.clear();
    REQUIRE(controller.update(0.5f));  // 0.375 -> 0 -> 0.125: [0, 0.375) has start; (0, 0.125] nothing
    CHECK(time(0) == 0.125);
    CHECK(fired == std::vector<std::string>{"start"});
    fired.clear();
    REQUIRE(controller.update(3.0f));  // two bounces or more: every trigger once
    CHECK(fired.size() == 4);
}

TEST_CASE_FIXTURE(sync_fixture, "ping-pong in a sync group: members bounce together") {
    REQUIRE(controller.add_animation(looped(walk, 1.0f).set_ping_pong()) == 0);
    REQUIRE(controller.add_animation(looped(run, 1.0f).set_ping_pong()) == 1);
    REQUIRE(controller.update(0.75f));  // D = 1.0: phase 0.75
    REQUIRE(controller.update(0.5f));   // phase 1.25 bounces to 0.75 going down: walk 0.9, run 0.6
    CHECK(time(0) == doctest::Approx(0.9).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.6).epsilon(eps));
    CHECK(controller.get_animation_parameters(0)->ping_pong_reversed);
    CHECK(controller.get_animation_parameters(1)->ping_pong_reversed);
    REQUIRE(controller.update(0.5f));  // phase 0.25: walk 0.3, run 0.2
    CHECK(time(0) == doctest::Approx(0.3).epsilon(eps));
    CHECK(time(1) == doctest::Approx(0.2).epsilon(eps));
}

TEST_CASE_FIXTURE(sync_fixture, "sync fields: validate, print, compare and survive snapshots and replication") {
    params p = looped(walk, 0.5f).set_ping_pong().set_time(0.25f);
    p.ping_pong_reversed = true;
    CHECK(p.validate());
    CHECK(p != looped(walk, 0.5f).set_time(0.25f));
    CHECK_FALSE(anim::identical(p, params(p).set_sync_group("other")));
    std::ostringstream text;
    text << p;
    CHECK(text.str().find("ping_pong=1 ping_pong_reversed=1 sync_group='loco'") != std::string::npos);

    REQUIRE(controller.add_animation(p) == 0);
    std::map<std::string, std::shared_ptr<const anim::animation>> lib{{"walk", walk}, {"run", run}};
    const auto resolve = [&](const std::string& name) -> std::shared_ptr<const anim::animation> {
        const auto it = lib.find(name);
        return it == lib.end() ? nullptr : it->second;
    };
    for (const auto format : {anim::snapshot_format::binary, anim::snapshot_format::text}) {
        CAPTURE(static_cast<int>(format));
        const auto saved = anim::save_snapshot(controller, format);
        REQUIRE(saved);
        anim::animation_controller other(scene, node);
        REQUIRE(anim::load_snapshot(other, *saved, resolve));
        REQUIRE(other.get_num_animations() == 1);
        CHECK(anim::identical(*other.get_animation_parameters(0), *controller.get_animation_parameters(0)));
    }
    // Replication carries them too.
    anim::animation_controller replica(scene, node);
    const auto all = controller.get_all_animation_parameters();
    REQUIRE(replica.replace_animations(all, 0.0f, 0.0f));
    CHECK(anim::identical(*replica.get_animation_parameters(0), p));
    // Version 2 text (no sync fields) still reads, with the defaults.
    const std::string v2 =
        "anim-snapshot 2 instances=1\n"
        "animation=\"run\" instance_index=0 layer=0 blend_mode=lerp start_bone=\"\" looped=true "
        "remove_on_completion=true remove_on_zero_weight=true time=0.5 time_min=0 time_max=0.8 speed=1 weight=1 "
        "target_weight=1 target_weight_delay=0 auto_fade_out_time=0\n"
        "end\n";
    const auto old = anim::read_snapshot_text(v2, resolve);
    REQUIRE_MESSAGE(old, old.error().message());
    CHECK((*old)[0].sync_group.empty());
    CHECK_FALSE((*old)[0].ping_pong);
    // ... and rejects the new keys, which version 2 does not know.
    const auto bad = anim::read_snapshot_text(
        "anim-snapshot 2 instances=1\n"
        "animation=\"run\" instance_index=0 layer=0 blend_mode=lerp start_bone=\"\" looped=true "
        "remove_on_completion=true remove_on_zero_weight=true time=0.5 time_min=0 time_max=0.8 speed=1 weight=1 "
        "target_weight=1 target_weight_delay=0 auto_fade_out_time=0 sync_group=\"loco\"\n"
        "end\n",
        resolve);
    REQUIRE_FALSE(bad);
    CHECK(bad.error().message().find("unknown key 'sync_group'") != std::string::npos);
}

TEST_CASE("sync groups and ping-pong allocate nothing per frame") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto walk = anim_test::line_animation("walk", 1.2f, {12, 0, 0});
    auto run = anim_test::line_animation("run", 0.8f, {8, 0, 0});
    REQUIRE(walk->add_trigger(0.6f, std::string("step")));
    REQUIRE(walk->add_sync_marker("L", 0.1f));
    REQUIRE(walk->add_sync_marker("R", 0.7f));
    REQUIRE(run->add_sync_marker("L", 0.05f));
    REQUIRE(run->add_sync_marker("R", 0.45f));
    anim::animation_controller controller(scene, actor);
    std::size_t triggers = 0;
    controller.set_trigger_callback([&](auto&, const auto&) { ++triggers; });
    REQUIRE(controller.add_animation(params(walk).set_looped().set_weight(0.5f).set_sync_group("loco")) == 0);
    REQUIRE(controller.add_animation(params(run).set_looped().set_weight(0.5f).set_sync_group("loco")) == 1);
    REQUIRE(controller.add_animation(params(walk).set_looped().set_ping_pong().set_layer(1).set_sync_group("b")) == 2);
    REQUIRE(controller.set_sync_leader("loco", 1));
    for (int i = 0; i < 30; ++i) REQUIRE(controller.update(1.0f / 30.0f));
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    bool ok = true;
    for (int i = 0; i < 300; ++i) ok = controller.update(1.0f / 30.0f).ok() && ok;
    anim_test::counting_allocations() = false;
    CHECK(ok);
    CHECK(anim_test::allocation_count().load() == 0);
    CHECK(triggers >= 8);  // D = 1.0 s: 10 cycles of walk's group; ping-pong walk passes 0.6 about 16 times
    CHECK(controller.get_sync_leader("loco") == 1);
}

#ifdef ANIM_HAVE_ASSIMP
TEST_CASE("sync through the assimp adapter: the follower drives the node at the group's phase") {
    std::unique_ptr<aiScene> scene = std::make_unique<aiScene>();
    scene->mRootNode = new aiNode("Model");
    aiNode* prop = new aiNode("Prop");
    scene->mRootNode->addChildren(1, &prop);
    auto walk = anim_test::empty_animation("walk", 1.2f);
    auto run = anim_test::empty_animation("run", 0.8f);
    for (auto* a : {walk.get(), run.get()}) {  // Prop.x = 10 t
        auto& t = a->add_transform_track("Prop", anim::channel::position);
        REQUIRE(t.add_key({0.0f, {0, 0, 0}}));
        REQUIRE(t.add_key({a->length(), {10 * a->length(), 0, 0}}));
    }
    anim::basic_animation_controller<anim::assimp_adapter> controller(*scene, *scene->mRootNode);
    REQUIRE(controller.add_animation(params(walk).set_looped().set_sync_group("loco")) == 0);
    REQUIRE(controller.add_animation(params(run).set_looped().set_sync_group("loco")) == 1);
    // D = (1.2 + 0.8) / 2 = 1.0; dt 0.25: run at 0.2 is applied last with weight 1: x = 2.
    REQUIRE(controller.update(0.25f));
    CHECK(controller.get_animation_parameters(0)->get_time() == doctest::Approx(0.3f));
    CHECK(prop->mTransformation.a4 == doctest::Approx(2.0f));
}
#endif

#ifdef ANIM_HAVE_OSG
TEST_CASE("sync through the OpenSceneGraph adapter: the follower drives the node at the group's phase") {
    osg::ref_ptr<osg::Group> world = new osg::Group;
    osg::ref_ptr<osg::PositionAttitudeTransform> actor = new osg::PositionAttitudeTransform;
    osg::ref_ptr<osg::MatrixTransform> prop = new osg::MatrixTransform;
    world->setName("World");
    actor->setName("Actor");
    prop->setName("Prop");
    world->addChild(actor);
    actor->addChild(prop);
    auto walk = anim_test::empty_animation("walk", 1.2f);
    auto run = anim_test::empty_animation("run", 0.8f);
    for (auto* a : {walk.get(), run.get()}) {  // Prop position x = 10 t
        auto track = a->add_variant_track<glm::vec3>("Prop/@/Position");
        REQUIRE(track->add_key(0.0f, glm::vec3(0, 0, 0)));
        REQUIRE(track->add_key(a->length(), glm::vec3(10 * a->length(), 0, 0)));
    }
    anim::osg_adapter adapter(*world);
    anim::basic_animation_controller<anim::osg_adapter> controller(adapter, actor.get());
    REQUIRE(controller.add_animation(params(walk).set_looped().set_sync_group("loco")) == 0);
    REQUIRE(controller.add_animation(params(run).set_looped().set_sync_group("loco")) == 1);
    REQUIRE(controller.update(0.25f));  // as above: run at 0.2, x = 2
    CHECK(controller.get_animation_parameters(1)->get_time() == doctest::Approx(0.2f));
    CHECK(prop->getMatrix().getTrans().x() == doctest::Approx(2.0));
}
#endif
