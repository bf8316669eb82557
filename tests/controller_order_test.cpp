// The instance list keeps insertion order; layers decide only the application order
// (docs/controller.md, "Instance list and indices"). Instance indices are the smallest free
// ones per animation, found without scanning the list.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <algorithm>
#include <memory>
#include <vector>

namespace {

using anim_test::constant_position;

struct order_fixture {
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    std::shared_ptr<anim::animation> a = constant_position("A", {1, 0, 0});
    std::shared_ptr<anim::animation> b = constant_position("B", {0, 1, 0});
    anim::animation_controller controller{scene, node};

    anim::animation_parameters at(std::size_t i) const { return *controller.get_animation_parameters(i); }
};

}  // namespace

TEST_CASE_FIXTURE(order_fixture, "update() keeps the list in insertion order; the last added instance stays last") {
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped().set_layer(1)) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped().set_layer(0)) == 1);
    REQUIRE(controller.update(0.1f));
    REQUIRE(controller.get_num_animations() == 2);
    CHECK(at(0).layer == 1u);
    CHECK(at(0).instance_index == 0u);
    CHECK(at(1).layer == 0u);
    CHECK(at(1).instance_index == 1u);
    CHECK(controller.find_last_animation(a) == 1u);
    CHECK(controller.get_last_animation_parameters(a).layer == 0u);
    CHECK(controller.find_last_animation(a, 1) == 0u);
    // Still so after more updates and after an instance before them is removed.
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped().set_layer(2)) == 2);
    REQUIRE(controller.update(0.1f));
    CHECK(at(2).layer == 2u);
    REQUIRE(controller.remove_animation(0));
    REQUIRE(controller.update(0.1f));
    CHECK(at(0).layer == 0u);
    CHECK(at(1).layer == 2u);
}

TEST_CASE_FIXTURE(order_fixture,
                  "layers decide the application order: a higher layer is applied last, whatever its index") {
    // A (layer 1, index 0) sets x, B (layer 0, index 1) sets y; both at full weight, so the
    // one applied last wins: A, though it was added first.
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped().set_layer(1)) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(b).set_looped().set_layer(0)) == 1);
    REQUIRE(controller.update(0.1f));
    CHECK(node.position() == glm::vec3(1, 0, 0));
    CHECK(controller.find_last_animation(b) == 1u);

    // Moving B to layer 2 through update_animation makes it the last applied.
    auto pb = at(1);
    pb.layer = 2;
    REQUIRE(controller.update_animation(1, pb));
    REQUIRE(controller.update(0.1f));
    CHECK(node.position() == glm::vec3(0, 1, 0));
    CHECK(at(0).animation() == a);  // the list itself did not move
    CHECK(at(1).animation() == b);

    // apply() without an update uses the new order too.
    pb.layer = 0;
    REQUIRE(controller.update_animation(1, pb));
    REQUIRE(controller.apply());
    CHECK(node.position() == glm::vec3(1, 0, 0));
}

TEST_CASE_FIXTURE(order_fixture, "within a layer, insertion order decides: the later instance is applied later") {
    REQUIRE(controller.play_new(anim::animation_parameters(b).set_looped().set_layer(3)) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped().set_layer(3)) == 1);
    REQUIRE(controller.play_new(anim::animation_parameters(b).set_looped().set_layer(5).set_weight(0.5f)) == 2);
    REQUIRE(controller.update(0.0f));
    // Order: B(3), A(3) -> (1,0,0); then B(5) at 0.5 -> (0.5, 0.5, 0).
    CHECK(node.position().x == doctest::Approx(0.5f));
    CHECK(node.position().y == doctest::Approx(0.5f));
}

TEST_CASE_FIXTURE(order_fixture,
                  "4000 instances of one animation get indices 0..3999; the smallest free one is reused") {
    constexpr std::size_t n = 4000;
    for (std::size_t i = 0; i < n; ++i)
        REQUIRE(controller.add_animation(anim::animation_parameters(a).set_looped()) == i);
    for (std::size_t i = 0; i < n; ++i) REQUIRE(at(i).instance_index == i);
    // Another animation has its own numbering.
    REQUIRE(controller.add_animation(anim::animation_parameters(b).set_looped()) == n);
    CHECK(at(n).instance_index == 0u);

    // Remove the instances with indices 3999, 17 and 2500 (list positions shift after each).
    REQUIRE(controller.remove_animation(3999));
    REQUIRE(controller.remove_animation(17));
    REQUIRE(controller.remove_animation(2499));  // instance 2500, moved down by one
    CHECK(controller.add_animation(anim::animation_parameters(a).set_looped()) != anim::npos);
    CHECK(controller.get_last_animation_parameters(a).instance_index == 17u);
    CHECK(controller.add_animation(anim::animation_parameters(a).set_looped()) != anim::npos);
    CHECK(controller.get_last_animation_parameters(a).instance_index == 2500u);
    CHECK(controller.add_animation(anim::animation_parameters(a).set_looped()) != anim::npos);
    CHECK(controller.get_last_animation_parameters(a).instance_index == 3999u);
    CHECK(controller.add_animation(anim::animation_parameters(a).set_looped()) != anim::npos);
    CHECK(controller.get_last_animation_parameters(a).instance_index == 4000u);

    // Instances removed by update (stop with fade 0 goes on the next update) free their index.
    REQUIRE(controller.stop(a));  // the last instance of A: instance index 4000
    auto p5 = at(5);
    p5.target_weight = 0.0f;  // instance 5 reaches zero weight in the update
    REQUIRE(controller.update_animation(5, p5));
    REQUIRE(controller.update(0.1f));
    CHECK(controller.get_num_animations() == n + 1 - 1);
    CHECK(controller.add_animation(anim::animation_parameters(a).set_looped()) != anim::npos);
    CHECK(controller.get_last_animation_parameters(a).instance_index == 5u);
    CHECK(controller.add_animation(anim::animation_parameters(a).set_looped()) != anim::npos);
    CHECK(controller.get_last_animation_parameters(a).instance_index == 4000u);

    // Every instance index of A is unique.
    std::vector<std::size_t> indices;
    for (std::size_t i = 0; i < controller.get_num_animations(); ++i)
        if (at(i).animation() == a) indices.push_back(at(i).instance_index);
    std::sort(indices.begin(), indices.end());
    CHECK(std::adjacent_find(indices.begin(), indices.end()) == indices.end());
    CHECK(indices.size() == n + 1);
    CHECK(indices.front() == 0u);
    CHECK(indices.back() == n);
}

TEST_CASE_FIXTURE(order_fixture, "an animation whose last instance went starts again at instance index 0") {
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 1);
    REQUIRE(controller.remove_animation(0));
    REQUIRE(controller.remove_animation(0));
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    CHECK(at(0).instance_index == 0u);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 1);
    CHECK(at(1).instance_index == 1u);
}
