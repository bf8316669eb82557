// SPDX-License-Identifier: MIT
#pragma once
// Importer-side form of a node tree: read completely and checked first, then created in the
// embedded scene in one pass that cannot fail (no half-built scene after a broken file).

#include <anim/io/import.hpp>

#include <string>
#include <unordered_map>
#include <vector>

namespace anim::io::detail {

struct planned_node {
    std::string name;
    transform local;
    std::size_t parent = npos;         // index in scene_plan::nodes; npos for the root
    std::vector<std::size_t> bones;    // node indices; bones of the animated model on this node
    std::vector<float> morph_weights;  // initial weights; size = morph count
    bool has_model = false;
};

struct scene_plan {
    std::vector<planned_node> nodes;  // parents before children, children in file order

    std::size_t add(std::string name, const transform& local, std::size_t parent) {
        nodes.push_back({std::move(name), local, parent, {}, {}, false});
        return nodes.size() - 1;
    }

    /// Names unique within the file: an unnamed node is "node<i>", a repeated name gets
    /// "~<i>" appended (i = the node's index in the plan). Tracks bind by name, so two
    /// nodes of one name could not be animated separately otherwise (docs/io.md).
    void make_names_unique() {
        std::unordered_map<std::string, std::size_t> seen;
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            auto& n = nodes[i];
            // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "literal" + string here.
            if (n.name.empty()) n.name.append("node").append(std::to_string(i));
            if (!seen.emplace(n.name, i).second) {
                n.name.append("~").append(std::to_string(i));
                seen.emplace(n.name, i);
            }
        }
    }

    /// Path of node `i` relative to the root node ("" for the root itself), as variant
    /// track names use it: "Child/Grandchild/".
    std::string path_from_root(std::size_t i) const {
        std::string path;
        while (i != npos && nodes[i].parent != npos) {
            path = nodes[i].name + "/" + path;
            i = nodes[i].parent;
        }
        return path;
    }

    /// Creates the nodes under `parent`; returns the root node. Cannot fail.
    scene_node* commit(scene_node& parent, std::vector<animated_model*>& models) const {
        std::vector<scene_node*> created(nodes.size(), nullptr);
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            scene_node& under = nodes[i].parent == npos ? parent : *created[nodes[i].parent];
            created[i] = &under.create_child(nodes[i].name);
            created[i]->set_local_transform(nodes[i].local);
        }
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            if (!nodes[i].has_model) continue;
            animated_model& m = created[i]->add_animated_model();
            std::vector<scene_node*> bones;
            for (std::size_t b : nodes[i].bones) bones.push_back(created[b]);
            m.set_bones(std::move(bones));
            m.set_morph_count(nodes[i].morph_weights.size());
            m.morph_weights() = nodes[i].morph_weights;
            models.push_back(&m);
        }
        return created.empty() ? nullptr : created[0];
    }
};

}  // namespace anim::io::detail
