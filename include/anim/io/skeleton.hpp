// SPDX-License-Identifier: MIT
#pragma once
// What a reader gives besides the clips: the file's node tree as plain data (names tracks
// bind by, parents, rest transforms, models), so that any scene graph can be built from it
// (docs/io.md, "Scene-free reads").

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace anim::io {

struct skeleton_node {
    /// Unique within the file: what transform tracks bind by (docs/io.md, "Names").
    std::string name;
    /// As the file gives it; empty for an unnamed node (and for the root a reader adds).
    std::string file_name;
    /// Index in file_skeleton::nodes, always smaller than this node's; npos for the root.
    std::size_t parent = npos;
    /// The rest (bind) local transform from the file.
    transform rest;
    /// The node's index in the file (glTF: its index in "nodes"; BVH: joints and End Sites
    /// in file order; assimp: depth-first order); npos for a root a reader adds.
    std::size_t file_index = npos;
};

/// A node that carries a mesh with bones or morph targets.
struct skeleton_model {
    std::size_t node = npos;               // index in file_skeleton::nodes
    std::vector<std::size_t> bones;        // indices in file_skeleton::nodes, in the skin's order
    std::vector<float> morph_weights;      // initial weights; size = morph count
    std::vector<glm::mat4> inverse_binds;  // empty, or one per bone (docs/io.md, "Skinning")
};

struct file_skeleton {
    /// Parents before children, children in file order; nodes[0] is the root when not empty.
    std::vector<skeleton_node> nodes;
    /// In node order.
    std::vector<skeleton_model> models;

    /// Index of the node called `name` (the unique name), or npos. Linear: for set-up code.
    std::size_t find(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < nodes.size(); ++i)
            if (nodes[i].name == name) return i;
        return npos;
    }

    /// Calls set_local(i, nodes[i].rest) for every node: puts a scene built from this
    /// skeleton back into the file's rest pose (a foreign graph's adapter, say).
    template <class SetLocal>
    void apply_rest_pose(SetLocal&& set_local) const {
        for (std::size_t i = 0; i < nodes.size(); ++i) set_local(i, nodes[i].rest);
    }
};

}  // namespace anim::io
