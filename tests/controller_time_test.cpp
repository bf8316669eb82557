// Time at the end of the range and over long playback (docs/controller.md, "Time"): wrap
// and completion are decided on the time as get_time() reports it, and time is kept in
// double so that hours of 1/60 s steps advance exactly.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

struct time_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    anim::animation_controller controller{scene, node};
    std::vector<std::string> fired;
    std::vector<float> fired_at;

    time_fixture() {
        controller.set_trigger_callback([this](auto& c, const auto& event) {
            fired.push_back(std::get<std::string>(event.trigger->payload));
            fired_at.push_back(c.get_num_animations() > 0 ? c.get_animation_parameters(0).get_time() : -1.0f);
        });
    }

    static std::shared_ptr<anim::animation> make(float length) {
        auto a = std::make_shared<anim::animation>("A");
        REQUIRE(a->set_length(length));
        return a;
    }
    anim::animation_parameters at(std::size_t i) const { return *controller.get_animation_parameters(i); }
};

}  // namespace

TEST_CASE_FIXTURE(time_fixture, "looped: a step that lands on max up to float rounding wraps to min") {
    auto a = make(1.0f);
    REQUIRE(a->add_trigger(0.97f, std::string("late")));
    REQUIRE(a->add_trigger(1.0f, std::string("end")));
    REQUIRE(a->add_trigger(0.0f, std::string("start")));
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped().set_time(0.95f)) == 0);
    // 0.95f + 0.05f in double is 0.99999998..., which get_time() would report as 1.0f.
    REQUIRE(controller.update(0.05f));
    CHECK(at(0).get_time() == 0.0f);
    CHECK(at(0).get_time_precise() == 0.0);
    // The seam was crossed: (0.95, 1] and [0, 0]; each trigger once.
    CHECK(fired == std::vector<std::string>{"start", "late", "end"});
    fired.clear();
    REQUIRE(controller.update(0.5f));
    CHECK(at(0).get_time() == 0.5f);
    CHECK(fired.empty());  // the start of the step is excluded
}

TEST_CASE_FIXTURE(time_fixture, "not looped: a step that lands on max up to float rounding completes in that step") {
    auto a = make(2.0f);
    REQUIRE(a->add_trigger(2.0f, std::string("end")));
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_time(1.9f)) == 0);
    REQUIRE(controller.update(0.1f));  // 1.9f + 0.1f = 1.99999997... -> 2.0f
    CHECK(controller.get_num_animations() == 0);
    CHECK(fired == std::vector<std::string>{"end"});
}

TEST_CASE_FIXTURE(time_fixture, "not looped with auto fade-out: the fade starts in the step that lands on max") {
    auto a = make(2.0f);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_time(1.9f).set_auto_fade_out(0.5f)) == 0);
    REQUIRE(controller.update(0.1f));
    REQUIRE(controller.get_num_animations() == 1);
    CHECK(at(0).get_time() == 2.0f);
    CHECK(at(0).target_weight == 0.0f);
    // Overtime is max(0, t - max) = 0 (t lies a hair below max): the whole fade is left.
    CHECK(at(0).target_weight_delay == 0.5f);
    CHECK(at(0).weight == 1.0f);
    CHECK(at(0).remove_on_zero_weight);
    REQUIRE(controller.update(0.25f));
    CHECK(at(0).weight == doctest::Approx(0.5f));
    REQUIRE(controller.update(0.25f));
    CHECK(controller.get_num_animations() == 0);
}

TEST_CASE_FIXTURE(time_fixture, "negative speed: a step that lands on min up to float rounding wraps or completes") {
    auto a = make(2.0f);
    REQUIRE(a->add_trigger(1.0f, std::string("min")));
    REQUIRE(a->add_trigger(2.0f, std::string("max")));
    // Range [1, 2]; 1.1f - 0.1f in double is 1.0000000223..., which rounds to 1.0f.
    REQUIRE(
        controller.play_new(
            anim::animation_parameters(a).set_looped().set_time_range(1.0f, 2.0f).set_time(1.1f).set_speed(-1.0f)) ==
        0);
    REQUIRE(controller.update(0.1f));
    CHECK(at(0).get_time() == 2.0f);  // reaching min gives max
    CHECK(fired == std::vector<std::string>{"min", "max"});
    fired.clear();
    REQUIRE(controller.update(0.5f));
    CHECK(at(0).get_time() == 1.5f);
    CHECK(fired.empty());  // 2 was the start of this step: excluded
    REQUIRE(controller.remove_animation(0));

    REQUIRE(controller.play_new(
                anim::animation_parameters(a).set_time_range(1.0f, 2.0f).set_time(1.1f).set_speed(-1.0f)) == 0);
    REQUIRE(controller.update(0.1f));
    CHECK(controller.get_num_animations() == 0);  // completed, removed
    CHECK(fired == std::vector<std::string>{"min"});
    fired.clear();

    // From 0 the same holds exactly: 0.05f - 0.05f = 0 = min.
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped().set_time(0.05f).set_speed(-1.0f)) == 0);
    REQUIRE(controller.update(0.05f));
    CHECK(at(0).get_time() == 2.0f);
}

TEST_CASE_FIXTURE(time_fixture, "a 10-hour range plays exactly: 1e6 steps of 1/60 s advance by 1e6 steps within 1 ms") {
    auto a = make(36000.0f);
    REQUIRE(a->add_trigger(10000.0f, std::string("10000 s")));
    REQUIRE(controller.play_new(anim::animation_parameters(a)) == 0);
    const float dt = 1.0f / 60.0f;
    bool ok = true;
    for (int i = 0; i < 1000000; ++i) ok = controller.update(dt).ok() && ok;
    REQUIRE(ok);
    const double expected = 1e6 * static_cast<double>(dt);  // 16666.6675... s
    CHECK(std::abs(at(0).get_time_precise() - expected) < 1e-3);
    CHECK(std::abs(static_cast<double>(at(0).get_time()) - expected) < 1e-3);
    REQUIRE(fired.size() == 1);
    CHECK(fired_at[0] >= 10000.0f);
    CHECK(fired_at[0] < 10000.0f + dt);
}

TEST_CASE_FIXTURE(time_fixture, "a looped 1 s range drifts less than 1 ms in phase over 1e6 steps of 1/60 s") {
    auto a = make(1.0f);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped()) == 0);
    const float dt = 1.0f / 60.0f;
    bool ok = true;
    for (int i = 0; i < 1000000; ++i) ok = controller.update(dt).ok() && ok;
    REQUIRE(ok);
    const double expected = std::fmod(1e6 * static_cast<double>(dt), 1.0);  // 0.6675...
    CHECK(std::abs(at(0).get_time_precise() - expected) < 1e-3);

    // Backwards too.
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped().set_speed(-1.0f)) == 1);
    for (int i = 0; i < 1000000; ++i) ok = controller.update(dt).ok() && ok;
    REQUIRE(ok);
    // Starting at 0, -16666.6675 s is 1 - 0.6675... in phase.
    CHECK(std::abs(at(1).get_time_precise() - (1.0 - expected)) < 1e-3);
}
