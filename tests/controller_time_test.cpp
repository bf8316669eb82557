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

TEST_CASE_FIXTURE(time_fixture, "a time range outside [0, length] is rejected by the call that receives it") {
    auto a = make(2.0f);
    std::vector<std::string> reported;
    controller.set_error_callback([&](const anim::status& s) { reported.push_back(s.message()); });
    // The builder keeps what it is given; it cannot fail (docs/parameters.md, "Validation").
    const auto late = anim::animation_parameters(a).set_looped().set_time_range(1.0f, 5.0f);
    CHECK(late.time_min() == 1.0f);
    CHECK(late.time_max() == 5.0f);
    CHECK(late.get_time() == 1.0f);  // clamped into the range as given
    CHECK(late.validate().code() == anim::errc::out_of_range);

    CHECK(controller.add_animation(late) == anim::animation_controller::npos);
    CHECK(controller.last_error().code() == anim::errc::out_of_range);
    CHECK(controller.last_error().message() ==
          "add_animation: animation parameters of 'A': time range [1.000000, 5.000000] lies outside the "
          "animation's [0, 2.000000]");
    const auto negative = anim::animation_parameters(a).set_looped().set_time_range(-3.0f, -1.0f);
    CHECK(controller.play_new(negative, 0.5f) == anim::animation_controller::npos);
    CHECK(controller.last_error().message() ==
          "play_new: animation parameters of 'A': time range [-3.000000, -1.000000] lies outside the "
          "animation's [0, 2.000000]");
    // Bounds in the wrong order are not swapped: the time could not be clamped into them.
    const auto reversed = anim::animation_parameters(a).set_time(0.75f).set_time_range(1.5f, 0.5f);
    CHECK(reversed.get_time() == 0.75f);
    CHECK(controller.play_existing_exclusive(reversed, 0.0f) == anim::animation_controller::npos);
    CHECK(controller.last_error().code() == anim::errc::invalid_argument);
    CHECK(controller.last_error().message() ==
          "play_existing_exclusive: animation parameters of 'A': time range [1.500000, 0.500000] has its minimum "
          "above its maximum");
    const auto nan = anim::animation_parameters(a).set_time_range(std::nanf(""), 1.0f);
    CHECK(controller.play_new_exclusive(nan, 0.0f) == anim::animation_controller::npos);
    CHECK(controller.last_error().message() ==
          "play_new_exclusive: animation parameters of 'A': time min is not finite");
    CHECK(reported.size() == 4);
    CHECK(controller.get_num_animations() == 0);

    // The whole length and an empty range at either end are accepted.
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_looped().set_time_range(0.0f, 2.0f)) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_time_range(2.0f, 2.0f)) == 1);
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_time_range(0.0f, 0.0f)) == 2);

    // update_animation and replace_animations name themselves and change nothing.
    const auto before = controller.get_all_animation_parameters();
    auto widened = at(0);
    widened.set_time_range(0.0f, 2.5f);
    CHECK_FALSE(controller.update_animation(0, widened));
    CHECK(controller.last_error().message() ==
          "update_animation: animation parameters of 'A': time range [0.000000, 2.500000] lies outside the "
          "animation's [0, 2.000000]");
    std::vector<anim::animation_parameters> list = before;
    list[1].set_time_range(-1.0f, 2.0f);
    CHECK_FALSE(controller.replace_animations(list, 0.0f, 0.0f));
    CHECK(controller.last_error().message() ==
          "replace_animations: entry 1: animation parameters of 'A': time range [-1.000000, 2.000000] lies outside "
          "the animation's [0, 2.000000]");
    CHECK(controller.get_all_animation_parameters() == before);
    CHECK(reported.size() == 6);
}

TEST_CASE_FIXTURE(time_fixture, "snapshots refuse to write and to read a time range outside [0, length]") {
    auto a = make(2.0f);
    auto p = anim::animation_parameters(a).set_looped().set_time_range(1.0f, 5.0f);
    const std::vector<anim::animation_parameters> state{p};
    const auto text = anim::write_snapshot_text(state);
    REQUIRE_FALSE(text);
    CHECK(text.error().message() ==
          "write_snapshot_text: instance 0: animation parameters of 'A': time range [1.000000, 5.000000] lies outside "
          "the animation's [0, 2.000000]");
    CHECK_FALSE(anim::write_snapshot_binary(state));
    // A text snapshot written for a longer clip of the same name is refused when read.
    auto longer = make(5.0f);
    const auto written = anim::write_snapshot_text(std::vector<anim::animation_parameters>{
        anim::animation_parameters(longer).set_looped().set_time_range(1.0f, 5.0f)});
    REQUIRE(written);
    const auto read = anim::read_snapshot_text(*written, [&](const std::string&) { return a; });
    REQUIRE_FALSE(read);
    CHECK(read.error().code() == anim::errc::out_of_range);
    CHECK(read.error().message().find("time range [1.000000, 5.000000] lies outside the animation's [0, 2.000000]") !=
          std::string::npos);
}
