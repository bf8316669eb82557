// replace_animations: merging an external parameter list into a running controller
// (docs/controller.md, "Replication: replace_animations"). Expected values are worked out by
// hand from the rules in that section.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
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
    "replace_animations: changed target gets at least the fade, unchanged target keeps the entry's delay") {
    REQUIRE(controller.play_new(params(a).set_looped(), 0.5f) == 0);  // weight 0 -> 1 over 0.5 s
    REQUIRE(controller.update(0.15f));
    REQUIRE(at(0).weight == 0.3f);

    params entry = params(a).set_looped();
    entry.weight = 0.9f;
    entry.target_weight = 1.0f;
    entry.target_weight_delay = 0.05f;

    SUBCASE("unchanged target: the entry's delay") {
        REQUIRE(controller.replace_animations(std::vector<params>{entry}, 0.0f, 0.4f));
        CHECK(at(0).weight == 0.3f);
        CHECK(at(0).target_weight == 1.0f);
        CHECK(at(0).target_weight_delay == 0.05f);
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
