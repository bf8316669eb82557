// The blend scenario's body, shared by blend_unit.cpp (the executable's build mode) and
// header_only_unit.cpp (header-only). Included inside a namespace that names the controller
// type `controller_type`.

blend_result blend() {
    blend_result r;
    anim::scene scene;
    auto& actor = scene.root().create_child("actor");
    auto& hips = actor.create_child("hips");
    auto make_clip = [](const char* name, glm::vec3 position) {
        auto clip = std::make_shared<anim::animation>(name);
        const bool ok = clip->set_length(1.0f).ok() &&
                        clip->add_transform_track("hips").add_key({0.0f, position, glm::quat(1, 0, 0, 0)}).ok();
        return ok ? clip : nullptr;
    };
    const auto a = make_clip("a", {2.0f, 0.0f, 0.0f});
    const auto b = make_clip("b", {0.0f, 2.0f, 0.0f});
    if (!a || !b) return r;
    auto speed = a->add_variant_track<float>("@/Variables/speed");
    if (!speed || !speed->add_key(0.0f, 0.0f) || !speed->add_key(1.0f, 10.0f)) return r;
    controller_type controller(scene, actor);
    if (controller.play_new(anim::animation_parameters(a)) == anim::npos) return r;
    if (controller.play_new(anim::animation_parameters(b).set_weight(0.5f)) == anim::npos) return r;
    if (!controller.update(0.5f)) return r;
    r.position = hips.position();
    const float* value = actor.variable_as<float>("speed");
    if (!value) return r;
    r.speed = *value;
    r.ok = controller.last_error().ok() && controller.binding_errors().empty();
    return r;
}
