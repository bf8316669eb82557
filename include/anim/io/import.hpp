// SPDX-License-Identifier: MIT
#pragma once
// What every reader and scene importer in anim/io takes and gives back (docs/io.md).

#include <anim/io/skeleton.hpp>
#include <anim/resource/animation.hpp>
#include <anim/scene/embedded_scene.hpp>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace anim::io {

struct import_options {
    bool import_animations = true;
    /// Create the file's node tree under `parent` (with bones and morph counts). Without
    /// it only animations are read and import_result::root stays null. Reads (read_*)
    /// always describe the tree.
    bool import_hierarchy = true;
};

/// A scene-free read: clips, the node tree as data, and what was tolerated.
template <class ValueTypes = default_value_types>
struct basic_read_result {
    /// In file order; names from the file (unnamed ones get "animation<i>").
    std::vector<std::shared_ptr<basic_animation<ValueTypes>>> animations;
    file_skeleton skeleton;
    /// What the reader tolerated and changed, one sentence each, naming the file.
    std::vector<std::string> warnings;
};
using read_result = basic_read_result<>;

template <class ValueTypes = default_value_types>
struct basic_import_result {
    using node_type = basic_scene_node<ValueTypes>;
    using animated_model_type = basic_animated_model<ValueTypes>;

    /// The node created for the file's root, a child of `parent`. Place the controller here:
    /// transform tracks carry the file's node names, variant tracks (morph weights) carry
    /// paths relative to this node.
    node_type* root = nullptr;
    /// In file order; names from the file (unnamed ones get "animation<i>").
    std::vector<std::shared_ptr<basic_animation<ValueTypes>>> animations;
    /// One per mesh-carrying node that has bones or morph targets, in node order
    /// (parallel to skeleton.models).
    std::vector<animated_model_type*> models;
    /// The created node of each skeleton node (parallel to skeleton.nodes).
    std::vector<node_type*> nodes;
    /// The created node of each file node index; null where the file's node is not in the
    /// scene (a glTF node outside the imported scene).
    std::vector<node_type*> file_nodes;
    file_skeleton skeleton;
    std::vector<std::string> warnings;

    /// The node created for the file's node `file_index`, or null.
    node_type* node_of_file_index(std::size_t file_index) const noexcept {
        return file_index < file_nodes.size() ? file_nodes[file_index] : nullptr;
    }

    /// Puts every created node back at the file's rest transform and every model's morph
    /// weights at the file's initial weights. Nodes the caller removed since must not be
    /// asked for (the pointers are not tracked).
    void restore_rest_pose() const {
        for (std::size_t i = 0; i < nodes.size(); ++i)
            if (nodes[i]) nodes[i]->set_local_transform(skeleton.nodes[i].rest);
        for (std::size_t m = 0; m < models.size(); ++m) {
            auto& weights = models[m]->morph_weights();
            const auto& initial = skeleton.models[m].morph_weights;
            for (std::size_t k = 0; k < weights.size() && k < initial.size(); ++k) weights[k] = initial[k];
        }
    }
};
using import_result = basic_import_result<>;

namespace detail {

/// Creates the skeleton's nodes under `parent` (with its models). Cannot fail: the read
/// checked everything before.
template <class ValueTypes>
void instantiate_skeleton(basic_import_result<ValueTypes>& out, basic_scene_node<ValueTypes>& parent) {
    const file_skeleton& sk = out.skeleton;
    out.nodes.assign(sk.nodes.size(), nullptr);
    std::size_t file_count = 0;
    for (const auto& n : sk.nodes)
        if (n.file_index != npos) file_count = std::max(file_count, n.file_index + 1);
    out.file_nodes.assign(file_count, nullptr);
    for (std::size_t i = 0; i < sk.nodes.size(); ++i) {
        auto& under = sk.nodes[i].parent == npos ? parent : *out.nodes[sk.nodes[i].parent];
        out.nodes[i] = &under.create_child(sk.nodes[i].name);
        out.nodes[i]->set_local_transform(sk.nodes[i].rest);
        if (sk.nodes[i].file_index != npos) out.file_nodes[sk.nodes[i].file_index] = out.nodes[i];
    }
    for (const auto& model : sk.models) {
        auto& m = out.nodes[model.node]->add_animated_model();
        std::vector<basic_scene_node<ValueTypes>*> bones;
        bones.reserve(model.bones.size());
        for (std::size_t b : model.bones) bones.push_back(out.nodes[b]);
        m.set_bones(std::move(bones));
        m.set_morph_count(model.morph_weights.size());
        m.morph_weights() = model.morph_weights;
        // Checked finite and one per bone by the reader: cannot fail here.
        if (!model.inverse_binds.empty()) (void)m.set_inverse_bind_matrices(model.inverse_binds);
        out.models.push_back(&m);
    }
    out.root = out.nodes.empty() ? nullptr : out.nodes[0];
}

/// The scene import every reader shares: `parent` must be a node of `scene`; on an error
/// nothing is created.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_into(result<basic_read_result<ValueTypes>> read,
                                                    basic_scene_node<ValueTypes>& parent,
                                                    const import_options& options) {
    if (!read) return read.error();
    basic_import_result<ValueTypes> out;
    out.animations = std::move(read->animations);
    out.skeleton = std::move(read->skeleton);
    out.warnings = std::move(read->warnings);
    if (options.import_hierarchy) instantiate_skeleton(out, parent);
    return out;
}

template <class ValueTypes>
status check_parent(const basic_scene<ValueTypes>& scene, const basic_scene_node<ValueTypes>& parent,
                    const std::string& source) {
    if (scene.node_id(&parent) == 0)
        return {errc::invalid_argument,
                source + ": the parent node '" + parent.name() + "' is not a node of the scene passed to the import"};
    return {};
}

}  // namespace detail

}  // namespace anim::io
