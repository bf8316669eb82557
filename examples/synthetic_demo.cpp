// Demo: two looping animations cross-faded on the embedded scene graph, with an additive
// layer on top, printed frame by frame.
//
//   walk: the actor sways on x (+-0.1) and bobs on y (0.05), keys every 0.25 s
//   run:  the same cycle with a wider sway (+-0.3) and a higher bob (0.15)
//   lean: additive, tilts the actor forward (rotation about z) and lowers it slightly
//
// At t = 1 s the controller cross-fades walk -> run over 0.5 s (play_existing_exclusive);
// at t = 1.5 s the lean layer fades in at weight 0.5. Footstep triggers are printed too.

#include <anim/anim.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace {

std::shared_ptr<anim::animation> make_locomotion(const char* name, float sway, float bob) {
    auto a = std::make_shared<anim::animation>(name);
    a->set_length(1.0f).ignore();
    // All channels: rotation and scale stay at rest, so the additive lean has a base to add to.
    auto& root = a->add_transform_track("");
    const float xs[] = {0.0f, sway, 0.0f, -sway, 0.0f};
    for (int k = 0; k <= 4; ++k) {
        const float y = (k % 2 == 1) ? bob : 0.0f;
        root.add_key({0.25f * static_cast<float>(k), {xs[k], y, 0.0f}}).ignore();
    }
    a->add_trigger(0.25f, std::string("left foot")).ignore();
    a->add_trigger(0.75f, std::string("right foot")).ignore();
    return a;
}

std::shared_ptr<anim::animation> make_lean() {
    auto a = std::make_shared<anim::animation>("lean");
    a->set_length(1.0f).ignore();
    auto& root = a->add_transform_track("");
    // The first key is the reference pose: additive layers add their difference to it.
    root.add_key({0.0f, {0, 0, 0}, glm::quat(1, 0, 0, 0)}).ignore();
    root.add_key({1.0f, {0, -0.2f, 0}, glm::angleAxis(glm::radians(-20.0f), glm::vec3(0, 0, 1))}).ignore();
    return a;
}

}  // namespace

int main() {
    anim::scene scene;
    anim::scene_node& actor = scene.root().create_child("Actor");
    anim::animation_controller controller(scene, actor);
    controller.set_error_callback([](const anim::status& s) { std::printf("error: %s\n", s.message().c_str()); });
    controller.set_trigger_callback([](auto&, const auto& event) {
        std::printf("        trigger %-10s from %s\n", std::get<std::string>(event.trigger->payload).c_str(),
                    event.animation->name().c_str());
    });

    const auto walk = make_locomotion("walk", 0.1f, 0.05f);
    const auto run = make_locomotion("run", 0.3f, 0.15f);
    const auto lean = make_lean();

    controller.play_new(anim::animation_parameters(walk).set_looped());

    const float dt = 0.1f;
    std::printf("  time  |        position          | lean deg |  instances (name weight)\n");
    for (int frame = 0; frame <= 25; ++frame) {
        const float now = frame * dt;
        if (frame == 10) controller.play_existing_exclusive(anim::animation_parameters(run).set_looped(), 0.5f);
        if (frame == 15)
            controller.play_new(
                anim::animation_parameters(lean).set_additive().set_layer(1).set_weight(0.5f).set_time(1.0f).set_speed(
                    0.0f),
                0.5f);
        if (!controller.update(frame == 0 ? 0.0f : dt)) return 1;

        const glm::vec3 p = actor.position();
        const float lean_deg = glm::degrees(2.0f * std::asin(glm::clamp(-actor.rotation().z, -1.0f, 1.0f)));
        // + 0.0f turns -0 into 0 for the printout.
        std::printf(" %5.2fs | (%6.3f, %6.3f, %6.3f) | %8.2f |", now, p.x + 0.0f, p.y + 0.0f, p.z + 0.0f,
                    lean_deg + 0.0f);
        for (std::size_t i = 0; i < controller.get_num_animations(); ++i) {
            const auto params = *controller.get_animation_parameters(i);
            std::printf("  %s %.2f", params.animation()->name().c_str(), params.weight);
        }
        std::printf("\n");
    }
    return 0;
}
