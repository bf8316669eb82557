// Variant tracks dispatch their per-type work through a table made where the track is
// created (docs/benchmarks.md, "Compile time"): a clip built in another unit plays here, the
// tables survive copies and moves of tracks, both built-in blending policies are in them, and
// tracks created by a run-time type index work like typed ones. This file is compiled on its
// own (in no unity group), so it never creates the clip's string and vec2 tracks itself.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <string>
#include <variant>

namespace anim_test {
std::shared_ptr<anim::animation> make_label_clip();  // variant_kinds_clip_test.cpp
}

namespace {

struct exact_policies : anim::default_policies {
    using blending = anim::exact_rotation_blending;
};
using exact_controller = anim::basic_embedded_controller<anim::default_value_types, exact_policies>;

}  // namespace

TEST_CASE("a clip whose string and vec2 tracks were created in another unit plays and blends here") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    actor.set_variable("label", std::string("none"));
    actor.set_variable("offset", glm::vec2(-1.0f));
    const auto clip = anim_test::make_label_clip();
    REQUIRE(clip);
    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.play_new(anim::animation_parameters(clip).set_looped().set_time(0.25f)) == 0);
    REQUIRE(controller.update(0.0f));
    CHECK(*actor.variable_as<std::string>("label") == "idle");  // step: the key at 0
    CHECK(*actor.variable_as<glm::vec2>("offset") == glm::vec2(0.5f, 1.0f));

    // A second instance at 0.75 with weight 0.5: the vec2 lerps halfway from (0.5, 1) to
    // (1.5, 3); the string cannot interpolate, so any positive weight replaces it.
    REQUIRE(controller.play_new(anim::animation_parameters(clip).set_looped().set_time(0.75f).set_weight(0.5f)) == 1);
    REQUIRE(controller.update(0.0f));
    CHECK(*actor.variable_as<std::string>("label") == "run");
    CHECK(*actor.variable_as<glm::vec2>("offset") == glm::vec2(1.0f, 2.0f));
}

TEST_CASE("exact_rotation_blending blends quaternion variant tracks with exact slerp") {
    // Identity at weight 1, then a 2.5 rad turn about z at weight 0.2: exact slerp gives a
    // 0.5 rad turn, (cos 0.25, 0, 0, sin 0.25). fast_slerp is 2.2e-5 off in z here, beyond
    // the tolerance below, so the check tells the two apart.
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    actor.set_variable("q", anim::identity_rotation());
    auto a = std::make_shared<anim::animation>("A");
    auto b = std::make_shared<anim::animation>("B");
    REQUIRE(a->set_length(1.0f));
    REQUIRE(b->set_length(1.0f));
    REQUIRE(a->add_variant_track<glm::quat>("@/Variables/q")->add_key(0.0f, anim::identity_rotation()));
    REQUIRE(b->add_variant_track<glm::quat>("@/Variables/q")
                ->add_key(0.0f, glm::angleAxis(2.5f, glm::vec3(0.0f, 0.0f, 1.0f))));
    exact_controller controller(scene, actor);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped()) == 0);
    REQUIRE(controller.play_new(anim::animation_parameters(b).set_looped().set_weight(0.2f)) == 1);
    REQUIRE(controller.update(0.0f));
    const glm::quat q = *actor.variable_as<glm::quat>("q");
    CHECK(q.w == doctest::Approx(std::cos(0.25)).epsilon(2e-6));
    CHECK(q.x == doctest::Approx(0.0).epsilon(1e-7));
    CHECK(q.y == doctest::Approx(0.0).epsilon(1e-7));
    CHECK(std::abs(q.z - std::sin(0.25)) < 2e-6);
}

TEST_CASE("variant track copies and moves keep keys, tangents and type") {
    using track_type = anim::animation::variant_track;
    track_type original("@/Variables/v", std::in_place_type<glm::vec3>, anim::interpolation::cubic);
    REQUIRE(original.add_key(0.0f, glm::vec3(1, 2, 3)));
    REQUIRE(original.add_key(1.0f, glm::vec3(4, 5, 6), glm::vec3(0.5f), glm::vec3(-0.5f)));
    REQUIRE(original.has_tangents());

    track_type copy(original);
    REQUIRE(original.add_key(2.0f, glm::vec3(7, 8, 9)));  // the copy keeps its own arrays
    CHECK(copy.size() == 2);
    CHECK(original.size() == 3);
    CHECK(copy.holds<glm::vec3>());
    CHECK(copy.effective_mode() == anim::interpolation::cubic);
    CHECK(std::get<glm::vec3>(copy.value(1)) == glm::vec3(4, 5, 6));
    CHECK(copy.has_tangents());
    CHECK(std::get<glm::vec3>(copy.in_tangent(0)) == glm::vec3(0.0f));  // earlier keys get zero tangents
    CHECK(std::get<glm::vec3>(copy.in_tangent(1)) == glm::vec3(0.5f));
    CHECK(std::get<glm::vec3>(copy.out_tangent(1)) == glm::vec3(-0.5f));

    track_type moved(std::move(copy));
    CHECK(moved.size() == 2);
    CHECK(std::get<glm::vec3>(moved.out_tangent(1)) == glm::vec3(-0.5f));

    // Assignment takes the other track's type: a float track becomes a vec3 track.
    track_type other("@/Variables/f", std::in_place_type<float>);
    REQUIRE(other.add_key(0.0f, 1.5f));
    CHECK(!other.has_tangents());
    other = moved;
    CHECK(other.holds<glm::vec3>());
    CHECK(std::string(other.type_name()) == "vec3");
    CHECK(other.name() == "@/Variables/v");
    CHECK(std::get<glm::vec3>(other.in_tangent(1)) == glm::vec3(0.5f));
    const auto& self = other;
    other = self;  // self-assignment changes nothing
    CHECK(other.size() == 2);
    CHECK(std::get<glm::vec3>(other.value(0)) == glm::vec3(1, 2, 3));

    // Back to a float track without tangents by move assignment.
    track_type floats("@/Variables/g", std::in_place_type<float>);
    REQUIRE(floats.add_key(0.0f, 2.0f));
    other = std::move(floats);
    CHECK(other.holds<float>());
    CHECK(!other.has_tangents());
    CHECK(std::get<float>(other.value(0)) == 2.0f);
    CHECK(std::get<float>(other.in_tangent(0)) == 0.0f);  // no tangents: the type's zero

    // Bulk keys without tangents drop the tangents a track had.
    const float times[] = {0.0f, 1.0f};
    const glm::vec3 values[] = {glm::vec3(0.0f), glm::vec3(1.0f)};
    REQUIRE(original.set_keys<glm::vec3>(times, values));
    CHECK(!original.has_tangents());
    CHECK(original.size() == 2);
}

TEST_CASE("a track created by run-time type index samples like a typed one") {
    anim::animation clip("runtime");
    REQUIRE(clip.set_length(1.0f));
    auto track = clip.add_variant_track("@/Variables/i", anim::default_value_types::index_of<int>);
    REQUIRE(track);
    CHECK(std::string((*track)->type_name()) == "int");
    REQUIRE((*track)->add_key(0.0f, anim::animation::value_type(0)));
    REQUIRE((*track)->add_key(1.0f, 10));
    anim::frame_hint hint;
    // 2.5 rounds half away from zero (docs/resource.md).
    CHECK(std::get<int>((*track)->sample(0.25f, 1.0f, false, hint)) == 3);
    // The same name with the typed call finds it; another type is an error.
    CHECK(clip.add_variant_track<int>("@/Variables/i"));
    const auto wrong = clip.add_variant_track<float>("@/Variables/i");
    REQUIRE(!wrong);
    CHECK(wrong.error().code() == anim::errc::duplicate_name);
    CHECK(wrong.error().message() == "variant track '@/Variables/i' already exists with type int, requested float");
    // An index past the list changes nothing.
    const auto past = clip.add_variant_track("@/Variables/j", anim::default_value_types::size);
    REQUIRE(!past);
    CHECK(past.error().code() == anim::errc::out_of_range);
    CHECK(clip.variant_tracks().size() == 1);
#if ANIM_HAS_EXCEPTIONS
    // Sampling as a type the track does not hold throws what std::get throws.
    CHECK_THROWS_AS((void)(*track)->sample_as<float>(0.5f, 1.0f, false, hint), std::bad_variant_access);
#endif
}
