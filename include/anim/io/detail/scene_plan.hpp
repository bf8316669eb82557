// SPDX-License-Identifier: MIT
#pragma once
// Importer-side form of a node tree: read completely and checked first, then created in the
// embedded scene in one pass that cannot fail (no half-built scene after a broken file).

#include <anim/io/skeleton.hpp>
#include <anim/core/math.hpp>

#include <cassert>
#include <string>
#include <unordered_map>
#include <vector>

namespace anim::io::detail {

/// Deepest nesting of nodes any reader accepts, counted from a root of the file (level 1).
/// Real skeletons are a few dozen levels deep; the bound keeps a hostile file from building a
/// scene whose depth recursive code (an engine's, a user's) and per-node paths (O(depth)
/// each) would pay for (docs/io.md, "Limits").
inline constexpr std::size_t max_node_depth = 1000;

struct planned_node {
    std::string name;
    transform local;
    std::size_t parent = npos;         // index in scene_plan::nodes; npos for the root
    std::vector<std::size_t> bones;    // node indices; bones of the animated model on this node
    std::vector<float> morph_weights;  // initial weights; size = morph count
    bool has_model = false;
    std::size_t number = npos;  // what an unnamed node is numbered by (its index in the file), else npos
    // Empty, or one per bone, checked finite (docs/io.md, "Skinning").
    std::vector<glm::mat4> inverse_binds;
    std::size_t file_index = npos;  // the node's index in the file (docs/io.md); npos for an added root
};

struct scene_plan {
    std::vector<planned_node> nodes;  // parents before children, children in file order

    /// `number`: what an unnamed node is numbered by; `file_index`: npos means the plan index.
    std::size_t add(std::string name, const transform& local, std::size_t parent, std::size_t number = npos,
                    std::size_t file_index = npos) {
        const std::size_t index = nodes.size();
        nodes.push_back(
            {std::move(name), local, parent, {}, {}, false, number, {}, file_index == npos ? index : file_index});
        return nodes.size() - 1;
    }

    /// Names unique within the file: an unnamed node is "node<n>" (n = `number`, else the
    /// node's index in the plan), a repeated name gets "~<i>" appended on the later node (i =
    /// its index in the plan). A generated name never takes a name the file gives any node (or
    /// one generated before): then "~2", "~3", ... is appended until it is free. Tracks bind
    /// by name, so two nodes of one name could not be animated separately otherwise
    /// (docs/io.md). Linear in the total length of the names.
    void make_names_unique() {
        // Sets of names, as maps (<unordered_set> is not worth its parse).
        std::unordered_map<std::string, bool> given;
        for (const auto& n : nodes)
            if (!n.name.empty()) given.emplace(n.name, true);
        std::unordered_map<std::string, bool> used;
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            auto& n = nodes[i];
            // Generated names avoid every given one, so a given name is free until its first node.
            if (!n.name.empty() && used.emplace(n.name, true).second) continue;
            // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "literal" + string here.
            std::string base;
            if (n.name.empty())
                base.append("node").append(std::to_string(n.number != npos ? n.number : i));
            else
                base.append(n.name).append("~").append(std::to_string(i));
            std::string candidate = base;
            for (std::size_t k = 2; given.count(candidate) != 0 || used.count(candidate) != 0; ++k)
                candidate = std::string(base).append("~").append(std::to_string(k));
            used.emplace(candidate, true);
            n.name = std::move(candidate);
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

    /// The public description (docs/io.md, "Scene-free reads"); the plan is left empty.
    /// `file_name`: the names as the file gave them, captured before make_names_unique.
    file_skeleton to_skeleton(const std::vector<std::string>& file_names) {
        file_skeleton out;
        out.nodes.reserve(nodes.size());
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            auto& n = nodes[i];
            out.nodes.push_back({std::move(n.name), i < file_names.size() ? file_names[i] : std::string(), n.parent,
                                 n.local, n.file_index});
        }
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            auto& n = nodes[i];
            if (!n.has_model) continue;
            out.models.push_back({i, std::move(n.bones), std::move(n.morph_weights), std::move(n.inverse_binds)});
        }
        nodes.clear();
        return out;
    }

    /// The names as they stand (before make_names_unique: as the file gives them).
    std::vector<std::string> names() const {
        std::vector<std::string> out;
        out.reserve(nodes.size());
        for (const auto& n : nodes) out.push_back(n.name);
        return out;
    }
};

}  // namespace anim::io::detail
