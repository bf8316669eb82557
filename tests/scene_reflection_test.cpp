// Members of a user's own struct, reflected with Boost.Hana, animated by attribute name with
// no hand-written resolver (docs/scene_adapter.md, "Reflected structs").

#include <anim/anim.hpp>
#include <boost/hana/adapt_struct.hpp>
#include <boost/hana/define_struct.hpp>
#include <doctest/doctest.h>

#include <memory>
#include <string>
#include <vector>

namespace {

struct light_settings {
    BOOST_HANA_DEFINE_STRUCT(light_settings, (glm::vec3, Color), (float, Intensity), (std::string, Label),
                             (std::vector<int>, Channels));
};

}  // namespace

// A struct the user cannot change, adapted from outside.
namespace third_party {
struct camera {
    float fov = 60.0f;
    int priority = 0;
};
}  // namespace third_party
BOOST_HANA_ADAPT_STRUCT(third_party::camera, fov, priority);

namespace {

std::shared_ptr<anim::animation> clip() {
    auto a = std::make_shared<anim::animation>("lamp");
    REQUIRE(a->set_length(1.0f));
    return a;
}

}  // namespace

TEST_CASE("reflected component: members animate by name, linear values between keys") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& lamp = actor.create_child("Lamp");
    auto& light = lamp.add_reflected_component("Light", light_settings{{9, 9, 9}, 9.0f, "off", {1, 2}});

    auto a = clip();
    auto intensity = a->add_variant_track<float>("Lamp/@Light/Intensity");
    REQUIRE(intensity);
    REQUIRE(intensity->add_key(0.0f, 0.0f));
    REQUIRE(intensity->add_key(1.0f, 2.0f));
    auto color = a->add_variant_track<glm::vec3>("Lamp/@Light/Color");
    REQUIRE(color);
    REQUIRE(color->add_key(0.0f, glm::vec3(0, 0, 0)));
    REQUIRE(color->add_key(1.0f, glm::vec3(1, 0.5f, 0)));
    auto label = a->add_variant_track<std::string>("Lamp/@Light/Label", anim::interpolation::step);
    REQUIRE(label);
    REQUIRE(label->add_key(0.0f, std::string("on")));

    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_keep_on_completion()) == 0);
    REQUIRE(controller.update(0.25f));
    CHECK(controller.binding_errors().empty());
    CHECK(light.data().Intensity == doctest::Approx(0.5f));  // 0 + (2 - 0) * 0.25
    CHECK(light.data().Color.x == doctest::Approx(0.25f));   // (1, 0.5, 0) * 0.25
    CHECK(light.data().Color.y == doctest::Approx(0.125f));
    CHECK(light.data().Color.z == 0.0f);
    CHECK(light.data().Label == "on");
    CHECK(light.data().Channels == std::vector<int>{1, 2});  // no track: left alone

    REQUIRE(controller.update(0.5f));
    CHECK(light.data().Intensity == doctest::Approx(1.5f));  // t = 0.75
    CHECK(light.data().Color.x == doctest::Approx(0.75f));
}

TEST_CASE("reflected component: wrong type, unknown member and unsupported member type are reported once") {
    anim::scene scene;
    auto& actor = scene.root().create_child("Actor");
    auto& lamp = actor.create_child("Lamp");
    auto& light = lamp.add_reflected_component("Light", light_settings{{1, 1, 1}, 3.0f, "x", {}});

    auto a = clip();
    REQUIRE(a->add_variant_track<int>("Lamp/@Light/Intensity")->add_key(0.0f, 7));
    REQUIRE(a->add_variant_track<float>("Lamp/@Light/Brightness")->add_key(0.0f, 1.0f));
    REQUIRE(a->add_variant_track<float>("Lamp/@Light/Channels")->add_key(0.0f, 1.0f));

    anim::animation_controller controller(scene, actor);
    REQUIRE(controller.play_new(anim::animation_parameters(a).set_looped()) == 0);
    REQUIRE(controller.update(0.1f));
    REQUIRE(controller.update(0.1f));
    const auto& errors = controller.binding_errors();
    REQUIRE(errors.size() == 3);
    const auto has = [&](std::size_t i, const char* text) {
        return errors[i].message().find(text) != std::string::npos;
    };
    CHECK(errors[0].code() == anim::errc::type_mismatch);
    CHECK(has(0, "member 'Intensity'"));
    CHECK(has(0, "has type float but the track has type int"));
    CHECK(errors[1].code() == anim::errc::unresolved_binding);
    CHECK(has(1, "no member 'Brightness'"));
    CHECK(has(1, "members: Color, Intensity, Label, Channels"));
    CHECK(errors[2].code() == anim::errc::type_mismatch);
    CHECK(has(2, "member 'Channels'"));
    CHECK(has(2, "not in the value type list"));
    CHECK(light.data().Intensity == 3.0f);  // nothing written
}

TEST_CASE("reflect_member: the helper for foreign adapters, on a struct adapted from outside") {
    using types = anim::default_value_types;
    third_party::camera cam;
    auto fov = anim::reflect_member<types>(cam, "fov", types::index_of<float>, "camera");
    REQUIRE(fov);
    CHECK(fov->type_index == types::index_of<float>);
    fov->assign(types::variant{42.0f});
    CHECK(cam.fov == 42.0f);
    fov->assign(types::variant{7});  // another type: dropped
    CHECK(cam.fov == 42.0f);

    auto priority = anim::reflect_member<types>(cam, "priority", types::index_of<int>, "camera");
    REQUIRE(priority);
    priority->assign(types::variant{3});
    CHECK(cam.priority == 3);

    auto wrong = anim::reflect_member<types>(cam, "priority", types::index_of<float>, "camera");
    REQUIRE_FALSE(wrong);
    CHECK(wrong.error().message() == "member 'priority' of camera has type int but the track has type float");
    auto missing = anim::reflect_member<types>(cam, "zoom", types::index_of<float>, "camera");
    REQUIRE_FALSE(missing);
    CHECK(missing.error().message() == "camera has no member 'zoom' (members: fov, priority)");
    static_assert(anim::reflected_struct<third_party::camera>);
    static_assert(!anim::reflected_struct<int>);
}
