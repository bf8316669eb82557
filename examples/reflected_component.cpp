// Animating the members of your own structs by name, with Boost.Hana reflection and no
// hand-written resolver (docs/scene_adapter.md, "Reflected structs"): once on the embedded
// scene graph, once through anim::reflect_member as a foreign adapter would use it.

#include <anim/anim.hpp>
#include <boost/hana/adapt_struct.hpp>
#include <boost/hana/define_struct.hpp>

#include <cstdio>
#include <memory>

namespace {

struct light_settings {
    BOOST_HANA_DEFINE_STRUCT(light_settings, (glm::vec3, Color), (float, Intensity));
};

}  // namespace

// A struct from a library you cannot edit, adapted from outside.
namespace engine {
struct camera {
    float fov = 60.0f;
};
}  // namespace engine
BOOST_HANA_ADAPT_STRUCT(engine::camera, fov);

int main() {
    anim::scene scene;
    auto& body = scene.root().create_child("Body");
    auto& lamp = body.create_child("Lamp");
    auto& light = lamp.add_reflected_component("Light", light_settings{{1, 1, 1}, 0.0f});

    // A one-second flicker: intensity 0 -> 4 -> 0, colour from white to orange.
    auto flicker = std::make_shared<anim::animation>("flicker");
    if (!flicker->set_length(1.0f)) return 1;
    auto intensity = flicker->add_variant_track<float>("Lamp/@Light/Intensity");
    auto color = flicker->add_variant_track<glm::vec3>("Lamp/@Light/Color");
    if (!intensity || !color) return 1;
    if (!intensity->add_key(0.0f, 0.0f) || !intensity->add_key(0.5f, 4.0f) || !intensity->add_key(1.0f, 0.0f)) return 1;
    if (!color->add_key(0.0f, glm::vec3(1, 1, 1)) || !color->add_key(1.0f, glm::vec3(1, 0.5f, 0))) return 1;

    anim::animation_controller controller(scene, body);
    controller.play_new(anim::animation_parameters(flicker).set_looped());
    for (int frame = 1; frame <= 4; ++frame) {
        if (!controller.update(0.25f)) return 1;
        std::printf("t=%.2f  Intensity=%.2f  Color=(%.3f, %.3f, %.3f)\n", static_cast<double>(frame) * 0.25,
                    static_cast<double>(light.data().Intensity), static_cast<double>(light.data().Color.x),
                    static_cast<double>(light.data().Color.y), static_cast<double>(light.data().Color.z));
    }
    if (!controller.binding_errors().empty()) return 1;

    // What a foreign adapter's resolve_attribute does with a struct it owns.
    using types = anim::default_value_types;
    engine::camera cam;
    auto fov = anim::reflect_member<types>(cam, "fov", types::index_of<float>, "camera");
    if (!fov) {
        std::printf("%s\n", fov.error().message().c_str());
        return 1;
    }
    fov->assign(types::variant{75.0f});
    std::printf("camera fov=%.1f\n", static_cast<double>(cam.fov));
    return cam.fov == 75.0f ? 0 : 1;
}
