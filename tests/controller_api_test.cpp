// docs/controller_api.md: the low- and medium-level controller API, and its rejection of bad input.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

using anim_test::constant_position;

struct api_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    std::shared_ptr<anim::animation> a = constant_position("A", {1, 2, 3});
    std::shared_ptr<anim::animation> b = constant_position("B", {1, 2, 3});
    anim::animation_controller controller{scene, node};

    anim::animation_parameters params(const std::shared_ptr<anim::animation>& animation) const {
        return anim::animation_parameters(animation);
    }
    anim::animation_parameters at(std::size_t i) const { return *controller.get_animation_parameters(i); }
};

constexpr float nan = std::numeric_limits<float>::quiet_NaN();
constexpr float inf = std::numeric_limits<float>::infinity();

}  // namespace

TEST_CASE("animation_parameters defaults, builders and equality (docs/parameters.md)") {
    auto a = constant_position("A", {1, 2, 3}, 2.0f);
    anim::animation_parameters p(a);
    CHECK(p.animation() == a);
    CHECK(p.animation_name_hash() == anim::hash_name("A"));
    CHECK(p.instance_index == 0);
    CHECK_FALSE(p.looped);
    CHECK(p.remove_on_completion);
    CHECK(p.layer == 0);
    CHECK(p.blend_mode == anim::blend_mode::lerp);
    CHECK(p.start_bone.empty());
    CHECK(p.auto_fade_out_time == 0.0f);
    CHECK(p.get_time() == 0.0f);
    CHECK(p.time_min() == 0.0f);
    CHECK(p.time_max() == 2.0f);
    CHECK(p.speed == 1.0f);
    CHECK(p.remove_on_zero_weight);
    CHECK(p.weight == 1.0f);
    CHECK(p.target_weight == 1.0f);
    CHECK(p.target_weight_delay == 0.0f);

    anim::animation_parameters q(a);
    CHECK(p == q);
    q.set_looped()
        .set_layer(3)
        .set_additive()
        .set_weight(0.25f)
        .set_speed(-2.0f)
        .set_start_bone("Spine")
        .set_auto_fade_out(0.5f)
        .set_time(1.5f)
        .set_keep_on_completion()
        .set_keep_on_zero_weight();
    CHECK(q.looped);
    CHECK(q.layer == 3);
    CHECK(q.blend_mode == anim::blend_mode::additive);
    CHECK(q.weight == 0.25f);
    CHECK(q.target_weight == 0.25f);  // set_weight sets both
    CHECK(q.speed == -2.0f);
    CHECK(q.start_bone == "Spine");
    CHECK(q.auto_fade_out_time == 0.5f);
    CHECK(q.get_time() == 1.5f);
    CHECK_FALSE(q.remove_on_completion);
    CHECK_FALSE(q.remove_on_zero_weight);
    CHECK(p != q);
    q.set_looped(false).set_additive(false).set_keep_on_completion(false).set_keep_on_zero_weight(false);
    CHECK_FALSE(q.looped);
    CHECK(q.blend_mode == anim::blend_mode::lerp);
    CHECK(q.remove_on_completion);
    CHECK(q.remove_on_zero_weight);

    // Time is always clamped into [min, max].
    q.set_time(5.0f);
    CHECK(q.get_time() == 2.0f);
    q.set_time(-1.0f);
    CHECK(q.get_time() == 0.0f);
    q.set_time(1.5f).set_time_range(0.25f, 1.0f);
    CHECK(q.time_min() == 0.25f);
    CHECK(q.time_max() == 1.0f);
    CHECK(q.get_time() == 1.0f);

    // Printing shows the fields (doctest failure messages use it).
    const std::string text = doctest::toString(q).c_str();
    CHECK(text.find("animation='A'") != std::string::npos);
    CHECK(text.find("layer=3") != std::string::npos);
    CHECK(text.find("blend_mode=lerp") != std::string::npos);
    CHECK(text.find("start_bone='Spine'") != std::string::npos);
}

TEST_CASE_FIXTURE(api_fixture, "add_animation appends and assigns the smallest free instance index") {
    CHECK(controller.get_num_animations() == 0);
    CHECK(controller.add_animation(params(a)) == 0);
    CHECK(controller.add_animation(params(a)) == 1);
    CHECK(controller.add_animation(params(b)) == 2);
    CHECK(controller.add_animation(params(a)) == 3);
    CHECK(at(0).instance_index == 0);
    CHECK(at(1).instance_index == 1);
    CHECK(at(2).instance_index == 0);  // indices are per animation
    CHECK(at(3).instance_index == 2);
    REQUIRE(controller.remove_animation(1));  // frees instance index 1 of A
    CHECK(controller.add_animation(params(a).set_layer(0)) == 3);
    CHECK(at(3).instance_index == 1);
    CHECK(controller.add_animation(params(a)) == 4);
    CHECK(at(4).instance_index == 3);
    // Whatever index the caller put in is replaced.
    auto p = params(b);
    p.instance_index = 7;
    CHECK(controller.add_animation(p) == 5);
    CHECK(at(5).instance_index == 1);
}

TEST_CASE_FIXTURE(api_fixture, "get_animation_parameters and remove_animation reject out-of-range indices") {
    REQUIRE(controller.add_animation(params(a)) == 0);
    CHECK_FALSE(controller.get_animation_parameters(1).has_value());
    CHECK_FALSE(controller.get_animation_parameters(anim::npos).has_value());
    const anim::status s = controller.remove_animation(1);
    CHECK(s.code() == anim::errc::out_of_range);
    CHECK(s.message().find("remove_animation") != std::string::npos);
    CHECK(controller.get_num_animations() == 1);
    CHECK(controller.last_error().code() == anim::errc::out_of_range);
    REQUIRE(controller.remove_animation(0));
    CHECK(controller.get_num_animations() == 0);
}

TEST_CASE_FIXTURE(api_fixture,
                  "update_animation replaces parameters at once but never the animation or instance index") {
    REQUIRE(controller.add_animation(params(a)) == 0);
    REQUIRE(controller.add_animation(params(a)) == 1);
    auto p = at(1);
    p.set_time(0.5f).set_weight(0.25f).set_speed(3.0f);
    REQUIRE(controller.update_animation(1, p));
    CHECK(at(1) == p);  // effective immediately, no smoothing

    auto other = anim::animation_parameters(b);
    other.instance_index = 1;
    CHECK(controller.update_animation(1, other).code() == anim::errc::invalid_argument);
    auto wrong_index = at(1);
    wrong_index.instance_index = 0;
    const anim::status s = controller.update_animation(1, wrong_index);
    CHECK(s.code() == anim::errc::invalid_argument);
    CHECK(s.message().find("instance index") != std::string::npos);
    auto bad = at(1);
    bad.weight = nan;
    CHECK(controller.update_animation(1, bad).code() == anim::errc::non_finite);
    CHECK(controller.update_animation(2, at(1)).code() == anim::errc::out_of_range);
    CHECK(at(1) == p);  // nothing changed by the rejected calls
}

TEST_CASE_FIXTURE(api_fixture, "find_last_animation, get_last_animation_parameters and is_playing") {
    CHECK(controller.find_last_animation(a) == anim::npos);
    CHECK_FALSE(controller.is_playing(a));
    CHECK_FALSE(controller.get_last_animation_parameters(a).has_value());
    REQUIRE(controller.add_animation(params(a).set_layer(1).set_speed(2.0f)) == 0);
    REQUIRE(controller.add_animation(params(b)) == 1);
    REQUIRE(controller.add_animation(params(a).set_layer(2).set_speed(3.0f)) == 2);
    CHECK(controller.find_last_animation(a) == 2);
    CHECK(controller.find_last_animation(a.get()) == 2);
    CHECK(controller.find_last_animation(*a) == 2);
    CHECK(controller.find_last_animation(a, 1) == 0);
    CHECK(controller.find_last_animation(a, 0) == anim::npos);
    CHECK(controller.find_last_animation(b) == 1);
    CHECK(controller.is_playing(a));
    CHECK(controller.get_last_animation_parameters(a)->speed == 3.0f);
}

TEST_CASE_FIXTURE(api_fixture, "play_new: without fade as given, with fade from weight 0 to the target") {
    CHECK(controller.play_new(params(a).set_weight(0.75f)) == 0);
    CHECK(at(0).weight == 0.75f);
    CHECK(at(0).target_weight_delay == 0.0f);
    CHECK(controller.play_new(params(a).set_weight(0.75f), 0.25f) == 1);
    CHECK(at(1).weight == 0.0f);
    CHECK(at(1).target_weight == 0.75f);
    CHECK(at(1).target_weight_delay == 0.25f);
    CHECK(at(1).instance_index == 1);
    CHECK(controller.play_new(params(a), -1.0f) == anim::npos);
    CHECK(controller.play_new(params(a), nan) == anim::npos);
    CHECK(controller.get_num_animations() == 2);
}

TEST_CASE_FIXTURE(api_fixture, "play_new_exclusive fades out the rest of the layer only") {
    REQUIRE(controller.add_animation(params(a)) == 0);
    REQUIRE(controller.add_animation(params(b).set_layer(1)) == 1);
    CHECK(controller.play_new_exclusive(params(b), 0.5f) == 2);
    CHECK(at(0).target_weight == 0.0f);
    CHECK(at(0).target_weight_delay == 0.5f);
    CHECK(at(1).target_weight == 1.0f);  // other layer untouched
    CHECK(at(2).target_weight == 1.0f);
    CHECK(at(2).weight == 0.0f);
}

TEST_CASE_FIXTURE(api_fixture, "play_existing reuses the last instance in the same layer") {
    REQUIRE(controller.add_animation(params(a).set_time(0.5f).set_weight(0.5f).set_keep_on_zero_weight()) == 0);
    REQUIRE(controller.add_animation(params(a).set_layer(1)) == 1);
    // Same target weight: only speed and remove-on-zero-weight are taken, no fade starts.
    auto p = params(a).set_speed(2.0f).set_weight(0.5f).set_time(0.0f);
    CHECK(controller.play_existing(p, 0.3f) == 0);
    CHECK(controller.get_num_animations() == 2);
    CHECK(at(0).get_time() == 0.5f);  // time kept
    CHECK(at(0).speed == 2.0f);
    CHECK(at(0).remove_on_zero_weight);
    CHECK(at(0).weight == 0.5f);
    CHECK(at(0).target_weight_delay == 0.0f);
    // Another target weight: fade to it over the fade time.
    CHECK(controller.play_existing(params(a).set_weight(1.0f), 0.3f) == 0);
    CHECK(at(0).target_weight == 1.0f);
    CHECK(at(0).target_weight_delay == 0.3f);
    CHECK(at(0).weight == 0.5f);
    // Not in that layer: a new instance.
    CHECK(controller.play_existing(params(a).set_layer(2), 0.3f) == 2);
    CHECK(at(2).instance_index == 2);
    CHECK(at(2).weight == 0.0f);
}

TEST_CASE_FIXTURE(api_fixture, "play_existing_exclusive keeps the reused instance and fades out its layer") {
    REQUIRE(controller.add_animation(params(a)) == 0);
    REQUIRE(controller.add_animation(params(b)) == 1);
    REQUIRE(controller.add_animation(params(a).set_layer(1)) == 2);
    CHECK(controller.play_existing_exclusive(params(a), 0.4f) == 0);
    CHECK(at(0).target_weight == 1.0f);
    CHECK(at(1).target_weight == 0.0f);
    CHECK(at(1).target_weight_delay == 0.4f);
    CHECK(at(2).target_weight == 1.0f);
}

TEST_CASE_FIXTURE(api_fixture, "fade sets the target of the last instance of any layer") {
    CHECK_FALSE(controller.fade(a, 0.5f, 1.0f));
    REQUIRE(controller.add_animation(params(a)) == 0);
    REQUIRE(controller.add_animation(params(a).set_layer(4)) == 1);
    CHECK(controller.fade(a, 0.5f, 1.0f));
    CHECK(at(1).target_weight == 0.5f);
    CHECK(at(1).target_weight_delay == 1.0f);
    CHECK(at(1).weight == 1.0f);
    CHECK(at(0).target_weight == 1.0f);
    CHECK_FALSE(controller.fade(a, nan, 1.0f));
    CHECK_FALSE(controller.fade(a, 0.0f, -0.5f));
    CHECK(at(1).target_weight == 0.5f);
}

TEST_CASE_FIXTURE(api_fixture,
                  "stop family: remove delayed, keeping the shorter delay of an instance already fading out") {
    REQUIRE(controller.add_animation(params(a).set_keep_on_zero_weight()) == 0);
    auto fading = params(b);
    fading.target_weight = 0.0f;
    fading.target_weight_delay = 0.2f;
    REQUIRE(controller.add_animation(fading) == 1);
    REQUIRE(controller.add_animation(params(b).set_layer(1)) == 2);

    CHECK(controller.stop(a, 0.5f));
    CHECK(at(0).remove_on_zero_weight);
    CHECK(at(0).target_weight == 0.0f);
    CHECK(at(0).target_weight_delay == 0.5f);

    CHECK(controller.stop_layer(0, 0.3f) == 2);
    CHECK(at(0).target_weight_delay == 0.3f);  // min(0.5, 0.3)
    CHECK(at(1).target_weight_delay == 0.2f);  // min(0.2, 0.3)
    CHECK(at(2).target_weight == 1.0f);

    CHECK(controller.stop_layer_except(1, 2, 0.1f) == 0);
    CHECK(at(2).target_weight == 1.0f);
    CHECK(controller.stop_all(0.7f) == 3);
    CHECK(at(2).target_weight == 0.0f);
    CHECK(at(2).target_weight_delay == 0.7f);
    CHECK(at(0).target_weight_delay == 0.3f);

    // With t = 0 the instance goes on the next update.
    CHECK(controller.stop_all(0.0f) == 3);
    REQUIRE(controller.update(0.0f));
    CHECK(controller.get_num_animations() == 0);
    CHECK_FALSE(controller.stop(a));
}

TEST_CASE_FIXTURE(api_fixture, "update_animation_time, _weight and _speed act on the last instance") {
    CHECK_FALSE(controller.update_animation_time(a, 0.5f));
    CHECK_FALSE(controller.update_animation_weight(a, 0.5f));
    CHECK_FALSE(controller.update_animation_speed(a, 2.0f));
    REQUIRE(controller.add_animation(params(a)) == 0);
    REQUIRE(controller.add_animation(params(a).set_time_range(0.25f, 0.75f)) == 1);
    CHECK(controller.update_animation_time(a, 0.5f));
    CHECK(at(1).get_time() == 0.5f);
    CHECK(controller.update_animation_time(a, 2.0f));
    CHECK(at(1).get_time() == 0.75f);  // clamped into the range
    CHECK(at(0).get_time() == 0.0f);
    CHECK(controller.update_animation_weight(a, 0.5f));
    CHECK(at(1).weight == 0.5f);
    CHECK(at(1).target_weight == 0.5f);
    CHECK(controller.update_animation_weight(a, 0.2f, 0.4f));
    CHECK(at(1).weight == 0.5f);
    CHECK(at(1).target_weight == 0.2f);
    CHECK(at(1).target_weight_delay == 0.4f);
    CHECK(controller.update_animation_speed(a, -2.0f));
    CHECK(at(1).speed == -2.0f);
    CHECK_FALSE(controller.update_animation_speed(a, nan));
    CHECK_FALSE(controller.update_animation_weight(a, inf));
    CHECK_FALSE(controller.update_animation_time(a, nan));
    CHECK(at(1).speed == -2.0f);
    CHECK(at(1).target_weight == 0.2f);
}

TEST_CASE_FIXTURE(api_fixture, "bad input is rejected with a clear error and changes nothing") {
    std::vector<std::string> reported;
    controller.set_error_callback([&](const anim::status& s) { reported.push_back(s.message()); });
    REQUIRE(controller.add_animation(params(a).set_time(0.25f)) == 0);
    const auto before = at(0);

    for (float dt : {nan, inf, -inf, -0.1f}) {
        CAPTURE(dt);
        const anim::status s = controller.update(dt);
        CHECK(s.code() == anim::errc::invalid_argument);
        CHECK(s.message().find("dt") != std::string::npos);
    }
    CHECK(at(0) == before);

    CHECK(controller.add_animation(anim::animation_parameters{}) == anim::npos);
    CHECK(controller.last_error().message().find("null") != std::string::npos);
    CHECK(controller.add_animation(params(a).set_speed(nan)) == anim::npos);
    CHECK(controller.last_error().message().find("speed") != std::string::npos);
    CHECK(controller.add_animation(params(a).set_weight(nan)) == anim::npos);
    auto negative_delay = params(a);
    negative_delay.target_weight_delay = -1.0f;
    CHECK(controller.add_animation(negative_delay) == anim::npos);
    CHECK(controller.add_animation(params(a).set_auto_fade_out(-1.0f)) == anim::npos);
    CHECK(controller.play_existing(params(a), -1.0f) == anim::npos);
    CHECK(controller.stop_all(-1.0f) == 0);
    CHECK(controller.get_num_animations() == 1);
    CHECK(at(0) == before);
    CHECK(reported.size() == 11);  // 4 dt values + 5 parameter errors + 2 fade errors
}

TEST_CASE_FIXTURE(api_fixture, "update keeps the list in insertion order whatever the layers") {
    REQUIRE(controller.add_animation(params(a).set_layer(1)) == 0);
    REQUIRE(controller.add_animation(params(b).set_layer(0)) == 1);
    REQUIRE(controller.add_animation(params(a).set_layer(1)) == 2);
    REQUIRE(controller.add_animation(params(b).set_layer(0)) == 3);
    REQUIRE(controller.update(0.0f));
    CHECK(at(0).animation() == a);
    CHECK(at(0).instance_index == 0);
    CHECK(at(1).animation() == b);
    CHECK(at(1).instance_index == 0);
    CHECK(at(2).animation() == a);
    CHECK(at(2).instance_index == 1);
    CHECK(at(3).animation() == b);
    CHECK(at(3).instance_index == 1);
}

TEST_CASE_FIXTURE(api_fixture, "parameter lookups read like the parameters and like an optional") {
    REQUIRE(controller.add_animation(params(a).set_weight(0.5f)) == 0);
    const auto found = controller.get_animation_parameters(0);
    CHECK(found.has_value());
    CHECK(static_cast<bool>(found));
    CHECK(found.weight == 0.5f);
    CHECK(found->weight == 0.5f);
    CHECK((*found).weight == 0.5f);
    CHECK(found == params(a).set_weight(0.5f));
    const auto none = controller.get_animation_parameters(3);
    CHECK_FALSE(none.has_value());
    CHECK_FALSE(static_cast<bool>(none));
    CHECK(none.animation() == nullptr);
    CHECK_FALSE(controller.get_last_animation_parameters(b));
    CHECK(controller.get_last_animation_parameters(a)->weight == 0.5f);
}

TEST_CASE("a controller is built from a scene and a node, a node handle, or an adapter") {
    anim::scene scene;
    auto& node = scene.root().create_child("Actor");
    auto a = constant_position("A", {1, 2, 3});
    anim::animation_controller by_ref(scene, node);
    anim::animation_controller by_handle(scene, &node);
    anim::animation_controller by_adapter(anim::embedded_adapter(scene), &node);
    for (auto* c : {&by_ref, &by_handle, &by_adapter}) {
        CHECK(c->node() == &node);
        node.set_position({0, 0, 0});
        REQUIRE(c->add_animation(anim::animation_parameters(a)) == 0);
        REQUIRE(c->update(0.0f));
        CHECK(node.position() == glm::vec3(1, 2, 3));
    }
}
