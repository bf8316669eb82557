// docs/controller.md, "Ownership and moving": a controller is movable (not copyable), so it
// can live in a std::vector; a move carries its instances, bindings and callbacks.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {
namespace move_test {

static_assert(std::is_nothrow_move_constructible_v<anim::animation_controller>);
static_assert(std::is_nothrow_move_assignable_v<anim::animation_controller>);
static_assert(!std::is_copy_constructible_v<anim::animation_controller>);
static_assert(!std::is_copy_assignable_v<anim::animation_controller>);

TEST_CASE("controller: std::vector<animation_controller> grows and every controller keeps playing") {
    anim::scene scene;
    auto line = anim_test::line_animation("Line", 1.0f, {1, 0, 0});
    std::vector<anim::scene_node*> actors;
    std::vector<anim::animation_controller> controllers;
    for (int i = 0; i < 9; ++i) {  // several reallocations, each moving every controller
        std::string name = "Actor";
        name += std::to_string(i);  // appended: g++ 12 warns falsely on "Actor" + to_string
        actors.push_back(&scene.root().create_child(name));
        controllers.emplace_back(scene, *actors.back());
        REQUIRE(controllers.back().add_animation(anim::animation_parameters(line)) == 0);
        REQUIRE(controllers.back().update(0.1f));  // bound before the next move
    }
    for (auto& c : controllers) REQUIRE(c.update(0.1f));
    for (std::size_t i = 0; i < actors.size(); ++i) {
        CAPTURE(i);
        CHECK(controllers[i].node() == actors[i]);
        CHECK(controllers[i].get_num_animations() == 1);
        CHECK(actors[i]->position().x == doctest::Approx(0.2f).epsilon(1e-6));
    }
}

TEST_CASE("controller: a moved controller's callbacks see the controller they now belong to") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto clip = anim_test::line_animation("Line", 1.0f, {1, 0, 0});
    REQUIRE(clip->add_trigger(0.15f, std::string("half")));
    anim::animation_controller first(scene, actor);
    const anim::animation_controller* fired_on = nullptr;
    first.set_trigger_callback([&](anim::animation_controller& c, const auto&) { fired_on = &c; });
    REQUIRE(first.add_animation(anim::animation_parameters(clip)) == 0);
    REQUIRE(first.update(0.1f));

    anim::animation_controller second(std::move(first));
    REQUIRE(second.update(0.1f));
    CHECK(fired_on == &second);
    CHECK(actor.position().x == doctest::Approx(0.2f).epsilon(1e-6));

    auto& other = scene.root().create_child("Other");
    anim::animation_controller third(scene, other);
    third = std::move(second);
    CHECK(third.node() == &actor);
    REQUIRE(third.get_num_animations() == 1);
    REQUIRE(third.update(0.1f));
    CHECK(actor.position().x == doctest::Approx(0.3f).epsilon(1e-6));
    CHECK(other.position() == glm::vec3(0, 0, 0));
}

}  // namespace move_test
}  // namespace
