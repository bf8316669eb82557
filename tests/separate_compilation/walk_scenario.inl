// The walk scenario's body, shared by walk_unit.cpp (the executable's build mode) and
// header_only_unit.cpp (header-only). Included inside a namespace that names the controller
// type `controller_type`.

walk_result walk() {
    walk_result r;
    anim::scene scene;
    auto& actor = scene.root().create_child("actor");
    auto& hips = actor.create_child("hips");
    auto clip = std::make_shared<anim::animation>("walk");
    if (!clip->set_length(1.0f)) return r;
    auto& track = clip->add_transform_track("hips");
    const glm::quat quarter_turn = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
    if (!track.add_key({0.0f, glm::vec3(0.0f), glm::quat(1, 0, 0, 0), glm::vec3(1.0f)})) return r;
    if (!track.add_key({1.0f, glm::vec3(4.0f, 0.0f, 0.0f), quarter_turn, glm::vec3(1.0f)})) return r;
    controller_type controller(scene, actor);
    if (controller.play_new(anim::animation_parameters(clip).set_looped()) != 0) return r;
    if (!controller.update(0.25f)) return r;
    r.position_at_quarter = hips.position();
    r.rotation_at_quarter = hips.rotation();
    if (!controller.update(0.5f)) return r;
    r.position_at_three_quarters = hips.position();
    r.ok = controller.last_error().ok();
    return r;
}
