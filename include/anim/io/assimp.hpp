// SPDX-License-Identifier: MIT
#pragma once
// Import through assimp (any format it reads: BVH, FBX, Collada, glTF, ...): every
// aiAnimation with per-channel keys in seconds, the node tree, bones and morph weights into
// the embedded scene. Needs libassimp (link assimp::assimp). Rules in docs/io.md.

#include <anim/io/detail/imported_animation.hpp>
#include <anim/io/detail/scene_plan.hpp>
#include <anim/io/import.hpp>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

namespace anim::io {

namespace detail {

inline glm::vec3 to_glm(const aiVector3D& v) { return {v.x, v.y, v.z}; }
inline glm::quat to_glm(const aiQuaternion& q) { return {q.w, q.x, q.y, q.z}; }

// aiMatrix4x4 is row-major (a1..a4 is the first row), glm column-major.
inline glm::mat4 to_glm(const aiMatrix4x4& m) {
    glm::mat4 r;
    for (unsigned row = 0; row < 4; ++row)
        for (unsigned col = 0; col < 4; ++col)
            r[static_cast<glm::length_t>(col)][static_cast<glm::length_t>(row)] = m[row][col];
    return r;
}

inline transform decompose(const aiMatrix4x4& m) {
    aiVector3D s, p;
    aiQuaternion r;
    m.Decompose(s, r, p);
    return {to_glm(p), to_glm(r), to_glm(s)};
}

// A node's transform follows the rules of key values (docs/io.md, "Values checked as keys
// are"): every matrix element a finite float, the decomposed position and scale within
// +-1e18, a rotation that is not the zero quaternion. `where` names the node.
inline status checked_node_transform(const aiMatrix4x4& m, const std::string& where, transform& out) {
    for (unsigned row = 0; row < 4; ++row)
        for (unsigned col = 0; col < 4; ++col)
            if (!std::isfinite(m[row][col]))
                return {errc::non_finite, where + ": transformation matrix element [" + std::to_string(row) + "][" +
                                              std::to_string(col) + "] is not a finite float"};
    transform t = decompose(m);
    if (!is_finite(t.position) || !is_finite(t.scale) || !anim::detail::within_key_bound(t.position) ||
        !anim::detail::within_key_bound(t.scale))
        return {errc::parse_error, where + ": transformation matrix has a translation or scale beyond +-1e18"};
    if (t.scale.x == 0.0f || t.scale.y == 0.0f || t.scale.z == 0.0f)
        t.rotation = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);  // undetermined: any will do, as in the glTF reader
    else if (!is_finite(t.rotation) || t.rotation == glm::quat(0.0f, 0.0f, 0.0f, 0.0f))
        return {errc::parse_error, where + ": transformation matrix does not decompose into a rotation"};
    else
        t.rotation = anim::detail::normalize_rotation(t.rotation);
    out = t;
    return {};
}

// assimp keeps an animation's time in ticks; 0 ticks per second means "unspecified".
inline double ticks_per_second(const aiAnimation& a) { return a.mTicksPerSecond > 0.0 ? a.mTicksPerSecond : 25.0; }

template <class Key, class T, class Convert>
status read_assimp_keys(const Key* keys, unsigned count, double tps, imported_channel<T>& out, float& last,
                        const std::string& where, Convert convert) {
    out.times.reserve(count);
    out.values.reserve(count);
    for (unsigned k = 0; k < count; ++k) {
        const auto t = static_cast<float>(keys[k].mTime / tps);
        if (!is_finite(t)) return {errc::non_finite, where + " key #" + std::to_string(k) + " has a non-finite time"};
        out.times.push_back(t);
        out.values.push_back(convert(keys[k].mValue));
        last = std::max(last, t);
    }
    return {};
}

/// assimp names an unnamed glTF node by its place in the file, "nodes[<i>]"; the number
/// when `name` is such a name of a glTF source, else npos (docs/io.md, "Root and names").
inline std::size_t assimp_gltf_node_number(std::string_view path, std::string_view name) noexcept {
    const auto ends_with = [&](std::string_view ext) {
        if (path.size() < ext.size()) return false;
        for (std::size_t i = 0; i < ext.size(); ++i) {
            char c = path[path.size() - ext.size() + i];
            if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
            if (c != ext[i]) return false;
        }
        return true;
    };
    if (!ends_with(".gltf") && !ends_with(".glb")) return npos;
    constexpr std::string_view prefix = "nodes[";
    if (name.size() < prefix.size() + 2 || name.substr(0, prefix.size()) != prefix || name.back() != ']') return npos;
    const std::string_view digits = name.substr(prefix.size(), name.size() - prefix.size() - 1);
    if (digits.size() > 9) return npos;
    std::size_t n = 0;
    for (const char c : digits) {
        if (c < '0' || c > '9') return npos;
        n = n * 10 + static_cast<std::size_t>(c - '0');
    }
    return n;
}

}  // namespace detail

/// Reads a scene assimp has already read (for callers with their own Assimp::Importer
/// settings), no anim scene involved (docs/io.md, "Scene-free reads"). `path` names the
/// source in errors and warnings.
template <class ValueTypes = default_value_types>
result<basic_read_result<ValueTypes>> read_assimp_scene(const aiScene& scene_in, const std::string& path,
                                                        const import_options& options = {}) {
    basic_read_result<ValueTypes> out;
    const aiScene* ai = &scene_in;
    if (!ai->mRootNode) return status{errc::parse_error, path + ": the file has no node tree"};

    // --- node tree (planned first, created at the end) ---
    detail::scene_plan plan;
    std::vector<const aiNode*> ai_nodes;  // parallel to plan.nodes
    struct pending {
        const aiNode* node;
        std::size_t parent_index;
        std::size_t level;  // 1 for the root
    };
    std::vector<pending> stack{{ai->mRootNode, npos, 1}};
    // Depth-first, children in file order (reverse push keeps the order).
    while (!stack.empty()) {
        const auto [node, parent_index, level] = stack.back();
        stack.pop_back();
        // The same bound as every reader's (docs/io.md, "Limits").
        if (level > detail::max_node_depth)
            return status{errc::parse_error, path + ": node '" + std::string(node->mName.C_Str()) +
                                                 "' is nested deeper than " + std::to_string(detail::max_node_depth) +
                                                 " levels"};
        // An unnamed glTF node ("nodes[<i>]" from assimp) is named as anim's glTF reader names it.
        const std::size_t number = detail::assimp_gltf_node_number(path, node->mName.C_Str());
        transform rest;
        if (auto s = detail::checked_node_transform(
                node->mTransformation,
                path + ": node #" + std::to_string(ai_nodes.size()) + " '" + std::string(node->mName.C_Str()) + "'",
                rest);
            !s)
            return s;
        const std::size_t i =
            plan.add(number != npos ? std::string() : std::string(node->mName.C_Str()), rest, parent_index, number);
        ai_nodes.push_back(node);
        for (unsigned c = node->mNumChildren; c-- > 0;) stack.push_back({node->mChildren[c], i, level + 1});
    }
    // Parents must precede children for commit(); depth-first pre-order gives that.
    std::unordered_map<std::string, std::size_t> by_original_name;
    // A repeated name refers to its first node (depth-first order), as binding does.
    for (std::size_t i = 0; i < ai_nodes.size(); ++i) by_original_name.emplace(ai_nodes[i]->mName.C_Str(), i);
    const std::vector<std::string> original_names = plan.names();
    plan.make_names_unique();
    const auto node_named = [&](const std::string& name) -> std::size_t {
        auto it = by_original_name.find(name);
        return it == by_original_name.end() ? npos : it->second;
    };

    // Meshes: the node carrying a mesh gets the animated model (bones, morph targets).
    for (std::size_t i = 0; i < ai_nodes.size(); ++i) {
        const aiNode* node = ai_nodes[i];
        for (unsigned m = 0; m < node->mNumMeshes; ++m) {
            if (node->mMeshes[m] >= ai->mNumMeshes)
                return status{errc::parse_error, path + ": node '" + original_names[i] + "' refers to mesh #" +
                                                     std::to_string(node->mMeshes[m]) + " of " +
                                                     std::to_string(ai->mNumMeshes)};
            const aiMesh* mesh = ai->mMeshes[node->mMeshes[m]];
            if (mesh->mNumBones == 0 && mesh->mNumAnimMeshes == 0) continue;
            auto& planned = plan.nodes[i];
            planned.has_model = true;
            for (unsigned b = 0; b < mesh->mNumBones; ++b) {
                const std::size_t bone = node_named(mesh->mBones[b]->mName.C_Str());
                if (bone == npos) {
                    // Skipped, not fatal: assimp itself keeps such a mesh (X/anim_test.x).
                    out.warnings.push_back(path + ": mesh '" + mesh->mName.C_Str() + "' has bone '" +
                                           mesh->mBones[b]->mName.C_Str() +
                                           "' with no node of that name; the bone is left out");
                    continue;
                }
                if (std::find(planned.bones.begin(), planned.bones.end(), bone) != planned.bones.end()) continue;
                // The offset matrix maps the mesh's space to the bone's in the bind pose: the
                // inverse bind matrix (docs/io.md, "Skinning"). A bone shared by two meshes of
                // one node keeps the first mesh's.
                const glm::mat4 offset = detail::to_glm(mesh->mBones[b]->mOffsetMatrix);
                for (glm::length_t c = 0; c < 4; ++c)
                    if (!is_finite(offset[c]))
                        return status{errc::non_finite, path + ": mesh '" + mesh->mName.C_Str() + "' bone '" +
                                                            mesh->mBones[b]->mName.C_Str() +
                                                            "' has a non-finite offset matrix"};
                planned.bones.push_back(bone);
                planned.inverse_binds.push_back(offset);
            }
            if (planned.morph_weights.size() < mesh->mNumAnimMeshes) {
                planned.morph_weights.resize(mesh->mNumAnimMeshes, 0.0f);
                for (unsigned k = 0; k < mesh->mNumAnimMeshes; ++k)
                    planned.morph_weights[k] = mesh->mAnimMeshes[k]->mWeight;
            }
        }
    }

    // --- animations ---
    if (options.import_animations) {
        for (unsigned a = 0; a < ai->mNumAnimations; ++a) {
            const aiAnimation& src = *ai->mAnimations[a];
            detail::imported_animation anim_in;
            anim_in.name = src.mName.length ? src.mName.C_Str() : "animation" + std::to_string(a);
            const double tps = detail::ticks_per_second(src);
            float last = 0.0f;
            for (unsigned c = 0; c < src.mNumChannels; ++c) {
                const aiNodeAnim& ch = *src.mChannels[c];
                const std::size_t node = node_named(ch.mNodeName.C_Str());
                detail::imported_transform_track t;
                // Tracks carry the name the node has in the scene (made unique above).
                t.name = node == npos ? std::string(ch.mNodeName.C_Str()) : plan.nodes[node].name;
                const std::string where = path + ": animation '" + anim_in.name + "' channel '" + t.name + "'";
                if (auto s = detail::read_assimp_keys(ch.mPositionKeys, ch.mNumPositionKeys, tps, t.position, last,
                                                      where + " position",
                                                      [](const aiVector3D& v) { return detail::to_glm(v); });
                    !s)
                    return s;
                if (auto s = detail::read_assimp_keys(ch.mRotationKeys, ch.mNumRotationKeys, tps, t.rotation, last,
                                                      where + " rotation",
                                                      [](const aiQuaternion& q) { return detail::to_glm(q); });
                    !s)
                    return s;
                if (auto s = detail::read_assimp_keys(ch.mScalingKeys, ch.mNumScalingKeys, tps, t.scale, last,
                                                      where + " scale",
                                                      [](const aiVector3D& v) { return detail::to_glm(v); });
                    !s)
                    return s;
                anim_in.transforms.push_back(std::move(t));
            }
            for (unsigned c = 0; c < src.mNumMorphMeshChannels; ++c) {
                const aiMeshMorphAnim& ch = *src.mMorphMeshChannels[c];
                // assimp names the channel after the node carrying the mesh (glTF and FBX
                // readers may append "*<mesh index>"); the weights go to that node's model.
                std::string target = ch.mName.C_Str();
                if (auto star = target.find('*'); star != std::string::npos) target.resize(star);
                const std::size_t node = node_named(target);
                const std::string where = path + ": animation '" + anim_in.name + "' morph channel '" + target + "'";
                if (node == npos) return status{errc::parse_error, where + ": no node of that name"};
                std::size_t targets = plan.nodes[node].morph_weights.size();
                for (unsigned k = 0; k < ch.mNumKeys; ++k)
                    for (unsigned v = 0; v < ch.mKeys[k].mNumValuesAndWeights; ++v) {
                        const std::size_t target_index = ch.mKeys[k].mValues[v];
                        // The mesh's own count when it has one; a sane bound otherwise.
                        const std::size_t limit =
                            plan.nodes[node].morph_weights.empty() ? 1024 : plan.nodes[node].morph_weights.size();
                        if (target_index >= limit)
                            return status{errc::parse_error, where + " key #" + std::to_string(k) + ": morph target " +
                                                                 std::to_string(target_index) + " but the mesh has " +
                                                                 std::to_string(plan.nodes[node].morph_weights.size())};
                        targets = std::max(targets, target_index + 1);
                    }
                if (plan.nodes[node].morph_weights.size() < targets) {
                    plan.nodes[node].morph_weights.resize(targets, 0.0f);
                    plan.nodes[node].has_model = true;
                }
                const std::string prefix = plan.path_from_root(node) + "@AnimatedModel/Morphs/";
                std::vector<detail::imported_float_track> tracks(targets);
                for (std::size_t m = 0; m < targets; ++m) tracks[m].name = prefix + std::to_string(m);
                for (unsigned k = 0; k < ch.mNumKeys; ++k) {
                    const aiMeshMorphKey& key = ch.mKeys[k];
                    const auto t = static_cast<float>(key.mTime / tps);
                    if (!is_finite(t))
                        return status{errc::non_finite,
                                      where + " key #" + std::to_string(k) + " has a non-finite time"};
                    last = std::max(last, t);
                    // A key lists only some targets; the others are 0 at that time.
                    for (auto& tr : tracks) tr.keys.times.push_back(t), tr.keys.values.push_back(0.0f);
                    for (unsigned v = 0; v < key.mNumValuesAndWeights; ++v)
                        tracks[key.mValues[v]].keys.values.back() = static_cast<float>(key.mWeights[v]);
                }
                for (auto& tr : tracks) anim_in.floats.push_back(std::move(tr));
            }
            anim_in.length = std::max(static_cast<float>(src.mDuration / tps), last);
            auto built = detail::build_animation<ValueTypes>(anim_in, path, out.warnings);
            if (!built) return built.error();
            out.animations.push_back(std::move(*built));
        }
    }
    out.skeleton = plan.to_skeleton(original_names);
    return out;
}

/// read_assimp_scene, then the node tree created under `parent`. On error nothing is created.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_assimp_scene(const aiScene& scene_in, const std::string& path,
                                                            basic_scene_node<ValueTypes>& parent,
                                                            const import_options& options = {}) {
    return detail::import_into(read_assimp_scene<ValueTypes>(scene_in, path, options), parent, options);
}

/// Reads `path` with assimp, no anim scene involved. The message of an error starts with the
/// path.
template <class ValueTypes = default_value_types>
result<basic_read_result<ValueTypes>> read_assimp(const std::string& path, const import_options& options = {}) {
    Assimp::Importer importer;
    // Without this FBX files get "$AssimpFbx$" helper nodes between a bone and its parent,
    // and the tracks would target those helpers instead of the bones.
    importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
    const aiScene* ai = importer.ReadFile(path, aiProcess_ValidateDataStructure);
    if (!ai) return status{errc::parse_error, path + ": assimp: " + importer.GetErrorString()};
    return read_assimp_scene<ValueTypes>(*ai, path, options);
}

/// Imports `path` with assimp under `parent`, a node of `scene`. On error nothing is created
/// and the message starts with the path.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_assimp(const std::string& path, basic_scene<ValueTypes>& scene,
                                                      basic_scene_node<ValueTypes>& parent,
                                                      const import_options& options = {}) {
    if (auto s = detail::check_parent(scene, parent, path); !s) return s;
    return detail::import_into(read_assimp<ValueTypes>(path, options), parent, options);
}

/// import_assimp under the scene's root.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_assimp(const std::string& path, basic_scene<ValueTypes>& scene,
                                                      const import_options& options = {}) {
    return import_assimp(path, scene, scene.root(), options);
}

}  // namespace anim::io
