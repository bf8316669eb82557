// The policy concepts accept the defaults and partial replacements, and reject bundles with a
// missing or mis-typed member (the compile_fail_* ctest cases check the messages).

#include <anim/anim.hpp>
#include <doctest/doctest.h>

namespace {

using params = anim::animation_parameters;
using types = anim::default_value_types;

struct step_only_blending {
    template <class T>
    static void lerp(T& current, const T& sample, float weight, bool) {
        if (weight > 0.0f) current = sample;
    }
    template <class T>
    static void add(T&, const T&, const T&, float) {}
};
struct replaced_blending : anim::default_policies {
    using blending = step_only_blending;
};
struct lerp_without_step {
    template <class T>
    static void lerp(T&, const T&, float) {}
    template <class T>
    static void add(T&, const T&, const T&, float) {}
};
struct vec3_only_blending {
    static void lerp(glm::vec3&, const glm::vec3&, float, bool) {}
    static void lerp(glm::quat&, const glm::quat&, float, bool) {}
    static void add(glm::vec3&, const glm::vec3&, const glm::vec3&, float) {}
    static void add(glm::quat&, const glm::quat&, const glm::quat&, float) {}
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
