// docs/controller_api.md, "One update": one update of an instance — time, weight, auto fade-out, removal, triggers.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <memory>
#include <string>
#include <vector>

namespace {

using anim_test::constant_position;

struct update_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    std::shared_ptr<anim::animation> a = constant_position("A", {1, 0, 0});
    anim::animation_controller controller{scene, node};

    anim::animation_parameters at(std::size_t i) const { return *controller.get_animation_parameters(i); }
    std::size_t play(const anim::animation_parameters& p) {
        const std::size_t i = controller.add_animation(p);
        REQUIRE(i != anim::npos);
        return i;
    }
    anim::animation_parameters params() const { return anim::animation_parameters(a); }
};

}  // namespace

TEST_CASE_FIXTURE(update_fixture, "looped time wraps with the remainder; reaching the end exactly gives the start") {
    play(params().set_looped().set_time(0.5f));
    REQUIRE(controller.update(0.5f));
    CHECK(at(0).get_time() == 0.0f);  // 0.5 + 0.5 reaches max 1 exactly -> min
    REQUIRE(controller.update(0.75f));
    CHECK(at(0).get_time() == 0.75f);
    REQUIRE(controller.update(0.5f));
    CHECK(at(0).get_time() == doctest::Approx(0.25f));  // 1.25 -> 0.25
    REQUIRE(controller.update(2.5f));
    CHECK(at(0).get_time() == doctest::Approx(0.75f));  // several loops in one step
}

TEST_CASE_FIXTURE(update_fixture, "looped time with negative speed wraps from the start to the end") {
    play(params().set_looped().set_time(0.25f).set_speed(-1.0f));
    REQUIRE(controller.update(0.5f));
    CHECK(at(0).get_time() == doctest::Approx(0.75f));  // 0.25 - 0.5 = -0.25 -> 1 - 0.25
    REQUIRE(controller.update(0.75f));
    CHECK(at(0).get_time() == 1.0f);  // reaching min exactly gives max
    REQUIRE(controller.update(0.25f));
    CHECK(at(0).get_time() == 0.75f);
}

TEST_CASE_FIXTURE(update_fixture, "a step of 1e9 seconds on a looped instance returns at once with the right time") {
    play(params().set_looped().set_time(0.25f));
    REQUIRE(controller.update(1e9f));
    CHECK(at(0).get_time() == 0.25f);  // 1e9 whole loops
    play(params().set_looped().set_time_range(0.0f, 0.75f).set_time(0.5f));
    REQUIRE(controller.update(1e9f));
    // (0.5 + 1e9) mod 0.75: 1e9 = 1333333333 * 0.75 + 0.25, so 0.5 + 0.25 = 0.75 -> wraps to 0.
    CHECK(at(1).get_time() == doctest::Approx(0.0f));
}

TEST_CASE_FIXTURE(update_fixture, "looped time with an empty range stays; speed scales time, not weights") {
    play(params().set_looped().set_time_range(0.5f, 0.5f));
    REQUIRE(controller.update(0.3f));
    CHECK(at(0).get_time() == 0.5f);
    auto p = params().set_looped().set_speed(2.0f);
    p.weight = 0.0f;
    p.target_weight = 1.0f;
    p.target_weight_delay = 1.0f;
    play(p);
    REQUIRE(controller.update(0.25f));
    CHECK(at(1).get_time() == 0.5f);
    CHECK(at(1).weight == doctest::Approx(0.25f));  // the ramp uses real seconds
    CHECK(at(1).target_weight_delay == doctest::Approx(0.75f));
}

TEST_CASE_FIXTURE(update_fixture, "zero speed leaves time alone and completes nothing") {
    play(params().set_time(1.0f).set_speed(0.0f));
    REQUIRE(controller.update(0.5f));
    REQUIRE(controller.get_num_animations() == 1);
    CHECK(at(0).get_time() == 1.0f);
}

TEST_CASE_FIXTURE(update_fixture, "non-looped instances clamp, complete and are removed unless kept") {
    play(params().set_time(0.5f));
    play(params().set_time(0.5f).set_keep_on_completion());
    REQUIRE(controller.update(0.25f));
    REQUIRE(controller.get_num_animations() == 2);
    CHECK(at(0).get_time() == 0.75f);
    REQUIRE(controller.update(0.25f));  // reaches max exactly: completes
    REQUIRE(controller.get_num_animations() == 1);
    CHECK(at(0).instance_index == 1);
    CHECK(at(0).get_time() == 1.0f);
    REQUIRE(controller.update(0.25f));
    CHECK(at(0).get_time() == 1.0f);
    CHECK(at(0).weight == 1.0f);
}

TEST_CASE_FIXTURE(update_fixture, "negative speed completes at the start") {
    play(params().set_time(0.5f).set_speed(-1.0f));
    REQUIRE(controller.update(0.25f));
    CHECK(at(0).get_time() == 0.25f);
    REQUIRE(controller.update(0.5f));
    CHECK(controller.get_num_animations() == 0);
}

TEST_CASE_FIXTURE(update_fixture, "weight ramps linearly to the target over the delay") {
    auto p = params().set_keep_on_zero_weight().set_looped();
    p.weight = 0.0f;
    p.target_weight = 1.0f;
    p.target_weight_delay = 1.0f;
    play(p);
    // lerp(w, target, dt / delay) with the delay shrinking by dt: 0.25, 0.5, 0.75, 1.
    for (float expected : {0.25f, 0.5f, 0.75f, 1.0f}) {
        REQUIRE(controller.update(0.25f));
        CHECK(at(0).weight == doctest::Approx(expected));
    }
    CHECK(at(0).target_weight_delay == 0.0f);
    REQUIRE(controller.update(0.25f));
    CHECK(at(0).weight == 1.0f);
    // Delay 0: the weight jumps to the target.
    REQUIRE(controller.update_animation_weight(a, 0.5f, 0.0f));
    auto q = at(0);
    q.target_weight = 0.25f;
    REQUIRE(controller.update_animation(0, q));
    REQUIRE(controller.update(0.0f));
    CHECK(at(0).weight == 0.25f);
}

TEST_CASE_FIXTURE(update_fixture, "auto fade-out starts at completion and counts the overtime") {
    play(params().set_time(0.75f).set_auto_fade_out(0.5f));
    // 0.75 + 0.5 = 1.25: completes with 0.25 s overtime. target 0, delay 0.5 - 0.25 = 0.25,
    // weight = lerp(1, 0, 0.25 / 0.5) = 0.5.
    REQUIRE(controller.update(0.5f));
    REQUIRE(controller.get_num_animations() == 1);
    CHECK(at(0).get_time() == 1.0f);
    CHECK(at(0).weight == doctest::Approx(0.5f));
    CHECK(at(0).target_weight == 0.0f);
    CHECK(at(0).target_weight_delay == doctest::Approx(0.25f));
    CHECK(at(0).remove_on_zero_weight);
    REQUIRE(controller.update(0.125f));
    CHECK(at(0).weight == doctest::Approx(0.25f));
    REQUIRE(controller.update(0.125f));
    CHECK(controller.get_num_animations() == 0);
}

TEST_CASE_FIXTURE(update_fixture, "auto fade-out with speed 2: overtime is in real seconds") {
    play(params().set_time(0.75f).set_speed(2.0f).set_auto_fade_out(1.0f).set_keep_on_zero_weight());
    // s = 0.25 * 2 = 0.5 -> 1.25: 0.25 past the end in animation time = 0.125 s real time.
    REQUIRE(controller.update(0.25f));
    CHECK(at(0).weight == doctest::Approx(0.875f));
    CHECK(at(0).target_weight_delay == doctest::Approx(0.875f));
    CHECK(at(0).remove_on_zero_weight);  // forced on
}

TEST_CASE_FIXTURE(update_fixture, "auto fade-out longer than the overtime removes at once") {
    play(params().set_time(0.75f).set_auto_fade_out(0.5f));
    REQUIRE(controller.update(1.0f));  // overtime 0.75 >= 0.5: weight 0, delay 0
    CHECK(controller.get_num_animations() == 0);
}

TEST_CASE_FIXTURE(update_fixture, "zero-weight removal: only when weight and target are both ~0") {
    auto fading_in = params().set_looped();
    fading_in.weight = 0.0f;
    fading_in.target_weight_delay = 0.5f;
    play(fading_in);
    auto zero = params().set_looped().set_weight(0.0f);
    play(zero);
    auto kept = params().set_looped().set_weight(0.0f).set_keep_on_zero_weight();
    play(kept);
    auto tiny = params().set_looped().set_weight(0.00005f);
    play(tiny);
    REQUIRE(controller.update(0.0f));
    REQUIRE(controller.get_num_animations() == 2);
    CHECK(at(0).instance_index == 0);  // fading in from 0 survives update(0)
    CHECK(at(1).instance_index == 2);  // kept on zero weight
    CHECK_FALSE(at(1).remove_on_zero_weight);
}

TEST_CASE_FIXTURE(update_fixture, "an instance with weight 0 contributes nothing; no instances, no effect") {
    node.set_position({5, 6, 7});
    REQUIRE(controller.update(0.1f));
    CHECK(node.position() == glm::vec3(5, 6, 7));
    play(params().set_looped().set_weight(0.0f).set_keep_on_zero_weight());
    REQUIRE(controller.update(0.1f));
    CHECK(node.position() == glm::vec3(5, 6, 7));
    REQUIRE(controller.update_animation_weight(a, 1.0f));
    REQUIRE(controller.update(0.1f));
    CHECK(node.position() == glm::vec3(1, 0, 0));
}

namespace {

struct trigger_fixture : update_fixture {
    std::vector<std::string> fired;

    trigger_fixture() {
        a = constant_position("T", {1, 0, 0});
        REQUIRE(a->add_trigger(0.0f, std::string("zero")));
        REQUIRE(a->add_trigger(0.25f, std::string("quarter")));
        REQUIRE(a->add_trigger(0.75f, std::string("three quarters")));
        controller.set_trigger_callback(
            [this](auto&, const auto& event) { fired.push_back(std::get<std::string>(event.trigger->payload)); });
    }
    std::vector<std::string> step(float dt) {
        fired.clear();
        REQUIRE(controller.update(dt));
        return fired;
    }
    using list = std::vector<std::string>;
};

}  // namespace

TEST_CASE_FIXTURE(trigger_fixture, "triggers fire forward: start excluded, end included, across the wrap") {
    play(params().set_looped().set_time(0.5f));
    CHECK(step(0.25f) == list{"three quarters"});  // (0.5, 0.75]
    CHECK(step(0.125f).empty());                   // (0.75, 0.875]: start excluded
    CHECK(step(0.25f) == list{"zero"});            // (0.875, 1] + [0, 0.125]
    CHECK(step(0.125f) == list{"quarter"});        // (0.125, 0.25]
    CHECK(step(0.0f).empty());
    CHECK(step(3.0f) == list{"zero", "quarter", "three quarters"});  // whole loops: each once
}

TEST_CASE_FIXTURE(trigger_fixture, "triggers fire backward across the wrap") {
    play(params().set_looped().set_time(0.125f).set_speed(-1.0f));
    CHECK(step(0.25f) == list{"zero"});             // [0, 0.125) then [0.875, 1]
    CHECK(step(0.125f) == list{"three quarters"});  // [0.75, 0.875)
    CHECK(step(0.25f).empty());                     // [0.5, 0.75): start excluded
    CHECK(step(0.25f) == list{"quarter"});          // [0.25, 0.5)
}

TEST_CASE_FIXTURE(trigger_fixture, "a non-looped instance reports the trigger at its end once, even when removed") {
    REQUIRE(a->add_trigger(1.0f, std::string("end")));
    play(params().set_time(0.5f));
    CHECK(step(1.0f) == list{"three quarters", "end"});
    CHECK(controller.get_num_animations() == 0);
}

TEST_CASE_FIXTURE(trigger_fixture, "trigger callbacks run after the pass and may stop and play animations") {
    auto other = constant_position("Other", {1, 0, 0});
    std::size_t seen_count = 0;
    controller.set_trigger_callback([&](anim::animation_controller& c, const auto& event) {
        fired.push_back(std::get<std::string>(event.trigger->payload));
        seen_count = c.get_num_animations();
        CHECK(c.stop(a));
        CHECK(c.play_new(anim::animation_parameters(other).set_looped(), 0.0f) != anim::npos);
    });
    play(params().set_looped().set_time(0.5f));
    play(params().set_time(0.75f));  // completes in this step: already removed when callbacks run
    CHECK(step(0.25f) == list{"three quarters"});
    CHECK(seen_count == 1);
    REQUIRE(controller.get_num_animations() == 2);
    CHECK(at(0).animation() == a);
    CHECK(at(0).target_weight == 0.0f);
    CHECK(at(1).animation() == other);
    step(0.1f);
    REQUIRE(controller.get_num_animations() == 1);
    CHECK(at(0).animation() == other);
}

TEST_CASE_FIXTURE(trigger_fixture,
                  "a trigger callback may update the controller; nested events fire after the outer ones") {
    int depth = 0;
    controller.set_trigger_callback([&](anim::animation_controller& c, const auto& event) {
        fired.push_back(std::get<std::string>(event.trigger->payload));
        if (depth++ == 0) CHECK(c.update(0.5f));  // 0.75 -> 1.25: crosses "zero" and "quarter"
    });
    play(params().set_looped().set_time(0.5f));
    CHECK(step(0.25f) == list{"three quarters", "zero", "quarter"});
    CHECK(at(0).get_time() == doctest::Approx(0.25f));
}
