// SPDX-License-Identifier: MIT
#pragma once
// What every scene importer in anim/io takes and gives back (docs/io.md).

#include <anim/resource/animation.hpp>
#include <anim/scene/embedded_scene.hpp>

#include <memory>
#include <vector>

namespace anim::io {

struct import_options {
    bool import_animations = true;
    /// Create the file's node tree under `parent` (with bones and morph counts). Without
    /// it only animations are read and import_result::root stays null.
    bool import_hierarchy = true;
};

struct import_result {
    /// The node created for the file's root, a child of `parent`. Place the controller here:
    /// transform tracks carry the file's node names, variant tracks (morph weights) carry
    /// paths relative to this node.
    scene_node* root = nullptr;
    /// In file order; names from the file (unnamed ones get "animation<i>").
    std::vector<std::shared_ptr<animation>> animations;
    /// One per mesh-carrying node that has bones or morph targets, in node order.
    std::vector<animated_model*> models;
};

}  // namespace anim::io
