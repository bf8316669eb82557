#pragma once
// Small animations and scenes that many tests build, in one place. Each helper REQUIREs
// that building succeeded, so a test using it fails at the helper, not later.

#include <anim/anim.hpp>
#include <doctest/doctest.h>

#include <memory>
#include <string>
#include <vector>

namespace anim_test {

/// An animation of `length` seconds without tracks (tests add their own).
inline std::shared_ptr<anim::animation> empty_animation(const std::string& name, float length = 1.0f) {
    auto a = std::make_shared<anim::animation>(name);
    REQUIRE(a->set_length(length));
    return a;
}

/// One position track for the controller's own node ("") holding `position` (one key at 0).
inline std::shared_ptr<anim::animation> constant_position(const std::string& name, glm::vec3 position,
                                                          float length = 1.0f) {
    auto a = empty_animation(name, length);
    REQUIRE(a->add_transform_track("", anim::channel::position).add_key({0.0f, position}));
    return a;
}

/// The controller's own node moves from the origin at 0 s to `to` at `length`.
inline std::shared_ptr<anim::animation> line_animation(const std::string& name, float length, glm::vec3 to) {
    auto a = empty_animation(name, length);
    auto& track = a->add_transform_track("", anim::channel::position);
    REQUIRE(track.add_key({0.0f, {0, 0, 0}}));
    REQUIRE(track.add_key({length, to}));
    return a;
}

/// A character: a node under the scene root with an animated model whose bones are a chain
/// of `bone_count` nodes "bone0" (child of the actor), "bone1" (child of bone0), ...
struct character {
    anim::scene_node* actor = nullptr;
    std::vector<anim::scene_node*> bones;
};

inline character make_character(anim::scene& scene, const std::string& name, int bone_count) {
    character c;
    c.actor = &scene.root().create_child(name);
    auto& model = c.actor->add_animated_model();
    anim::scene_node* parent = c.actor;
    for (int b = 0; b < bone_count; ++b) {
        parent = &parent->create_child("bone" + std::to_string(b));
        model.add_bone(*parent);
        c.bones.push_back(parent);
    }
    return c;
}

}  // namespace anim_test
