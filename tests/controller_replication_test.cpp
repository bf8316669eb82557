// replace_animations: merging an external parameter list into a running controller
// (docs/controller.md, "Replication: replace_animations"). Expected values are worked out by
// hand from the rules in that section.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "allocation_counter.hpp"
#include "test_support.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using anim_test::line_animation;

using params = anim::animation_parameters;

struct replication_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    std::shared_ptr<anim::animation> a = line_animation("A", 1.0f, {1, 0, 0});
    std::shared_ptr<anim::animation> b = line_animation("B", 1.0f, {0, 1, 0});
    std::shared_ptr<anim::animation> c = line_animation("C", 2.0f, {0, 0, 1});
    anim::animation_controller controller{scene, node};

    params at(std::size_t i) const { return *controller.get_animation_parameters(i); }
};

void check_identical(const std::vector<params>& expected, const std::vector<params>& actual) {
    REQUIRE(expected.size() == actual.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        INFO("instance " << i << ": expected " << expected[i] << " got " << actual[i]);
        CHECK(anim::identical(expected[i], actual[i]));
    }
}

}  // namespace

TEST_CASE_FIXTURE(replication_fixture,
                  "replace_animations: a matched instance keeps its weight and fades to the entry's target") {
    REQUIRE(controller.play_new(params(a).set_looped()) == 0);
    REQUIRE(controller.update_animation_weight(a, 0.5f));  // weight = target = 0.5

    params entry = params(a).set_looped().set_weight(1.0f).set_speed(2.0f).set_time(0.6f);
    entry.instance_index = 0;
    const std::vector<params> list{entry};
    REQUIRE(controller.replace_animations(list, 0.1f, 0.4f));

    REQUIRE(controller.get_num_animations() == 1);
    // The entry advanced by 0.1 s at speed 2: 0.6 + 0.2; its own weight step is superseded
    // by the running weight 0.5, and the changed target (1 vs 0.5) takes max(0, 0.4) s.
    CHECK(at(0).get_time() == 0.8f);
    CHECK(at(0).speed == 2.0f);
    CHECK(at(0).weight == 0.5f);
    CHECK(at(0).target_weight == 1.0f);
    CHECK(at(0).target_weight_delay == 0.4f);
    REQUIRE(controller.update(0.2f));
    CHECK(at(0).weight == 0.75f);  // half of the 0.4 s ramp from 0.5 to 1
    REQUIRE(controller.update(0.2f));
    CHECK(at(0).weight == 1.0f);
    CHECK(at(0).target_weight_delay == 0.0f);
}

TEST_CASE_FIXTURE(
    replication_fixture,
    "replace_animations: changed target gets at least the fade, unchanged target keeps the running delay") {
    REQUIRE(controller.play_new(params(a).set_looped(), 0.5f) == 0);  // weight 0 -> 1 over 0.5 s
    REQUIRE(controller.update(0.15f));
    REQUIRE(at(0).weight == 0.3f);

    params entry = params(a).set_looped();
    entry.weight = 0.9f;
    entry.target_weight = 1.0f;
    entry.target_weight_delay = 0.05f;

    SUBCASE("unchanged target: the running instance's delay") {
        // 0.35 s of the 0.5 s ramp are left; the entry's 0.05 s would make the weight jump.
        const float running_delay = at(0).target_weight_delay;
        REQUIRE(running_delay == doctest::Approx(0.35f).epsilon(1e-6));
        REQUIRE(controller.replace_animations(std::vector<params>{entry}, 0.0f, 0.4f));
        CHECK(at(0).weight == 0.3f);
        CHECK(at(0).target_weight == 1.0f);
        CHECK(at(0).target_weight_delay == running_delay);
    }
    SUBCASE("changed target, short entry delay: the fade time") {
        entry.target_weight = 0.6f;
        REQUIRE(controller.replace_animations(std::vector<params>{entry}, 0.0f, 0.4f));
        CHECK(at(0).weight == 0.3f);
        CHECK(at(0).target_weight == 0.6f);
        CHECK(at(0).target_weight_delay == 0.4f);
    }
    SUBCASE("changed target, long entry delay: the entry's delay") {
        entry.target_weight = 0.6f;
        entry.target_weight_delay = 0.7f;
        REQUIRE(controller.replace_animations(std::vector<params>{entry}, 0.0f, 0.4f));
        CHECK(at(0).weight == 0.3f);
        CHECK(at(0).target_weight_delay == 0.7f);
    }
    SUBCASE("fade 0: the entry is taken exactly") {
        REQUIRE(controller.replace_animations(std::vector<params>{entry}, 0.0f, 0.0f));
        CHECK(at(0).weight == 0.9f);
        CHECK(at(0).target_weight_delay == 0.05f);
    }
}

TEST_CASE_FIXTURE(replication_fixture, "replace_animations: unmatched running instances fade out over the fade time") {
    REQUIRE(controller.play_new(params(a).set_looped().set_keep_on_zero_weight()) == 0);
    REQUIRE(controller.play_new(params(b).set_looped()) == 1);
    const std::vector<params> list{params(b).set_looped()};  // (B, 0) only

    SUBCASE("fade > 0: remove delayed over the fade") {
        REQUIRE(controller.replace_animations(list, 0.0f, 0.5f));
        REQUIRE(controller.get_num_animations() == 2);
        CHECK(at(0).animation() == a);
        CHECK(at(0).weight == 1.0f);
        CHECK(at(0).target_weight == 0.0f);
        CHECK(at(0).target_weight_delay == 0.5f);
        CHECK(at(0).remove_on_zero_weight);  // set by the fade-out, like stop()
        CHECK(at(1).animation() == b);
        REQUIRE(controller.update(0.25f));
        CHECK(at(0).weight == 0.5f);
        REQUIRE(controller.update(0.25f));
        REQUIRE(controller.get_num_animations() == 1);  // reached zero: removed
        CHECK(at(0).animation() == b);
    }
    SUBCASE("already fading out with a shorter delay: keeps it") {
        REQUIRE(controller.stop(a, 0.2f));
        REQUIRE(controller.replace_animations(list, 0.0f, 0.5f));
        CHECK(at(0).target_weight_delay == 0.2f);
    }
    SUBCASE("already fading out with a longer delay: takes the fade") {
        REQUIRE(controller.stop(a, 0.8f));
        REQUIRE(controller.replace_animations(list, 0.0f, 0.5f));
        CHECK(at(0).target_weight_delay == 0.5f);
    }
    SUBCASE("fade 0: removed at once") {
        REQUIRE(controller.replace_animations(list, 0.0f, 0.0f));
        REQUIRE(controller.get_num_animations() == 1);
        CHECK(at(0).animation() == b);
    }
}

TEST_CASE_FIXTURE(replication_fixture,
                  "replace_animations: new entries fade in from 0, or appear at their weight without a fade") {
    const std::vector<params> list{params(a).set_looped().set_weight(0.8f)};
    SUBCASE("fade 0.5") {
        REQUIRE(controller.replace_animations(list, 0.0f, 0.5f));
        REQUIRE(controller.get_num_animations() == 1);
        CHECK(at(0).weight == 0.0f);
        CHECK(at(0).target_weight == 0.8f);
        CHECK(at(0).target_weight_delay == 0.5f);
        REQUIRE(controller.update(0.25f));  // not removed: only the weight is at 0
        CHECK(at(0).weight == 0.4f);
    }
    SUBCASE("fade 0") {
        REQUIRE(controller.replace_animations(list, 0.0f, 0.0f));
        CHECK(at(0).weight == 0.8f);
        CHECK(at(0).target_weight_delay == 0.0f);
    }
    SUBCASE("the entry's instance index is kept") {
        std::vector<params> indexed = list;
        indexed[0].instance_index = 5;
        REQUIRE(controller.replace_animations(indexed, 0.0f, 0.0f));
        CHECK(at(0).instance_index == 5);
        // The controller keeps assigning the smallest free index next to it.
        CHECK(controller.add_animation(params(a)) == 1);
        CHECK(at(1).instance_index == 0);
    }
}

TEST_CASE_FIXTURE(replication_fixture, "replace_animations: the elapsed step drops entries update() would remove") {
    REQUIRE(controller.play_new(params(c)) == 0);  // (C, 0) running at time 0

    SUBCASE("non-looped entry completing in the step, removed on completion") {
        const std::vector<params> list{params(c).set_time(1.95f)};
        REQUIRE(controller.replace_animations(list, 0.1f, 0.3f));
        // The entry ended (1.95 + 0.1 >= 2) and is dropped, so the running (C, 0) is unmatched.
        REQUIRE(controller.get_num_animations() == 1);
        CHECK(at(0).get_time() == 0.0f);
        CHECK(at(0).target_weight == 0.0f);
        CHECK(at(0).target_weight_delay == 0.3f);
    }
    SUBCASE("with auto fade-out the completed entry survives, already fading") {
        const std::vector<params> list{params(c).set_time(1.95f).set_auto_fade_out(0.5f)};
        REQUIRE(controller.replace_animations(list, 0.1f, 0.0f));
        REQUIRE(controller.get_num_animations() == 1);
        // Overtime 0.05 s of a 0.5 s fade: weight 1 * (1 - 0.1), 0.45 s left, time at the end.
        CHECK(at(0).get_time() == 2.0f);
        CHECK(at(0).weight == doctest::Approx(0.9f).epsilon(1e-5));
        CHECK(at(0).target_weight == 0.0f);
        CHECK(at(0).target_weight_delay == doctest::Approx(0.45f).epsilon(1e-5));
        CHECK(at(0).remove_on_zero_weight);
    }
    SUBCASE("an entry that reaches zero weight in the step") {
        params fading_out = params(c).set_weight(0.00005f);
        fading_out.target_weight = 0.0f;
        REQUIRE(controller.replace_animations(std::vector<params>{fading_out}, 0.01f, 0.0f));
        CHECK(controller.get_num_animations() == 0);
    }
    SUBCASE("elapsed 0 takes the entry as it is, even one update(0) would remove") {
        params stopped = params(c).set_weight(1.0f);
        stopped.target_weight = 0.0f;  // as right after stop(C, 0): weight still 1
        REQUIRE(controller.replace_animations(std::vector<params>{stopped}, 0.0f, 0.0f));
        REQUIRE(controller.get_num_animations() == 1);
        CHECK(at(0).weight == 1.0f);
        CHECK(at(0).target_weight == 0.0f);
    }
}

TEST_CASE_FIXTURE(replication_fixture,
                  "replace_animations: unmatched old instances first in old order, then the entries in list order") {
    REQUIRE(controller.play_new(params(a).set_looped()) == 0);  // (A, 0)
    REQUIRE(controller.play_new(params(b).set_looped()) == 1);  // (B, 0)
    REQUIRE(controller.play_new(params(a).set_looped()) == 2);  // (A, 1)
    REQUIRE(controller.play_new(params(c).set_looped()) == 3);  // (C, 0)

    params a1 = params(a).set_looped();
    a1.instance_index = 1;
    const std::vector<params> list{params(c).set_looped().set_time(0.5f), a1, params(b).set_looped()};
    // (C, 0), (A, 1) and (B, 0) are matched; only (A, 0) is unmatched.
    REQUIRE(controller.replace_animations(list, 0.0f, 0.2f));
    REQUIRE(controller.get_num_animations() == 4);
    CHECK(at(0).animation() == a);
    CHECK(at(0).instance_index == 0);
    CHECK(at(0).target_weight == 0.0f);
    CHECK(at(1).animation() == c);
    CHECK(at(1).get_time() == 0.5f);
    CHECK(at(2).animation() == a);
    CHECK(at(2).instance_index == 1);
    CHECK(at(3).animation() == b);
    CHECK(at(3).instance_index == 0);
}

TEST_CASE_FIXTURE(replication_fixture, "replace_animations: a layer filter leaves the other layers alone") {
    REQUIRE(controller.play_new(params(a).set_looped()) == 0);               // layer 0
    REQUIRE(controller.play_new(params(b).set_looped().set_layer(1)) == 1);  // layer 1
    REQUIRE(controller.play_new(params(c).set_looped().set_layer(1)) == 2);  // layer 1
    const std::vector<unsigned> layer1{1};

    SUBCASE("only layer 1 is matched and faded") {
        const std::vector<params> list{params(b).set_looped().set_layer(1).set_weight(0.5f)};
        REQUIRE(controller.replace_animations(list, 0.0f, 0.0f, layer1));
        REQUIRE(controller.get_num_animations() == 2);
        CHECK(at(0).animation() == a);  // untouched, still first
        CHECK(at(0).weight == 1.0f);
        CHECK(at(0).target_weight == 1.0f);
        CHECK(at(1).animation() == b);  // (C, 0) was removed at once (fade 0)
        CHECK(at(1).weight == 0.5f);
    }
    SUBCASE("an entry outside the filter is rejected") {
        const auto before = controller.get_all_animation_parameters();
        const std::vector<params> list{params(a).set_looped()};
        const anim::status s = controller.replace_animations(list, 0.0f, 0.0f, {1u, 2u});
        CHECK_FALSE(s);
        CHECK(s.message().find("replace_animations: entry 0: layer 0") != std::string::npos);
        check_identical(before, controller.get_all_animation_parameters());
    }
    SUBCASE("an identity held outside the filter gets a free instance index") {
        // (A, 0) runs in layer 0, so the entry (A, 0) for layer 1 cannot keep its index.
        const std::vector<params> list{params(a).set_looped().set_layer(1)};
        REQUIRE(controller.replace_animations(list, 0.0f, 0.0f, layer1));
        REQUIRE(controller.get_num_animations() == 2);
        CHECK(at(0).animation() == a);
        CHECK(at(0).instance_index == 0);
        CHECK(at(0).layer == 0);
        CHECK(at(1).animation() == a);
        CHECK(at(1).instance_index == 1);
        CHECK(at(1).layer == 1);
    }
}

TEST_CASE_FIXTURE(replication_fixture, "replace_animations: invalid input is rejected and changes nothing") {
    REQUIRE(controller.play_new(params(a).set_looped(), 0.5f) == 0);
    REQUIRE(controller.play_new(params(b)) == 1);
    REQUIRE(controller.update(0.1f));
    const auto before = controller.get_all_animation_parameters();
    std::string seen;
    controller.set_error_callback([&](const anim::status& s) { seen = s.message(); });

    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<params> list{params(b), params(a)};
    std::string expected;
    float elapsed = 0.1f, fade_time = 0.2f;
    SUBCASE("null animation") {
        list[1] = params();
        expected = "replace_animations: entry 1: animation parameters of '': animation is null";
    }
    SUBCASE("instance index beyond the limit (a fuzzed snapshot asked for 2^28)") {
        list[1].instance_index = std::size_t{1} << 28;
        expected = "replace_animations: entry 1: instance index 268435456 exceeds the limit 1048575";
    }
    SUBCASE("non-finite weight") {
        list[1].weight = nan;
        expected = "replace_animations: entry 1: animation parameters of 'A': weight is not finite";
    }
    SUBCASE("non-finite time") {
        list[1].set_time_precise(std::numeric_limits<double>::quiet_NaN());
        expected = "replace_animations: entry 1: animation parameters of 'A': time is not finite";
    }
    SUBCASE("negative delay") {
        list[1].target_weight_delay = -1.0f;
        expected = "replace_animations: entry 1: animation parameters of 'A': target weight delay is negative";
    }
    SUBCASE("duplicate identity") {
        list.push_back(params(a));
        expected = "replace_animations: entry 2 repeats animation 'A' instance index 0 of entry 1";
    }
    SUBCASE("elapsed not finite") {
        elapsed = inf;
        expected = "replace_animations: elapsed time is not finite";
    }
    SUBCASE("negative fade") {
        fade_time = -0.5f;
        expected = "replace_animations: fade time -0.500000 is negative";
    }
    const anim::status s = controller.replace_animations(list, elapsed, fade_time);
    CHECK_FALSE(s);
    CHECK(s.message() == expected);
    CHECK(seen == expected);
    CHECK(controller.last_error().message() == expected);
    check_identical(before, controller.get_all_animation_parameters());
}

TEST_CASE_FIXTURE(replication_fixture, "replace_animations: a changed start bone re-binds the matched instance") {
    anim::scene_node& arm = node.create_child("Arm");
    anim::scene_node& arm_hand = arm.create_child("Hand");
    anim::scene_node& leg = node.create_child("Leg");
    anim::scene_node& leg_hand = leg.create_child("Hand");
    auto move_hand = std::make_shared<anim::animation>("move hand");
    REQUIRE(move_hand->set_length(1.0f));
    REQUIRE(move_hand->add_transform_track("Hand", anim::channel::position).add_key({0.0f, {5, 0, 0}}));

    REQUIRE(controller.play_new(params(move_hand).set_looped()) == 0);
    REQUIRE(controller.update(0.1f));
    CHECK(arm_hand.position() == glm::vec3(5, 0, 0));  // first "Hand" depth-first
    CHECK(leg_hand.position() == glm::vec3(0, 0, 0));

    const std::vector<params> list{params(move_hand).set_looped().set_start_bone("Leg")};
    REQUIRE(controller.replace_animations(list, 0.0f, 0.0f));
    arm_hand.set_position({0, 0, 0});
    REQUIRE(controller.update(0.1f));
    CHECK(arm_hand.position() == glm::vec3(0, 0, 0));
    CHECK(leg_hand.position() == glm::vec3(5, 0, 0));
}

TEST_CASE("replace_animations: replaying recorded states reproduces the sender bit for bit") {
    auto x = line_animation("X", 1.0f, {1, 0, 0});
    auto y = line_animation("Y", 1.0f, {0, 1, 0});
    auto z = line_animation("Z", 1.0f, {0, 0, 1});
    auto once = line_animation("Once", 0.7f, {2, 2, 0});

    anim::scene scene_a, scene_b;
    anim::scene_node& node_a = scene_a.root().create_child("Actor");
    anim::scene_node& node_b = scene_b.root().create_child("Actor");
    anim::animation_controller sender(scene_a, node_a), receiver(scene_b, node_b);

    const auto replicate = [&](int frame) {
        const auto state = sender.get_all_animation_parameters();
        REQUIRE(receiver.replace_animations(state, 0.0f, 0.0f));
        INFO("frame " << frame);
        check_identical(state, receiver.get_all_animation_parameters());
    };

    std::size_t max_instances = 0;
    for (int frame = 0; frame < 160; ++frame) {
        switch (frame) {
        case 0: sender.play_new(params(x).set_looped(), 0.3f); break;
        case 10: sender.play_new_exclusive(params(y).set_looped().set_speed(1.5f), 0.4f); break;
        case 20: sender.play_new(params(z).set_looped().set_layer(1).set_additive().set_weight(0.5f)); break;
        case 30: sender.play_existing(params(x).set_looped(), 0.2f); break;
        case 40: sender.play_new(params(once).set_auto_fade_out(0.3f)); break;
        case 55: sender.fade(y, 0.5f, 0.25f); break;
        case 70: sender.stop(x, 0.3f); break;
        case 80: sender.update_animation_speed(z, -2.0f); break;
        case 90: sender.play_new(params(x).set_keep_on_completion().set_time_range(0.2f, 0.8f), 0.1f); break;
        case 95: sender.update_animation_time(y, 0.123f); break;
        case 100: sender.stop_layer(1, 0.0f); break;
        case 120: sender.stop_all(0.5f); break;
        case 140: sender.play_new(params(once).set_speed(-1.0f).set_time(0.7f)); break;
        default: break;
        }
        replicate(frame);  // after the calls, before the update
        const float dt = frame % 3 == 0 ? 1.0f / 60.0f : (frame % 3 == 1 ? 0.033f : 0.1f);
        REQUIRE(sender.update(dt));
        max_instances = std::max(max_instances, sender.get_num_animations());
        replicate(frame);
        REQUIRE(receiver.apply());
        CHECK(std::bit_cast<std::uint32_t>(node_a.position().x) == std::bit_cast<std::uint32_t>(node_b.position().x));
        CHECK(std::bit_cast<std::uint32_t>(node_a.position().y) == std::bit_cast<std::uint32_t>(node_b.position().y));
        CHECK(std::bit_cast<std::uint32_t>(node_a.position().z) == std::bit_cast<std::uint32_t>(node_b.position().z));
    }
    CHECK(max_instances >= 4);  // the script really overlapped fades, layers and stops
}

namespace {

/// A looped 2 s clip moving "Quad 2" by `magnitude` around (0, 1, 0): the clips of the Rebel Fork controller's own test.
std::shared_ptr<anim::animation> seed_translation(const std::string& name, glm::vec3 magnitude) {
    auto a = std::make_shared<anim::animation>(name);
    REQUIRE(a->set_length(2.0f));
    auto& track = a->add_transform_track("Quad 2", anim::channel::position);
    const glm::vec3 origin(0.0f, 1.0f, 0.0f);
    REQUIRE(track.add_key({0.0f, origin}));
    REQUIRE(track.add_key({0.5f, origin - magnitude}));
    REQUIRE(track.add_key({1.5f, origin + magnitude}));
    REQUIRE(track.add_key({2.0f, origin}));
    return a;
}

struct seed_actor {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Node");
    anim::scene_node& quad = node.create_child("Quad 1").create_child("Quad 2");
    anim::animation_controller controller{scene, node};
};

void check_state(const params& p, double time, float weight, float target, float delay) {
    CHECK(p.get_time_precise() == time);
    CHECK(p.weight == weight);
    CHECK(p.target_weight == target);
    CHECK(p.target_weight_delay == delay);
}

}  // namespace

TEST_CASE("replace_animations: a recorded cross-fade replayed with latency and a fade matches the recording") {
    // The Rebel Fork Framework's test "AnimationController merges result in smooth transition",
    // in our API.
    const auto x = seed_translation("TranslateX", {1, 0, 0});
    const auto z = seed_translation("TranslateZ", {0, 0, 2});

    seed_actor sender;
    REQUIRE(sender.controller.play_new(params(x).set_looped()) == 0);
    REQUIRE(sender.controller.update(5.0f));
    REQUIRE(sender.controller.play_new_exclusive(params(z).set_looped(), 1.0f) == 1);
    std::vector<std::vector<params>> recorded{sender.controller.get_all_animation_parameters()};
    for (int i = 0; i < 4; ++i) {
        REQUIRE(sender.controller.update(0.25f));
        recorded.push_back(sender.controller.get_all_animation_parameters());
    }

    // The recording, by hand: X at 5 s mod 2 = 1 s fades out over 1 s while Z fades in; both
    // advance 0.25 s per update; X is removed when it reaches 0.
    REQUIRE(recorded[0].size() == 2);
    check_state(recorded[0][0], 1.0, 1.0f, 0.0f, 1.0f);
    check_state(recorded[0][1], 0.0, 0.0f, 1.0f, 1.0f);
    for (int i = 1; i <= 3; ++i) {
        INFO("recording " << i + 1);
        const float f = 0.25f * static_cast<float>(i);
        REQUIRE(recorded[static_cast<std::size_t>(i)].size() == 2);
        check_state(recorded[static_cast<std::size_t>(i)][0], 1.0 + f, 1.0f - f, 0.0f, 1.0f - f);
        check_state(recorded[static_cast<std::size_t>(i)][1], f, f, 1.0f, 1.0f - f);
    }
    REQUIRE(recorded[4].size() == 1);
    check_state(recorded[4][0], 1.0, 1.0f, 1.0f, 0.0f);

    // The receiver runs X the same way, then gets each recording 2 s late (a whole loop of
    // both clips, so the caught-up times are the recorded ones) with a 1 s fade.
    seed_actor receiver;
    REQUIRE(receiver.controller.play_new(params(x).set_looped()) == 0);
    REQUIRE(receiver.controller.update(5.0f));
    for (std::size_t i = 0; i < recorded.size(); ++i) {
        INFO("replay " << i + 1);
        if (i > 0) REQUIRE(receiver.controller.update(0.25f));
        REQUIRE(receiver.controller.replace_animations(recorded[i], 2.0f, 1.0f));
        check_identical(recorded[i], receiver.controller.get_all_animation_parameters());
    }
    // The pop the rule prevents: Z's weight goes on rising linearly after the third replay.
    seed_actor again;
    REQUIRE(again.controller.play_new(params(x).set_looped()) == 0);
    REQUIRE(again.controller.update(5.0f));
    for (std::size_t i = 0; i < 3; ++i) {
        if (i > 0) REQUIRE(again.controller.update(0.25f));
        REQUIRE(again.controller.replace_animations(recorded[i], 2.0f, 1.0f));
    }
    REQUIRE(again.controller.get_num_animations() == 2);
    CHECK(again.controller.get_animation_parameters(1).target_weight_delay == 0.5f);
    REQUIRE(again.controller.update(0.25f));
    CHECK(again.controller.get_animation_parameters(1).weight == 0.75f);  // not 1
    CHECK(sender.quad.position() == receiver.quad.position());
}

TEST_CASE("replace_animations: random scripts replayed with latency and a fade match the sender") {
    // A sender plays random scripts; a receiver gets every frame's list `elapsed` late with a
    // fade. Which scripts a replay can reproduce exactly follows from the rules:
    // - elapsed * speed is a whole number of loops of every clip (lengths 0.5, 1 and 2 s,
    //   speeds 0, +-0.5, +-1, 2; elapsed 4 s), so the caught-up time is the recorded one;
    // - every call fades over the replay's fade time and changes the target it sets (a fade to
    //   the target already set restarts the sender's ramp, and a list carries no calls);
    // - the catch-up drops every entry heading to 0 (elapsed > fade), so the receiver keeps its
    //   own copy of it: the script does not change the speed or time of such an instance.
    constexpr float elapsed = 4.0f, fade_time = 0.5f;
    std::vector<std::shared_ptr<anim::animation>> clips{line_animation("Half", 0.5f, {1, 0, 0}),
                                                        line_animation("One", 1.0f, {0, 1, 0}),
                                                        line_animation("Two", 2.0f, {0, 0, 1})};
    const float speeds[] = {1.0f, -1.0f, 2.0f, 0.5f, -0.5f, 0.0f};
    const float steps[] = {1.0f / 60.0f, 1.0f / 30.0f, 0.033f, 0.1f, 0.25f};
    const float targets[] = {0.0f, 0.5f, 1.0f};
    // Tolerance on time, the only field computed differently on the two sides. The sender's
    // time t becomes t + elapsed * speed, wrapped, on the receiver: three double roundings
    // (sum, difference, fmod's base added back) at magnitudes below length + elapsed * |speed|
    // (at most 2 + 8 s), each at most half an ulp there. A fading-out instance keeps its own
    // copy on the receiver (its entry is dropped) for at most fade / smallest step = 30 more
    // updates, each adding one rounding. 64 half-ulps at 10 s covers both. The original test compares
    // with exact equality; it uses 0.25 s steps, where every sum is exact.
    const double time_tolerance = 64.0 * 10.0 * std::numeric_limits<double>::epsilon() / 2.0;

    std::size_t ramps_in_flight = 0;  // matched instances mid-ramp: where the delay rule matters
    std::size_t dropped_seen = 0;
    for (unsigned script = 1; script <= 24; ++script) {
        std::mt19937 rng(script);
        const auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };
        anim::scene scene_a, scene_b;
        anim::animation_controller sender(scene_a, scene_a.root().create_child("Actor"));
        anim::animation_controller receiver(scene_b, scene_b.root().create_child("Actor"));

        for (int frame = 0; frame < 150; ++frame) {
            INFO("script " << script << " frame " << frame);
            const auto& clip = clips[pick(clips.size())];
            const std::size_t last = sender.find_last_animation(clip);
            const bool fading_out = last != anim::npos && sender.get_animation_parameters(last).target_weight == 0.0f;
            const float target = targets[pick(3)];
            const bool new_target = last != anim::npos && sender.get_animation_parameters(last).target_weight != target;
            const params p = params(clip)
                                 .set_looped()
                                 .set_layer(static_cast<unsigned>(pick(2)))
                                 .set_speed(speeds[pick(6)])
                                 .set_weight(targets[1 + pick(2)])
                                 .set_additive(pick(4) == 0);
            const bool room = sender.get_num_animations() < 8;
            switch (pick(16)) {
            case 0:
                if (room) sender.play_new(p, fade_time);
                break;
            case 1:
                if (room) sender.play_new_exclusive(p, fade_time);
                break;
            case 2:
                if (room) sender.play_existing(p, fade_time);
                break;
            case 3:
                if (room) sender.play_existing_exclusive(p, fade_time);
                break;
            case 4:
                if (new_target) sender.fade(clip, target, fade_time);
                break;
            case 5:
                if (new_target) sender.update_animation_weight(clip, target, fade_time);
                break;
            case 6: sender.stop(clip, fade_time); break;
            case 7: sender.stop_layer(static_cast<unsigned>(pick(2)), fade_time); break;
            case 8:
                if (pick(4) == 0) sender.stop_all(fade_time);
                break;
            case 9:
                if (!fading_out) sender.update_animation_speed(clip, speeds[pick(6)]);
                break;
            case 10:
                // Below the length: the loop's end and start are one point, written either way.
                if (!fading_out)
                    sender.update_animation_time(clip, clip->length() * static_cast<float>(pick(8)) / 8.0f);
                break;
            default: break;  // most frames only update
            }
            const auto state = sender.get_all_animation_parameters();
            REQUIRE(receiver.replace_animations(state, elapsed, fade_time));
            const auto replayed = receiver.get_all_animation_parameters();

            // Order (docs/controller.md, "Replication", step 6): the receiver's own copies of
            // dropped entries first, then every other entry in list order.
            REQUIRE(replayed.size() == state.size());
            std::vector<const params*> live;
            for (const auto& e : state)
                if (e.target_weight != 0.0f) live.push_back(&e);
            const std::size_t dropped = state.size() - live.size();
            dropped_seen += dropped;
            for (std::size_t i = 0; i < live.size(); ++i) {
                CHECK(replayed[dropped + i].animation() == live[i]->animation());
                CHECK(replayed[dropped + i].instance_index == live[i]->instance_index);
            }
            for (const params& expected : state) {
                const auto got = std::find_if(replayed.begin(), replayed.end(), [&](const params& r) {
                    return r.animation() == expected.animation() && r.instance_index == expected.instance_index;
                });
                REQUIRE(got != replayed.end());
                INFO("expected " << expected << " got " << *got);
                params same_time = *got;
                const double diff = std::abs(got->get_time_precise() - expected.get_time_precise());
                const double length = expected.time_max() - expected.time_min();
                // 0 and the length are the same point of a loop; the direction of travel
                // decides which of them a wrap produces.
                CHECK((diff <= time_tolerance || std::abs(diff - length) <= time_tolerance));
                same_time.set_time_precise(expected.get_time_precise());
                CHECK(anim::identical(expected, same_time));
                if (expected.target_weight != 0.0f && expected.target_weight_delay > 0.0f && expected.weight != 0.0f)
                    ++ramps_in_flight;
            }
            const float dt = steps[pick(5)];
            REQUIRE(sender.update(dt));
            REQUIRE(receiver.update(dt));
        }
    }
    // The scripts really ran ramps through replays, and fade-outs whose entries were dropped.
    CHECK(ramps_in_flight > 500);
    CHECK(dropped_seen > 500);
}

namespace {

/// Bytes the heap hands out while `f` runs (frees not subtracted).
template <class F>
std::size_t bytes_allocated_by(F&& f) {
    anim_test::allocated_bytes() = 0;
    anim_test::counting_allocations() = true;
    f();
    anim_test::counting_allocations() = false;
    return anim_test::allocated_bytes();
}

std::vector<params> one_entry_per_clip(const std::vector<std::shared_ptr<anim::animation>>& clips,
                                       std::size_t instance_index) {
    std::vector<params> list;
    for (const auto& clip : clips) {
        params p = params(clip).set_looped();
        p.instance_index = instance_index;
        list.push_back(p);
    }
    return list;
}

}  // namespace

TEST_CASE_FIXTURE(replication_fixture, "replace_animations: free instance indices below a large one are still found") {
    params high = params(a).set_looped();
    high.instance_index = 5;
    REQUIRE(controller.replace_animations(std::vector<params>{high}, 0.0f, 0.0f));
    // Free below 5: 0..4, then 6 (5 is taken).
    for (std::size_t expected : {0u, 1u, 2u, 3u, 4u, 6u}) {
        const std::size_t i = controller.add_animation(params(a));
        REQUIRE(i != anim::npos);
        CHECK(at(i).instance_index == expected);
    }
    REQUIRE(controller.remove_animation(3));  // frees instance index 2 (positions: 5, 0, 1, 2, ...)
    const std::size_t i = controller.add_animation(params(a));
    CHECK(at(i).instance_index == 2);
    const std::size_t j = controller.add_animation(params(a));
    CHECK(at(j).instance_index == 7);
}

TEST_CASE("replace_animations: instance index 1,048,575 costs what index 0 costs") {
    // Sixteen clips, one entry each with the largest accepted index: the free indices below
    // it are one run per clip, not a million entries (which made this grow by 128 MB).
    std::vector<std::shared_ptr<anim::animation>> clips;
    for (int i = 0; i < 16; ++i) clips.push_back(line_animation("clip" + std::to_string(i), 1.0f, {1, 0, 0}));
    const auto low = one_entry_per_clip(clips, 0);
    const auto high = one_entry_per_clip(clips, anim::detail::max_replicated_instance_index);
    REQUIRE(high[0].instance_index == 1'048'575u);

    anim::scene scene;
    anim::animation_controller controller(scene, scene.root().create_child("Actor"));
    std::size_t low_bytes = 0, high_bytes = 0;
    for (int round = 0; round < 3; ++round) {  // also again and again, as a replicated game calls it
        low_bytes = bytes_allocated_by([&] { REQUIRE(controller.replace_animations(low, 0.0f, 0.0f)); });
        high_bytes = bytes_allocated_by([&] { REQUIRE(controller.replace_animations(high, 0.0f, 0.0f)); });
    }
    INFO("index 0: " << low_bytes << " bytes, index 1048575: " << high_bytes << " bytes");
    // One free run (two words) per clip, plus room for releasing: well below a kilobyte more.
    CHECK(high_bytes <= low_bytes + 16 * 64);
    CHECK(high_bytes < 64 * 1024);

    // The indices below are still free, smallest first; removing instances again allocates
    // nothing (removal runs inside update()).
    REQUIRE(controller.add_animation(params(clips[0]).set_looped()) == 16);
    REQUIRE(controller.add_animation(params(clips[0]).set_looped()) == 17);
    CHECK(controller.get_animation_parameters(16).instance_index == 0);
    CHECK(controller.get_animation_parameters(17).instance_index == 1);
    REQUIRE(controller.stop_all(0.0f) == 18);
    anim_test::allocation_count() = 0;
    anim_test::counting_allocations() = true;
    const anim::status s = controller.update(0.1f);
    anim_test::counting_allocations() = false;
    REQUIRE(s);
    CHECK(controller.get_num_animations() == 0);
    CHECK(anim_test::allocation_count() == 0);
}

TEST_CASE("replace_animations: the work per call grows with the list, not with its instance indices") {
    // Lists of 64 and 256 entries over 64 clips, all at the largest index: the bytes a call
    // allocates (the merge and the index pool) grow by at most the 4x of the list.
    std::vector<std::shared_ptr<anim::animation>> clips;
    for (int i = 0; i < 64; ++i) clips.push_back(line_animation("clip" + std::to_string(i), 1.0f, {1, 0, 0}));
    const auto list_of = [&](std::size_t per_clip) {
        std::vector<params> list;
        for (std::size_t k = 0; k < per_clip; ++k)
            for (const auto& clip : clips) {
                params p = params(clip).set_looped();
                p.instance_index = anim::detail::max_replicated_instance_index - k * 1000;
                list.push_back(p);
            }
        return list;
    };
    const auto small = list_of(1), large = list_of(4);
    anim::scene scene;
    anim::animation_controller controller(scene, scene.root().create_child("Actor"));
    REQUIRE(controller.replace_animations(small, 0.0f, 0.0f));
    const std::size_t small_bytes =
        bytes_allocated_by([&] { REQUIRE(controller.replace_animations(small, 0.0f, 0.0f)); });
    REQUIRE(controller.replace_animations(large, 0.0f, 0.0f));
    const std::size_t large_bytes =
        bytes_allocated_by([&] { REQUIRE(controller.replace_animations(large, 0.0f, 0.0f)); });
    INFO("64 entries: " << small_bytes << " bytes, 256 entries: " << large_bytes << " bytes");
    CHECK(large_bytes <= 5 * small_bytes);
    CHECK(large_bytes < 1024 * 1024);
}
