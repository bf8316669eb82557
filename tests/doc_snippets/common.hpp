// Names the docs' code blocks use without declaring them (tests/doc_snippets/doc_snippets.cmake).
#pragma once

#include <anim/anim.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace doc_context {
// Animations a snippet plays, a frame's time step and a library to resolve names with.
inline std::shared_ptr<const anim::animation> walk, x, y;
inline float dt = 1.0f / 60.0f;
struct animation_library {
    std::shared_ptr<const anim::animation> find(const std::string&) const { return walk; }
};
inline animation_library library;
inline anim::scene scene;
inline anim::scene_node& actor = scene.root().create_child("Actor");
inline anim::scene_node& lamp = actor.create_child("Lamp");
inline anim::animation_controller controller(scene, actor);
inline anim::animation_controller other(scene, actor.create_child("Other"));
inline std::string path = "walk.fbx";
}  // namespace doc_context
