// docs/controller.md, "Binding": renaming a node keeps the bindings that hold it; renames never
// stop other tracks or other controllers.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace {
namespace rename_test {

using anim_test::empty_animation;

struct deferred : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};
using deferred_controller = anim::basic_embedded_controller<anim::default_value_types, deferred>;

/// Position track `track` from the origin at 0 s to (1, 0, 0) at 1 s.
void add_line(anim::animation& a, const char* track) {
    auto& t = a.add_transform_track(track, anim::channel::position);
    REQUIRE(t.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(t.add_key({1.0f, {1, 0, 0}}));
}

/// A step string track `track` with the given (time, text) keys.
void add_names(anim::animation& a, const char* track, std::initializer_list<std::pair<float, const char*>> keys) {
    auto t = a.add_variant_track<std::string>(track, anim::interpolation::step);
    REQUIRE(t);
    for (const auto& [time, text] : keys) REQUIRE(t->add_key(time, std::string(text)));
}

/// An actor under the scene root with an animated model whose one bone is the child "Bone".
anim::scene_node& make_actor(anim::scene& scene, const char* name) {
    auto& actor = scene.root().create_child(name);
    actor.add_animated_model().add_bone(actor.create_child("Bone"));
    return actor;
}

float bone_x(const anim::scene_node& actor) { return actor.child(0).position().x; }

TEST_CASE("rename: an @/Name track on one actor stops no controller's deferred bones") {
    anim::scene scene;
    auto& actor1 = make_actor(scene, "Actor1");
    auto& actor2 = make_actor(scene, "Actor2");
    auto move = empty_animation("Move");
    add_line(*move, "Bone");
    auto label = empty_animation("Label");
    add_names(*label, "@/Name", {{0.0f, "Actor1 (running)"}});

    std::vector<std::unique_ptr<deferred_controller>> controllers;
    controllers.push_back(std::make_unique<deferred_controller>(scene, actor1));
    controllers.push_back(std::make_unique<deferred_controller>(scene, actor2));
    for (auto& c : controllers) REQUIRE(c->add_animation(anim::animation_parameters(move)) != anim::npos);
    REQUIRE(controllers[0]->add_animation(anim::animation_parameters(label).set_looped()) != anim::npos);

    const std::array<float, 4> expected{0.1f, 0.2f, 0.3f, 0.4f};
    for (float x : expected) {
        CAPTURE(x);
        REQUIRE(anim::update_controllers(controllers, 0.1f));
        anim::evaluate_bones(controllers);
        CHECK(bone_x(actor1) == doctest::Approx(x).epsilon(1e-5));
        CHECK(bone_x(actor2) == doctest::Approx(x).epsilon(1e-5));
    }
    CHECK(actor1.name() == "Actor1 (running)");
    for (auto& c : controllers) CHECK(c->binding_errors().empty());
}

TEST_CASE("rename: with default policies the renamed controller's own bones keep moving") {
    anim::scene scene;
    auto& actor = make_actor(scene, "Actor");
    auto clip = empty_animation("Clip");
    add_line(*clip, "Bone");
    // A label that changes on every step, so each update renames the node.
    add_names(*clip, "@/Name", {{0.0f, "Idle"}, {0.15f, "Walk"}, {0.25f, "Run"}, {0.35f, "Jump"}});
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);
    const std::array<std::pair<float, const char*>, 4> expected{
        {{0.1f, "Idle"}, {0.2f, "Walk"}, {0.3f, "Run"}, {0.4f, "Jump"}}};
    for (const auto& step : expected) {
        // Plain copies: clang 14 cannot capture structured bindings in CAPTURE's lambda.
        const float x = step.first;
        const char* const name = step.second;
        CAPTURE(x);
        REQUIRE(controller.update(0.1f));
        CHECK(bone_x(actor) == doctest::Approx(x).epsilon(1e-5));
        CHECK(actor.name() == name);
    }
    CHECK(controller.binding_errors().empty());
}

TEST_CASE("rename: the track named after the controller's node stays on it after the node is renamed") {
    anim::scene scene;
    auto& hips = scene.root().create_child("Hips");
    auto clip = empty_animation("Run");
    add_line(*clip, "Hips");  // an imported root track: named after the file's root node
    add_names(*clip, "@/Name", {{0.0f, "Hips"}, {0.25f, "Hips (running)"}});
    anim::animation_controller controller(scene, hips);
    std::vector<std::string> reported;
    controller.set_error_callback([&](const anim::status& s) { reported.push_back(s.message()); });
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);
    for (int step = 1; step <= 6; ++step) {
        CAPTURE(step);
        REQUIRE(controller.update(0.1f));
        CHECK(hips.position().x == doctest::Approx(0.1f * static_cast<float>(step)).epsilon(1e-5));
    }
    CHECK(hips.name() == "Hips (running)");
    CHECK(reported.empty());
    CHECK(controller.binding_errors().empty());

    // A structure change re-resolves everything: the binding still holds the node.
    hips.create_child("Extra");
    REQUIRE(controller.update(0.1f));
    CHECK(hips.position().x == doctest::Approx(0.7f).epsilon(1e-5));
    CHECK(reported.empty());
}

TEST_CASE("rename: Child/@/Name keeps renaming the same child") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& child = actor.create_child("Child");
    auto clip = empty_animation("Labels");
    add_names(*clip, "Child/@/Name", {{0.0f, "First"}, {0.15f, "Second"}, {0.25f, "Third"}});
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);
    REQUIRE(controller.update(0.1f));
    CHECK(child.name() == "First");
    REQUIRE(controller.update(0.1f));
    CHECK(child.name() == "Second");
    actor.create_child("Sibling");  // a structure change in between
    REQUIRE(controller.update(0.1f));
    CHECK(child.name() == "Third");
    CHECK(controller.binding_errors().empty());
}

TEST_CASE("rename: by hand and from a trigger callback, tracks keep their nodes") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& arm = actor.create_child("Arm");
    auto clip = empty_animation("Wave");
    add_line(*clip, "Arm");
    REQUIRE(clip->add_trigger(0.25f, std::string("rename")));
    anim::animation_controller controller(scene, actor);
    std::vector<std::string> reported;
    controller.set_error_callback([&](const anim::status& s) { reported.push_back(s.message()); });
    controller.set_trigger_callback([&](auto&, const auto&) { arm.set_name("Arm (from callback)"); });
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);

    REQUIRE(controller.update(0.1f));
    arm.set_name("Arm (by hand)");
    REQUIRE(controller.update(0.1f));
    CHECK(arm.position().x == doctest::Approx(0.2f).epsilon(1e-5));
    REQUIRE(controller.update(0.1f));  // fires the trigger
    CHECK(arm.name() == "Arm (from callback)");
    REQUIRE(controller.update(0.1f));
    CHECK(arm.position().x == doctest::Approx(0.4f).epsilon(1e-5));
    actor.create_child("Other");  // re-resolution after a structure change
    REQUIRE(controller.update(0.1f));
    CHECK(arm.position().x == doctest::Approx(0.5f).epsilon(1e-5));
    CHECK(reported.empty());
}

TEST_CASE("rename: a path that no longer resolves is reported once through the error callback") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& arm = actor.create_child("Arm");
    auto clip = empty_animation("Wave");
    add_line(*clip, "Arm");
    add_names(*clip, "Arm/@/Name", {{0.0f, "Arm"}});
    anim::animation_controller controller(scene, actor);
    std::vector<std::string> reported;
    controller.set_error_callback([&](const anim::status& s) { reported.push_back(s.message()); });
    REQUIRE(controller.add_animation(anim::animation_parameters(clip)) == 0);
    REQUIRE(controller.update(0.1f));
    CHECK(reported.empty());

    // The held node is gone: the names are searched again and nothing of that name is left.
    REQUIRE(actor.remove_child(arm));
    auto& other = actor.create_child("Arm (renamed)");
    for (int i = 0; i < 3; ++i) REQUIRE(controller.update(0.1f));
    REQUIRE(reported.size() == 2);
    CHECK(reported[0] == "transform track 'Arm': no node or bone of that name under 'Actor'");
    CHECK(reported[1] == "variant track 'Arm/@/Name': node 'Arm' not found");
    CHECK(other.position() == glm::vec3(0, 0, 0));
    CHECK(other.name() == "Arm (renamed)");
}

}  // namespace rename_test
}  // namespace
