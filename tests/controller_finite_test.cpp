// Nothing non-finite reaches the scene (docs/controller.md, "Applying to the scene" and
// "Errors"): huge but finite input is sanitised, non-finite input is rejected uniformly,
// and errors name the call the user made.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>

namespace {

constexpr float huge = 3e38f;
constexpr float inf = std::numeric_limits<float>::infinity();
const float nan = std::numeric_limits<float>::quiet_NaN();

bool unit(const glm::quat& q) { return std::abs(glm::length(q) - 1.0f) < 1e-5f; }

// Keys beyond the resource's limits are rejected where they enter (docs/resource.md,
// "Limits"), so blending built-in types cannot overflow any more. A user blending policy still
// can; this one overflows every float and vec3 lerp, so the controller's final guard is what
// keeps the scene finite.
struct overflowing_blending : anim::default_blending {
    template <class T, class Channel>
    static void lerp(T& current, const T& sample, float weight, bool step, Channel c) {
        if constexpr (std::is_same_v<T, float> || std::is_same_v<T, glm::vec3>)
            current = current + (sample - current) * (weight * 1e30f * 1e30f);
        else
            anim::default_blending::lerp(current, sample, weight, step, c);
    }
};
struct overflowing_policies : anim::default_policies {
    using blending = overflowing_blending;
};
using overflowing_controller = anim::basic_embedded_controller<anim::default_value_types, overflowing_policies>;

struct finite_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    anim::animation_controller controller{scene, node};
    std::vector<anim::status> errors;
    finite_fixture() {
        controller.set_error_callback([this](const anim::status& s) { errors.push_back(s); });
    }

    static std::shared_ptr<anim::animation> constant(const char* name, glm::vec3 position, glm::quat rotation) {
        auto a = std::make_shared<anim::animation>(name);
        REQUIRE(a->set_length(1.0f));
        REQUIRE(a->add_transform_track("").add_key({0.0f, position, rotation, glm::vec3(1.0f)}));
        return a;
    }
    anim::animation_parameters at(std::size_t i) const { return *controller.get_animation_parameters(i); }
};

}  // namespace

TEST_CASE_FIXTURE(finite_fixture, "weights of 3e38 fading to -3e38 stay finite and move linearly") {
    auto a = constant("A", glm::vec3(1.0f), anim::identity_rotation());
    auto p = anim::animation_parameters(a).set_looped().set_keep_on_zero_weight();
    p.weight = huge;
    p.target_weight = -huge;
    p.target_weight_delay = 1.0f;
    REQUIRE(controller.add_animation(p) == 0);
    REQUIRE(controller.update(0.5f));
    CHECK(std::isfinite(at(0).weight));
    CHECK(at(0).weight == 0.0f);  // halfway: 3e38 + (-6e38) * 0.5, computed in double
    REQUIRE(controller.update(0.25f));
    CHECK(at(0).weight == doctest::Approx(-1.5e38f));
    REQUIRE(controller.update(10.0f));
    CHECK(at(0).weight == -huge);
    CHECK(node.position() == glm::vec3(0.0f));  // the blend weight clamps to 0: contributes nothing
}

TEST_CASE_FIXTURE(finite_fixture, "a blend that overflows is not written and is reported once") {
    // Built-in keys cannot be that large: 3e38 is rejected at entry.
    auto rejected = std::make_shared<anim::animation>("R");
    CHECK(rejected->add_transform_track("").add_key({0.0f, glm::vec3(huge, 1.0f, 1.0f)}).code() ==
          anim::errc::out_of_range);
    // First writer sets x = 1e18; the later lerp at weight 0.5 toward -1e18 goes through the
    // overflowing policy: -2e18 * 0.5e60 overflows to -inf, so the result is not finite.
    auto a = constant("A", glm::vec3(1e18f, 1.0f, 1.0f), anim::identity_rotation());
    auto b = constant("B", glm::vec3(-1e18f, 1.0f, 1.0f), glm::angleAxis(1.0f, glm::vec3(0, 0, 1)));
    overflowing_controller overflowing{scene, node};
    overflowing.set_error_callback([this](const anim::status& s) { errors.push_back(s); });
    REQUIRE(overflowing.play_new(anim::animation_parameters(a).set_looped()) == 0);
    REQUIRE(overflowing.play_new(anim::animation_parameters(b).set_looped().set_weight(0.5f)) == 1);
    node.set_position(glm::vec3(7.0f));
    REQUIRE(overflowing.update(0.1f));
    CHECK(node.position() == glm::vec3(7.0f));  // position dropped: not finite
    CHECK(unit(node.rotation()));               // rotation written, unit length
    // Halfway to 1 rad about z; the default rotation lerp is within 0.004 degrees of slerp.
    CHECK(node.rotation().z == doctest::Approx(std::sin(0.25f)).epsilon(5e-4));
    REQUIRE(errors.size() == 1);
    CHECK(errors[0].code() == anim::errc::non_finite);
    CHECK(errors[0].message() == "node 'Actor': the blended value is not finite; it is not written (reported once)");
    REQUIRE(overflowing.update(0.1f));
    CHECK(errors.size() == 1);  // once
    CHECK(overflowing.binding_errors().size() == 1);
}

TEST_CASE_FIXTURE(finite_fixture, "variant values that overflow are not written; quaternions reach the scene unit") {
    auto a = std::make_shared<anim::animation>("A");
    REQUIRE(a->set_length(1.0f));
    CHECK(a->add_variant_track<float>("@/Variables/F")->add_key(0.0f, huge).code() == anim::errc::out_of_range);
    REQUIRE(a->add_variant_track<float>("@/Variables/F")->add_key(0.0f, 1e18f));
    auto b = std::make_shared<anim::animation>("B");
    REQUIRE(b->set_length(1.0f));
    REQUIRE(b->add_variant_track<float>("@/Variables/F")->add_key(0.0f, -1e18f));
    {
        overflowing_controller overflowing{scene, node};
        overflowing.set_error_callback([this](const anim::status& s) { errors.push_back(s); });
        REQUIRE(overflowing.play_new(anim::animation_parameters(a).set_looped()) == 0);
        REQUIRE(overflowing.play_new(anim::animation_parameters(b).set_looped().set_weight(0.5f)) == 1);
        node.set_variable("F", 5.0f);
        REQUIRE(overflowing.update(0.1f));
        CHECK(*node.variable_as<float>("F") == 5.0f);
        REQUIRE(errors.size() == 1);
        CHECK(errors[0].message() ==
              "variant track '@/Variables/F': the blended value is not finite; it is not written (reported once)");
    }
    errors.clear();

    // Additive rotations on top of a lerp one stay unit length.
    auto r = std::make_shared<anim::animation>("R");
    REQUIRE(r->set_length(1.0f));
    auto& track = r->add_transform_track("", anim::channel::rotation);
    REQUIRE(track.add_key({0.0f, {}, anim::identity_rotation()}));
    REQUIRE(track.add_key({1.0f, {}, glm::angleAxis(3.0f, glm::normalize(glm::vec3(1, 2, 3)))}));
    REQUIRE(controller.play_new(anim::animation_parameters(r).set_looped().set_time(0.3f)) == 0);
    for (int i = 0; i < 5; ++i)
        REQUIRE(controller.play_new(anim::animation_parameters(r).set_looped().set_additive().set_time(0.1f * i)) !=
                anim::npos);
    for (int i = 0; i < 50; ++i) {
        REQUIRE(controller.update(0.037f));
        REQUIRE(unit(node.rotation()));
    }
}

TEST_CASE_FIXTURE(finite_fixture, "non-finite times are rejected everywhere, naming the call") {
    auto a = constant("A", glm::vec3(1.0f), anim::identity_rotation());
    for (float bad : {nan, inf, -inf}) {
        errors.clear();
        // The builder keeps the value as given (no silent clamp) ...
        CHECK_FALSE(std::isfinite(anim::animation_parameters(a).set_time(bad).get_time_precise()));
        // ... so every call that takes parameters rejects it.
        CHECK(controller.add_animation(anim::animation_parameters(a).set_time(bad)) == anim::npos);
        CHECK(controller.play_new(anim::animation_parameters(a).set_time(bad)) == anim::npos);
        CHECK(controller.play_existing(anim::animation_parameters(a).set_time(bad)) == anim::npos);
        REQUIRE(errors.size() == 3);
        CHECK(errors[0].message() == "add_animation: animation parameters of 'A': time is not finite");
        CHECK(errors[1].message() == "play_new: animation parameters of 'A': time is not finite");
        CHECK(errors[2].message() == "play_existing: animation parameters of 'A': time is not finite");
        for (const auto& e : errors) CHECK(e.code() == anim::errc::non_finite);
    }
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_time(0.5f)) == 0);
    auto p = at(0);
    p.set_time(inf);
    CHECK(controller.update_animation(0, p).code() == anim::errc::non_finite);
    CHECK_FALSE(controller.update_animation_time(a, inf));
    CHECK(controller.last_error().message() == "update_animation_time: time is not finite");
    CHECK(at(0).get_time() == 0.5f);
    // Finite values out of range are clamped, as documented.
    CHECK(controller.update_animation_time(a, 1e30f));
    CHECK(at(0).get_time() == 1.0f);
}

TEST_CASE_FIXTURE(finite_fixture, "errors of the exclusive plays name the exclusive call") {
    auto a = constant("A", glm::vec3(1.0f), anim::identity_rotation());
    CHECK(controller.play_new_exclusive(anim::animation_parameters(a).set_weight(nan)) == anim::npos);
    CHECK(controller.last_error().message() == "play_new_exclusive: animation parameters of 'A': weight is not finite");
    CHECK(controller.play_new_exclusive(anim::animation_parameters(a), -1.0f) == anim::npos);
    CHECK(controller.last_error().message().rfind("play_new_exclusive: fade time", 0) == 0);
    CHECK(controller.play_existing_exclusive(anim::animation_parameters(a).set_speed(inf)) == anim::npos);
    CHECK(controller.last_error().message() ==
          "play_existing_exclusive: animation parameters of 'A': speed is not finite");
    CHECK(controller.play_existing_exclusive(anim::animation_parameters(a), nan) == anim::npos);
    CHECK(controller.last_error().message() == "play_existing_exclusive: fade time is not finite");
    CHECK(controller.get_num_animations() == 0);
}

TEST_CASE_FIXTURE(finite_fixture, "stop_layer_except with an index out of range is an error and stops nothing") {
    auto a = constant("A", glm::vec3(1.0f), anim::identity_rotation());
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_layer(2)) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_layer(2)) == 1);
    CHECK(controller.stop_layer_except(2, 99, 0.5f) == 0);
    CHECK(controller.last_error().code() == anim::errc::out_of_range);
    CHECK(controller.last_error().message() == "stop_layer_except: index 99 is out of range");
    CHECK(at(0).target_weight == 1.0f);
    CHECK(at(1).target_weight == 1.0f);
    CHECK(controller.stop_layer_except(2, 1, 0.5f) == 1);
    CHECK(at(0).target_weight == 0.0f);
    CHECK(at(1).target_weight == 1.0f);
}

TEST_CASE_FIXTURE(finite_fixture, "a huge step with a tiny speed completes with a finite overtime that ends the fade") {
    auto a = constant("A", glm::vec3(1.0f), anim::identity_rotation());
    REQUIRE(controller.play_new(
                anim::animation_parameters(a).set_time(1.0f).set_speed(1e-38f).set_auto_fade_out(1.0f)) == 0);
    REQUIRE(controller.update(huge));  // 3e38 * 1e-38 = 3 s of animation time past the end
    // Overtime = 3 / 1e-38 = 3e38 real seconds (finite), longer than the 1 s fade: weight 0.
    CHECK(controller.get_num_animations() == 0);
}
