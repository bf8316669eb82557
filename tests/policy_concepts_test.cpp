// The policy concepts accept the defaults and partial replacements, and reject bundles with a
// missing or mis-typed member (the compile_fail_* ctest cases check the messages).

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <memory>
#include <type_traits>

namespace {

using params = anim::animation_parameters;
using types = anim::default_value_types;

struct step_only_blending {
    template <class T, class Channel>
    static void lerp(T& current, const T& sample, float weight, bool, Channel) {
        if (weight > 0.0f) current = sample;
    }
    template <class T, class Channel>
    static void add(T&, const T&, const T&, float, Channel) {}
};
struct replaced_blending : anim::default_policies {
    using blending = step_only_blending;
};
struct lerp_without_step {
    template <class T, class Channel>
    static void lerp(T&, const T&, float, Channel) {}
    template <class T, class Channel>
    static void add(T&, const T&, const T&, float, Channel) {}
};
struct vec3_only_blending {
    template <class Channel>
    static void lerp(glm::vec3&, const glm::vec3&, float, bool, Channel) {}
    template <class Channel>
    static void lerp(glm::quat&, const glm::quat&, float, bool, Channel) {}
    template <class Channel>
    static void add(glm::vec3&, const glm::vec3&, const glm::vec3&, float, Channel) {}
    template <class Channel>
    static void add(glm::quat&, const glm::quat&, const glm::quat&, float, Channel) {}
};
/// Blends every channel as the default does, except scale: the first writer's scale stays
/// (possible only because the policy is told the channel; position is a glm::vec3 too).
struct all_but_scale_blending : anim::default_blending {
    template <class T, class Channel>
    static void lerp(T& current, const T& sample, float weight, bool step, Channel c) {
        if constexpr (!std::is_same_v<Channel, anim::scale_tag>)
            anim::default_blending::lerp(current, sample, weight, step, c);
    }
    template <class T, class Channel>
    static void add(T& current, const T& sample, const T& reference, float weight, Channel c) {
        if constexpr (!std::is_same_v<Channel, anim::scale_tag>)
            anim::default_blending::add(current, sample, reference, weight, c);
    }
};
struct all_but_scale_policies : anim::default_policies {
    using blending = all_but_scale_blending;
};
struct no_auto_fade {
    static void update_weight(params&, float) {}
};
struct no_defer_flag {
    using scheduling = anim::default_scheduling;
    using fading = anim::linear_fading;
    using blending = anim::default_blending;
};

}  // namespace

TEST_CASE("policy concepts: defaults and replacements pass, broken policies fail") {
    static_assert(anim::controller_policies<anim::default_policies, params, types>);
    static_assert(anim::controller_policies<replaced_blending, params, types>);
    static_assert(anim::scheduling_policy<anim::default_scheduling, params>);
    static_assert(anim::fading_policy<anim::linear_fading, params>);
    static_assert(anim::blending_policy<anim::default_blending, types>);

    static_assert(!anim::blends<lerp_without_step, glm::vec3>);
    static_assert(!anim::blending_policy<lerp_without_step, types>);
    // Transforms alone are not enough when the value type list has strings, floats, ...
    static_assert(anim::blends<vec3_only_blending, glm::vec3>);
    static_assert(!anim::blending_policy<vec3_only_blending, types>);
    static_assert(anim::blending_policy<vec3_only_blending, anim::type_list<glm::vec3, glm::quat>>);
    static_assert(!anim::fading_policy<no_auto_fade, params>);
    static_assert(!anim::controller_policies<no_defer_flag, params, types>);

    // A replaced blending policy is used: step-only blending snaps to the later instance.
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto a = std::make_shared<anim::animation>("a");
    auto b = std::make_shared<anim::animation>("b");
    REQUIRE(a->set_length(1.0f));
    REQUIRE(b->set_length(1.0f));
    REQUIRE(a->add_transform_track("", anim::channel::position).add_key({0.0f, glm::vec3(1, 0, 0)}));
    REQUIRE(b->add_transform_track("", anim::channel::position).add_key({0.0f, glm::vec3(0, 1, 0)}));
    anim::basic_embedded_controller<types, replaced_blending> controller(scene, actor);
    controller.play_new(anim::animation_parameters(a).set_looped());
    controller.play_new(anim::animation_parameters(b).set_looped().set_weight(0.25f));
    REQUIRE(controller.update(0.1f));
    CHECK(actor.position() == glm::vec3(0, 1, 0));  // default blending would give (0.75, 0.25, 0)
}

TEST_CASE("a blending policy told the channel blends position but not scale (both glm::vec3)") {
    const auto clip = [](const char* name, glm::vec3 position, glm::quat rotation, glm::vec3 scale) {
        auto a = std::make_shared<anim::animation>(name);
        REQUIRE(a->set_length(1.0f));
        REQUIRE(a->add_transform_track("").add_key({0.0f, position, rotation, scale}));
        return a;
    };
    const auto a = clip("A", glm::vec3(0.0f), anim::identity_rotation(), glm::vec3(2.0f));
    const auto b = clip("B", glm::vec3(4.0f, 0.0f, 0.0f), glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1)),
                        glm::vec3(6.0f));
    anim::scene scene;
    anim::scene_node& node = scene.root().create_child("Actor");
    anim::basic_embedded_controller<anim::default_value_types, all_but_scale_policies> custom(scene, node);
    // A at weight 1 writes first; B at weight 0.5 blends into it.
    REQUIRE(custom.play_new(anim::animation_parameters(a).set_looped()) == 0);
    REQUIRE(custom.play_new(anim::animation_parameters(b).set_looped().set_weight(0.5f)) == 1);
    REQUIRE(custom.update(0.1f));
    // Position halfway from 0 to 4; rotation halfway to 90 degrees about z (45 degrees: w =
    // cos 22.5, z = sin 22.5, within the rotation bound); scale stays A's 2.
    CHECK(node.position().x == doctest::Approx(2.0f));
    CHECK(node.position().y == 0.0f);
    CHECK(node.rotation().w == doctest::Approx(0.9238795f).epsilon(1e-4));
    CHECK(node.rotation().z == doctest::Approx(0.3826834f).epsilon(1e-4));
    CHECK(node.scale() == glm::vec3(2.0f));

    // The default policy, on the same clips, blends the scale too: 2 + (6 - 2) * 0.5 = 4.
    anim::scene other_scene;
    anim::scene_node& other = other_scene.root().create_child("Actor");
    anim::animation_controller plain(other_scene, other);
    REQUIRE(plain.play_new(anim::animation_parameters(a).set_looped()) == 0);
    REQUIRE(plain.play_new(anim::animation_parameters(b).set_looped().set_weight(0.5f)) == 1);
    REQUIRE(plain.update(0.1f));
    CHECK(other.position().x == doctest::Approx(2.0f));
    CHECK(other.scale().x == doctest::Approx(4.0f));
}
