// Per-channel keys through the controller: a transform track applies only the channels that
// have keys, so an unkeyed channel neither overrides nor adds (its reference would be the
// identity while its "sample" is whatever was there).

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <cmath>
#include <memory>

namespace {
glm::quat about_z(float degrees) { return glm::angleAxis(glm::radians(degrees), glm::vec3(0, 0, 1)); }
}  // namespace

TEST_CASE("per-channel keys: an additive track keyed only on position leaves rotation and scale alone") {
    anim::scene scene;
    auto& node = scene.root().create_child("Node");
    auto base = std::make_shared<anim::animation>("base");
    REQUIRE(base->set_length(1.0f));
    REQUIRE(base->add_transform_track("").add_key({0.0f, {1, 0, 0}, about_z(30.0f), {2, 2, 2}}));
    auto add = std::make_shared<anim::animation>("add");
    REQUIRE(add->set_length(1.0f));
    auto& t = add->add_transform_track("");  // mask: all channels, but only position is keyed
    REQUIRE(t.add_position_key(0.0f, {0, 0, 0}));
    REQUIRE(t.add_position_key(1.0f, {2, 0, 0}));
    REQUIRE(t.keyed_channels() == anim::channel::position);

    anim::animation_controller controller(scene, node);
    REQUIRE(controller.add_animation(anim::animation_parameters(base)) == 0);
    REQUIRE(controller.add_animation(
                anim::animation_parameters(add).set_layer(1).set_additive().set_time(1.0f).set_speed(0)) == 1);
    REQUIRE(controller.update(0.0f));
    // position: (1,0,0) + ((2,0,0) - first key (0,0,0)) * 1 = (3,0,0)
    CHECK(node.position() == glm::vec3(3, 0, 0));
    // rotation and scale: the base's, not doubled by an unkeyed additive channel
    CHECK(std::fabs(std::fabs(glm::dot(node.rotation(), about_z(30.0f))) - 1.0f) < 1e-6f);
    CHECK(node.scale() == glm::vec3(2, 2, 2));
}
