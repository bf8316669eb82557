// SPDX-License-Identifier: MIT
#pragma once
// The "AnimatedModel" component of the embedded scene: a skeleton of scene nodes plus morph
// weights.

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/scene/component.hpp>
#include <anim/scene/detail/skinning_plan.hpp>
#include <anim/scene/scene_fwd.hpp>

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anim {

/// The "AnimatedModel" component: a skeleton whose bones are scene nodes (usually
/// descendants of the model's node) plus morph weights. A bone's pose is its node's local
/// transform, so evaluating bone tracks writes the bone nodes.
template <class ValueTypes>
class basic_animated_model : public basic_component<ValueTypes> {
    using base = basic_component<ValueTypes>;

public:
    using node_type = basic_scene_node<ValueTypes>;
    static constexpr std::string_view component_type_name = "AnimatedModel";

    /// Appends a bone and returns its index. Precondition: `bone` belongs to the same scene.
    std::size_t add_bone(node_type& bone) {
        assert(&bone.scene() == &this->node().scene() && "bones must be nodes of the model's scene");
        bones_.push_back(&bone);
        bone_transforms_.push_back(bone.local_);
        if (bones_.size() == 1)
            bone_run_ = bone.local_;
        else if (bone_run_ && bone.local_ != bone_run_ + (bones_.size() - 1))
            bone_run_ = nullptr;
        if (!inverse_binds_.empty()) {
            // The pairing with inverse binds survives: the new bone starts with identity.
            inverse_binds_.emplace_back(1.0f);
            skinning_.emplace_back(1.0f);
        }
        skin_plan_.invalidate();
        this->node().bump_structure();
        return bones_.size() - 1;
    }
    /// Replaces the whole bone list and clears the inverse bind matrices (they belonged to the
    /// old list). Precondition: no null entries, all of the same scene.
    void set_bones(std::vector<node_type*> bones) {
        assert(std::none_of(bones.begin(), bones.end(), [](const node_type* b) { return b == nullptr; }));
        bones_ = std::move(bones);
        inverse_binds_.clear();
        skinning_.clear();
        refresh_bone_transforms();
        this->node().bump_structure();
    }
    std::size_t bone_count() const noexcept { return bones_.size(); }
    /// Precondition: i < bone_count().
    node_type& bone_node(std::size_t i) noexcept { return *bones_[i]; }
    const node_type& bone_node(std::size_t i) const noexcept { return *bones_[i]; }
    /// Index of the first bone whose node has this name, or npos.
    std::size_t find_bone(std::string_view name) const noexcept {
        for (std::size_t i = 0; i < bones_.size(); ++i)
            if (bones_[i]->name() == name) return i;
        return npos;
    }

    /// Resizing through this reference does not bump the structure version; prefer
    /// set_morph_count. Writes through the adapter are bounds-checked either way.
    std::vector<float>& morph_weights() noexcept { return morph_weights_; }
    const std::vector<float>& morph_weights() const noexcept { return morph_weights_; }
    std::size_t morph_count() const noexcept { return morph_weights_.size(); }
    /// New weights start at 0. A change of count bumps the structure version (morph
    /// bindings were range-checked against the old count).
    void set_morph_count(std::size_t n) {
        if (n == morph_weights_.size()) return;
        morph_weights_.resize(n, 0.0f);
        this->node().bump_structure();
    }

    // --- skinning (docs/scene_adapter.md, "Skinning") --------------------------------------

    /// One matrix per bone (bind-pose model space to bone space), or none to switch skinning
    /// off. Fails, changing nothing, on a count other than bone_count() or a non-finite
    /// matrix (the error names the bone). On success the skinning matrices are computed.
    status set_inverse_bind_matrices(std::vector<glm::mat4> matrices);
    const std::vector<glm::mat4>& inverse_bind_matrices() const noexcept { return inverse_binds_; }
    /// Per bone: inverse(world(model node)) x world(bone node) x inverse bind, as of the last
    /// update_skinning_matrices(); empty without inverse binds.
    const std::vector<glm::mat4>& skinning_matrices() const noexcept { return skinning_; }
    /// Recomputes the skinning matrices from the current node transforms. Without inverse
    /// binds it returns at once; otherwise it allocates only after a structure change.
    void update_skinning_matrices() {
        if (!inverse_binds_.empty()) compute_skinning();
    }

private:
    friend class basic_scene_node<ValueTypes>;
    friend class basic_embedded_adapter<ValueTypes>;

    explicit basic_animated_model(node_type& node) : base(node, std::string(component_type_name)) {}

    /// Drops bones that are about to be destroyed; `dying` is sorted.
    bool forget_bones(const std::vector<const node_type*>& dying) {
        const auto before = bones_.size();
        const bool skinned = !inverse_binds_.empty();
        std::size_t kept = 0;
        for (std::size_t i = 0; i < before; ++i) {
            if (std::binary_search(dying.begin(), dying.end(), bones_[i])) continue;
            // A bone's inverse bind leaves with it, so the rest stay paired with their bones.
            if (skinned) {
                inverse_binds_[kept] = inverse_binds_[i];
                skinning_[kept] = skinning_[i];
            }
            bones_[kept++] = bones_[i];
        }
        if (kept == before) return false;
        bones_.resize(kept);
        if (skinned) {
            inverse_binds_.resize(kept);
            skinning_.resize(kept);
        }
        refresh_bone_transforms();
        return true;
    }

    /// Bone i's local transform, reached without touching its node object: the adapter's
    /// per-frame write (docs/scene_adapter.md, "Memory layout"). Precondition: i < bone_count().
    transform& bone_transform(std::size_t i) noexcept { return bone_run_ ? bone_run_[i] : *bone_transforms_[i]; }

    void refresh_bone_transforms();
    void compute_skinning();

    std::vector<node_type*> bones_;
    // bones_[i]->local_, kept in step with bones_: a node's slot never moves while it lives.
    std::vector<transform*> bone_transforms_;
    // &bone 0's transform when bone i's transform is at bone_run_ + i for every i (bones
    // created in a row, in bone order), else null: then a pose write reads no pointer array.
    transform* bone_run_ = nullptr;
    std::vector<float> morph_weights_;
    std::vector<glm::mat4> inverse_binds_;  // empty, or one per bone
    std::vector<glm::mat4> skinning_;       // as many as inverse_binds_
    detail::skinning_plan<node_type> skin_plan_;
};

template <class ValueTypes>
void basic_animated_model<ValueTypes>::refresh_bone_transforms() {
    bone_transforms_.resize(bones_.size());
    bone_run_ = bones_.empty() ? nullptr : bones_.front()->local_;
    for (std::size_t i = 0; i < bones_.size(); ++i) {
        bone_transforms_[i] = bones_[i]->local_;
        if (bone_run_ && bone_transforms_[i] != bone_run_ + i) bone_run_ = nullptr;
    }
    skin_plan_.invalidate();
}

template <class ValueTypes>
status basic_animated_model<ValueTypes>::set_inverse_bind_matrices(std::vector<glm::mat4> matrices) {
    const auto where = [&] { return "animated model of node '" + this->node().name() + "'"; };
    if (!matrices.empty() && matrices.size() != bones_.size())
        return {errc::invalid_argument, where() + ": " + std::to_string(matrices.size()) +
                                            " inverse bind matrices for " + std::to_string(bones_.size()) + " bones"};
    for (std::size_t i = 0; i < matrices.size(); ++i)
        for (glm::length_t c = 0; c < 4; ++c)
            if (!is_finite(matrices[i][c]))
                return {errc::non_finite, where() + ": the inverse bind matrix of bone " + std::to_string(i) + " ('" +
                                              bones_[i]->name() + "') is not finite (column " + std::to_string(c) +
                                              ")"};
    inverse_binds_ = std::move(matrices);
    skinning_.assign(inverse_binds_.size(), glm::mat4(1.0f));
    skin_plan_.invalidate();
    update_skinning_matrices();
    return {};
}

template <class ValueTypes>
void basic_animated_model<ValueTypes>::compute_skinning() {
    // The plan holds node addresses: rebuilt after any structure change (one comparison to
    // notice) besides the bone-list changes that invalidate it directly.
    const std::uint64_t version = this->node().scene().structure_version();
    if (!skin_plan_.built_for(version))
        skin_plan_.build(this->node(), std::span<node_type* const>(bones_.data(), bones_.size()), version);
    skin_plan_.evaluate(inverse_binds_, skinning_);
}

using animated_model = basic_animated_model<>;

}  // namespace anim
