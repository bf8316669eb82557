// Root motion (docs/root_motion.md): the motion of a root track per update, across loop wraps,
// blended by weight, optionally taken out of the pose. Expected values are worked out by hand
// in the comments; clips are linear, so a sample at t is the key values' lerp.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include "test_support.hpp"

#ifdef ANIM_HAVE_ASSIMP
#include <anim/scene/adapters/assimp_adapter.hpp>
#endif
#ifdef ANIM_HAVE_OSG
#include <anim/scene/adapters/osg_adapter.hpp>
#endif

#include <cmath>
#include <memory>
#include <string>

namespace {

constexpr float rm_pi = 3.14159265358979f;

/// Actor
///   Hips
struct rm_scene {
    anim::scene scene;
    anim::scene_node* actor = &scene.root().create_child("Actor");
    anim::scene_node* hips = &actor->create_child("Hips");
};

/// "Hips" walks along +x: x = 0 at 0 s, x = speed at 1 s (linear), y bobs 0 -> 0.1 -> 0;
/// the clip is 1 s long, so a looped playback moves `speed` m per cycle.
std::shared_ptr<anim::animation> rm_walk(const char* name, float speed) {
    auto a = anim_test::empty_animation(name, 1.0f);
    auto& t = a->add_transform_track("Hips", anim::channel::position);
    REQUIRE(t.add_key({0.0f, {0.0f, 0.0f, 0.0f}}));
    REQUIRE(t.add_key({0.5f, {0.5f * speed, 0.1f, 0.0f}}));
    REQUIRE(t.add_key({1.0f, {speed, 0.0f, 0.0f}}));
    return a;
}

/// "Hips" turns about +y: 0 at 0 s, `degrees` at 1 s (slerp: linear in angle).
std::shared_ptr<anim::animation> rm_turn(const char* name, float degrees) {
    auto a = anim_test::empty_animation(name, 1.0f);
    auto& t = a->add_transform_track("Hips", anim::channel::rotation);
    REQUIRE(t.add_key({0.0f, {}, glm::quat(1.0f, 0.0f, 0.0f, 0.0f)}));
    REQUIRE(t.add_key({1.0f, {}, glm::angleAxis(degrees * rm_pi / 180.0f, glm::vec3(0, 1, 0))}));
    return a;
}

struct rm_deferred : anim::default_policies {
    static constexpr bool defer_bone_evaluation = true;
};

anim::root_motion_settings rm_ground(bool keep = true) {
    anim::root_motion_settings s;
    s.bone = "Hips";
    s.mode = anim::root_motion_mode::ground_translation;
    s.keep_root_in_place = keep;
    return s;
}

/// Runs `steps` updates of dt and returns the summed translation (no rotation involved).
glm::vec3 rm_travel(anim::animation_controller& c, int steps, float dt) {
    glm::vec3 sum(0.0f);
    for (int i = 0; i < steps; ++i) {
        REQUIRE(c.update(dt));
        sum += c.root_motion().translation;
    }
    return sum;
}

}  // namespace

TEST_CASE("root motion: a looped walk of 1 m per cycle travels 10 m in 10 cycles, whatever the steps") {
    rm_scene s;
    anim::animation_controller c(s.scene, *s.actor);
    REQUIRE(c.set_root_motion(rm_ground()));
    REQUIRE(c.add_animation(anim::animation_parameters(rm_walk("walk", 1.0f)).set_looped()) == 0);

    SUBCASE("dt = 0.1: 100 steps, 10 of them land exactly on the seam") {
        // 100 * 0.1 s = 10 s = 10 cycles of 1 m.
        const glm::vec3 d = rm_travel(c, 100, 0.1f);
        CHECK(d.x == doctest::Approx(10.0f).epsilon(1e-5));
        CHECK(d.y == 0.0f);  // ground plane: the bob is not motion
        CHECK(d.z == 0.0f);
    }
    SUBCASE("dt = 0.3: steps cross the seam (0.9 -> 0.2 is 0.1 before it plus 0.2 after it)") {
        // 33 * 0.3 = 9.9 s, then 0.1 s: 10 s, 10 m.
        glm::vec3 d = rm_travel(c, 33, 0.3f);
        CHECK(d.x == doctest::Approx(9.9f).epsilon(1e-5));
        d += rm_travel(c, 1, 0.1f);
        CHECK(d.x == doctest::Approx(10.0f).epsilon(1e-5));
    }
    SUBCASE("one step of 3.5 cycles: seam three times, two whole cycles between") {
        // 0 -> 1 (1 m), two whole cycles (2 m), 0 -> 0.5 (0.5 m): 3.5 m, time ends at 0.5.
        REQUIRE(c.update(3.5f));
        CHECK(c.root_motion().translation.x == doctest::Approx(3.5f).epsilon(1e-6));
        CHECK(c.get_animation_parameters(0)->get_time() == doctest::Approx(0.5f));
    }
    SUBCASE("negative speed walks backwards: -10 m in 10 s") {
        REQUIRE(c.update_animation_speed(c.get_animation_parameters(0)->animation(), -1.0f));
        // First step 0 -> 0.7 backwards: 0 m to the seam at 0, then 1 -> 0.7 is -0.3 m.
        REQUIRE(c.update(0.3f));
        CHECK(c.root_motion().translation.x == doctest::Approx(-0.3f).epsilon(1e-5));
        // 32 more steps of 0.3 and one of 0.1: 9.9 + 0.1 = 10 s in all, -10 m.
        const glm::vec3 d = glm::vec3(-0.3f, 0, 0) + rm_travel(c, 32, 0.3f) + rm_travel(c, 1, 0.1f);
        CHECK(d.x == doctest::Approx(-10.0f).epsilon(1e-5));
    }
    SUBCASE("a time set between updates is where the next step starts") {
        REQUIRE(c.update(0.25f));
        // Jump to 0.5 s by hand: the next step runs 0.5 -> 0.6, 0.1 m; the jump is no motion.
        REQUIRE(c.update_animation_time(c.get_animation_parameters(0)->animation(), 0.5f));
        REQUIRE(c.update(0.1f));
        CHECK(c.root_motion().translation.x == doctest::Approx(0.1f));
    }
    SUBCASE("update(0) and a paused instance move nothing") {
        REQUIRE(c.update(0.25f));
        CHECK(c.root_motion().translation.x == doctest::Approx(0.25f));
        REQUIRE(c.update(0.0f));
        CHECK(c.root_motion() == anim::root_motion_delta{});
    }
}

TEST_CASE("root motion: yaw only, 90 degrees per cycle, turns 900 degrees in 10 cycles") {
    rm_scene s;
    anim::animation_controller c(s.scene, *s.actor);
    anim::root_motion_settings settings;
    settings.bone = "Hips";
    settings.mode = anim::root_motion_mode::yaw;
    REQUIRE(c.set_root_motion(settings));
    REQUIRE(c.add_animation(anim::animation_parameters(rm_turn("turn", 90.0f)).set_looped()) == 0);
    // dt = 0.25 s turns 22.5 degrees a step; 40 steps are 10 s: 10 * 90 = 900 degrees. The
    // heading composed from the deltas is then 900 - 2 * 360 = 180 degrees about +y.
    float degrees = 0.0f;
    glm::quat heading(1.0f, 0.0f, 0.0f, 0.0f);
    for (int i = 0; i < 40; ++i) {
        REQUIRE(c.update(0.25f));
        const glm::quat r = c.root_motion().rotation;
        CHECK(r.x == doctest::Approx(0.0f));
        CHECK(r.z == doctest::Approx(0.0f));
        degrees += 2.0f * std::atan2(r.y, r.w) * 180.0f / rm_pi;
        heading = heading * r;
    }
    CHECK(degrees == doctest::Approx(900.0f).epsilon(1e-4));
    // 180 degrees about +y: (w, y) = (cos 90, sin 90) = (0, +-1).
    CHECK(std::abs(heading.w) == doctest::Approx(0.0f).epsilon(1e-4));
    CHECK(std::abs(heading.y) == doctest::Approx(1.0f).epsilon(1e-4));
    // Keep in place: the extracted yaw leaves the pose, so the hips face forward.
    CHECK(s.hips->local_transform().rotation.w == doctest::Approx(1.0f));
}

TEST_CASE("root motion: a turning walk's translation is in the frame of its start heading") {
    rm_scene s;
    anim::animation_controller c(s.scene, *s.actor);
    anim::root_motion_settings settings;
    settings.bone = "Hips";
    settings.mode = anim::root_motion_mode::ground_translation | anim::root_motion_mode::yaw;
    REQUIRE(c.set_root_motion(settings));
    // Hips at 0 s: at the origin facing +z (identity); at 1 s: at (1, 0, 0), turned 90 degrees
    // about +y (so +z became +x).
    auto a = anim_test::empty_animation("arc", 1.0f);
    auto& t = a->add_transform_track("Hips");
    REQUIRE(t.add_key({0.0f, {0, 0, 0}, glm::quat(1, 0, 0, 0)}));
    REQUIRE(t.add_key({1.0f, {1, 0, 0}, glm::angleAxis(rm_pi / 2.0f, glm::vec3(0, 1, 0))}));
    REQUIRE(c.add_animation(anim::animation_parameters(a).set_looped()) == 0);
    // Two half steps: 0 -> 0.5: position (0.5, 0, 0), heading 45 degrees. In the start frame
    // (identity) the first delta is (0.5, 0, 0) turning 45. The second: (1,0,0) - (0.5,0,0) =
    // (0.5, 0, 0) seen from a 45-degree heading: rotate by -45 about y, i.e. x' = 0.5 cos 45,
    // z' = 0.5 sin 45 (rotating (1,0,0) by -45 about +y gives (cos 45, 0, sin 45)).
    REQUIRE(c.update(0.5f));
    anim::root_motion_delta first = c.root_motion();
    CHECK(first.translation.x == doctest::Approx(0.5f));
    CHECK(first.translation.z == doctest::Approx(0.0f));
    REQUIRE(c.update(0.5f));
    const anim::root_motion_delta second = c.root_motion();
    CHECK(second.translation.x == doctest::Approx(0.5f * std::sqrt(0.5f)));
    CHECK(second.translation.z == doctest::Approx(0.5f * std::sqrt(0.5f)));
    // Composed, the two are the whole cycle: at (1, 0, 0), turned 90 degrees.
    anim::transform character;
    anim::apply_root_motion(character, first);
    anim::apply_root_motion(character, second);
    CHECK(character.position.x == doctest::Approx(1.0f));
    CHECK(character.position.z == doctest::Approx(0.0f).epsilon(1e-5));
    CHECK(character.rotation.w == doctest::Approx(std::sqrt(0.5f)));
    CHECK(character.rotation.y == doctest::Approx(std::sqrt(0.5f)));
}

TEST_CASE("root motion: instances blend by weight as the pose does; additive adds its motion") {
    rm_scene s;
    anim::animation_controller c(s.scene, *s.actor);
    REQUIRE(c.set_root_motion(rm_ground()));
    // Walk 1 m/s at weight 0.25, run 3 m/s at weight 0.75 (later in the list): the first sets
    // the delta, the second lerps toward its own by 0.75. dt = 0.1:
    // 0.1 + (0.3 - 0.1) * 0.75 = 0.1 + 0.15 = 0.25 m (= 0.25 * 0.1 + 0.75 * 0.3).
    REQUIRE(c.add_animation(anim::animation_parameters(rm_walk("walk", 1.0f)).set_looped().set_weight(0.25f)) == 0);
    REQUIRE(c.add_animation(anim::animation_parameters(rm_walk("run", 3.0f)).set_looped().set_weight(0.75f)) == 1);
    REQUIRE(c.update(0.1f));
    CHECK(c.root_motion().translation.x == doctest::Approx(0.25f));

    SUBCASE("an additive instance on a higher layer adds its delta times its weight") {
        // A 2 m/s additive walk at weight 0.5 adds 0.2 * 0.5 = 0.1 m: 0.25 + 0.1 = 0.35 m.
        REQUIRE(c.add_animation(anim::animation_parameters(rm_walk("lean", 2.0f))
                                    .set_looped()
                                    .set_additive()
                                    .set_weight(0.5f)
                                    .set_layer(1)) == 2);
        REQUIRE(c.update(0.1f));
        CHECK(c.root_motion().translation.x == doctest::Approx(0.35f));
    }
    SUBCASE("a paused instance blends in no motion, as it blends in a still pose") {
        // The run paused (speed 0) at weight 0.75: 0.1 + (0 - 0.1) * 0.75 = 0.025 m.
        REQUIRE(c.update_animation_speed(c.get_animation_parameters(1)->animation(), 0.0f));
        REQUIRE(c.update(0.1f));
        CHECK(c.root_motion().translation.x == doctest::Approx(0.025f));
    }
    SUBCASE("weight as of the step: a fade-in ramps the run's share") {
        // Run restarted at weight 0 fading to 1 over 0.2 s: after the 0.1 s step its weight is
        // 0.5, so 0.1 + (0.3 - 0.1) * 0.5 = 0.2 m.
        REQUIRE(c.update_animation_weight(c.get_animation_parameters(1)->animation(), 0.0f));
        REQUIRE(c.update_animation_weight(c.get_animation_parameters(1)->animation(), 1.0f, 0.2f));
        REQUIRE(c.update(0.1f));
        CHECK(c.root_motion().translation.x == doctest::Approx(0.2f));
    }
}

TEST_CASE("root motion: keep in place pins the extracted components in the pose") {
    rm_scene s;
    anim::animation_controller c(s.scene, *s.actor);
    REQUIRE(c.add_animation(anim::animation_parameters(rm_walk("walk", 1.0f)).set_looped()) == 0);
    SUBCASE("ground plane: x and z are 0, the vertical bob stays") {
        REQUIRE(c.set_root_motion(rm_ground(true)));
        // At 0.25 s the hips are at lerp((0,0,0), (0.5,0.1,0), 0.5) = (0.25, 0.05, 0).
        REQUIRE(c.update(0.25f));
        CHECK(c.root_motion().translation.x == doctest::Approx(0.25f));
        CHECK(s.hips->position().x == 0.0f);
        CHECK(s.hips->position().y == doctest::Approx(0.05f));
        CHECK(s.hips->position().z == 0.0f);
    }
    SUBCASE("not kept: the pose moves as without root motion") {
        REQUIRE(c.set_root_motion(rm_ground(false)));
        REQUIRE(c.update(0.25f));
        CHECK(s.hips->position().x == doctest::Approx(0.25f));
    }
    SUBCASE("cleared: no motion, the pose moves") {
        REQUIRE(c.set_root_motion(rm_ground(true)));
        c.clear_root_motion();
        CHECK(!c.has_root_motion());
        REQUIRE(c.update(0.25f));
        CHECK(c.root_motion() == anim::root_motion_delta{});
        CHECK(s.hips->position().x == doctest::Approx(0.25f));
    }
}

TEST_CASE("root motion: a skeleton bone as the root, with deferred bone evaluation") {
    anim::scene scene;
    const auto ch = anim_test::make_character(scene, "Actor", 2);
    anim::basic_embedded_controller<anim::default_value_types, rm_deferred> c(scene, *ch.actor);
    auto a = anim_test::empty_animation("walk", 1.0f);
    auto& t = a->add_transform_track("bone0", anim::channel::position);
    REQUIRE(t.add_key({0.0f, {0, 1, 0}}));
    REQUIRE(t.add_key({1.0f, {2, 1, 0}}));
    REQUIRE(c.add_animation(anim::animation_parameters(a).set_looped()) == 0);
    anim::root_motion_settings settings;
    settings.bone = "bone0";
    settings.mode = anim::root_motion_mode::full_translation;
    REQUIRE(c.set_root_motion(settings));
    // 0.5 s of 2 m/s: (1, 0, 0); full translation, so the pose keeps nothing: (0, 0, 0).
    REQUIRE(c.update(0.5f));
    CHECK(c.root_motion().translation.x == doctest::Approx(1.0f));
    c.evaluate_bones();
    // The embedded skeleton's bone pose is the bone node's own transform.
    CHECK(ch.bones[0]->position() == glm::vec3(0.0f));
}

TEST_CASE("root motion: bad settings are rejected with nothing changed") {
    rm_scene s;
    anim::animation_controller c(s.scene, *s.actor);
    REQUIRE(c.set_root_motion(rm_ground()));
    SUBCASE("unknown bone") {
        auto bad = rm_ground();
        bad.bone = "Hipz";
        const anim::status st = c.set_root_motion(bad);
        CHECK(st.code() == anim::errc::invalid_argument);
        CHECK(st.message().find("'Hipz'") != std::string::npos);
        CHECK(st.message().find("'Actor'") != std::string::npos);
    }
    SUBCASE("NaN up axis") {
        auto bad = rm_ground();
        bad.up = glm::vec3(0.0f, std::nanf(""), 0.0f);
        const anim::status st = c.set_root_motion(bad);
        CHECK(st.code() == anim::errc::invalid_argument);
        CHECK(st.message().find("up axis") != std::string::npos);
    }
    SUBCASE("zero up axis and empty mode") {
        auto bad = rm_ground();
        bad.up = glm::vec3(0.0f);
        CHECK(c.set_root_motion(bad).code() == anim::errc::invalid_argument);
        bad = rm_ground();
        bad.mode = anim::root_motion_mode::none;
        CHECK(c.set_root_motion(bad).code() == anim::errc::invalid_argument);
    }
    // The earlier settings stay.
    CHECK(c.has_root_motion());
    CHECK(c.get_root_motion_settings().bone == "Hips");
    CHECK(c.get_root_motion_settings().mode == anim::root_motion_mode::ground_translation);
}

TEST_CASE("root motion: the up axis is a setting (+z up) and is normalised") {
    rm_scene s;
    anim::animation_controller c(s.scene, *s.actor);
    auto settings = rm_ground();
    settings.up = glm::vec3(0.0f, 0.0f, 2.0f);
    REQUIRE(c.set_root_motion(settings));
    CHECK(c.get_root_motion_settings().up == glm::vec3(0, 0, 1));
    // With +z up the walk's y bob is in the ground plane: at 0.25 s (0.25, 0.05, 0) all moves.
    REQUIRE(c.add_animation(anim::animation_parameters(rm_walk("walk", 1.0f)).set_looped()) == 0);
    REQUIRE(c.update(0.25f));
    CHECK(c.root_motion().translation.x == doctest::Approx(0.25f));
    CHECK(c.root_motion().translation.y == doctest::Approx(0.05f));
    CHECK(s.hips->position() == glm::vec3(0.0f));
}

// The same walk through the foreign scene graphs: the delta comes from the clip alone, the
// keep-in-place rewrite goes through the adapter's local transforms.
// At 0.25 s: hips at (0.25, 0.05, 0) in the clip; delta 0.25 m along x; pose (0, 0.05, 0).

#ifdef ANIM_HAVE_ASSIMP
TEST_CASE("root motion through the assimp adapter") {
    auto scene = std::make_unique<aiScene>();
    aiNode* model = new aiNode("Model");
    aiNode* hips = new aiNode("Hips");
    scene->mRootNode = model;
    model->addChildren(1, &hips);
    anim::assimp_adapter adapter(*scene);
    anim::basic_animation_controller<anim::assimp_adapter> c(adapter, model);
    REQUIRE(c.set_root_motion(rm_ground()));
    auto bad = rm_ground();
    bad.bone = "Spine";
    CHECK(c.set_root_motion(bad).code() == anim::errc::invalid_argument);
    REQUIRE(c.add_animation(anim::animation_parameters(rm_walk("walk", 1.0f)).set_looped()) == 0);
    REQUIRE(c.update(0.25f));
    CHECK(c.root_motion().translation.x == doctest::Approx(0.25f));
    CHECK(hips->mTransformation.a4 == doctest::Approx(0.0f));
    CHECK(hips->mTransformation.b4 == doctest::Approx(0.05f));
    CHECK(hips->mTransformation.c4 == doctest::Approx(0.0f));
}
#endif

#ifdef ANIM_HAVE_OSG
TEST_CASE("root motion through the OpenSceneGraph adapter") {
    osg::ref_ptr<osg::Group> world = new osg::Group;
    osg::ref_ptr<osg::PositionAttitudeTransform> actor = new osg::PositionAttitudeTransform;
    osg::ref_ptr<osg::MatrixTransform> hips = new osg::MatrixTransform;
    world->setName("World");
    actor->setName("Actor");
    hips->setName("Hips");
    world->addChild(actor);
    actor->addChild(hips);
    anim::osg_adapter adapter(*world);
    anim::basic_animation_controller<anim::osg_adapter> c(adapter, actor.get());
    REQUIRE(c.set_root_motion(rm_ground()));
    REQUIRE(c.add_animation(anim::animation_parameters(rm_walk("walk", 1.0f)).set_looped()) == 0);
    REQUIRE(c.update(0.25f));
    CHECK(c.root_motion().translation.x == doctest::Approx(0.25f));
    const osg::Vec3d at = hips->getMatrix().getTrans();
    CHECK(at.x() == doctest::Approx(0.0));
    CHECK(at.y() == doctest::Approx(0.05));
    CHECK(at.z() == doctest::Approx(0.0));
    // The walk over 10 cycles in steps of 0.3 s (33 of them, then 0.1 s): 10 m.
    const glm::vec3 d = glm::vec3(0.25f, 0, 0) + [&] {
        glm::vec3 sum(0.0f);
        for (int i = 0; i < 33; ++i) {
            REQUIRE(c.update(0.3f));
            sum += c.root_motion().translation;
        }
        return sum;
    }();
    // 0.25 + 9.9 = 10.15 m after 10.15 s.
    CHECK(d.x == doctest::Approx(10.15f).epsilon(1e-5));
}
#endif

TEST_CASE("root motion: set_root_motion after the controller's node was removed is an error, nothing read") {
    // Found by a long controller_fuzz run: the bone lookup read the removed node.
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    actor.create_child("Hips");
    anim::animation_controller c(scene, actor);
    scene.root().remove_child(actor);
    anim::root_motion_settings settings;
    settings.bone = "Hips";
    const anim::status s = c.set_root_motion(settings);
    REQUIRE_FALSE(s);
    CHECK(s.code() == anim::errc::invalid_state);
    CHECK(s.message() == "set_root_motion: animation controller: its node was removed from the scene");
    CHECK_FALSE(c.has_root_motion());
}
