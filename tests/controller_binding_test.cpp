// docs/scene_adapter.md and docs/controller.md: binding tracks to the scene and blending instances into it.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace {

using anim_test::empty_animation;

using anim::channel;

void key_position(anim::animation& a, const char* track, glm::vec3 p) {
    REQUIRE(a.add_transform_track(track, channel::position).add_key({0.0f, p}));
}

template <class T>
void key_value(anim::animation& a, const char* track, const T& value,
               anim::interpolation mode = anim::interpolation::linear) {
    auto t = a.add_variant_track<T>(track, mode);
    REQUIRE(t);
    REQUIRE(t->add_key(0.0f, value));
}

const glm::vec3 untouched{9, 9, 9};

}  // namespace

TEST_CASE("transform binding: empty name is the controller's node; search is depth-first pre-order (Child B)") {
    // The "Child B" hierarchy (docs/scene_adapter.md):
    //   Parent
    //     Child A
    //       Parent
    //         Child A
    //         Child B      <- a track named "Child B" binds here (found first, depth-first)
    //     Child B          <- although the user may have meant this closer one
    anim::scene scene;
    auto& parent = scene.root().create_child("Parent");
    auto& child_a = parent.create_child("Child A");
    auto& inner_parent = child_a.create_child("Parent");
    auto& inner_a = inner_parent.create_child("Child A");
    auto& deep_b = inner_parent.create_child("Child B");
    auto& near_b = parent.create_child("Child B");
    for (auto* n : {&parent, &child_a, &inner_parent, &inner_a, &deep_b, &near_b}) n->set_position(untouched);

    auto a = empty_animation("A");
    key_position(*a, "", {1, 0, 0});
    key_position(*a, "Child B", {2, 0, 0});
    key_position(*a, "Child A", {3, 0, 0});
    anim::animation_controller controller(scene, parent);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(parent.position() == glm::vec3(1, 0, 0));
    CHECK(deep_b.position() == glm::vec3(2, 0, 0));
    CHECK(near_b.position() == untouched);
    CHECK(child_a.position() == glm::vec3(3, 0, 0));  // the first "Child A" in pre-order
    CHECK(inner_a.position() == untouched);
    CHECK(controller.binding_errors().empty());
}

TEST_CASE("transform binding: only the animated channels change") {
    anim::scene scene;
    auto& node = scene.root().create_child("Actor");
    node.set_local_transform({{9, 9, 9}, glm::angleAxis(1.0f, glm::vec3(0, 0, 1)), {2, 2, 2}});
    auto a = empty_animation("A");
    REQUIRE(a->add_transform_track("", channel::scale).add_key({0.0f, {}, glm::quat(1, 0, 0, 0), {3, 3, 3}}));
    anim::animation_controller controller(scene, node);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(node.position() == glm::vec3(9, 9, 9));
    CHECK(node.rotation() == glm::angleAxis(1.0f, glm::vec3(0, 0, 1)));
    CHECK(node.scale() == glm::vec3(3, 3, 3));
}

TEST_CASE("transform binding: start bone restricts the search to its sub-hierarchy (node mode)") {
    //   Actor
    //     Torso
    //       Arm
    //         Hand     <- "Hand" without a start bone
    //     Legs         <- start bone
    //       Hand       <- "Hand" with start bone "Legs"
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& torso = actor.create_child("Torso");
    auto& arm = torso.create_child("Arm");
    auto& arm_hand = arm.create_child("Hand");
    auto& legs = actor.create_child("Legs");
    auto& leg_hand = legs.create_child("Hand");
    for (auto* n : {&actor, &torso, &arm, &arm_hand, &legs, &leg_hand}) n->set_position(untouched);

    auto a = empty_animation("A");
    key_position(*a, "Hand", {1, 0, 0});
    key_position(*a, "Arm", {2, 0, 0});
    key_position(*a, "Legs", {3, 0, 0});

    SUBCASE("without a start bone") {
        anim::animation_controller controller(scene, actor);
        REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
        REQUIRE(controller.update(0.0f));
        CHECK(arm_hand.position() == glm::vec3(1, 0, 0));
        CHECK(leg_hand.position() == untouched);
        CHECK(arm.position() == glm::vec3(2, 0, 0));
        CHECK(legs.position() == glm::vec3(3, 0, 0));
    }
    SUBCASE("with start bone Legs") {
        anim::animation_controller controller(scene, actor);
        REQUIRE(controller.add_animation(anim::animation_parameters(a).set_start_bone("Legs")) == 0);
        REQUIRE(controller.update(0.0f));
        CHECK(leg_hand.position() == glm::vec3(1, 0, 0));
        CHECK(arm_hand.position() == untouched);
        CHECK(arm.position() == untouched);            // outside the start bone: skipped and reported
        CHECK(legs.position() == glm::vec3(3, 0, 0));  // named like the start bone: the start bone
        REQUIRE(controller.binding_errors().size() == 1);
        CHECK(controller.binding_errors()[0].message().find("'Arm'") != std::string::npos);

        // Changing the start bone re-resolves the bindings.
        auto p = *controller.get_animation_parameters(0);
        p.set_start_bone("");
        REQUIRE(controller.update_animation(0, p));
        REQUIRE(controller.update(0.0f));
        CHECK(arm_hand.position() == glm::vec3(1, 0, 0));
        CHECK(arm.position() == glm::vec3(2, 0, 0));
    }
}

TEST_CASE("transform binding: a track named like the controller's node binds to that node") {
    //   Hips           <- controller; "Hips" binds here (an imported clip's root track)
    //     Spine        <- start bone in the second subcase
    //       Hips       <- a descendant of the same name; found only below a start bone
    anim::scene scene;
    auto& hips = scene.root().create_child("Hips");
    auto& spine = hips.create_child("Spine");
    auto& inner_hips = spine.create_child("Hips");
    for (auto* n : {&hips, &spine, &inner_hips}) n->set_position(untouched);

    auto a = empty_animation("A");
    key_position(*a, "Hips", {1, 2, 3});
    key_position(*a, "Spine", {4, 5, 6});

    SUBCASE("without a start bone: the controller's node, not the descendant") {
        anim::animation_controller controller(scene, hips);
        REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
        REQUIRE(controller.update(0.0f));
        CHECK(hips.position() == glm::vec3(1, 2, 3));
        CHECK(inner_hips.position() == untouched);
        CHECK(spine.position() == glm::vec3(4, 5, 6));
        CHECK(hips.scale() == glm::vec3(1, 1, 1));  // only the position channel is animated
        CHECK(controller.binding_errors().empty());
    }
    SUBCASE("with a start bone the track stays inside the start bone's sub-hierarchy") {
        anim::animation_controller controller(scene, hips);
        REQUIRE(controller.add_animation(anim::animation_parameters(a).set_start_bone("Spine")) == 0);
        REQUIRE(controller.update(0.0f));
        CHECK(hips.position() == untouched);
        CHECK(inner_hips.position() == glm::vec3(1, 2, 3));
        CHECK(spine.position() == glm::vec3(4, 5, 6));
        CHECK(controller.binding_errors().empty());
    }
}

namespace {

// Actor carries an animated model whose skeleton is Hips > Spine > Head and Hips > LegL. A
// plain node "Head" under "Props" comes first in depth-first order.
struct skeleton_fixture {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    anim::scene_node& props = actor.create_child("Props");
    anim::scene_node& prop_head = props.create_child("Head");
    anim::scene_node& hips = actor.create_child("Hips");
    anim::scene_node& spine = hips.create_child("Spine");
    anim::scene_node& head = spine.create_child("Head");
    anim::scene_node& leg = hips.create_child("LegL");
    std::shared_ptr<anim::animation> a = empty_animation("A");

    skeleton_fixture() {
        auto& model = actor.add_animated_model();
        model.set_bones({&hips, &spine, &head, &leg});
        for (auto* n : {&props, &prop_head, &hips, &spine, &head, &leg}) n->set_position(untouched);
        key_position(*a, "Head", {1, 0, 0});
        key_position(*a, "LegL", {2, 0, 0});
        key_position(*a, "Spine", {3, 0, 0});
    }
};

struct deferred_bones : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};

}  // namespace

TEST_CASE_FIXTURE(skeleton_fixture, "transform binding: a bone of the animated model wins over a plain node") {
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(head.position() == glm::vec3(1, 0, 0));
    CHECK(prop_head.position() == untouched);
    CHECK(leg.position() == glm::vec3(2, 0, 0));
    CHECK(spine.position() == glm::vec3(3, 0, 0));
}

TEST_CASE_FIXTURE(skeleton_fixture, "transform binding: start bone in skeleton mode") {
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_start_bone("Spine")) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(head.position() == glm::vec3(1, 0, 0));
    CHECK(spine.position() == glm::vec3(3, 0, 0));
    CHECK(leg.position() == untouched);  // a bone, but outside Spine's sub-hierarchy
    CHECK(prop_head.position() == untouched);
}

TEST_CASE_FIXTURE(skeleton_fixture, "bone tracks are evaluated in a separate step; plain nodes in update") {
    key_position(*a, "Props", {4, 0, 0});
    anim::basic_embedded_controller<anim::default_value_types, deferred_bones> controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(props.position() == glm::vec3(4, 0, 0));  // plain node: written by update
    CHECK(head.position() == untouched);            // bone: waits for the pose step
    controller.evaluate_bones();
    CHECK(head.position() == glm::vec3(1, 0, 0));
    CHECK(leg.position() == glm::vec3(2, 0, 0));
}

TEST_CASE("variant binding: every path form") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& body = actor.create_child("Body");
    auto& some = actor.create_child("Some Node");
    auto& child = some.create_child("Child Node");
    body.add_component("CollisionShape").set_attribute("Size", glm::vec3(1, 1, 1));
    body.add_component("CollisionShape").set_attribute("Size", glm::vec3(2, 2, 2));
    child.add_component("UserComponent").set_attribute("Attribute Name", 5);
    auto& model = actor.add_animated_model();
    model.set_morph_count(4);
    some.set_variable("Variable Name", 1.5f);

    auto a = empty_animation("A");
    key_value(*a, "@/Position", glm::vec3(7, 8, 9));
    key_value(*a, "Body/@CollisionShape#1/Size", glm::vec3(4, 5, 6));
    key_value(*a, "Some Node/Child Node/@UserComponent/Attribute Name", 42);
    key_value(*a, "Some Node/@/Variables/Variable Name", 2.5f);
    key_value(*a, "@/Variables/Fresh", std::string("made"));
    key_value(*a, "@AnimatedModel/Morphs/3", 0.75f);

    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(a)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(controller.binding_errors().empty());
    CHECK(actor.position() == glm::vec3(7, 8, 9));
    CHECK(std::get<glm::vec3>(*body.find_component("CollisionShape", 1)->attribute("Size")) == glm::vec3(4, 5, 6));
    CHECK(std::get<glm::vec3>(*body.find_component("CollisionShape", 0)->attribute("Size")) == glm::vec3(1, 1, 1));
    CHECK(std::get<int>(*child.find_component("UserComponent")->attribute("Attribute Name")) == 42);
    CHECK(std::get<float>(*some.variable("Variable Name")) == 2.5f);
    CHECK(std::get<std::string>(*actor.variable("Fresh")) == "made");
    CHECK(model.morph_weights()[3] == 0.75f);
    CHECK(model.morph_weights()[2] == 0.0f);
}

TEST_CASE("variant binding: unresolvable paths are reported once with name and reason, and skipped") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    actor.add_component("CollisionShape").set_attribute("Size", glm::vec3(1, 1, 1));
    actor.add_animated_model().set_morph_count(2);
    auto a = empty_animation("A");
    key_value(*a, "Missing/@/Position", glm::vec3(1, 2, 3));
    key_value(*a, "@Nope/Attr", 1.0f);
    key_value(*a, "@CollisionShape#5/Size", glm::vec3(1, 2, 3));
    key_value(*a, "@CollisionShape/Size", 1.0f);  // wrong type
    key_value(*a, "@AnimatedModel/Morphs/9", 1.0f);
    key_value(*a, "no at sign", 1.0f);
    key_value(*a, "@/Variables/Fine", 3.0f);

    std::size_t callbacks = 0;
    anim::animation_controller controller(scene, actor);
    controller.set_error_callback([&](const anim::status&) { ++callbacks; });
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_looped()) == 0);
    for (int i = 0; i < 5; ++i) REQUIRE(controller.update(0.1f));
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_looped()) == 1);  // same names again
    REQUIRE(controller.update(0.1f));

    const auto& errors = controller.binding_errors();
    REQUIRE(errors.size() == 6);
    CHECK(callbacks == 6);
    const char* names[] = {"Missing/@/Position",      "@Nope/Attr", "@CollisionShape#5/Size", "@CollisionShape/Size",
                           "@AnimatedModel/Morphs/9", "no at sign"};
    for (std::size_t i = 0; i < 6; ++i) {
        CAPTURE(errors[i].message());
        CHECK(errors[i].message().find(std::string("'") + names[i] + "'") != std::string::npos);
    }
    CHECK(errors[0].message().find("Missing") != std::string::npos);
    CHECK(std::get<float>(*actor.variable("Fine")) == 3.0f);  // the rest still plays
    CHECK(std::get<glm::vec3>(*actor.find_component("CollisionShape")->attribute("Size")) == glm::vec3(1, 1, 1));
}

TEST_CASE("bindings are re-resolved when the scene's structure changes") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto a = empty_animation("A");
    key_position(*a, "Late", {1, 2, 3});
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(a).set_looped()) == 0);
    REQUIRE(controller.update(0.1f));
    CHECK(controller.binding_errors().size() == 1);
    auto& late = actor.create_child("Late");
    REQUIRE(controller.update(0.1f));
    CHECK(late.position() == glm::vec3(1, 2, 3));
    CHECK(controller.binding_errors().size() == 1);
}

TEST_CASE("blending three layered instances: lerp, lerp at 0.5, additive at 0.5 on float, int, string, vec3") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto base = empty_animation("Base");
    key_value(*base, "@/Variables/F", 10.0f);
    key_value(*base, "@/Variables/I", 10);
    key_value(*base, "@/Variables/S", std::string("base"));
    key_value(*base, "@/Variables/V", glm::vec3(1, 2, 3));
    auto over = empty_animation("Over");
    key_value(*over, "@/Variables/F", 20.0f);
    key_value(*over, "@/Variables/I", 21);
    key_value(*over, "@/Variables/S", std::string("over"));
    key_value(*over, "@/Variables/V", glm::vec3(3, 4, 5));
    // Additive: played at t = 1; difference to the first key is what gets added.
    auto add = empty_animation("Add");
    auto f = add->add_variant_track<float>("@/Variables/F");
    REQUIRE(f->add_key(0.0f, 1.0f));
    REQUIRE(f->add_key(1.0f, 5.0f));
    auto i = add->add_variant_track<int>("@/Variables/I");
    REQUIRE(i->add_key(0.0f, 0));
    REQUIRE(i->add_key(1.0f, 3));
    auto s = add->add_variant_track<std::string>("@/Variables/S");
    REQUIRE(s->add_key(0.0f, std::string("x")));
    REQUIRE(s->add_key(1.0f, std::string("y")));
    auto v = add->add_variant_track<glm::vec3>("@/Variables/V");
    REQUIRE(v->add_key(0.0f, glm::vec3(0, 0, 0)));
    REQUIRE(v->add_key(1.0f, glm::vec3(2, 2, 2)));

    anim::animation_controller controller(scene, actor);
    // Added in reverse so the stable layer sort has work to do.
    REQUIRE(controller.add_animation(
                anim::animation_parameters(add).set_layer(2).set_additive().set_weight(0.5f).set_time(1.0f).set_speed(
                    0.0f)) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(over).set_layer(1).set_weight(0.5f).set_speed(0.0f)) ==
            1);
    REQUIRE(controller.add_animation(anim::animation_parameters(base).set_speed(0.0f)) == 2);
    REQUIRE(controller.update(0.0f));
    // float: 10 -> lerp(10, 20, .5) = 15 -> 15 + (5 - 1) * .5 = 17
    CHECK(std::get<float>(*actor.variable("F")) == doctest::Approx(17.0f));
    // int: 10 -> lerp(10, 21, .5) = 15.5, rounded half away from zero = 16 -> 16 + 3 * .5 = 17.5 -> 18
    CHECK(std::get<int>(*actor.variable("I")) == 18);
    // string: cannot interpolate, so weight .5 > 0 replaces it; cannot add, so additive leaves it
    CHECK(std::get<std::string>(*actor.variable("S")) == "over");
    // vec3: (1,2,3) -> lerp to (3,4,5) by .5 = (2,3,4) -> + ((2,2,2) - 0) * .5 = (3,4,5)
    CHECK(std::get<glm::vec3>(*actor.variable("V")) == glm::vec3(3, 4, 5));
}

TEST_CASE("additive with nothing written before does nothing; weights are clamped and scaled by track weights") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    actor.set_position(untouched);
    auto add = empty_animation("Add");
    auto& t = add->add_transform_track("", channel::position);
    REQUIRE(t.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(t.add_key({1.0f, {1, 1, 1}}));
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(add).set_additive().set_time(1.0f).set_speed(0)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(actor.position() == untouched);

    auto base = empty_animation("Base");
    auto& bt = base->add_transform_track("", channel::position);
    REQUIRE(bt.add_key({0.0f, {2, 0, 0}}));
    auto over = empty_animation("Over");
    auto& ot = over->add_transform_track("", channel::position);
    REQUIRE(ot.add_key({0.0f, {4, 0, 0}}));
    REQUIRE(ot.set_weight(channel::position, 0.5f));
    REQUIRE(controller.remove_animation(0));
    REQUIRE(controller.add_animation(anim::animation_parameters(base).set_speed(0).set_weight(0.25f)) == 0);
    auto heavy = anim::animation_parameters(over).set_speed(0).set_weight(3.0f);  // clamped to 1
    REQUIRE(controller.add_animation(heavy) == 1);
    REQUIRE(controller.update(0.0f));
    // first writer at full weight: 2; then lerp(2, 4, min(3,1) * 0.5) = 3
    CHECK(actor.position() == glm::vec3(3, 0, 0));
}

TEST_CASE("additive rotation: slerp(identity, sample * inverse(first key), w) * current") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    const float h = std::sqrt(0.5f);
    const glm::quat rot_z90(h, 0, 0, h), rot_x90(h, h, 0, 0);
    auto base = empty_animation("Base");
    REQUIRE(base->add_transform_track("", channel::rotation).add_key({0.0f, {}, rot_z90}));
    auto add = empty_animation("Add");
    auto& t = add->add_transform_track("", channel::rotation);
    REQUIRE(t.add_key({0.0f, {}, glm::quat(1, 0, 0, 0)}));
    REQUIRE(t.add_key({1.0f, {}, rot_x90}));
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(base).set_speed(0)) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(add).set_additive().set_time(1.0f).set_speed(0)) == 1);
    REQUIRE(controller.update(0.0f));
    // rot_x90 * rot_z90: w = h*h = .5; v = h*(0,0,h) + h*(h,0,0) + (h,0,0)x(0,0,h) = (.5, -.5, .5)
    const glm::quat q = actor.rotation();
    CHECK(q.w == doctest::Approx(0.5f));
    CHECK(q.x == doctest::Approx(0.5f));
    CHECK(q.y == doctest::Approx(-0.5f));
    CHECK(q.z == doctest::Approx(0.5f));
}

TEST_CASE("bindings are resolved lazily: a node created after play but before update binds without error") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto a = empty_animation("A");
    key_position(*a, "Arm", {1, 2, 3});
    key_value(*a, "Arm/@/Variables/V", 4.0f);
    anim::animation_controller controller(scene, actor);
    std::size_t errors = 0;
    controller.set_error_callback([&](const anim::status&) { ++errors; });
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped()) == 0);
    auto& arm = actor.create_child("Arm");
    REQUIRE(controller.update(0.1f));
    CHECK(errors == 0);
    CHECK(controller.binding_errors().empty());
    CHECK(arm.position() == glm::vec3(1, 2, 3));
    CHECK(std::get<float>(*arm.variable("V")) == 4.0f);
}

TEST_CASE("integer values blend saturated and int64 values exactly through the controller") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    constexpr std::int64_t big = (std::int64_t{1} << 53) + 1;  // 9,007,199,254,740,993
    auto base = empty_animation("Base");
    key_value(*base, "@/Variables/I", 2147483637);
    key_value(*base, "@/Variables/J", -2147483640);
    key_value(*base, "@/Variables/L", big);
    key_value(*base, "@/Variables/M", big);
    // Same constant at weight 0.5: lerp(v, v, 0.5) must give v back.
    auto over = empty_animation("Over");
    key_value(*over, "@/Variables/M", big);
    // Additive, played at t = 1 with weight 1: differences 50, -50 and 2.
    auto add = empty_animation("Add");
    auto ramp = [&](const char* name, auto first, auto last) {
        auto t = add->add_variant_track<decltype(first)>(name);
        REQUIRE(t->add_key(0.0f, first));
        REQUIRE(t->add_key(1.0f, last));
    };
    ramp("@/Variables/I", 0, 50);
    ramp("@/Variables/J", 0, -50);
    ramp("@/Variables/L", std::int64_t{0}, std::int64_t{2});

    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.add_animation(anim::animation_parameters(base).set_speed(0.0f)) == 0);
    REQUIRE(controller.add_animation(anim::animation_parameters(over).set_layer(1).set_weight(0.5f).set_speed(0.0f)) ==
            1);
    REQUIRE(controller.add_animation(
                anim::animation_parameters(add).set_layer(2).set_additive().set_time(1.0f).set_speed(0.0f)) == 2);
    REQUIRE(controller.update(0.0f));
    CHECK(std::get<int>(*actor.variable("I")) == 2147483647);                 // 2,147,483,637 + 50, saturated
    CHECK(std::get<int>(*actor.variable("J")) == -2147483647 - 1);            // -2,147,483,640 - 50, saturated
    CHECK(std::get<std::int64_t>(*actor.variable("L")) == 9007199254740995);  // 2^53 + 1 + 2
    CHECK(std::get<std::int64_t>(*actor.variable("M")) == 9007199254740993);  // unchanged 2^53 + 1
}
