// SPDX-License-Identifier: MIT
#pragma once
// Scene adapter over assimp's own node tree: the controller animates an aiScene in place
// (needs libassimp; not part of <anim/anim.hpp>). What it maps and what it does not is in
// docs/scene_adapter.md ("assimp").
//
//   aiScene* s = importer.ReadFile(...);   // or one built by hand
//   anim::basic_animation_controller<anim::assimp_adapter> controller(*s, *s->mRootNode);

#include <anim/core/math.hpp>
#include <anim/core/status.hpp>
#include <anim/core/type_list.hpp>
#include <anim/resource/animation.hpp>
#include <anim/resource/value_traits.hpp>
#include <anim/scene/adapters/matrix_transform.hpp>
#include <anim/scene/attribute_path.hpp>
#include <anim/scene/node_attribute.hpp>
#include <anim/scene/scene_adapter.hpp>

#include <assimp/scene.h>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <variant>
#include <vector>

namespace anim {

/// The bones of the meshes attached to one node, each the aiNode of the bone's name.
struct assimp_skeleton {
    aiNode* owner = nullptr;
    std::vector<aiNode*> bones;
};

/// A resolved variant target on an aiScene.
struct assimp_attribute_handle {
    enum class kind : std::uint8_t { none, position, rotation, scale, morph };
    kind target = kind::none;
    aiNode* node = nullptr;
    std::size_t index = 0;  ///< morph index

    friend bool operator==(const assimp_attribute_handle&, const assimp_attribute_handle&) = default;
};

template <class ValueTypes = default_value_types>
class basic_assimp_adapter {
public:
    using value_types = ValueTypes;
    using value_type = typename ValueTypes::variant;
    using node_handle = aiNode*;
    using skeleton_handle = const assimp_skeleton*;
    using attribute_handle = assimp_attribute_handle;

    /// Refers to `scene`, which must outlive every copy. Copies share the caches below.
    explicit basic_assimp_adapter(aiScene& scene) : state_(std::make_shared<state>()) {
        state_->scene = &scene;
        rebuild();
    }

    aiScene& scene() const noexcept { return *state_->scene; }

    /// Call after adding, removing or renaming nodes, meshes or bones of the scene: the
    /// controller re-resolves its bindings and the skeleton and transform caches are rebuilt.
    void notify_structure_changed() {
        ++state_->version;
        rebuild();
    }

    // --- hierarchy ---------------------------------------------------------------------

    std::string_view name(node_handle n) const noexcept { return {n->mName.data, n->mName.length}; }
    node_handle parent(node_handle n) const noexcept { return n->mParent; }
    std::size_t child_count(node_handle n) const noexcept { return n->mNumChildren; }
    node_handle child(node_handle n, std::size_t i) const noexcept { return n->mChildren[i]; }

    /// Decomposed mTransformation. When the matrix is still the one this adapter wrote, the
    /// transform it was composed from is returned, so untouched channels never drift.
    transform local_transform(node_handle n) const noexcept {
        const auto it = state_->transforms.find(n);
        if (it != state_->transforms.end() && it->second.valid && it->second.matrix == n->mTransformation)
            return it->second.value;
        return decompose_matrix(to_glm(n->mTransformation));
    }

    void set_local_transform(node_handle n, const transform& t) const noexcept {
        n->mTransformation = to_assimp(compose_matrix(t));
        const auto it = state_->transforms.find(n);
        if (it != state_->transforms.end()) it->second = {n->mTransformation, t, true};
    }

    // --- skeletons ---------------------------------------------------------------------

    /// The bones of the meshes on node n (their aiBone names looked up in the tree), or null.
    skeleton_handle skeleton(node_handle n) const noexcept {
        const auto it = state_->skeleton_of.find(n);
        return it == state_->skeleton_of.end() ? nullptr : &state_->skeletons[it->second];
    }
    std::size_t bone_count(skeleton_handle s) const noexcept { return s->bones.size(); }
    node_handle bone_node(skeleton_handle s, std::size_t i) const noexcept { return s->bones[i]; }
    transform bone_pose(skeleton_handle s, std::size_t i) const noexcept { return local_transform(s->bones[i]); }
    /// Writes only bone i's node and its own cache entry: safe for different skeletons at once.
    void set_bone_pose(skeleton_handle s, std::size_t i, const transform& t) const noexcept {
        set_local_transform(s->bones[i], t);
    }

    // --- variant attributes --------------------------------------------------------------

    /// Node attributes Position (vec3), Rotation (quat), Scale (vec3); component
    /// "AnimatedModel": Morphs/N (float), the weight of anim mesh N of every mesh on the node.
    result<attribute_handle> resolve_attribute(node_handle n, const attribute_path& path, std::size_t type_index) {
        using kind = attribute_handle::kind;
        if (!n) return status{errc::unresolved_binding, "no target node"};
        const std::string where = "node '" + std::string(name(n)) + "'";
        if (path.component.empty()) {
            const auto attribute =
                resolve_node_attribute(path, where, transform_attributes, "an aiNode has Position, Rotation, Scale");
            if (!attribute) return attribute.error();
            if (auto s = check_node_attribute_type<ValueTypes>(*attribute, where, type_index); !s) return s;
            const kind k = *attribute == node_attribute::rotation ? kind::rotation
                           : *attribute == node_attribute::scale  ? kind::scale
                                                                  : kind::position;
            return attribute_handle{k, n, 0};
        }
        if (path.component != "AnimatedModel" || path.component_index != 0)
            return status{errc::unresolved_binding, where + " has no component '" + std::string(path.component) +
                                                        "' #" + std::to_string(path.component_index) +
                                                        " (an aiNode has only AnimatedModel #0, its meshes' morphs)"};
        if (path.attribute != "Morphs")
            return status{errc::unresolved_binding, "component 'AnimatedModel' of " + where + " has no attribute '" +
                                                        std::string(path.attribute) + "'"};
        std::size_t index = 0;
        const char* first = path.sub.data();
        const char* last = first + path.sub.size();
        const auto [end, ec] = std::from_chars(first, last, index);
        if (path.sub.empty() || ec != std::errc{} || end != last)
            return status{errc::unresolved_binding,
                          "morph index '" + std::string(path.sub) + "' of " + where + " is not a decimal number"};
        const std::size_t have = morph_count(n);
        if (index >= have)
            return status{errc::unresolved_binding,
                          where + " has no morph " + std::to_string(index) + " (it has " + std::to_string(have) + ")"};
        if (auto s = detail::check_value_type<float, ValueTypes>("Morphs", where, type_index); !s) return s;
        return attribute_handle{kind::morph, n, index};
    }

    void write_attribute(const attribute_handle& h, const value_type& value) const {
        using kind = attribute_handle::kind;
        if (h.target == kind::none) return;
        transform t = h.target == kind::morph ? transform{} : local_transform(h.node);
        switch (h.target) {
        case kind::position:
            if constexpr (ValueTypes::template contains<glm::vec3>)
                if (const auto* p = std::get_if<glm::vec3>(&value)) t.position = *p, set_local_transform(h.node, t);
            return;
        case kind::rotation:
            if constexpr (ValueTypes::template contains<glm::quat>)
                if (const auto* q = std::get_if<glm::quat>(&value)) t.rotation = *q, set_local_transform(h.node, t);
            return;
        case kind::scale:
            if constexpr (ValueTypes::template contains<glm::vec3>)
                if (const auto* s = std::get_if<glm::vec3>(&value)) t.scale = *s, set_local_transform(h.node, t);
            return;
        case kind::morph:
            if constexpr (ValueTypes::template contains<float>)
                if (const auto* w = std::get_if<float>(&value)) {
                    // Bounds-checked: meshes may be edited without notify_structure_changed().
                    for (unsigned m = 0; m < h.node->mNumMeshes; ++m) {
                        const unsigned mesh = h.node->mMeshes[m];
                        if (mesh >= state_->scene->mNumMeshes) continue;
                        aiMesh* me = state_->scene->mMeshes[mesh];
                        if (h.index < me->mNumAnimMeshes) me->mAnimMeshes[h.index]->mWeight = *w;
                    }
                }
            return;
        case kind::none: return;
        }
    }

    std::uint64_t structure_version() const noexcept { return state_->version; }

    static glm::dmat4 to_glm(const aiMatrix4x4& m) noexcept {
        // aiMatrix4x4 is row-major with column vectors: row r is a..d, column c is 1..4.
        const float rows[4][4] = {
            {m.a1, m.a2, m.a3, m.a4}, {m.b1, m.b2, m.b3, m.b4}, {m.c1, m.c2, m.c3, m.c4}, {m.d1, m.d2, m.d3, m.d4}};
        glm::dmat4 g(1.0);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) g[c][r] = static_cast<double>(rows[r][c]);
        return g;
    }
    static aiMatrix4x4 to_assimp(const glm::dmat4& g) noexcept {
        const auto f = [&](int r, int c) { return static_cast<ai_real>(g[c][r]); };
        return aiMatrix4x4(f(0, 0), f(0, 1), f(0, 2), f(0, 3), f(1, 0), f(1, 1), f(1, 2), f(1, 3), f(2, 0), f(2, 1),
                           f(2, 2), f(2, 3), f(3, 0), f(3, 1), f(3, 2), f(3, 3));
    }

private:
    struct cached_transform {
        aiMatrix4x4 matrix;
        transform value;
        bool valid = false;
    };
    struct state {
        aiScene* scene = nullptr;
        std::uint64_t version = 0;
        std::vector<assimp_skeleton> skeletons;
        std::unordered_map<const aiNode*, std::size_t> skeleton_of;
        // One entry per node, created here so that per-frame writes never insert.
        std::unordered_map<const aiNode*, cached_transform> transforms;
    };

    std::size_t morph_count(node_handle n) const noexcept {
        std::size_t most = 0;
        for (unsigned m = 0; m < n->mNumMeshes; ++m)
            if (n->mMeshes[m] < state_->scene->mNumMeshes)
                most = std::max<std::size_t>(most, state_->scene->mMeshes[n->mMeshes[m]]->mNumAnimMeshes);
        return most;
    }

    void rebuild() {
        state& st = *state_;
        st.skeletons.clear();
        st.skeleton_of.clear();
        st.transforms.clear();
        aiNode* root = st.scene->mRootNode;
        if (!root) return;
        visit(root);
    }

    void visit(aiNode* n) {
        state& st = *state_;
        st.transforms.emplace(n, cached_transform{});
        assimp_skeleton sk{n, {}};
        for (unsigned m = 0; m < n->mNumMeshes; ++m) {
            if (n->mMeshes[m] >= st.scene->mNumMeshes) continue;
            const aiMesh* mesh = st.scene->mMeshes[n->mMeshes[m]];
            for (unsigned b = 0; b < mesh->mNumBones; ++b) {
                aiNode* bone = st.scene->mRootNode->FindNode(mesh->mBones[b]->mName);
                if (bone && std::find(sk.bones.begin(), sk.bones.end(), bone) == sk.bones.end())
                    sk.bones.push_back(bone);
            }
        }
        if (!sk.bones.empty()) {
            st.skeleton_of.emplace(n, st.skeletons.size());
            st.skeletons.push_back(std::move(sk));
        }
        for (unsigned c = 0; c < n->mNumChildren; ++c) visit(n->mChildren[c]);
    }

    std::shared_ptr<state> state_;
};

using assimp_adapter = basic_assimp_adapter<>;

static_assert(scene_adapter<assimp_adapter>, "the assimp adapter must satisfy anim::scene_adapter");

}  // namespace anim
