// The translation unit whose compile time scripts/compile_time.sh measures (docs/benchmarks.md,
// "Compile time"): the single header, a scene with one bone, a clip with one transform track
// and one float variant track, played by one controller on the embedded scene, updated once,
// then evaluate_bones, as a typical user's file would.

#include <anim/anim.hpp>

#include <memory>

int compile_time_unit() {
    anim::scene scene;
    auto& actor = scene.root().create_child("actor");
    actor.create_child("hips");
    auto clip = std::make_shared<anim::animation>("walk");
    if (!clip->set_length(1.0f)) return 1;
    auto& track = clip->add_transform_track("hips");
    if (!track.add_key({0.0f, glm::vec3(0.0f), glm::quat(1, 0, 0, 0), glm::vec3(1.0f)})) return 1;
    auto speed = clip->add_variant_track<float>("@/Variables/speed");
    if (!speed || !speed->add_key(0.0f, 1.0f)) return 1;
    anim::animation_controller controller(scene, actor);
    controller.play_new(anim::animation_parameters(clip).set_looped());
    if (!controller.update(1.0f / 60.0f)) return 1;
    controller.evaluate_bones();
    return 0;
}
