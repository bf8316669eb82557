// SPDX-License-Identifier: MIT
#pragma once
// The cached structure behind an animated model's skinning matrices: which nodes lie between
// the model's node and its bones, and in which order to multiply their local matrices
// (docs/scene_adapter.md, "Skinning").

#include <anim/core/math.hpp>
#include <anim/core/transform_math.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace anim::detail {

/// Every node needed to bring the bones into the model node's space, each once, parents
/// first. Only the nodes between the model node, the bones and their lowest common ancestor
/// take part: what lies above that ancestor cancels out of inverse(world(model)) x
/// world(bone), so it is neither read nor multiplied.
template <class Node>
class skinning_plan {
public:
    bool built_for(std::uint64_t version) const noexcept { return built_ && version_ == version; }
    void invalidate() noexcept { built_ = false; }

    /// Precondition: every bone is a node of the model's scene (the tree has one root).
    void build(const Node& model, std::span<Node* const> bones, std::uint64_t version) {
        steps_.clear();
        bone_entry_.clear();
        std::vector<const Node*> up;  // the model node, its parent, ... the root
        std::unordered_map<const Node*, std::size_t> up_index;
        for (const Node* n = &model; n; n = n->parent()) {
            up_index.emplace(n, up.size());
            up.push_back(n);
        }
        // The lowest common ancestor: the highest node of the model's chain a bone reaches.
        std::size_t top = 0;
        {
            std::unordered_map<const Node*, bool> seen;  // a set (<unordered_set> is not worth its parse)
            for (const Node* bone : bones)
                for (const Node* n = bone; n; n = n->parent()) {
                    if (const auto it = up_index.find(n); it != up_index.end()) {
                        top = std::max(top, it->second);
                        break;
                    }
                    if (!seen.emplace(n, true).second) break;  // this path was walked already
                }
        }
        std::unordered_map<const Node*, std::uint32_t> entry;
        steps_.push_back({nullptr, 0, false});  // the model node: identity
        entry.emplace(up[0], 0u);
        // Going up: the parent's matrix in model space is the child's times inverse(child local).
        for (std::size_t j = 1; j <= top; ++j) {
            entry.emplace(up[j], static_cast<std::uint32_t>(j));
            steps_.push_back({&up[j - 1]->local_transform(), static_cast<std::uint32_t>(j - 1), true});
        }
        std::vector<const Node*> path;
        for (const Node* bone : bones) {
            path.clear();
            for (const Node* n = bone; !entry.contains(n); n = n->parent()) path.push_back(n);
            for (auto it = path.rbegin(); it != path.rend(); ++it) {
                entry.emplace(*it, static_cast<std::uint32_t>(steps_.size()));
                steps_.push_back({&(*it)->local_transform(), entry.at((*it)->parent()), false});
            }
            bone_entry_.push_back(entry.at(bone));
        }
        space_.assign(steps_.size(), glm::mat4(1.0f));
        version_ = version;
        built_ = true;
    }

    /// out[i] = (bone i in model space) x inverse_binds[i]. No allocation.
    /// Precondition: built; both spans have one element per bone.
    void evaluate(std::span<const glm::mat4> inverse_binds, std::span<glm::mat4> out) {
        for (std::size_t k = 1; k < steps_.size(); ++k) {
            const step& s = steps_[k];
            const glm::mat4 local = to_matrix(*s.local);
            space_[k] = space_[s.from] * (s.up ? glm::inverse(local) : local);
        }
        for (std::size_t i = 0; i < bone_entry_.size(); ++i) out[i] = space_[bone_entry_[i]] * inverse_binds[i];
    }

    /// How many nodes take part (the model node included): the per-frame work.
    std::size_t node_count() const noexcept { return steps_.size(); }

private:
    struct step {
        const transform* local;  // the node's own local transform, or (up) its child's on the model's chain
        std::uint32_t from;      // the entry this one is derived from
        bool up;
    };
    std::vector<step> steps_;  // entry 0 is the model node
    std::vector<std::uint32_t> bone_entry_;
    std::vector<glm::mat4> space_;  // per entry: the node's matrix in the model node's space
    std::uint64_t version_ = 0;
    bool built_ = false;
};

}  // namespace anim::detail
